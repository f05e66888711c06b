//! Calibration inputs from files, for the front ends that have a file system (the CLI's
//! `--reference FILE.csv` and `--platoon FILE`, the Python package's paths): each read bounded
//! by the limits ([`crate::experiment::read_capped_file`]), then parsed by the core's reader.

use super::platoon_record::{parse_platoon_record, PlatoonFileOptions, PlatoonRecord};
use super::reference::{read_reference_csv, Reference};
use crate::budget::Limits;
use crate::experiment::read_capped_file;
use crate::models::ParamError;
use crate::ngsim::file_name;
use std::path::Path;

/// `paper`, or the `car,std` CSV file at `path` ([`read_reference_csv`]). Errors name the
/// field `reference` and the file.
pub fn reference_file(path: &str, limits: &Limits) -> Result<Reference, ParamError> {
    if path == "paper" {
        return Ok(Reference::Paper);
    }
    let p = Path::new(path);
    let bytes =
        read_capped_file(p, limits).map_err(|e| ParamError::new("reference", e.to_string()))?;
    Ok(Reference::Curve(read_reference_csv(
        &bytes,
        &file_name(p),
        limits,
    )?))
}

/// The platoon file at `path` read with `opts` (its `file_name` set from the path):
/// [`parse_platoon_record`]. Errors name the field `platoon` and say `file:line:column`.
pub fn platoon_file(
    path: &Path,
    opts: PlatoonFileOptions,
    limits: &Limits,
) -> Result<PlatoonRecord, ParamError> {
    let bytes =
        read_capped_file(path, limits).map_err(|e| ParamError::new("platoon", e.to_string()))?;
    parse_platoon_record(
        &bytes,
        &PlatoonFileOptions {
            file_name: file_name(path),
            ..opts
        },
    )
}
