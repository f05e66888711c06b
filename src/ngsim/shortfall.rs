//! Why no platoon qualifies on a lane ([`propose_platoons`](super::propose_platoons) found none): the counts of each
//! step of the selection (Section 2.1's criteria), computed here so the page and the CLI only
//! show them.

use super::platoon::{platoon_from, LaneDiagram, PlatoonOptions};
use serde::Serialize;

/// Why no platoon qualifies as a candidate on a lane ([`propose_platoons`](super::propose_platoons) found none), with
/// the counts of each step of the selection: the lane's vehicles, those left out as lane
/// changers or short stays, and of the chains the others lead, how many are too short, form
/// their oscillation outside the section, or show no growth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateShortfall {
    /// Vehicles on the lane.
    pub vehicles: usize,
    /// Of them, lane changers.
    pub lane_changers: usize,
    /// Of them, short stays (and not lane changers).
    pub short_stays: usize,
    /// Chains led by the others with fewer than [`PlatoonOptions::min_cars`] cars.
    pub too_short: usize,
    /// The most cars of any of those chains.
    pub longest: usize,
    /// Long enough, but the oscillation forms outside the section.
    pub formed_outside: usize,
    /// Long enough and formed inside, but no growth behind the leader.
    pub no_growth: usize,
    /// The reason as a sentence, for the page and the CLI.
    pub message: String,
}

/// The counts behind an empty [`propose_platoons`](super::propose_platoons) (see [`CandidateShortfall`]).
pub fn candidate_shortfall(diagram: &LaneDiagram, opts: &PlatoonOptions) -> CandidateShortfall {
    let vs = &diagram.vehicles;
    let lane_changers = vs.iter().filter(|v| v.changes_lane).count();
    let short_stays = vs.iter().filter(|v| v.short && !v.changes_lane).count();
    let (mut too_short, mut longest, mut formed_outside, mut no_growth) = (0, 0, 0, 0);
    for i in (0..vs.len()).filter(|&i| vs[i].exclusion().is_none()) {
        let Ok(p) = platoon_from(diagram, i, opts) else {
            too_short += 1;
            continue;
        };
        longest = longest.max(p.std.len());
        if p.std.len() < opts.min_cars {
            too_short += 1;
        } else if !p.formation_inside {
            formed_outside += 1;
        } else if p.growth <= 0.0 {
            no_growth += 1;
        }
    }
    let n = vs.len();
    let leaders = n - lane_changers - short_stays;
    let plural = |k: usize, one: &str, many: &str| {
        if k == 1 {
            format!("1 {one}")
        } else {
            format!("{k} {many}")
        }
    };
    let mut message = format!(
        "No platoon qualifies on this lane: of its {}, {} and {} (under {} s on the lane or {} × the section)",
        plural(n, "vehicle", "vehicles"),
        plural(lane_changers, "changes lanes", "change lanes"),
        plural(short_stays, "stays only shortly", "stay only shortly"),
        crate::budget::readable_number(opts.min_time_on_lane_s),
        crate::budget::readable_number(opts.min_section_fraction),
    );
    if leaders == 0 {
        message.push_str("; no vehicle is left to lead a platoon.");
    } else {
        let mut why = Vec::new();
        if too_short > 0 {
            why.push(format!(
                "{} fewer than {} cars (the longest has {longest})",
                plural(too_short, "chain has", "chains have"),
                opts.min_cars
            ));
        }
        if formed_outside > 0 {
            why.push(format!(
                "{} {} its oscillation outside the section",
                plural(formed_outside, "chain", "chains"),
                if formed_outside == 1 { "forms" } else { "form" }
            ));
        }
        if no_growth > 0 {
            why.push(format!(
                "{} no growth behind the leader",
                plural(no_growth, "chain shows", "chains show")
            ));
        }
        message.push_str(&format!(
            "; of the chains the other {} lead, {}.",
            leaders,
            why.join(", ")
        ));
    }
    CandidateShortfall {
        vehicles: n,
        lane_changers,
        short_stays,
        too_short,
        longest,
        formed_outside,
        no_growth,
        message,
    }
}
