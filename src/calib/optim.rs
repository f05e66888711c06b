//! A bounded, seeded, derivative-free minimiser in the unit cube, driven by ask/tell so that a
//! generation's candidates can be evaluated anywhere (rayon over cores, the page's workers, a
//! cluster) and the search stops cleanly between generations.
//!
//! Method: differential evolution (DE/current-to-best/1/bin, Storn & Price 1997 with the
//! current-to-best mutation of Zhang & Sanderson 2009) for the global phase, then Nelder–Mead
//! (Nelder & Mead 1965, with the dimension-adaptive coefficients of Gao & Han 2012) started
//! from the best point to polish it. Written here rather than taken from a crate because the
//! candidates must leave the process between `ask` and `tell` (argmin's `Executor` owns the
//! loop) and the same bits are needed on wasm32. The only randomness is a `Xoshiro256PlusPlus`
//! seeded from [`OptimOptions::seed`]; with the same seed and the same objective values the
//! search asks the same points.

use crate::models::EngineRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Settings of one search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimOptions {
    /// Objective evaluations in all, global phase and polish together (at least 1).
    pub budget: usize,
    /// Seed of the search's random draws.
    pub seed: u64,
    /// DE population (default: 5 per dimension, at least 10, at most 40).
    pub population: Option<usize>,
    /// Share of the budget for the global phase (the rest polishes), 0 to 1.
    pub global_share: f64,
}

impl Default for OptimOptions {
    fn default() -> Self {
        OptimOptions {
            budget: 400,
            seed: 1,
            population: None,
            global_share: 0.75,
        }
    }
}

/// One line of the convergence history: after `evaluations`, the best value so far and the
/// spread of the generation just told.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// Evaluations so far.
    pub evaluations: usize,
    /// The best value so far.
    pub best: f64,
    /// Smallest and largest value of the generation (the largest finite one).
    pub generation_min: f64,
    /// Largest finite value of the generation.
    pub generation_max: f64,
    /// `global` (differential evolution) or `polish` (Nelder–Mead).
    pub phase: &'static str,
}

/// Nelder–Mead's state between two tells.
#[derive(Debug, Clone)]
enum NmWait {
    /// The simplex's other vertices.
    Init,
    /// Every vertex of the simplex (a search that starts with Nelder–Mead, its start unscored).
    Start,
    Reflect,
    Expand {
        xr: Vec<f64>,
        fr: f64,
    },
    Contract {
        fr: f64,
        outside: bool,
    },
    Shrink,
}

#[derive(Debug, Clone)]
struct NelderMead {
    /// Vertices and values, sorted best first once initialised.
    x: Vec<Vec<f64>>,
    f: Vec<f64>,
    wait: NmWait,
}

#[derive(Debug, Clone)]
enum Phase {
    /// DE: the population (empty until the first generation is told) and the trials asked.
    Global {
        pop: Vec<Vec<f64>>,
        f: Vec<f64>,
        generation: usize,
    },
    Polish(NelderMead),
    Done,
}

/// The minimiser. `ask` gives the next generation (points of [0, 1]^d), `tell` takes their
/// values in the same order; asking again before telling returns the same points.
#[derive(Debug, Clone)]
pub struct Optimizer {
    d: usize,
    opts: OptimOptions,
    rng: EngineRng,
    phase: Phase,
    pending: Vec<Vec<f64>>,
    start: Option<Vec<f64>>,
    evaluations: usize,
    best: Option<(Vec<f64>, f64)>,
    history: Vec<HistoryPoint>,
}

/// Values of points that could not be evaluated (NaN) rank after every real value.
fn key(v: f64) -> f64 {
    if v.is_nan() {
        f64::INFINITY
    } else {
        v
    }
}

/// Nelder–Mead stops when every vertex is this close to the best in every coordinate.
const NM_TOL: f64 = 1e-7;

impl Optimizer {
    /// A search in `d` dimensions. `start` (a unit-cube point, e.g. the preset's values) joins
    /// the first generation, so the result is never worse than it.
    pub fn new(d: usize, opts: OptimOptions, start: Option<Vec<f64>>) -> Optimizer {
        let rng = EngineRng::seed_from_u64(opts.seed);
        Optimizer {
            d,
            rng,
            phase: Phase::Global {
                pop: Vec::new(),
                f: Vec::new(),
                generation: 0,
            },
            pending: Vec::new(),
            start: start.map(|s| s.iter().map(|v| v.clamp(0.0, 1.0)).collect()),
            evaluations: 0,
            best: None,
            history: Vec::new(),
            opts,
        }
    }

