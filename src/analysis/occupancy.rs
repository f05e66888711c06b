//! The region of the speed–spacing plane a follower wanders over: a 2D histogram of its
//! (spacing, speed) samples over the analysis window, and the distance between two of them
//! (the histograms' overlap), so that "does the model's follower cover the same region as
//! the driver?" (the 2D region of the paper's future work) has a number.

use super::AnalysisError;
use serde::Serialize;

/// Most bins along one axis.
pub const MAX_BINS: usize = 1000;
/// Most cells of one histogram (spacing bins × speed bins).
pub const MAX_CELLS: usize = 250_000;
/// Bins per axis when none are asked for.
pub const DEFAULT_BINS: (usize, usize) = (40, 40);
/// The smallest cell of an axis whose range is taken from the data: 0.5 m of spacing and
/// 0.1 m/s of speed (about what a measured platoon resolves). A range narrower than its bins
/// of this width is padded to them, so that a follower at one steady state (its samples
/// apart by rounding noise, 10⁻⁶ m/s) fills one cell and not every bin.
pub const MIN_CELL: (f64, f64) = (0.5, 0.1);

/// A 2D histogram over the speed–spacing plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Occupancy {
    /// Spacing bin edges, m, increasing (bins + 1 of them).
    pub spacing_edges: Vec<f64>,
    /// Speed bin edges, m/s, increasing.
    pub speed_edges: Vec<f64>,
    /// `counts[spacing bin][speed bin]`: samples in each cell (a bin holds its lower edge; the
    /// last also its upper one).
    pub counts: Vec<Vec<u64>>,
    /// Samples inside the edges (the sum of `counts`).
    pub samples: u64,
    /// Samples outside the edges or not finite, left out of `counts`.
    pub outside: u64,
}

/// A distance between two occupancies, named.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distance {
    /// What is measured: `overlap`, 1 − Σ min(p, q) over the cells of the two histograms
    /// each normalised to sum 1 (0 for the same shares, 1 for disjoint regions).
    pub kind: &'static str,
    /// Its value.
    pub value: f64,
}

/// Checks bins per axis before anything is allocated: 1 to [`MAX_BINS`] each and at most
/// [`MAX_CELLS`] together. The message says which and the limits.
pub fn check_bins(spacing_bins: usize, speed_bins: usize) -> Result<(), AnalysisError> {
    let cells = spacing_bins as u128 * speed_bins as u128;
    if !(1..=MAX_BINS).contains(&spacing_bins)
        || !(1..=MAX_BINS).contains(&speed_bins)
        || cells > MAX_CELLS as u128
    {
        return Err(AnalysisError::Input(format!(
            "{spacing_bins}:{speed_bins}: spacing and speed bins are each a whole number from 1 to {MAX_BINS}, and together at most {MAX_CELLS} cells ({cells} asked)"
        )));
    }
    Ok(())
}

/// Where an axis' range comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RangeSource {
    /// Asked for: the edges span it exactly.
    Given,
    /// The data's range, at least `bins` minimum cells wide.
    Data,
    /// The data's range was narrower than `bins` minimum cells: the axis spans exactly that
    /// many, around the data.
    Padded,
}

/// One axis of a histogram: its edges and how they were chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// The bin edges, increasing (bins + 1 of them).
    pub edges: Vec<f64>,
    /// The width of each bin.
    pub cell: f64,
    /// Where the range comes from.
    pub range: RangeSource,
    /// The smallest bin width of a range taken from the data (`None` for a given range).
    pub min_cell: Option<f64>,
    /// The samples' smallest and largest finite value over every input (`None`: none).
    pub data_range: Option<(f64, f64)>,
}

/// `bins` equal bins over `[lo, hi]`: the edges lo + i·(hi − lo)/bins, the last exactly `hi`.
pub fn uniform_edges(lo: f64, hi: f64, bins: usize) -> Vec<f64> {
    let mut e: Vec<f64> = (0..bins)
        .map(|i| lo + i as f64 * (hi - lo) / bins as f64)
        .collect();
    e.push(hi);
    e
}

