//! Table 1 as the lab prints it, once for the CLI's `reproduce` and the page: one line per
//! model (or panel) with the lab's errors beside the paper's published values, the verdict in
//! words that cannot contradict its number ([`ConcavityReport::describe`]), the fit of the
//! seed-mean curve as a formula ([`ExpCurve::formula`]), one CSV writer ([`table1_csv`]), and the
//! note that says where and why the lab's ranking differs from the paper's ([`ranking_note`]).

use crate::analysis::{ConcavityReport, CurveScores, ExpCurve, MeanSd, Verdict, PAPER_FIT};
use crate::budget::Plain;
use crate::format::{count, fixed, number};
use serde::{Deserialize, Serialize};

/// Table 1 of the paper: (model, RMSE, RMSPE).
pub const PAPER_TABLE1: [(&str, f64, f64); 4] = [
    ("2d-idm", 0.35, 0.21),
    ("sdam", 0.47, 0.39),
    ("kkw", 1.26, 0.51),
    ("insensitive", 0.67, 0.26),
];

/// The field reference the paper's Table 1 is scored against, as a sentence: its Figure 4b fit.
pub fn paper_reference_text() -> String {
    format!(
        "the paper's fit y = {} m/s (Figure 4b)",
        PAPER_FIT.formula(4)
    )
}

/// The paper's Table 1 values of a model id: (RMSE, RMSPE), `None` where the paper does not
/// report the model.
pub fn paper_values(model: &str) -> Option<(f64, f64)> {
    PAPER_TABLE1
        .iter()
        .find(|(m, _, _)| *m == model)
        .map(|&(_, rmse, rmspe)| (rmse, rmspe))
}

/// One row of Table 1: a model's seed ensemble scored against the field reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Row {
    /// Model id.
    pub model: &'static str,
    /// Number of seeds.
    pub seeds: usize,
    /// RMSE (eq. 23) of the seed-mean curve over cars 1..N.
    pub rmse: f64,
    /// RMSPE (eq. 24) of the seed-mean curve over cars 1..N.
    pub rmspe: f64,
    /// RMSPE of the seed-mean curve over cars 2..N (the leader's std is 0 in a simulation).
    pub rmspe_cars_2_n: f64,
    /// Mean and s.d. over seeds of the per-seed RMSE.
    pub rmse_per_seed_mean: f64,
    /// Sample s.d. over seeds of the per-seed RMSE.
    pub rmse_per_seed_sd: f64,
    /// Mean and s.d. over seeds of the per-seed RMSPE over cars 1..N.
    pub rmspe_per_seed_mean: f64,
    /// Sample s.d. over seeds of the per-seed RMSPE.
    pub rmspe_per_seed_sd: f64,
    /// Mean and s.d. over seeds of the per-seed RMSPE over cars 2..N.
    pub rmspe_cars_2_n_per_seed: MeanSd,
    /// Concavity of the front of the seed-mean curve (cars 1..40).
    pub verdict: Verdict,
    /// The curvature statistic q the verdict rests on, with its standard error.
    pub curvature: f64,
    /// Standard error of q.
    pub curvature_se: f64,
    /// The verdict and the statistics it rests on (its text: [`ConcavityReport::describe`]).
    pub concavity: ConcavityReport,
    /// Exponential fit y = a·exp(−x/x0) + y0 of the seed-mean curve, when one exists.
    pub fit: Option<ExpCurve>,
    /// The paper's Table 1 values, where the paper reports the model.
    pub paper_rmse: Option<f64>,
    /// The paper's RMSPE.
    pub paper_rmspe: Option<f64>,
    /// Collisions summed over seeds.
    pub collisions: usize,
    /// Seed-mean std curve and its s.d. over seeds (m/s, car 1 first).
    pub mean: Vec<f64>,
    /// s.d. over seeds of each car's std, m/s.
    pub sd: Vec<f64>,
}