    /// Nelder–Mead alone, without the global phase: the simplex `start` and `start ± step·e_j`
    /// (+ unless that leaves the cube), every vertex asked in the first generation, then the
    /// polish's steps until `budget` evaluations are told or it converges. The short local
    /// search of a profile point ([`super::profile`]); no random draws.
    pub fn nelder_mead(start: &[f64], step: f64, budget: usize) -> Optimizer {
        let d = start.len();
        let x0: Vec<f64> = start.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let mut x = vec![x0.clone()];
        for j in 0..d {
            let mut v = x0.clone();
            v[j] = if x0[j] + step <= 1.0 {
                x0[j] + step
            } else {
                x0[j] - step
            };
            x.push(v);
        }
        Optimizer {
            d,
            rng: EngineRng::seed_from_u64(0),
            phase: Phase::Polish(NelderMead {
                x,
                f: vec![f64::NAN; d + 1],
                wait: NmWait::Start,
            }),
            pending: Vec::new(),
            start: None,
            evaluations: 0,
            best: None,
            history: Vec::new(),
            opts: OptimOptions {
                budget,
                ..OptimOptions::default()
            },
        }
    }

    /// Points per generation of the global phase.
    pub fn population(&self) -> usize {
        self.opts
            .population
            .unwrap_or((5 * self.d).clamp(10, 40))
            .max(4)
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The evaluation budget.
    pub fn budget(&self) -> usize {
        self.opts.budget
    }

    /// The best point and value told so far.
    pub fn best(&self) -> Option<(&[f64], f64)> {
        self.best.as_ref().map(|(x, f)| (&x[..], *f))
    }

    /// The convergence history, one point per generation told.
    pub fn history(&self) -> &[HistoryPoint] {
        &self.history
    }

    /// No more points will be asked: the budget is spent or the polish has converged.
    pub fn is_done(&self) -> bool {
        matches!(self.phase, Phase::Done) || self.evaluations >= self.opts.budget
    }

    fn remaining(&self) -> usize {
        self.opts.budget.saturating_sub(self.evaluations)
    }

    /// The next generation (empty when done).
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.is_done() {
            return Vec::new();
        }
        if self.pending.is_empty() {
            self.pending = self.next_points();
            self.pending.truncate(self.remaining());
        }
        self.pending.clone()
    }

    fn next_points(&mut self) -> Vec<Vec<f64>> {
        let d = self.d;
        let np = self.population();
        match &self.phase {
            Phase::Global { pop, .. } if pop.is_empty() => {
                // Latin hypercube: each coordinate's np strata used once, in random order.
                let mut pts = vec![vec![0.0; d]; np];
                for j in 0..d {
                    let mut strata: Vec<usize> = (0..np).collect();
                    for i in (1..np).rev() {
                        let k = self.rng.random_range(0..=i);
                        strata.swap(i, k);
                    }
                    for (i, p) in pts.iter_mut().enumerate() {
                        p[j] = (strata[i] as f64 + self.rng.random::<f64>()) / np as f64;
                    }
                }
                if let Some(s) = &self.start {
                    pts[0] = s.clone();
                }
                pts
            }
            Phase::Global { pop, f, .. } => {
                let best = (0..pop.len())
                    .min_by(|&a, &b| key(f[a]).total_cmp(&key(f[b])))
                    .unwrap_or(0);
                // F dithered per generation (Das et al. 2005), CR = 0.9.
                let big_f = 0.5 + 0.4 * self.rng.random::<f64>();
                let cr = 0.9;
                let mut trials = Vec::with_capacity(pop.len());
                for i in 0..pop.len() {
                    let pick = |rng: &mut EngineRng, not: &[usize]| loop {
                        let r = rng.random_range(0..pop.len());
                        if !not.contains(&r) {
                            break r;
                        }
                    };
                    let r1 = pick(&mut self.rng, &[i]);
                    let r2 = pick(&mut self.rng, &[i, r1]);
                    let jrand = self.rng.random_range(0..d);
                    let mut t = pop[i].clone();
                    for j in 0..d {
                        if j == jrand || self.rng.random::<f64>() < cr {
                            let v = pop[i][j]
                                + big_f * (pop[best][j] - pop[i][j])
                                + big_f * (pop[r1][j] - pop[r2][j]);
                            // Bounce back: halfway between the parent and the violated bound.
                            t[j] = if v < 0.0 {
                                0.5 * pop[i][j]
                            } else if v > 1.0 {
                                0.5 * (pop[i][j] + 1.0)
                            } else {
                                v
                            };
                        }
                    }
                    trials.push(t);
                }
                trials
            }
            Phase::Polish(nm) => match &nm.wait {
                NmWait::Init | NmWait::Shrink => nm.x[1..].to_vec(),
                NmWait::Start => nm.x.clone(),
                NmWait::Reflect => vec![nm_point(nm, 1.0)],
                NmWait::Expand { .. } => vec![nm_point(nm, 1.0 + 2.0 / d as f64)],
                NmWait::Contract { outside, .. } => {
                    let g = 0.75 - 0.5 / d as f64;
                    vec![nm_point(nm, if *outside { g } else { -g })]
                }
            },
            Phase::Done => Vec::new(),
        }
    }