/// The range of an axis of `bins` bins over data from `lo` to `hi`, no bin narrower than
/// `min_cell`: the data's range when it is at least `bins · min_cell` wide; otherwise exactly
/// that width around the data, placed so that the data's middle is the middle of a bin (data
/// narrower than one cell then lies in one bin). Returns the range and whether it was padded.
pub fn data_range_with_min_cell(
    lo: f64,
    hi: f64,
    bins: usize,
    min_cell: f64,
) -> ((f64, f64), bool) {
    let span = bins as f64 * min_cell;
    if hi - lo >= span {
        return ((lo, hi), false);
    }
    let mid = 0.5 * (lo + hi);
    // The middle bin (bin bins/2) centred on the data's middle.
    let start = mid - ((bins / 2) as f64 + 0.5) * min_cell;
    if start <= lo && start + span >= hi {
        ((start, start + span), true)
    } else {
        ((mid - 0.5 * span, mid + 0.5 * span), true)
    }
}

/// Checks a minimum cell width; `what` names it in the message.
pub fn check_min_cell(min_cell: f64, what: &str, unit: &str) -> Result<(), AnalysisError> {
    if !(min_cell.is_finite() && min_cell > 0.0) {
        return Err(AnalysisError::Input(format!(
            "{} {unit}: the smallest {what} cell is a finite width above 0",
            crate::budget::readable_number(min_cell)
        )));
    }
    Ok(())
}