/// A model's row of Table 1 without its curves: what the page's table, the CLI's table and the
/// CSV show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Line {
    /// What the row is called: the model id on the CLI, the panel's name on the page.
    pub label: String,
    /// Model id.
    pub model: String,
    /// Seeds averaged.
    pub seeds: usize,
    /// Mean and s.d. over seeds of the per-seed RMSE (eq. 23), m/s.
    pub rmse_per_seed: MeanSd,
    /// Mean and s.d. over seeds of the per-seed RMSPE (eq. 24) over cars 1..N.
    pub rmspe_per_seed: MeanSd,
    /// Mean and s.d. over seeds of the per-seed RMSPE over cars 2..N.
    pub rmspe_cars_2_n_per_seed: MeanSd,
    /// Errors of the seed-mean curve.
    pub mean_curve: CurveScores,
    /// The front's verdict and curvature.
    pub concavity: ConcavityReport,
    /// Exponential fit of the seed-mean curve, when one exists.
    pub fit: Option<ExpCurve>,
    /// Collisions summed over seeds.
    pub collisions: usize,
    /// The paper's Table 1 RMSE of the model (only against the paper's own reference).
    pub paper_rmse: Option<f64>,
    /// The paper's Table 1 RMSPE.
    pub paper_rmspe: Option<f64>,
}

/// The page's and the CLI's Table 1 columns: (heading, what it means).
pub const TABLE1_COLUMNS: [(&str, &str); 10] = [
    ("Panel", "model and panel"),
    ("Seeds", "seeds averaged"),
    (
        "RMSE (m/s)",
        "eq. (23), per seed: mean ± s.d. over the seeds",
    ),
    (
        "RMSPE 1..N",
        "eq. (24) over cars 1..N, per seed: mean ± s.d.",
    ),
    (
        "RMSPE 2..N",
        "eq. (24) over cars 2..N (a simulated leader's std is 0, which alone adds to 1..N)",
    ),
    (
        "seed-mean curve",
        "RMSE / RMSPE 1..N of the seed-mean curve (the paper's Table 1 measure)",
    ),
    ("paper", "the paper's Table 1: RMSE / RMSPE"),
    (
        "fit (m/s)",
        "y = a·exp(−x/x0) + y0 fitted to the seed-mean curve, x the car number; the field \
         reference is the paper's fit of the field data",
    ),
    (
        "front (cars 1–40)",
        "shape of the front of the seed-mean curve: q < 0 concave, q > 0 convex; \
         no growth when car 40's std is within 20 % of the level above car 1's",
    ),
    ("collisions", "collisions summed over the seeds"),
];

impl Table1Line {
    /// The line of a CLI row ([`super::paper::score`]), labelled by its model id.
    pub fn of_row(r: &Table1Row) -> Table1Line {
        Table1Line {
            label: r.model.to_string(),
            model: r.model.to_string(),
            seeds: r.seeds,
            rmse_per_seed: MeanSd {
                mean: r.rmse_per_seed_mean,
                sd: r.rmse_per_seed_sd,
            },
            rmspe_per_seed: MeanSd {
                mean: r.rmspe_per_seed_mean,
                sd: r.rmspe_per_seed_sd,
            },
            rmspe_cars_2_n_per_seed: r.rmspe_cars_2_n_per_seed,
            mean_curve: CurveScores {
                cars: r.mean.len(),
                rmse: r.rmse,
                rmspe: r.rmspe,
                rmspe_from_car_2: r.rmspe_cars_2_n,
            },
            concavity: r.concavity.clone(),
            fit: r.fit,
            collisions: r.collisions,
            paper_rmse: r.paper_rmse,
            paper_rmspe: r.paper_rmspe,
        }
    }

    /// The texts of the row's cells, in [`TABLE1_COLUMNS`] order.
    pub fn cells(&self) -> Vec<String> {
        let ms = |m: &MeanSd| format!("{} ± {}", fixed(m.mean, 2), fixed(m.sd, 2));
        let paper = match (self.paper_rmse, self.paper_rmspe) {
            (Some(a), Some(b)) => format!("{} / {}", fixed(a, 2), fixed(b, 2)),
            _ => "–".into(),
        };
        vec![
            self.label.clone(),
            self.seeds.to_string(),
            ms(&self.rmse_per_seed),
            ms(&self.rmspe_per_seed),
            ms(&self.rmspe_cars_2_n_per_seed),
            format!(
                "{} / {}",
                fixed(self.mean_curve.rmse, 2),
                fixed(self.mean_curve.rmspe, 2)
            ),
            paper,
            self.fit_text(),
            self.concavity.describe(),
            self.collisions.to_string(),
        ]
    }

