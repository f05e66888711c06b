//! The NGSIM column set and the two layouts (text format, portal CSV header).

use serde::{Deserialize, Serialize};

/// Every column of either format, in the portal order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Col {
    VehicleId,
    FrameId,
    TotalFrames,
    GlobalTime,
    LocalX,
    LocalY,
    GlobalX,
    GlobalY,
    VLength,
    VWidth,
    VClass,
    VVel,
    VAcc,
    LaneId,
    OZone,
    DZone,
    IntId,
    SectionId,
    Direction,
    Movement,
    Preceding,
    Following,
    SpaceHeadway,
    TimeHeadway,
    Location,
}

pub(crate) const NCOL: usize = 25;

/// All columns, indexable by `Col as usize`.
pub(crate) const ALL: [Col; NCOL] = [
    Col::VehicleId,
    Col::FrameId,
    Col::TotalFrames,
    Col::GlobalTime,
    Col::LocalX,
    Col::LocalY,
    Col::GlobalX,
    Col::GlobalY,
    Col::VLength,
    Col::VWidth,
    Col::VClass,
    Col::VVel,
    Col::VAcc,
    Col::LaneId,
    Col::OZone,
    Col::DZone,
    Col::IntId,
    Col::SectionId,
    Col::Direction,
    Col::Movement,
    Col::Preceding,
    Col::Following,
    Col::SpaceHeadway,
    Col::TimeHeadway,
    Col::Location,
];

/// The documented spelling (NGSIM data dictionary). Header names are matched ignoring case;
/// a match that needs case folding is noted ([`super::ProblemKind::ColumnNameCase`]).
pub(crate) const NAMES: [&str; NCOL] = [
    "Vehicle_ID",
    "Frame_ID",
    "Total_Frames",
    "Global_Time",
    "Local_X",
    "Local_Y",
    "Global_X",
    "Global_Y",
    "v_Length",
    "v_Width",
    "v_Class",
    "v_Vel",
    "v_Acc",
    "Lane_ID",
    "O_Zone",
    "D_Zone",
    "Int_ID",
    "Section_ID",
    "Direction",
    "Movement",
    "Preceding",
    "Following",
    "Space_Headway",
    "Time_Headway",
    "Location",
];

/// Columns of the original text files, in file order (18 fields, no header).
pub(crate) const TEXT_LAYOUT: [Col; 18] = [
    Col::VehicleId,
    Col::FrameId,
    Col::TotalFrames,
    Col::GlobalTime,
    Col::LocalX,
    Col::LocalY,
    Col::GlobalX,
    Col::GlobalY,
    Col::VLength,
    Col::VWidth,
    Col::VClass,
    Col::VVel,
    Col::VAcc,
    Col::LaneId,
    Col::Preceding,
    Col::Following,
    Col::SpaceHeadway,
    Col::TimeHeadway,
];

/// Columns a header must have: without them there is no trajectory to analyse.
pub(crate) const REQUIRED: [Col; 5] = [
    Col::VehicleId,
    Col::FrameId,
    Col::LocalY,
    Col::VVel,
    Col::LaneId,
];

/// Columns the store keeps or uses; the others are only checked to look numeric.
pub(crate) fn is_used(c: Col) -> bool {
    !matches!(
        c,
        Col::GlobalX
            | Col::GlobalY
            | Col::OZone
            | Col::DZone
            | Col::IntId
            | Col::SectionId
            | Col::Direction
            | Col::Movement
    )
}

pub(crate) fn name(c: Col) -> &'static str {
    NAMES[c as usize]
}

enum_with_all! {
    /// The detected file format.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum Format {
        /// The original per-period text files: 18 whitespace-separated columns, no header (24 for
        /// the arterial files, which add O_Zone, D_Zone, Int_ID, Section_ID, Direction and Movement
        /// after Lane_ID).
        #[serde(rename = "ngsim-text")]
        NgsimText,
        /// The data-portal CSV: a header line naming the columns (any order, any case).
        #[serde(rename = "portal-csv")]
        PortalCsv,
    }
}

impl Format {
    /// The format as the page's summary names it.
    pub fn label(self) -> &'static str {
        match self {
            Format::NgsimText => "NGSIM text (18/24 columns)",
            Format::PortalCsv => "data-portal CSV",
        }
    }
}