    /// The values of the points last asked, in order. Values may be NaN (a failed point), which
    /// ranks after any number. Extra values are ignored; a short list counts what it covers.
    pub fn tell(&mut self, values: &[f64]) {
        let pts = std::mem::take(&mut self.pending);
        let n = pts.len().min(values.len());
        if n == 0 {
            return;
        }
        let (pts, values) = (&pts[..n], &values[..n]);
        self.evaluations += n;
        for (x, &v) in pts.iter().zip(values) {
            if self.best.as_ref().is_none_or(|(_, b)| key(v) < key(*b)) {
                self.best = Some((x.clone(), v));
            }
        }
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let mut phase_name = "global";
        let phase = std::mem::replace(&mut self.phase, Phase::Done);
        self.phase = match phase {
            Phase::Global {
                mut pop,
                mut f,
                generation,
            } => {
                if pop.is_empty() {
                    pop = pts.to_vec();
                    f = values.to_vec();
                } else {
                    for (i, (x, &v)) in pts.iter().zip(values).enumerate() {
                        if key(v) <= key(f[i]) {
                            pop[i] = x.clone();
                            f[i] = v;
                        }
                    }
                }
                let global_budget =
                    (self.opts.global_share.clamp(0.0, 1.0) * self.opts.budget as f64) as usize;
                let spread = (0..self.d)
                    .map(|j| {
                        let (lo, hi) = pop
                            .iter()
                            .fold((1.0f64, 0.0f64), |(lo, hi), p| (lo.min(p[j]), hi.max(p[j])));
                        hi - lo
                    })
                    .fold(0.0, f64::max);
                if self.evaluations + pop.len() > global_budget.max(pop.len()) || spread < 1e-6 {
                    self.polish_from(&pop)
                } else {
                    Phase::Global {
                        pop,
                        f,
                        generation: generation + 1,
                    }
                }
            }
            Phase::Polish(nm) => {
                phase_name = "polish";
                self.nm_tell(nm, pts, values)
            }
            Phase::Done => Phase::Done,
        };
        let best = self.best.as_ref().map_or(f64::NAN, |b| b.1);
        self.history.push(HistoryPoint {
            evaluations: self.evaluations,
            best,
            generation_min: finite.iter().copied().fold(f64::INFINITY, f64::min),
            generation_max: finite.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            phase: phase_name,
        });
    }