    /// The fit of the seed-mean curve as a formula in m/s, or "no exponential fit".
    pub fn fit_text(&self) -> String {
        match &self.fit {
            Some(f) => f.formula(3),
            None => "no exponential fit".into(),
        }
    }
}

/// Table 1 as CSV, the one writer of the CLI's `reproduce --out DIR` (`table1.csv`) and the
/// page's export: one row per line, SI units, empty cells where the paper has no value.
pub fn table1_csv(lines: &[Table1Line]) -> String {
    let mut t = String::from(
        "label,model,seeds,rmse,rmspe,rmspe_cars_2_n,rmse_per_seed_mean,rmse_per_seed_sd,\
         rmspe_per_seed_mean,rmspe_per_seed_sd,rmspe_cars_2_n_per_seed_mean,\
         rmspe_cars_2_n_per_seed_sd,verdict,curvature,curvature_se,fit_a,fit_x0,fit_y0,\
         paper_rmse,paper_rmspe,collisions\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| Plain(v).to_string());
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    for l in lines {
        let q = l.concavity.shown_curvature();
        t += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            quote(&l.label),
            quote(&l.model),
            l.seeds,
            Plain(l.mean_curve.rmse),
            Plain(l.mean_curve.rmspe),
            Plain(l.mean_curve.rmspe_from_car_2),
            Plain(l.rmse_per_seed.mean),
            Plain(l.rmse_per_seed.sd),
            Plain(l.rmspe_per_seed.mean),
            Plain(l.rmspe_per_seed.sd),
            Plain(l.rmspe_cars_2_n_per_seed.mean),
            Plain(l.rmspe_cars_2_n_per_seed.sd),
            quote(l.concavity.verdict.label()),
            opt(q.map(|q| q.0)),
            opt(q.map(|q| q.1)),
            opt(l.fit.map(|f| f.a)),
            opt(l.fit.map(|f| f.x0)),
            opt(l.fit.map(|f| f.y0)),
            opt(l.paper_rmse),
            opt(l.paper_rmspe),
            l.collisions
        );
    }
    t
}

/// A per-seed RMSE this many seed s.d. from the paper's value is more than the scatter of one
/// run explains (two-sided, about 95 % for a normal spread).
pub const SEED_SPREAD_Z: f64 = 2.0;