/// The smallest and largest finite value over several series; `None` when there is none.
pub fn joint_range<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> Option<(f64, f64)> {
    let (lo, hi) = series
        .into_iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// Checks that `edges` are at least two finite, strictly increasing values; `what` names
/// the axis.
fn check_edges(edges: &[f64], what: &str) -> Result<(), AnalysisError> {
    if edges.len() < 2 || edges.len() - 1 > MAX_BINS {
        return Err(AnalysisError::Input(format!(
            "{} {what} edges: a histogram axis has 2 to {} edges",
            edges.len(),
            MAX_BINS + 1
        )));
    }
    super::check_finite(edges, &format!("the {what} edges"), |i| format!("edge {i}"))?;
    if let Some(i) = edges.windows(2).position(|w| w[1] <= w[0]) {
        return Err(AnalysisError::Input(format!(
            "the {what} edges {} and {} (edges {i} and {}) do not increase",
            edges[i],
            edges[i + 1],
            i + 1
        )));
    }
    Ok(())
}

/// The bin of `x` among `edges` (a bin holds its lower edge, the last also its upper one);
/// `None` outside them or for a value that is not finite.
fn bin_of(x: f64, edges: &[f64]) -> Option<usize> {
    let last = edges.len() - 1;
    if !(x >= edges[0] && x <= edges[last]) {
        return None;
    }
    Some((edges.partition_point(|&e| e <= x) - 1).min(last - 1))
}

/// The occupancy of the samples (`spacing[j]`, `speed[j]`) over the given edges.
pub fn occupancy(
    spacing: &[f64],
    speed: &[f64],
    spacing_edges: &[f64],
    speed_edges: &[f64],
) -> Result<Occupancy, AnalysisError> {
    if spacing.len() != speed.len() {
        return Err(AnalysisError::Input(format!(
            "{} spacings and {} speeds: one of each per sample",
            spacing.len(),
            speed.len()
        )));
    }
    check_edges(spacing_edges, "spacing")?;
    check_edges(speed_edges, "speed")?;
    check_bins(spacing_edges.len() - 1, speed_edges.len() - 1)?;
    let mut counts = vec![vec![0u64; speed_edges.len() - 1]; spacing_edges.len() - 1];
    let (mut samples, mut outside) = (0, 0);
    for (&s, &v) in spacing.iter().zip(speed) {
        match (bin_of(s, spacing_edges), bin_of(v, speed_edges)) {
            (Some(i), Some(j)) => {
                counts[i][j] += 1;
                samples += 1;
            }
            _ => outside += 1,
        }
    }
    Ok(Occupancy {
        spacing_edges: spacing_edges.to_vec(),
        speed_edges: speed_edges.to_vec(),
        counts,
        samples,
        outside,
    })
}

/// The overlap distance 1 − Σ min(p, q) of two occupancies on the same edges, p and q their
/// counts over their samples (the total variation distance of the two histograms).
pub fn overlap_distance(p: &Occupancy, q: &Occupancy) -> Result<Distance, AnalysisError> {
    if p.spacing_edges != q.spacing_edges || p.speed_edges != q.speed_edges {
        return Err(AnalysisError::Input(
            "the two occupancies have different edges: bin both on the same ones".into(),
        ));
    }
    if p.samples == 0 || q.samples == 0 {
        return Err(AnalysisError::Input(format!(
            "an occupancy without samples inside its edges ({} and {}) has no distribution to compare",
            p.samples, q.samples
        )));
    }
    // Σ min(a/np, b/nq) = Σ min(a·nq, b·np) / (np·nq), summed in integers so that equal
    // shares give exactly 0 (the products stay below 2¹²⁸ for any u64 counts).
    let (np, nq) = (p.samples as u128, q.samples as u128);
    let common: u128 = p
        .counts
        .iter()
        .flatten()
        .zip(q.counts.iter().flatten())
        .map(|(&a, &b)| (a as u128 * nq).min(b as u128 * np))
        .sum();
    let total = np * nq;
    Ok(Distance {
        kind: "overlap",
        value: (total - common.min(total)) as f64 / total as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_on_an_inner_edge_is_in_the_upper_bin_and_the_last_edge_in_the_last() {
        let e = [0.0, 1.0, 2.0];
        assert_eq!(bin_of(1.0, &e), Some(1));
        assert_eq!(bin_of(2.0, &e), Some(1));
        assert_eq!(bin_of(0.0, &e), Some(0));
        assert_eq!(bin_of(-0.1, &e), None);
        assert_eq!(bin_of(f64::NAN, &e), None);
    }

    #[test]
    fn uniform_edges_end_on_the_range_and_a_narrow_range_is_padded_to_whole_cells() {
        assert_eq!(uniform_edges(0.0, 2.0, 4), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        // Wide enough: the data's range.
        assert_eq!(
            data_range_with_min_cell(0.0, 2.0, 4, 0.5),
            ((0.0, 2.0), false)
        );
        // One value, 4 bins of 0.5: bin 2 is centred on it, 3 ± 0.25.
        assert_eq!(
            data_range_with_min_cell(3.0, 3.0, 4, 0.5),
            ((1.75, 3.75), true)
        );
        // An odd number of bins: symmetric, the middle bin centred.
        assert_eq!(
            data_range_with_min_cell(3.0, 3.0, 3, 0.5),
            ((2.25, 3.75), true)
        );
        // Data 1.9 wide in 4 cells of 0.5: centring a bin on the middle would leave the top
        // out, so the 2 wide range is centred instead.
        let ((lo, hi), padded) = data_range_with_min_cell(0.0, 1.9, 4, 0.5);
        assert!(padded);
        assert!(
            (lo + 0.05).abs() < 1e-12 && (hi - 1.95).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert!(check_min_cell(0.0, "speed", "m/s").is_err());
        assert!(check_min_cell(f64::NAN, "speed", "m/s").is_err());
        assert_eq!(
            joint_range([&[1.0, f64::NAN][..], &[-2.0, 0.5][..]]),
            Some((-2.0, 1.0))
        );
    }

    #[test]
    fn bins_are_bounded_before_allocation() {
        assert!(check_bins(40, 40).is_ok());
        for (a, b) in [(0, 4), (4, 0), (1001, 1), (600, 600)] {
            let e = check_bins(a, b).unwrap_err();
            assert!(e.message().contains("at most 250000 cells"), "{e}");
        }
    }
}