    /// Nelder–Mead around the best point, with a simplex as wide as the population's spread
    /// per coordinate (at least 2 % and at most 25 % of the range).
    fn polish_from(&mut self, pop: &[Vec<f64>]) -> Phase {
        let Some((x0, f0)) = self.best.clone() else {
            return Phase::Done;
        };
        let mut x = vec![x0.clone()];
        for j in 0..self.d {
            let n = pop.len() as f64;
            let mean = pop.iter().map(|p| p[j]).sum::<f64>() / n;
            let sd = (pop.iter().map(|p| (p[j] - mean).powi(2)).sum::<f64>() / n).sqrt();
            let h = sd.clamp(0.02, 0.25);
            let mut v = x0.clone();
            v[j] = if x0[j] + h <= 1.0 {
                x0[j] + h
            } else {
                x0[j] - h
            };
            x.push(v);
        }
        let mut f = vec![f0];
        f.resize(self.d + 1, f64::NAN);
        Phase::Polish(NelderMead {
            x,
            f,
            wait: NmWait::Init,
        })
    }

    fn nm_tell(&mut self, mut nm: NelderMead, pts: &[Vec<f64>], values: &[f64]) -> Phase {
        let worst = nm.x.len() - 1;
        let second = worst.saturating_sub(1);
        let wait = std::mem::replace(&mut nm.wait, NmWait::Reflect);
        match wait {
            NmWait::Start => {
                if pts.len() < nm.x.len() {
                    return Phase::Done; // the budget ended inside the step
                }
                nm.x = pts.to_vec();
                nm.f = values.to_vec();
            }
            NmWait::Init | NmWait::Shrink => {
                if pts.len() < nm.x.len() - 1 {
                    return Phase::Done; // the budget ended inside the step
                }
                for (i, (x, &v)) in pts.iter().zip(values).enumerate() {
                    nm.x[i + 1] = x.clone();
                    nm.f[i + 1] = v;
                }
            }
            NmWait::Reflect => {
                let (xr, fr) = (pts[0].clone(), values[0]);
                if key(fr) < key(nm.f[0]) {
                    nm.wait = NmWait::Expand { xr, fr };
                    return Phase::Polish(nm);
                } else if key(fr) < key(nm.f[second]) {
                    nm.x[worst] = xr;
                    nm.f[worst] = fr;
                } else {
                    let outside = key(fr) < key(nm.f[worst]);
                    nm.wait = NmWait::Contract { fr, outside };
                    return Phase::Polish(nm);
                }
            }
            NmWait::Expand { xr, fr } => {
                let (xe, fe) = (pts[0].clone(), values[0]);
                let take_e = key(fe) < key(fr);
                nm.x[worst] = if take_e { xe } else { xr };
                nm.f[worst] = if take_e { fe } else { fr };
            }
            NmWait::Contract { fr, outside, .. } => {
                let (xc, fc) = (pts[0].clone(), values[0]);
                let accept = if outside {
                    key(fc) <= key(fr)
                } else {
                    key(fc) < key(nm.f[worst])
                };
                if accept {
                    nm.x[worst] = xc;
                    nm.f[worst] = fc;
                } else {
                    // Shrink every vertex towards the best one.
                    let delta = 1.0 - 1.0 / self.d.max(2) as f64;
                    let x0 = nm.x[0].clone();
                    for v in nm.x.iter_mut().skip(1) {
                        for (vj, bj) in v.iter_mut().zip(&x0) {
                            *vj = bj + delta * (*vj - bj);
                        }
                    }
                    nm.wait = NmWait::Shrink;
                    return Phase::Polish(nm);
                }
            }
        }
        // Sort best first (stable, so ties keep their order) and test convergence.
        let mut order: Vec<usize> = (0..nm.x.len()).collect();
        order.sort_by(|&a, &b| key(nm.f[a]).total_cmp(&key(nm.f[b])));
        nm.x = order.iter().map(|&i| nm.x[i].clone()).collect();
        nm.f = order.iter().map(|&i| nm.f[i]).collect();
        let size = nm.x[1..]
            .iter()
            .flat_map(|v| v.iter().zip(&nm.x[0]).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < NM_TOL {
            return Phase::Done;
        }
        nm.wait = NmWait::Reflect;
        Phase::Polish(nm)
    }
}

/// c + t·(c − x_worst), c the centroid of all vertices but the worst, clamped to the cube.
fn nm_point(nm: &NelderMead, t: f64) -> Vec<f64> {
    let n = nm.x.len() - 1;
    let d = nm.x[0].len();
    let worst = &nm.x[n];
    (0..d)
        .map(|j| {
            let c = nm.x[..n].iter().map(|v| v[j]).sum::<f64>() / n as f64;
            (c + t * (c - worst[j])).clamp(0.0, 1.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimises `f` over [lo, hi]^d with the given budget and seed; returns (x, f(x), evals).
    pub(crate) fn minimise(
        f: impl Fn(&[f64]) -> f64,
        d: usize,
        lo: f64,
        hi: f64,
        budget: usize,
        seed: u64,
    ) -> (Vec<f64>, f64, usize) {
        let scale = |u: &[f64]| u.iter().map(|t| lo + t * (hi - lo)).collect::<Vec<_>>();
        let mut o = Optimizer::new(
            d,
            OptimOptions {
                budget,
                seed,
                ..OptimOptions::default()
            },
            None,
        );
        while !o.is_done() {
            let pts = o.ask();
            let v: Vec<f64> = pts.iter().map(|p| f(&scale(p))).collect();
            o.tell(&v);
        }
        let (x, v) = o.best().unwrap();
        (scale(x), v, o.evaluations())
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                .sum::<f64>()
    }

    #[test]
    fn rosenbrock_is_solved_for_several_seeds() {
        // The banana valley needs the polish: DE alone gets near (1, 1), Nelder–Mead to 1e-6.
        for seed in 1..=5 {
            let (x, v, n) = minimise(rosenbrock, 2, -2.0, 2.0, 1500, seed);
            assert!(v < 1e-8, "seed {seed}: f = {v} at {x:?}");
            assert!((x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 1e-3);
            assert!(n <= 1500);
        }
    }

    #[test]
    fn rastrigin_global_minimum_is_found() {
        // 3D Rastrigin has ~ 11³ local minima in [-5.12, 5.12]³; a local method from a random
        // start ends in one of them almost surely. At least 4 of 5 seeds must reach the global
        // one (f < 1e-6), and none may end worse than the nearest local minima (f ≤ 2).
        let mut hits = 0;
        for seed in 1..=5 {
            let (_, v, _) = minimise(rastrigin, 3, -5.12, 5.12, 3000, seed);
            assert!(v <= 2.0, "seed {seed}: f = {v}");
            hits += usize::from(v < 1e-6);
        }
        assert!(hits >= 4, "{hits} of 5 seeds found the global minimum");
    }

    #[test]
    fn same_seed_same_search_and_the_budget_is_kept() {
        let a = minimise(rosenbrock, 3, -2.0, 2.0, 250, 9);
        let b = minimise(rosenbrock, 3, -2.0, 2.0, 250, 9);
        let c = minimise(rosenbrock, 3, -2.0, 2.0, 250, 10);
        assert_eq!(a, b);
        assert_ne!(a.0, c.0);
        assert_eq!(a.2, 250);
    }

    #[test]
    fn stopping_between_generations_keeps_the_best() {
        let mut o = Optimizer::new(2, OptimOptions::default(), Some(vec![0.5, 0.5]));
        let f = |u: &[f64]| rosenbrock(&[4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0]);
        let mut seen = f64::INFINITY;
        for _ in 0..5 {
            let pts = o.ask();
            assert_eq!(o.ask(), pts, "asking twice gives the same generation");
            let v: Vec<f64> = pts.iter().map(|p| f(p)).collect();
            seen = v.iter().copied().fold(seen, f64::min);
            o.tell(&v);
            assert_eq!(o.best().unwrap().1, seen);
            assert_eq!(o.history().last().unwrap().best, seen);
        }
        // The start point (0, 0) → f = 1 was in the first generation.
        assert!(seen <= 1.0);
        let (x, v) = o.best().unwrap();
        assert_eq!(f(x), v);
    }

    #[test]
    fn failed_points_rank_last() {
        let mut o = Optimizer::new(
            1,
            OptimOptions {
                budget: 60,
                ..OptimOptions::default()
            },
            None,
        );
        while !o.is_done() {
            let pts = o.ask();
            let v: Vec<f64> = pts
                .iter()
                .map(|p| {
                    if p[0] > 0.5 {
                        f64::NAN
                    } else {
                        (p[0] - 0.25).abs()
                    }
                })
                .collect();
            o.tell(&v);
        }
        let (x, v) = o.best().unwrap();
        assert!(v.is_finite() && (x[0] - 0.25).abs() < 1e-3, "{x:?} {v}");
    }
}