/// Where the lab's RMSE ranking of the models the paper reports differs from the paper's, and
/// whether the seed spread explains each difference; `None` when fewer than two such models are
/// in the table or the rankings agree. Ranks use the seed-mean curve's RMSE, the paper's
/// measure; a model's per-seed RMSE (mean ± s.d. over the seeds) says how far one run — the
/// paper does not say over how many runs it scored — may fall from that mean.
pub fn ranking_note(lines: &[Table1Line]) -> Option<String> {
    let mut rows: Vec<(&Table1Line, f64)> = lines
        .iter()
        .filter_map(|l| l.paper_rmse.map(|p| (l, p)))
        .filter(|(l, _)| l.mean_curve.rmse.is_finite())
        .collect();
    // One line per model (the first), so the paper's ranking is well defined.
    let mut seen = Vec::new();
    rows.retain(|(l, _)| {
        let fresh = !seen.contains(&l.model);
        seen.push(l.model.clone());
        fresh
    });
    if rows.len() < 2 {
        return None;
    }
    let mut lab: Vec<usize> = (0..rows.len()).collect();
    lab.sort_by(|&a, &b| {
        rows[a]
            .0
            .mean_curve
            .rmse
            .total_cmp(&rows[b].0.mean_curve.rmse)
    });
    let mut paper: Vec<usize> = (0..rows.len()).collect();
    paper.sort_by(|&a, &b| rows[a].1.total_cmp(&rows[b].1));
    if lab == paper {
        return None;
    }
    let order = |idx: &[usize], v: &dyn Fn(usize) -> f64| {
        idx.iter()
            .map(|&i| format!("{} {}", rows[i].0.label, fixed(v(i), 2)))
            .collect::<Vec<_>>()
            .join(" < ")
    };
    let mut note = format!(
        "Ranked by RMSE, the lab gives {}; the paper {}.",
        order(&lab, &|i| rows[i].0.mean_curve.rmse),
        order(&paper, &|i| rows[i].1)
    );
    let rank_of = |idx: &[usize], i: usize| idx.iter().position(|&j| j == i).unwrap_or(0) + 1;
    for (i, &(l, p)) in rows.iter().enumerate() {
        let (rl, rp) = (rank_of(&lab, i), rank_of(&paper, i));
        if rl == rp {
            continue;
        }
        let s = &l.rmse_per_seed;
        let z = if s.sd > 0.0 {
            (p - s.mean) / s.sd
        } else {
            f64::INFINITY.copysign(p - s.mean)
        };
        let verdict = if z.abs() <= SEED_SPREAD_Z {
            "within the seed spread".to_string()
        } else {
            format!("{} seed s.d. away", number(z.abs(), 2))
        };
        note += &format!(
            " {}: rank {rl} here, {rp} in the paper; per-seed RMSE {} ± {} m/s over {}, the \
             paper's {} is {verdict}.",
            l.label,
            fixed(s.mean, 2),
            fixed(s.sd, 2),
            count(l.seeds, "seed"),
            fixed(p, 2),
        );
    }
    note += &format!(
        " Within {} seed s.d. a difference is the scatter of one run (the paper does not say over \
         how many runs it scored); beyond, the seed spread does not explain it: the lab's model \
         differs from the run the paper scored, in parameters or details the paper leaves open.",
        number(SEED_SPREAD_Z, 2)
    );
    Some(note)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{concavity, DEFAULT_FRONT};

    /// A line with the given seed-mean RMSE and per-seed RMSE mean ± s.d.; the paper's values
    /// from [`PAPER_TABLE1`]; the front of `front` (a curve of 40 cars).
    fn line(model: &str, rmse: f64, per_seed: (f64, f64), front: &[f64]) -> Table1Line {
        let paper = paper_values(model);
        Table1Line {
            label: model.into(),
            model: model.into(),
            seeds: 20,
            rmse_per_seed: MeanSd {
                mean: per_seed.0,
                sd: per_seed.1,
            },
            rmspe_per_seed: MeanSd {
                mean: 0.3,
                sd: 0.05,
            },
            rmspe_cars_2_n_per_seed: MeanSd {
                mean: 0.25,
                sd: 0.04,
            },
            mean_curve: CurveScores {
                cars: 95,
                rmse,
                rmspe: 0.26,
                rmspe_from_car_2: 0.24,
            },
            concavity: concavity(front, DEFAULT_FRONT).unwrap(),
            fit: Some(ExpCurve {
                a: -9.8,
                x0: 88.0,
                y0: 9.9,
            }),
            collisions: 0,
            paper_rmse: paper.map(|p| p.0),
            paper_rmspe: paper.map(|p| p.1),
        }
    }

    fn concave() -> Vec<f64> {
        (1..=40).map(|k| PAPER_FIT.eval(k as f64)).collect()
    }

    /// The README's reproduction (20 seeds): the lab ranks Insensitive first, the paper third.
    fn readme_lines() -> Vec<Table1Line> {
        vec![
            line("2d-idm", 0.48, (0.51, 0.09), &concave()),
            line("sdam", 0.71, (0.76, 0.13), &concave()),
            line("kkw", 1.13, (1.16, 0.27), &concave()),
            line("insensitive", 0.27, (0.36, 0.12), &concave()),
        ]
    }

    #[test]
    fn the_paper_values_are_its_table_1() {
        // Table 1 of the paper: 2D-IDM 0.35/0.21, SDAM 0.47/0.39, KKW 1.26/0.51, Insensitive
        // 0.67/0.26; Figure 7's models are not in it.
        assert_eq!(paper_values("2d-idm"), Some((0.35, 0.21)));
        assert_eq!(paper_values("sdam"), Some((0.47, 0.39)));
        assert_eq!(paper_values("kkw"), Some((1.26, 0.51)));
        assert_eq!(paper_values("insensitive"), Some((0.67, 0.26)));
        assert_eq!(paper_values("ovm"), None);
        assert_eq!(
            paper_reference_text(),
            "the paper's fit y = −10.4·exp(−x/94.29) + 10.56 m/s (Figure 4b)"
        );
    }

    #[test]
    fn cells_show_the_paper_beside_the_lab_and_the_fit_as_a_formula() {
        let l = line("2d-idm", 0.48, (0.51, 0.09), &concave());
        let cells = l.cells();
        assert_eq!(cells.len(), TABLE1_COLUMNS.len());
        assert_eq!(cells[2], "0.51 ± 0.09");
        assert_eq!(cells[5], "0.48 / 0.26");
        assert_eq!(cells[6], "0.35 / 0.21");
        assert_eq!(cells[7], "−9.8·exp(−x/88) + 9.9");
        assert!(cells[8].starts_with("concave (q −0.4"), "{}", cells[8]);
        let ovm = line("ovm", 1.24, (1.24, 0.04), &concave());
        assert_eq!(ovm.cells()[6], "–");
    }

    #[test]
    fn the_ranking_note_says_where_and_whether_the_seed_spread_explains_it() {
        let note = ranking_note(&readme_lines()).unwrap();
        assert!(
            note.starts_with(
                "Ranked by RMSE, the lab gives insensitive 0.27 < 2d-idm 0.48 < sdam 0.71 < kkw \
                 1.13; the paper 2d-idm 0.35 < sdam 0.47 < insensitive 0.67 < kkw 1.26."
            ),
            "{note}"
        );
        // Insensitive: (0.67 − 0.36)/0.12 = 2.58 seed s.d. (printed to 2 digits): beyond the spread.
        assert!(
            note.contains("insensitive: rank 1 here, 3 in the paper; per-seed RMSE 0.36 ± 0.12 m/s over 20 seeds, the paper's 0.67 is 2.6 seed s.d. away"),
            "{note}"
        );
        // 2D-IDM: (0.35 − 0.51)/0.09 = −1.78: within; SDAM −2.23: beyond.
        assert!(
            note.contains("2d-idm: rank 2 here, 1 in the paper"),
            "{note}"
        );
        assert!(
            note.contains("the paper's 0.35 is within the seed spread.")
                && note.ends_with("in parameters or details the paper leaves open."),
            "{note}"
        );
        assert!(
            note.contains("the paper's 0.47 is 2.2 seed s.d. away"),
            "{note}"
        );
        // KKW is 4th in both: not mentioned after the rankings.
        assert!(!note.contains("kkw: rank"), "{note}");
    }

    #[test]
    fn no_note_when_the_rankings_agree_or_cannot_be_compared() {
        let mut lines = readme_lines();
        lines[3].mean_curve.rmse = 0.9; // insensitive between SDAM and KKW, as in the paper
        assert_eq!(ranking_note(&lines), None);
        // Models the paper does not report, or only one that it does: nothing to compare.
        let ovm = line("ovm", 1.24, (1.24, 0.04), &concave());
        assert_eq!(ranking_note(&[ovm.clone(), lines[0].clone()]), None);
        // Against another reference the page gives no paper values: no note either.
        let mut other = readme_lines();
        for l in &mut other {
            l.paper_rmse = None;
        }
        assert_eq!(ranking_note(&other), None);
    }

    #[test]
    fn one_csv_writer_with_empty_cells_where_there_is_no_value() {
        let flat: Vec<f64> = (0..40).map(|k| 0.1 + 1e-4 * k as f64).collect();
        let mut fvdm = line("fvdm", 4.36, (4.36, 0.01), &flat);
        fvdm.label = "#2 FVDM, \"noise\"".into();
        fvdm.fit = None;
        let csv = table1_csv(&[readme_lines().remove(0), fvdm]);
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows.len(), 3);
        let head: Vec<&str> = rows[0].split(',').collect();
        assert_eq!(head.len(), 21);
        assert_eq!(head[0], "label");
        assert!(rows[1].starts_with("2d-idm,2d-idm,20,0.48,0.26,0.24,0.51,0.09,"));
        assert!(rows[1].contains(",concave,"));
        assert!(rows[1].ends_with(",-9.8,88,9.9,0.35,0.21,0"), "{}", rows[1]);
        // No growth: no curvature; no fit; no paper value; the label quoted.
        assert!(
            rows[2].starts_with("\"#2 FVDM, \"\"noise\"\"\",fvdm,"),
            "{}",
            rows[2]
        );
        assert!(rows[2].ends_with(",no growth,,,,,,,,0"), "{}", rows[2]);
    }
}
