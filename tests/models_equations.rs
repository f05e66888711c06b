//! Every model's step against the paper's equations (Section 3 and Section 5), worked out in
//! the test: the expected numbers come from the formulas written here (and docs/MODELS.md's
//! decisions: ballistic moves, front-to-front headway for the OVM/FVDM, bumper gap for the IDM,
//! KKW's "d > v·h", ...), never from the function under test or a recorded run. Randomness is
//! either reproduced (the same seeded generator, drawn in the order the model documents: one
//! number per follower, from the back of the platoon) or measured over many draws with a
//! tolerance of five standard errors.

mod models_common;

use models_common::*;
use platoon_lab::models::kkw::KkwDraws;
use platoon_lab::models::{
    idm, CarFollowing, EngineRng, Fvdm, FvdmParams, Idm, IdmParams, Insensitive,
    InsensitiveDrivers, InsensitiveParams, Kkw, KkwParams, LeaderCommand, ModelSpec, Ovm,
    OvmParams, PlatoonState, Sdam, SdamParams, StepAccelerations, TwoDIdm, TwoDIdmDrivers,
    TwoDIdmParams, MODELS,
};
use platoon_lab::sim::{run, Scenario, Start};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

const V38: f64 = 38.0 / 3.6;

// ---------------------------------------------------------------------------------------------
// Presets

/// Section 5 (and docs/MODELS.md's tables) parameter by parameter, for every parameter the registry
/// lists: a preset that drifted from the paper fails here, naming the parameter.
#[test]
fn presets_carry_the_papers_parameters() {
    let kmh120 = 120.0 / 3.6;
    let idm2d: &[(&str, f64)] = &[
        ("v_max", kmh120),
        ("a_max", 0.6),
        ("b", 2.0),
        ("d0", 1.5),
        ("t1", 0.5),
        ("t2", 1.9),
        ("p", 0.015),
        ("l_veh", 5.0),
        ("dt", 0.1),
    ];
    let sdam = |sigma: f64| -> Vec<(&'static str, f64)> {
        vec![
            ("v_max", kmh120),
            ("beta", 0.03),
            ("sigma", sigma),
            ("delta", 1.5),
            ("tau", 1.2),
        ]
    };
    // (model, time step, every parameter with its value)
    type Preset<'a> = (&'a str, f64, Vec<(&'a str, f64)>);
    let cases: Vec<Preset> = vec![
        (
            "ovm",
            0.1,
            vec![
                ("v1", 6.75),
                ("v2", 7.91),
                ("c1", 0.13),
                ("c2", 1.57),
                ("l_c", 5.0),
                ("kappa", 0.85),
                ("dt", 0.1),
            ],
        ),
        (
            "fvdm",
            0.1,
            vec![
                ("v1", 6.75),
                ("v2", 7.91),
                ("c1", 0.13),
                ("c2", 1.57),
                ("l_c", 5.0),
                ("kappa", 0.41),
                ("lambda", 0.5),
                ("dt", 0.1),
            ],
        ),
        (
            "idm",
            0.1,
            vec![
                ("v_max", kmh120),
                ("a_max", 0.6),
                ("b", 2.0),
                ("d0", 1.5),
                ("t", 1.5),
                ("l_veh", 5.0),
                ("dt", 0.1),
            ],
        ),
        ("newell", 1.2, sdam(0.0)),
        ("2d-idm", 0.1, idm2d.to_vec()),
        ("sdam", 1.2, sdam(0.9)),
        (
            "kkw",
            1.0,
            vec![
                ("l_cell", 0.5),
                ("l_veh", 15.0),
                ("h", 2.55),
                ("a", 5.0),
                ("v_p", 28.0),
                ("p0", 0.425),
                ("pa", 0.2),
                ("pc", 0.052),
                ("pd", 0.08),
                ("v_max", 60.0),
            ],
        ),
        (
            "insensitive",
            0.1,
            vec![
                ("kappa", 0.4),
                ("lambda", 0.35),
                ("v_max", 30.0),
                ("ov_slope", 0.7),
                ("d_hold", 6.0),
                ("r_up_slope", 1.2),
                ("r_lo1_slope", 0.3),
                ("r_lo1_d", 6.8),
                ("r_lo2_slope", 0.57),
                ("r_lo2_d", 9.0),
                ("r_cap_slope", 0.35),
                ("r_cap_v", 3.3),
                ("dvc_min", 0.6),
                ("dvc_slope", 0.054),
                ("dvc_offset", 0.15),
                ("dvc_max", 1.0),
                ("xi", 0.02),
                ("a_bound", 0.1),
                ("l_veh", 5.0),
                ("dt", 0.1),
            ],
        ),
    ];
    assert_eq!(cases.len(), MODELS.len());
    for (id, dt, params) in &cases {
        let spec = ModelSpec::preset(id).unwrap();
        assert_eq!(spec.dt(), *dt, "{id}: time step");
        let listed: Vec<&str> = spec.param_info().iter().map(|p| p.name).collect();
        let want: Vec<&str> = params.iter().map(|p| p.0).collect();
        assert_eq!(listed, want, "{id}: the parameters the registry lists");
        for (name, value) in params {
            assert_eq!(spec.get(name), Some(*value), "{id}.{name}");
        }
    }
    // The stochastic flags follow the parameters: Newell is SDAM with σ = 0, and a 2D-IDM that
    // never redraws T is deterministic.
    let mut s = ModelSpec::preset("sdam").unwrap();
    assert!(s.is_stochastic());
    s.set("sigma", 0.0).unwrap();
    assert!(!s.is_stochastic());
    let mut s = ModelSpec::preset("2d-idm").unwrap();
    s.set("p", 0.0).unwrap();
    assert!(!s.is_stochastic());
}

// ---------------------------------------------------------------------------------------------
// The acceleration models: OVM, FVDM, IDM (dv/dt = f(d, v, v_ahead), eq. 1)

fn steps_platoon(n: usize, x: &[f64], v: &[f64]) -> PlatoonState<StepAccelerations> {
    assert_eq!((x.len(), v.len()), (n, n));
    PlatoonState {
        x: x.to_vec(),
        v: v.to_vec(),
        drivers: StepAccelerations { a: vec![0.0; n] },
    }
}

/// Runs `model` and the hand step ([`acceleration_step`] with `f` and `free`) side by side for
/// `steps` steps from (x, v) under each leader command; returns whether any follower of the
/// hand computation stopped inside a step (the stopping branch of the ballistic rule).
fn check_against_hand_steps<M: CarFollowing<Drivers = StepAccelerations>>(
    what: &str,
    model: &M,
    f: impl Fn(f64, f64, f64) -> f64 + Copy,
    free: impl Fn(f64) -> f64 + Copy,
    x: &[f64],
    v: &[f64],
    steps: usize,
) -> bool {
    let dt = model.dt();
    let mut stopped = false;
    // Steps where the leader took its free-road speed / was capped by a non-exact command.
    let (mut free_road, mut capped) = (0, 0);
    for c in [
        cmd(30.0, false),
        cmd(V38, false),
        cmd(10.1, false),
        cmd(5.0, true),
    ] {
        let mut p = steps_platoon(x.len(), x, v);
        let (mut hx, mut hv) = (x.to_vec(), v.to_vec());
        let mut r = rng(1);
        for s in 0..steps {
            for k in 1..hx.len() {
                let a = f(hx[k - 1] - hx[k], hv[k], hv[k - 1]);
                stopped |= hv[k] + a * dt < 0.0;
            }
            if !c.exact {
                if hv[0] + free(hv[0]) * dt > c.target {
                    capped += 1;
                } else {
                    free_road += 1;
                }
            }
            (hx, hv) = acceleration_step(&hx, &hv, f, free, dt, c);
            model.step(&mut p, c, &mut r);
            same_state(
                &format!("{what}, {c:?}, step {}", s + 1),
                &p.x,
                &p.v,
                &hx,
                &hv,
            );
        }
        assert_eq!(r, rng(1), "{what}: a deterministic model draws nothing");
    }
    assert!(free_road > 0 && capped > 0, "{what}: both leader branches");
    stopped
}

/// Helbing–Tilch OV function on the headway (front to front), docs/MODELS.md#ovm:
/// V(Δx) = V1 + V2·tanh(C1(Δx − l_c) − C2).
fn ov(v1: f64, v2: f64, c1: f64, c2: f64, l_c: f64, headway: f64) -> f64 {
    v1 + v2 * (c1 * (headway - l_c) - c2).tanh()
}

/// Headways, speeds: a free car, a close one, one faster than its leader, one at the jam
/// headway, one far behind. None of the followers stops within three steps.
const CRUISE_X: [f64; 6] = [0.0, -20.0, -30.0, -37.4, -45.0, -140.0];
const CRUISE_V: [f64; 6] = [10.0, 9.0, 11.0, 3.0, 6.0, 12.0];

/// OVM (Bando et al. 1995): dv/dt = κ(V(Δx) − v), the leader's free road κ(V1 + V2 − v);
/// ballistic moves of every follower from the state at the start of the step
/// (docs/MODELS.md#integration).
#[test]
fn ovm_step_is_kappa_times_ov_minus_speed_with_ballistic_moves() {
    let other = OvmParams {
        v1: 5.0,
        v2: 9.5,
        c1: 0.21,
        c2: 1.2,
        l_c: 4.5,
        kappa: 1.3,
        dt: 0.25,
    };
    for p in [OvmParams::default(), other] {
        let m = Ovm::new(p);
        let f =
            move |s: f64, v: f64, _vl: f64| p.kappa * (ov(p.v1, p.v2, p.c1, p.c2, p.l_c, s) - v);
        let free = move |v: f64| p.kappa * (p.v1 + p.v2 - v);
        check_against_hand_steps("ovm", &m, f, free, &CRUISE_X, &CRUISE_V, 3);
        // Car 3 at 6 m from car 2 with 0.02 m/s: V(6) < 0 brakes it to a stop inside the step.
        let stopped = check_against_hand_steps(
            "ovm stopping",
            &m,
            f,
            free,
            &[0.0, -20.0, -26.0],
            &[10.0, 9.0, 0.02],
            2,
        );
        assert!(stopped, "the case must exercise the stopping branch");
        // The jam headway where V = 0, where a standstill start puts the cars.
        let standing = p.l_c + ((-p.v1 / p.v2).atanh() + p.c2) / p.c1;
        near(m.standing_spacing(), standing, TOL, "ovm standing headway");
        assert_eq!(m.max_speed(), p.v1 + p.v2);
        assert_eq!(m.vehicle_length(), p.l_c);
    }
}

/// FVDM (Jiang, Wu & Zhu 2001): dv/dt = κ(V(Δx) − v) + λΔv, Δv = v_ahead − v (the lab's sign),
/// the leader's free road κ(V1 + V2 − v).
#[test]
fn fvdm_step_adds_lambda_times_speed_difference() {
    let other = FvdmParams {
        v1: 5.0,
        v2: 9.5,
        c1: 0.21,
        c2: 1.2,
        l_c: 4.5,
        kappa: 0.7,
        lambda: 0.9,
        dt: 0.2,
    };
    for p in [FvdmParams::default(), other] {
        let m = Fvdm::new(p);
        let f = move |s: f64, v: f64, vl: f64| {
            p.kappa * (ov(p.v1, p.v2, p.c1, p.c2, p.l_c, s) - v) + p.lambda * (vl - v)
        };
        let free = move |v: f64| p.kappa * (p.v1 + p.v2 - v);
        check_against_hand_steps("fvdm", &m, f, free, &CRUISE_X, &CRUISE_V, 3);
        let stopped = check_against_hand_steps(
            "fvdm stopping",
            &m,
            f,
            free,
            &[0.0, -20.0, -26.0],
            &[10.0, 0.0, 0.01],
            2,
        );
        assert!(stopped, "the case must exercise the stopping branch");
    }
}

/// IDM, eq. (11) with a constant T: a_max(1 − (v/v_max)⁴ − (s*/d)²),
/// s* = d0 + vT − vΔv/(2√(a_max·b)), d the bumper gap (spacing − L_veh).
fn idm_f(p: IdmParams) -> impl Fn(f64, f64, f64) -> f64 + Copy {
    move |s: f64, v: f64, vl: f64| {
        let gap = (s - p.l_veh).max(idm::MIN_GAP);
        let s_star = p.d0 + v * p.t - v * (vl - v) / (2.0 * (p.a_max * p.b).sqrt());
        p.a_max * (1.0 - (v / p.v_max).powi(4) - (s_star / gap).powi(2))
    }
}

#[test]
fn idm_step_is_eq_11_on_the_bumper_gap() {
    let other = IdmParams {
        v_max: 25.0,
        a_max: 1.1,
        b: 1.7,
        d0: 2.5,
        t: 0.9,
        l_veh: 4.0,
        dt: 0.05,
    };
    for p in [IdmParams::default(), other] {
        let m = Idm::new(p);
        let free = move |v: f64| p.a_max * (1.0 - (v / p.v_max).powi(4));
        // Spacing, not gap, in the state: car 4 is 6.5 m behind car 3 (1.5 m gap at L 5 m).
        check_against_hand_steps(
            "idm",
            &m,
            idm_f(p),
            free,
            &[0.0, -25.0, -40.0, -46.5, -80.0],
            &[12.0, 10.0, 14.0, 8.0, 10.0],
            3,
        );
        // Car 3 at a 0.3 m gap behind a standing car 2 brakes to a stop inside the step.
        let stopped = check_against_hand_steps(
            "idm stopping",
            &m,
            idm_f(p),
            free,
            &[0.0, -30.0, -30.3 - p.l_veh],
            &[10.0, 0.0, 0.5],
            2,
        );
        assert!(stopped, "the case must exercise the stopping branch");
        assert_eq!(m.standing_spacing(), p.l_veh + p.d0);
    }
}

/// Eq. (11) as the paper writes it: s* is not clipped at d0, so a car closing in fast on a
/// much faster leader (s* < 0) brakes by (s*/d)² all the same; the closed-form equilibrium
/// gap (d0 + vT)/√(1 − (v/v_max)⁴); an overlap (gap ≤ 0) is evaluated at the smallest gap
/// `MIN_GAP` (a large finite braking, no division by zero).
#[test]
fn idm_desired_gap_is_not_clipped_and_an_overlap_brakes_finitely() {
    let p = IdmParams::default();
    let m = Idm::new(p);
    let am = m.acceleration_model().unwrap();
    let sab = (p.a_max * p.b).sqrt();
    // v = 8, leader at 14 m/s, gap 1.5 m: s* = 1.5 + 12 − 8·6/(2√1.2) = −8.4 m.
    let s_star = p.d0 + 8.0 * p.t - 8.0 * 6.0 / (2.0 * sab);
    assert!(s_star < 0.0);
    let want = p.a_max * (1.0 - (8.0 / p.v_max).powi(4) - (s_star / 1.5).powi(2));
    near(am.acceleration(6.5, 8.0, 14.0), want, TOL, "s* < 0");
    assert!(want < -10.0, "{want}");
    // Equilibrium: f(s_e + L, v, v) = 0 at the closed-form gap.
    for v in [0.0, 5.0, V38, 25.0] {
        let gap = (p.d0 + v * p.t) / (1.0 - (v / p.v_max).powi(4)).sqrt();
        near(m.equilibrium_gap(v), gap, TOL, "equilibrium gap");
        assert!(am.acceleration(gap + p.l_veh, v, v).abs() < 1e-12, "v {v}");
    }
    // Overlap by 0.1 m at 5 m/s: the gap is taken as MIN_GAP.
    let s_star = p.d0 + 5.0 * p.t;
    let want = p.a_max * (1.0 - (5.0 / p.v_max).powi(4) - (s_star / idm::MIN_GAP).powi(2));
    near_rel(am.acceleration(4.9, 5.0, 5.0), want, 1e-12, "overlap");
    assert!(want.is_finite() && want < -1e12);
    assert_eq!(
        am.free_acceleration(20.0),
        p.a_max * (1.0 - (20.0 / p.v_max).powi(4))
    );
}

// ---------------------------------------------------------------------------------------------
// SDAM and Newell (eq. 13–16)

/// (1 − e^{−βτ}) as a series (no cancellation): Σ_{k≥1} −(−u)^k/k!.
fn one_minus_exp(u: f64) -> f64 {
    let (mut sum, mut term) = (0.0, 1.0);
    for k in 1..40 {
        term *= -u / k as f64;
        sum -= term;
    }
    sum
}

/// V[ξ] of eq. (16), σ²/(2β³)·(e^{−βτ}(4 − e^{−βτ}) + 2βτ − 3), with the bracket summed as its
/// Taylor series Σ_{k≥3} (4(−1)^k − (−2)^k)·u^k/k! (u = βτ; the k = 0, 1, 2 terms cancel
/// exactly), so that small βτ loses no digits; the closed form above u = 2.
fn eq16(sigma: f64, beta: f64, tau: f64) -> f64 {
    let u = beta * tau;
    let bracket = if u > 2.0 {
        let e = (-u).exp();
        e * (4.0 - e) + 2.0 * u - 3.0
    } else {
        let mut sum = 0.0;
        let mut uk_over_k = u * u / 2.0; // u^k / k! at k = 2
        for k in 3..60 {
            uk_over_k *= u / k as f64;
            let c = 4.0 * if k % 2 == 0 { 1.0 } else { -1.0 } - (-2.0f64).powi(k);
            sum += c * uk_over_k;
        }
        sum
    };
    sigma * sigma / (2.0 * beta.powi(3)) * bracket
}

/// E[ξ] of eq. (15): v_max·τ − (1 − e^{−βτ})(v_max − v)/β.
fn eq15(p: &SdamParams, v: f64) -> f64 {
    p.v_max * p.tau - one_minus_exp(p.beta * p.tau) * (p.v_max - v) / p.beta
}

/// Eq. (15)–(16) at the paper's values and elsewhere, including βτ < 10⁻³ (where the model
/// switches to a two-term series, relative error 0.35(βτ)² ≤ 3.5·10⁻⁷) and just above it
/// (where the closed form loses ~10⁻⁶ to cancellation).
#[test]
fn sdam_mean_and_variance_of_xi_are_eq_15_and_16() {
    // The paper's σ = 0.9, β = 0.03, τ = 1.2: V = 0.81·(τ³/3 − βτ⁴/4 + 7β²τ⁵/60 − …)
    // = 0.45417 m², √V = 0.67393 m.
    let preset = SdamParams::default();
    let v = eq16(0.9, 0.03, 1.2);
    assert!((v - 0.45417).abs() < 1e-5, "{v}");
    let cases = [
        (preset, 1e-9),
        (
            SdamParams {
                beta: 0.5,
                tau: 2.0,
                sigma: 2.0,
                ..preset
            },
            1e-12,
        ),
        (
            SdamParams {
                beta: 4.0,
                tau: 1.0,
                sigma: 1.5,
                ..preset
            },
            1e-12,
        ),
        (
            SdamParams {
                beta: 1e-4,
                ..preset
            },
            1e-8,
        ),
        (
            SdamParams {
                beta: 8e-4,
                ..preset
            },
            4e-7,
        ),
        (
            SdamParams {
                beta: 1e-3,
                ..preset
            },
            4e-6,
        ),
    ];
    for (p, tol) in cases {
        let m = Sdam::new(p);
        let what = format!("β {} τ {} σ {}", p.beta, p.tau, p.sigma);
        near_rel(
            m.advance_sd().powi(2),
            eq16(p.sigma, p.beta, p.tau),
            tol,
            &format!("V[ξ], {what}"),
        );
        for v in [0.0, 5.0, V38, 30.0, p.v_max] {
            near(
                m.mean_advance(v),
                eq15(&p, v),
                1e-13,
                &format!("E[ξ] at v {v}, {what}"),
            );
        }
    }
    // Newell: no noise at all.
    assert_eq!(Sdam::new(SdamParams::newell()).advance_sd(), 0.0);
}

/// One τ of eq. (13)–(14) from the state at t − τ, followers from the back, car k with the
/// normal number `z[k]`: x_k(t) = min(x_k + max(min(ξ, v_max τ), 0), x_{k−1}(t − τ) − δ),
/// ξ = E[ξ] + √V·z, v_k = (x_k(t) − x_k(t − τ))/τ. A car already closer than δ to the one ahead
/// stays where it is (sdam.rs: only a user's start can put it there). The leader advances by
/// E[ξ] clamped to [0, v_max τ], as a speed capped by its command. Returns the branches each
/// follower took: (free, limited by the car ahead, ξ < 0, ξ > v_max τ, stays put).
fn sdam_hand_step(
    p: &SdamParams,
    x: &mut [f64],
    v: &mut [f64],
    z: &[f64],
    c: LeaderCommand,
    branches: &mut [usize; 5],
) {
    let sd = eq16(p.sigma, p.beta, p.tau).sqrt();
    let cap = p.v_max * p.tau;
    let (x0, v0) = (x.to_vec(), v.to_vec());
    for k in 1..x.len() {
        let xi = eq15(p, v0[k]) + sd * z[k];
        let advance = if xi < 0.0 {
            branches[2] += 1;
            0.0
        } else if xi > cap {
            branches[3] += 1;
            cap
        } else {
            xi
        };
        let limit = x0[k - 1] - p.delta;
        let new = if x0[k] + advance <= limit {
            branches[0] += 1;
            x0[k] + advance
        } else if limit >= x0[k] {
            branches[1] += 1;
            limit
        } else {
            branches[4] += 1;
            x0[k]
        };
        x[k] = new;
        v[k] = (new - x0[k]) / p.tau;
    }
    let free = eq15(p, v0[0]).clamp(0.0, cap) / p.tau;
    v[0] = leader_ref(free, c);
    x[0] = x0[0] + v[0] * p.tau;
}

/// Newell (SDAM with σ = 0): the free advance E[ξ], the cap v_max·τ (a car started above
/// v_max), the car ahead's old position minus δ, and a car started closer than δ staying put;
/// the leader under three commands. No random number is drawn.
#[test]
fn newell_step_is_eq_13_14_without_noise() {
    let other = SdamParams {
        v_max: 25.0,
        beta: 0.4,
        sigma: 0.0,
        delta: 7.0,
        tau: 0.8,
    };
    for p in [SdamParams::newell(), other] {
        let m = Sdam::new(p);
        assert!(!m.is_stochastic());
        for c in [cmd(V38, false), cmd(8.0, false), cmd(12.0, true)] {
            // Car 2 free, car 3 limited by car 2, car 4 started δ/2 behind car 3, car 5 above
            // v_max far behind.
            let d = p.delta;
            let x = [0.0, -100.0, -103.5 - d, -103.5 - 1.5 * d, -200.0];
            let v = [10.0, 8.0, 9.0, 3.0, 45.0];
            let mut pl = PlatoonState {
                x: x.to_vec(),
                v: v.to_vec(),
                drivers: (),
            };
            let (mut hx, mut hv) = (x.to_vec(), v.to_vec());
            let mut branches = [0; 5];
            let mut r = rng(5);
            for s in 0..3 {
                sdam_hand_step(&p, &mut hx, &mut hv, &[0.0; 5], c, &mut branches);
                m.step(&mut pl, c, &mut r);
                same_state(
                    &format!("newell δ {}, {c:?}, step {}", p.delta, s + 1),
                    &pl.x,
                    &pl.v,
                    &hx,
                    &hv,
                );
            }
            assert_eq!(r, rng(5), "Newell draws nothing");
            assert!(
                branches[0] > 0 && branches[1] > 0 && branches[3] > 0 && branches[4] > 0,
                "{branches:?}"
            );
        }
    }
}

/// SDAM: one standard normal per follower per τ, drawn from the back of the platoon (the first
/// draw is the last car's), none for the leader; ξ = E[ξ] + √V[ξ]·z. The normals are
/// reproduced with rand_distr's ziggurat on the same seeded generator (the engine's
/// `normal::standard_normal` is that ziggurat with portable log/exp in its rare paths). A noise
/// of σ = 20 makes every branch of eq. (13) occur; the paper's σ = 0.9 is run too.
#[test]
fn sdam_step_adds_one_normal_per_follower_from_the_back() {
    for (sigma, seed) in [(20.0, 3), (0.9, 4)] {
        let p = SdamParams {
            sigma,
            ..SdamParams::default()
        };
        let m = Sdam::new(p);
        let n = 61;
        let gaps = [4.0, 15.0, 200.0, 1.0];
        let speeds = [0.0, 10.0, 33.0];
        let mut x = vec![0.0; n];
        for k in 1..n {
            x[k] = x[k - 1] - gaps[k % gaps.len()];
        }
        let v: Vec<f64> = (0..n).map(|k| speeds[k % speeds.len()]).collect();
        let mut pl = PlatoonState {
            x: x.clone(),
            v: v.clone(),
            drivers: (),
        };
        let (mut hx, mut hv) = (x, v);
        let mut draws = rng(seed);
        let mut r = rng(seed);
        let mut branches = [0; 5];
        for s in 0..3 {
            let mut z = vec![0.0; n];
            for zk in z[1..].iter_mut().rev() {
                *zk = StandardNormal.sample(&mut draws);
            }
            sdam_hand_step(&p, &mut hx, &mut hv, &z, cmd(V38, false), &mut branches);
            m.step(&mut pl, cmd(V38, false), &mut r);
            for k in 0..n {
                let what = format!("sdam σ {sigma}, step {}, car {}", s + 1, k + 1);
                near(pl.x[k], hx[k], 1e-9, &format!("{what}: x"));
                near(pl.v[k], hv[k], 1e-9, &format!("{what}: v"));
            }
        }
        assert_eq!(r, draws, "one normal per follower per step");
        if sigma > 1.0 {
            assert!(branches.iter().all(|&b| b > 0), "{branches:?}");
        }
    }
}

/// The distribution of the advance: 10⁵ free followers at v = 10 m/s (E[ξ] = 12.5 m, 18 s.d.
/// from both clamps) advance by ξ; the sample mean is within 5 s.e. (√V/√n = 0.0021 m) of
/// eq. (15) and the sample variance within 5 s.e. (V·√(2/n) = 0.0020 m²) of eq. (16): using σ
/// instead of σ² (−10 %), β² for β³ or dropping the factor 2 are all far outside.
#[test]
fn sdam_advances_have_the_mean_and_variance_of_eq_15_16() {
    let p = SdamParams::default();
    let m = Sdam::new(p);
    let n = 100_001;
    let x: Vec<f64> = (0..n).map(|k| -1000.0 * k as f64).collect();
    let mut pl = PlatoonState {
        x: x.clone(),
        v: vec![10.0; n],
        drivers: (),
    };
    m.step(&mut pl, cmd(V38, false), &mut rng(9));
    let adv: Vec<f64> = (1..n).map(|k| pl.x[k] - x[k]).collect();
    assert!(adv.iter().all(|&a| a > 0.0 && a < p.v_max * p.tau));
    let cnt = adv.len() as f64;
    let mean = adv.iter().sum::<f64>() / cnt;
    let var = adv.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (cnt - 1.0);
    let (e, vv) = (eq15(&p, 10.0), eq16(p.sigma, p.beta, p.tau));
    let se_mean = (vv / cnt).sqrt();
    let se_var = vv * (2.0 / (cnt - 1.0)).sqrt();
    assert!((mean - e).abs() < 5.0 * se_mean, "mean {mean} vs E {e}");
    assert!((var - vv).abs() < 5.0 * se_var, "variance {var} vs V {vv}");
    // The speed is the advance over τ (eq. 14).
    for k in 1..n {
        near(pl.v[k], adv[k - 1] / p.tau, TOL, "eq. 14");
    }
}

// ---------------------------------------------------------------------------------------------
// KKW (eq. 17–20)

/// Steps 1–2 of the KKW model written from the paper, d the gap in cells:
/// Step 1: v_c = v + a if d > D − L_veh = v·h, else v + a·sgn(Δv) (eq. 20);
/// ṽ = max(0, min(v_max, v_s, v_c)), v_s = d.
/// Step 2: v' = max(0, min(ṽ + aη, v̂)), v̂ = min(v + a, v_max, v_s), η by eq. (17)–(19).
fn kkw_hand(p: &KkwParams, v: f64, d: f64, v_ahead: f64, r: f64) -> f64 {
    let dv = v_ahead - v;
    let sgn = if dv > 0.0 {
        1.0
    } else if dv < 0.0 {
        -1.0
    } else {
        0.0
    };
    let v_c = if d > v * p.h { v + p.a } else { v + p.a * sgn };
    let v_s = d;
    let v_tilde = v_c.min(v_s).min(p.v_max).max(0.0);
    let p1 = if v == 0.0 { p.p0 } else { p.pd };
    let p2 = if v < p.v_p { p.pa } else { p.pc };
    let eta = if r < p1 {
        -1.0
    } else if r < p1 + p2 {
        1.0
    } else {
        0.0
    };
    let v_hat = (v + p.a).min(p.v_max).min(v_s);
    (v_tilde + p.a * eta).min(v_hat).max(0.0)
}

/// Hand-worked cases, one per branch, with the paper's parameters (h = 2.55 s, a = 5,
/// v_p = 28, v_max = 60 cells/s, p0 0.425, pa 0.2, pc 0.052, pd 0.08): each expected speed is
/// worked out in the comment, and would change if the band used ≥, sgn were dropped, p0/pd or
/// pa/pc were exchanged, v_p used ≤, or a cap were left out.
#[test]
fn kkw_follower_speed_takes_every_branch_of_steps_1_and_2() {
    let p = KkwParams::default();
    let m = Kkw::new(p);
    let pd_pa = p.pd + p.pa; // 0.28, the end of η = +1 below v_p
    #[rustfmt::skip]
    let cases: &[(f64, f64, f64, f64, f64, &str)] = &[
        // (v, d, v_ahead, r, expected, why)
        (10.0, 30.0, 10.0, 0.99, 15.0, "d = 30 > v·h = 25.5: v + a"),
        (10.0, 25.0, 5.0, 0.99, 5.0, "d = 25 ≤ 25.5, Δv < 0: v − a"),
        (10.0, 20.0, 12.0, 0.99, 15.0, "band, Δv > 0: v + a"),
        (10.0, 20.0, 10.0, 0.99, 10.0, "band, Δv = 0: sgn 0 keeps v"),
        (10.0, 12.0, 12.0, 0.99, 12.0, "band, Δv > 0, capped by v_s = d = 12"),
        (58.0, 1000.0, 58.0, 0.99, 60.0, "free, capped by v_max"),
        (3.0, 5.0, 0.0, 0.99, 0.0, "band, v − a = −2: floored at 0"),
        (10.0, 20.0, 10.0, 0.05, 5.0, "v > 0: r < pd = 0.08 gives η = −1"),
        (10.0, 20.0, 10.0, down(0.08), 5.0, "r just below pd: η = −1"),
        (10.0, 20.0, 10.0, 0.08, 15.0, "r = pd: η = +1 (p1 ≤ r)"),
        (10.0, 20.0, 10.0, 0.15, 15.0, "pd ≤ r < pd + pa: η = +1 (−1 with pa for pd)"),
        (10.0, 20.0, 10.0, down(pd_pa), 15.0, "r just below pd + pa: η = +1"),
        (10.0, 20.0, 10.0, pd_pa, 10.0, "r = pd + pa: η = 0"),
        (10.0, 20.0, 10.0, 0.3, 10.0, "r = 0.3: η = 0 with pd (−1 with p0)"),
        (10.0, 20.0, 8.0, 0.05, 0.0, "band, Δv < 0 and η = −1: 10 − 5 − 5"),
        (10.0, 12.0, 12.0, 0.1, 12.0, "η = +1 capped by v̂ = min(v + a, v_s) = 12"),
        (30.0, 50.0, 30.0, 0.1, 35.0, "v ≥ v_p: pd ≤ r < pd + pc = 0.132, η = +1"),
        (30.0, 50.0, 30.0, 0.2, 30.0, "v ≥ v_p: r = 0.2 ≥ 0.132, η = 0 (+1 with pa)"),
        (30.0, 50.0, 30.0, 0.05, 25.0, "v ≥ v_p: r < pd, η = −1"),
        (30.0, 50.0, 30.0, 0.06, 25.0, "v ≥ v_p: r = 0.06 < pd, η = −1 (+1 with pc for pd)"),
        (28.0, 50.0, 28.0, 0.15, 28.0, "v = v_p takes pc: η = 0 (+1 with pa)"),
        (27.0, 50.0, 27.0, 0.15, 32.0, "v = 27 < v_p takes pa: η = +1"),
        (0.0, 10.0, 0.0, 0.3, 0.0, "v = 0: r < p0 = 0.425, η = −1 (0 with pd)"),
        (0.0, 10.0, 0.0, down(0.425), 0.0, "v = 0: r just below p0, η = −1"),
        (0.0, 10.0, 0.0, 0.425, 5.0, "v = 0: r = p0, η = +1 capped by v̂ = 5"),
        (0.0, 10.0, 0.0, 0.7, 5.0, "v = 0: r ≥ p0 + pa, η = 0: v + a"),
        (0.0, 0.0, 0.0, 0.99, 0.0, "no gap: 0 > 0·h is false, v_s = 0"),
    ];
    for &(v, d, va, r, want, why) in cases {
        assert_eq!(m.follower_speed(v, d, va, r), want, "{why}");
        assert_eq!(kkw_hand(&p, v, d, va, r), want, "the hand rule: {why}");
    }
    // The band's edge exactly: with h = 2.5, v·h = 25 is exact; d = 25 is inside the band
    // (d > v·h is false: Δv = 0 keeps v), d = 26 outside (v + a).
    let p = KkwParams { h: 2.5, ..p };
    let m = Kkw::new(p);
    assert_eq!(m.follower_speed(10.0, 25.0, 10.0, 0.99), 10.0);
    assert_eq!(m.follower_speed(10.0, 26.0, 10.0, 0.99), 15.0);
}

/// The table above tells the rules apart: run by the model with two probabilities exchanged,
/// or with the v_p threshold moved by one cell/s (which is what "v ≤ v_p" would do on whole
/// speeds), some case of it gives another speed. (The band's "d > v·h" against "d ≥ v·h" is the
/// h = 2.5 pair above.)
#[test]
fn kkw_cases_tell_exchanged_probabilities_apart() {
    let p = KkwParams::default();
    let mutants = [
        (
            "p0 ↔ pd",
            KkwParams {
                p0: p.pd,
                pd: p.p0,
                ..p
            },
        ),
        (
            "pa ↔ pc",
            KkwParams {
                pa: p.pc,
                pc: p.pa,
                ..p
            },
        ),
        (
            "pa ↔ pd",
            KkwParams {
                pa: p.pd,
                pd: p.pa,
                ..p
            },
        ),
        (
            "pc ↔ pd",
            KkwParams {
                pc: p.pd,
                pd: p.pc,
                ..p
            },
        ),
        (
            "v < v_p as v ≤ v_p",
            KkwParams {
                v_p: p.v_p + 1.0,
                ..p
            },
        ),
        (
            "v_p one lower",
            KkwParams {
                v_p: p.v_p - 1.0,
                ..p
            },
        ),
    ];
    // (v, d, v_ahead, r): the probability cases of the table.
    let cases = [
        (10.0, 20.0, 10.0, 0.3),
        (30.0, 50.0, 30.0, 0.1),
        (30.0, 50.0, 30.0, 0.2),
        (28.0, 50.0, 28.0, 0.15),
        (27.0, 50.0, 27.0, 0.15),
        (0.0, 10.0, 0.0, 0.3),
        (10.0, 20.0, 10.0, 0.15),
        (30.0, 50.0, 30.0, 0.06),
    ];
    for (name, q) in mutants {
        let wrong = Kkw::new(q);
        let told = cases
            .iter()
            .any(|&(v, d, va, r)| wrong.follower_speed(v, d, va, r) != kkw_hand(&p, v, d, va, r));
        assert!(told, "{name} is not detected by the cases");
    }
}

fn kkw_platoon(x: &[f64], v: &[f64]) -> PlatoonState<KkwDraws> {
    PlatoonState {
        x: x.to_vec(),
        v: v.to_vec(),
        drivers: KkwDraws {
            r: vec![0.0; x.len()],
        },
    }
}

/// One KKW second (parallel update, Step 3 x ← x + v): every follower's uniform drawn first,
/// the last car's first; the gap d = x_ahead − x − L_veh from the car ahead's old position. The
/// leader accelerates by a up to ⌊target⌋ (or drives at the nearest whole speed to an exact
/// target), within [0, v_max].
fn kkw_hand_step(
    p: &KkwParams,
    x: &mut [f64],
    v: &mut [f64],
    draws: &mut EngineRng,
    c: LeaderCommand,
) {
    let n = x.len();
    let mut r = vec![0.0; n];
    for rk in r[1..].iter_mut().rev() {
        *rk = draws.random::<f64>();
    }
    let (x0, v0) = (x.to_vec(), v.to_vec());
    for k in 1..n {
        let d = x0[k - 1] - x0[k] - p.l_veh;
        v[k] = kkw_hand(p, v0[k], d, v0[k - 1], r[k]);
        x[k] = x0[k] + v[k];
    }
    let lead = if c.exact {
        c.target.round()
    } else {
        (v0[0] + p.a).min(p.v_max).min(c.target.floor())
    };
    v[0] = lead.clamp(0.0, p.v_max);
    x[0] = x0[0] + v[0];
}

/// The KKW step with its draws reproduced: five steps of a platoon in every regime (free,
/// synchronised band, standing), under three leader commands.
#[test]
fn kkw_step_updates_in_parallel_with_one_uniform_per_follower() {
    let p = KkwParams::default();
    let m = Kkw::new(p);
    let x = [0.0, -40.0, -70.0, -86.0, -150.0, -166.0, -400.0];
    let v = [20.0, 18.0, 10.0, 0.0, 30.0, 2.0, 40.0];
    for (c, seed) in [
        (cmd(V38 / p.l_cell, false), 1),
        (cmd(12.3, false), 2),
        (cmd(14.6, true), 3),
    ] {
        let mut pl = kkw_platoon(&x, &v);
        let (mut hx, mut hv) = (x.to_vec(), v.to_vec());
        let (mut draws, mut r) = (rng(seed), rng(seed));
        for s in 0..5 {
            kkw_hand_step(&p, &mut hx, &mut hv, &mut draws, c);
            m.step(&mut pl, c, &mut r);
            assert_eq!((&pl.x, &pl.v), (&hx, &hv), "{c:?}, step {}", s + 1);
        }
        assert_eq!(r, draws, "one uniform per follower per step");
    }
}

/// η's probabilities over 10⁵ followers each: in the band with Δv = 0 the outcomes v − a, v,
/// v + a have probabilities p1, 1 − p1 − p2, p2 (eq. 17): pd/pa below v_p, pd/pc at or above
/// it, and at v = 0 p0 (η = +1 and 0 both give v + a there). Tolerance 5 binomial s.e.
/// √(p(1−p)/n) ≤ 0.0079: pa/pd or pc/pd exchanged move a fraction by 0.028 or more.
#[test]
fn kkw_eta_has_the_probabilities_of_eq_17_to_19() {
    let p = KkwParams::default();
    let m = Kkw::new(p);
    let n = 100_001;
    // (v, gap d, [(outcome, probability)])
    type Outcomes = [(f64, f64); 3];
    let cases: [(f64, f64, Outcomes); 3] = [
        (
            10.0,
            20.0,
            [(5.0, p.pd), (10.0, 1.0 - p.pd - p.pa), (15.0, p.pa)],
        ),
        (
            30.0,
            50.0,
            [(25.0, p.pd), (30.0, 1.0 - p.pd - p.pc), (35.0, p.pc)],
        ),
        (0.0, 10.0, [(0.0, p.p0), (5.0, 1.0 - p.p0), (-1.0, 0.0)]),
    ];
    for (v, d, outcomes) in cases {
        let x: Vec<f64> = (0..n).map(|k| -(d + p.l_veh) * k as f64).collect();
        let mut pl = kkw_platoon(&x, &vec![v; n]);
        m.step(&mut pl, cmd(v, true), &mut rng(17));
        let cnt = (n - 1) as f64;
        for (speed, prob) in outcomes {
            let frac = pl.v[1..].iter().filter(|&&s| s == speed).count() as f64 / cnt;
            let se = (prob * (1.0 - prob) / cnt).sqrt();
            assert!(
                (frac - prob).abs() <= 5.0 * se,
                "v {v}: speed {speed} in {frac}, want {prob} ± {}",
                5.0 * se
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The Insensitive model (eq. 21–22)

/// R as the paper bounds it: v ≤ 1.2(d − 6), v ≥ min(max(0.3(d − 6.8), 0.57(d − 9)),
/// 0.35d + 3.3), 0 ≤ v ≤ v_max; edges inclusive.
fn in_r(d: f64, v: f64) -> bool {
    let upper = 1.2 * (d - 6.0);
    let lower = (0.3 * (d - 6.8)).max(0.57 * (d - 9.0)).min(0.35 * d + 3.3);
    (0.0..=30.0).contains(&v) && v <= upper && v >= lower
}

/// Every edge of R, on it and one ulp outside: the upper line, each of the three pieces of the
/// lower edge (0.3(d − 6.8) at d = 10, 0.57(d − 9) at d = 20, 0.35d + 3.3 at d = 50), v_max
/// (at d = 60, where R reaches it) and v = 0 (at d = 6.5, where the lower edge is below 0).
#[test]
fn insensitive_region_r_has_the_papers_edges() {
    let m = Insensitive::new(InsensitiveParams::default());
    let mut edges = vec![];
    for d in [8.0, 10.0, 16.0] {
        edges.push((d, 1.2 * (d - 6.0), "upper: v = 1.2(d − 6)", false));
    }
    edges.push((10.0, 0.3 * (10.0 - 6.8), "lower: 0.3(d − 6.8)", true));
    edges.push((20.0, 0.57 * (20.0 - 9.0), "lower: 0.57(d − 9)", true));
    edges.push((50.0, 0.35 * 50.0 + 3.3, "lower: 0.35d + 3.3", true));
    edges.push((60.0, 30.0, "v = v_max", false));
    edges.push((6.5, 0.0, "v = 0", true));
    for (d, v, what, lower) in edges {
        assert!(
            m.in_region(d, v),
            "{what} at d = {d}: on the edge is inside"
        );
        let outside = if lower { down(v) } else { up(v) };
        assert!(!m.in_region(d, outside), "{what} at d = {d}: one ulp out");
        assert!(in_r(d, v) && !in_r(d, outside), "the hand R: {what}");
    }
    // Interior and exterior points of every side, and the OV curve inside R
    // (docs/MODELS.md#insensitive).
    for (d, v, inside) in [
        (20.0, 8.0, true),
        (20.0, 17.0, false),
        (20.0, 6.0, false),
        (50.0, 20.0, false),
        (50.0, 25.0, true),
        (100.0, 30.0, false),
        (30.0, 5.0, false),
    ] {
        assert_eq!(m.in_region(d, v), inside, "({d}, {v})");
        assert_eq!(in_r(d, v), inside, "hand R ({d}, {v})");
    }
    for d in [7.0f64, 10.0, 20.0, 40.0, 48.0] {
        let v = (0.7 * (d - 6.0)).min(30.0);
        assert!(m.in_region(d, v), "V({d}) = {v} lies in R");
    }
}

/// Δv_c = min(max(0.6, 0.054v + 0.15), 1.0) and V(d) = max(min(v_max, 0.7(d − 6)), 0) on each
/// of their three pieces.
#[test]
fn insensitive_threshold_and_ov_function_are_the_papers() {
    let m = Insensitive::new(InsensitiveParams::default());
    for (v, want) in [
        (0.0, 0.6),
        (5.0, 0.6),
        (10.0, 0.054 * 10.0 + 0.15),
        (12.0, 0.054 * 12.0 + 0.15),
        (15.0, 0.054 * 15.0 + 0.15),
        (16.0, 1.0),
        (30.0, 1.0),
    ] {
        assert_eq!(m.dv_threshold(v), want, "Δv_c at v = {v}");
    }
    for (d, want) in [
        (0.0, 0.0),
        (5.0, 0.0),
        (6.0, 0.0),
        (10.0, 0.7 * 4.0),
        (40.0, 0.7 * 34.0),
        (48.0, 0.7 * 42.0),
        (49.0, 30.0),
        (200.0, 30.0),
    ] {
        assert_eq!(m.optimal_velocity(d), want, "V({d})");
    }
}

struct InsensitiveCase {
    d: f64,
    v: f64,
    v_ahead: f64,
    last_a: f64,
}

/// Which rule a follower of the Insensitive model took.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    Held,
    Fvdm,
    Drift,
    Sensitive,
}

/// One step of the Insensitive model for follower state (d, v, v_ahead, a(t)) and its uniform
/// u: in R with |Δv| < Δv_c eq. (21), a = max(min(a(t) + ξ, 0.1), −0.1) with ξ = (2u − 1)·0.02;
/// in R otherwise eq. (22), a = λΔv; outside R the FVDM, κ(V(d) − v) + λΔv. Ballistic move;
/// d ≤ 6 holds the car (v = 0, not moved); the speed is capped at v_max (insensitive.rs).
/// Returns (Δx, v(t+Δt), a(t+Δt) = (v(t+Δt) − v)/Δt, the rule).
fn insensitive_hand(p: &InsensitiveParams, c: &InsensitiveCase, u: f64) -> (f64, f64, f64, Rule) {
    let (d, v) = (c.d, c.v);
    let dv = c.v_ahead - v;
    let dvc = (0.054 * v + 0.15).clamp(0.6, 1.0);
    let ov = (0.7 * (d - 6.0)).clamp(0.0, 30.0);
    let (a, rule) = if in_r(d, v) {
        if dv.abs() < dvc {
            let xi = (2.0 * u - 1.0) * 0.02;
            ((c.last_a + xi).clamp(-0.1, 0.1), Rule::Drift)
        } else {
            (0.35 * dv, Rule::Sensitive)
        }
    } else {
        (0.4 * (ov - v) + 0.35 * dv, Rule::Fvdm)
    };
    if d <= 6.0 {
        return (0.0, 0.0, -v / p.dt, Rule::Held);
    }
    let (x1, v1) = ballistic_ref(0.0, v, a, p.dt);
    let v1 = v1.min(30.0);
    (x1, v1, (v1 - v) / p.dt, rule)
}

fn insensitive_pair(c: &InsensitiveCase) -> PlatoonState<InsensitiveDrivers> {
    PlatoonState {
        x: vec![0.0, -c.d],
        v: vec![c.v_ahead, c.v],
        drivers: InsensitiveDrivers {
            last_a: vec![0.0, c.last_a],
        },
    }
}

/// Each rule in a two-car platoon with the follower's uniform reproduced: FVDM outside R, the
/// drift of eq. (21) (inside R, |Δv| < Δv_c, also saturated at ±0.1 and stopping the car inside
/// the step), eq. (22) at |Δv| = Δv_c exactly (the strict "<" of the paper) and for Δv < 0,
/// the hold at d = 6 exactly (not one ulp above), and the v_max cap.
#[test]
fn insensitive_step_takes_eq_21_22_or_the_fvdm() {
    let p = InsensitiveParams::default();
    let m = Insensitive::new(p);
    let case = |d, v, v_ahead, last_a| InsensitiveCase {
        d,
        v,
        v_ahead,
        last_a,
    };
    let cases = [
        (
            case(30.0, 5.0, 7.0, 0.05),
            Rule::Fvdm,
            "outside R, below it",
        ),
        (case(10.0, 9.0, 9.2, 0.0), Rule::Fvdm, "outside R, above it"),
        (case(20.0, 8.0, 8.2, 0.05), Rule::Drift, "eq. 21"),
        (
            case(20.0, 8.0, 8.0, 0.15),
            Rule::Drift,
            "eq. 21 saturated at +0.1",
        ),
        (
            case(20.0, 8.0, 8.0, -0.2),
            Rule::Drift,
            "eq. 21 saturated at −0.1",
        ),
        (
            case(6.3, 0.005, 0.005, -0.1),
            Rule::Drift,
            "eq. 21, stops in the step",
        ),
        (
            case(6.5, 0.0, down(0.6), 0.0),
            Rule::Drift,
            "|Δv| just below Δv_c",
        ),
        (
            case(6.5, 0.0, 0.6, 0.0),
            Rule::Sensitive,
            "|Δv| = Δv_c: eq. 22",
        ),
        (
            case(20.0, 8.0, 7.0, 0.05),
            Rule::Sensitive,
            "eq. 22 with Δv < 0",
        ),
        (case(6.0, 0.3, 1.0, 0.0), Rule::Held, "d = 6: held"),
        (
            case(up(6.0), 0.3, 1.0, 0.0),
            Rule::Fvdm,
            "d just above 6: moves",
        ),
        (
            case(200.0, 29.99, 34.99, 0.0),
            Rule::Fvdm,
            "FVDM capped at v_max",
        ),
    ];
    for (i, (c, rule, what)) in cases.iter().enumerate() {
        for seed in [1, 2] {
            let mut draws = rng(seed + 10 * i as u64);
            let mut r = draws.clone();
            let u = draws.random::<f64>();
            let (dx, v1, a1, got_rule) = insensitive_hand(&p, c, u);
            assert_eq!(got_rule, *rule, "the case is what it says: {what}");
            let mut pl = insensitive_pair(c);
            let lead = cmd(V38, false);
            m.step(&mut pl, lead, &mut r);
            assert_eq!(
                r, draws,
                "{what}: one uniform for the follower, none for the leader"
            );
            near(pl.x[1], -c.d + dx, TOL, &format!("{what}: x"));
            near(pl.v[1], v1, TOL, &format!("{what}: v"));
            near(pl.drivers.last_a[1], a1, 1e-9, &format!("{what}: a(t+Δt)"));
            // The leader: the FVDM on an empty road, κ(v_max − v), capped by its command.
            let vl = leader_ref(c.v_ahead + p.kappa * (p.v_max - c.v_ahead) * p.dt, lead);
            near(pl.v[0], vl, TOL, &format!("{what}: leader v"));
            near(pl.x[0], 0.5 * (c.v_ahead + vl) * p.dt, TOL, "leader x");
            near(
                pl.drivers.last_a[0],
                (vl - c.v_ahead) / p.dt,
                1e-9,
                "leader a",
            );
        }
        // The expected numbers in the special cases, worked out.
        let (_, v1, _, _) = insensitive_hand(&p, c, 0.5);
        match *what {
            "eq. 21 saturated at +0.1" => near(v1, 8.0 + 0.1 * p.dt, TOL, what),
            "eq. 21 saturated at −0.1" => near(v1, 8.0 - 0.1 * p.dt, TOL, what),
            "|Δv| = Δv_c: eq. 22" => near(v1, 0.35 * 0.6 * p.dt, TOL, what),
            "FVDM capped at v_max" => assert_eq!(v1, 30.0),
            "eq. 21, stops in the step" => assert_eq!(v1, 0.0),
            _ => {}
        }
    }
}

/// A 40-car platoon in all regimes at once, five steps: followers updated from the back, each
/// reading the car ahead before the step, one uniform each in that order.
#[test]
fn insensitive_platoon_step_draws_from_the_back() {
    let p = InsensitiveParams::default();
    let m = Insensitive::new(p);
    let n = 41;
    let gaps = [30.0, 20.0, 6.0, 20.0, 6.5, 10.0, 200.0, 20.0];
    let speeds = [5.0, 8.0, 0.3, 8.2, 0.0, 9.0, 25.0, 7.0];
    let mut x = vec![0.0; n];
    for k in 1..n {
        x[k] = x[k - 1] - gaps[k % gaps.len()];
    }
    let v: Vec<f64> = (0..n).map(|k| speeds[k % speeds.len()]).collect();
    let mut pl = PlatoonState {
        x: x.clone(),
        v: v.clone(),
        drivers: InsensitiveDrivers {
            last_a: (0..n).map(|k| 0.03 * (k % 5) as f64 - 0.06).collect(),
        },
    };
    let (mut hx, mut hv, mut ha) = (x, v, pl.drivers.last_a.clone());
    let (mut draws, mut r) = (rng(21), rng(21));
    let mut rules = vec![];
    for s in 0..5 {
        let mut u = vec![0.0; n];
        for uk in u[1..].iter_mut().rev() {
            *uk = draws.random::<f64>();
        }
        let (x0, v0) = (hx.clone(), hv.clone());
        for k in 1..n {
            let c = InsensitiveCase {
                d: x0[k - 1] - x0[k],
                v: v0[k],
                v_ahead: v0[k - 1],
                last_a: ha[k],
            };
            let (dx, v1, a1, rule) = insensitive_hand(&p, &c, u[k]);
            (hx[k], hv[k], ha[k]) = (x0[k] + dx, v1, a1);
            rules.push(rule);
        }
        let vl = leader_ref(v0[0] + p.kappa * (p.v_max - v0[0]) * p.dt, cmd(V38, false));
        (hx[0], hv[0], ha[0]) = (x0[0] + 0.5 * (v0[0] + vl) * p.dt, vl, (vl - v0[0]) / p.dt);
        m.step(&mut pl, cmd(V38, false), &mut r);
        for k in 0..n {
            let what = format!("step {}, car {}", s + 1, k + 1);
            near(pl.x[k], hx[k], TOL, &format!("{what}: x"));
            near(pl.v[k], hv[k], TOL, &format!("{what}: v"));
            near(pl.drivers.last_a[k], ha[k], 1e-9, &format!("{what}: a"));
        }
    }
    assert_eq!(r, draws);
    for rule in [Rule::Held, Rule::Fvdm, Rule::Drift, Rule::Sensitive] {
        assert!(rules.contains(&rule), "{rule:?} never taken");
    }
}

/// ξ of eq. (21) is uniform on [−0.02, 0.02]: 10⁵ followers in R with Δv = 0 and a(t) = 0 take
/// a = ξ (|ξ| < 0.1, no clamp). Mean within 5 s.e. (0.02/√(3n) = 3.7·10⁻⁵) of 0, variance within
/// 5 s.e. (√(4/45)·0.02²/√n = 3.8·10⁻⁷) of 0.02²/3, and the extremes near ±0.02.
#[test]
fn insensitive_xi_is_uniform_on_plus_minus_0_02() {
    let p = InsensitiveParams::default();
    let m = Insensitive::new(p);
    let n = 100_001;
    let mut pl = PlatoonState {
        x: (0..n).map(|k| -20.0 * k as f64).collect(),
        v: vec![8.0; n],
        drivers: InsensitiveDrivers {
            last_a: vec![0.0; n],
        },
    };
    m.step(&mut pl, cmd(8.0, true), &mut rng(33));
    let a = &pl.drivers.last_a[1..];
    let cnt = a.len() as f64;
    let mean = a.iter().sum::<f64>() / cnt;
    let var = a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (cnt - 1.0);
    let h = p.xi;
    assert!(mean.abs() < 5.0 * h / (3.0 * cnt).sqrt(), "mean {mean}");
    let se_var = (4.0f64 / 45.0).sqrt() * h * h / cnt.sqrt();
    assert!((var - h * h / 3.0).abs() < 5.0 * se_var, "variance {var}");
    let (lo, hi) = a
        .iter()
        .fold((1.0f64, -1.0f64), |(l, u), &x| (l.min(x), u.max(x)));
    assert!(lo >= -h - 1e-12 && hi <= h + 1e-12, "{lo} {hi}");
    assert!(lo < -0.999 * h && hi > 0.999 * h, "{lo} {hi}");
}

// ---------------------------------------------------------------------------------------------
// 2D-IDM (eq. 11–12)

/// A 2D-IDM driver's wait until its next redraw: never when p = 0, one step when p = 1, else
/// ⌊ln U / ln(1 − p)⌋ + 1 with U = 1 − (uniform in [0, 1)) — the steps until the first success
/// of a Bernoulli(p) trial per step, drawn at once.
fn wait_hand(p: f64, draws: &mut EngineRng) -> u64 {
    if p <= 0.0 {
        return u64::MAX;
    }
    if p >= 1.0 {
        return 1;
    }
    let u = 1.0 - draws.random::<f64>();
    ((libm::log(u) / libm::log1p(-p)).floor() + 1.0) as u64
}

struct TwoDHand {
    x: Vec<f64>,
    v: Vec<f64>,
    t: Vec<f64>,
    wait: Vec<u64>,
}

/// Init: every driver, leader first, draws T = T1 + r·T2 then its wait. Step: eq. (11) with
/// each follower's T(t) and the moves; then T(t + Δt) by eq. (12): from the back, each
/// follower's wait counts down, and one that reaches 0 draws a new T and a new wait.
impl TwoDHand {
    fn init(p: &TwoDIdmParams, x: &[f64], v: &[f64], draws: &mut EngineRng) -> Self {
        let n = x.len();
        let (mut t, mut wait) = (vec![0.0; n], vec![0; n]);
        for k in 0..n {
            t[k] = p.t1 + draws.random::<f64>() * p.t2;
            wait[k] = wait_hand(p.p, draws);
        }
        TwoDHand {
            x: x.to_vec(),
            v: v.to_vec(),
            t,
            wait,
        }
    }

    /// Returns the number of redraws.
    fn step(&mut self, p: &TwoDIdmParams, draws: &mut EngineRng, c: LeaderCommand) -> usize {
        let t = self.t.clone();
        let sab = (p.a_max * p.b).sqrt();
        let (x0, v0) = (self.x.clone(), self.v.clone());
        for k in 1..x0.len() {
            let gap = x0[k - 1] - x0[k] - p.l_veh;
            let s_star = p.d0 + v0[k] * t[k] - v0[k] * (v0[k - 1] - v0[k]) / (2.0 * sab);
            let a = p.a_max * (1.0 - (v0[k] / p.v_max).powi(4) - (s_star / gap).powi(2));
            (self.x[k], self.v[k]) = ballistic_ref(x0[k], v0[k], a, p.dt);
        }
        let free = p.a_max * (1.0 - (v0[0] / p.v_max).powi(4));
        self.v[0] = leader_ref(v0[0] + free * p.dt, c);
        self.x[0] = x0[0] + 0.5 * (v0[0] + self.v[0]) * p.dt;
        let mut redraws = 0;
        for k in (1..x0.len()).rev() {
            self.wait[k] -= 1;
            if self.wait[k] == 0 {
                self.t[k] = p.t1 + draws.random::<f64>() * p.t2;
                self.wait[k] = wait_hand(p.p, draws);
                redraws += 1;
            }
        }
        redraws
    }
}

fn two_d_platoon(n: usize) -> (Vec<f64>, Vec<f64>) {
    let gaps = [25.0, 12.0, 40.0, 9.0, 18.0];
    let speeds = [10.0, 8.0, 12.0, 6.0, 9.5, 11.0];
    let mut x = vec![0.0; n];
    for k in 1..n {
        x[k] = x[k - 1] - gaps[k % gaps.len()];
    }
    (x, (0..n).map(|k| speeds[k % speeds.len()]).collect())
}

/// The 2D-IDM with every draw reproduced: the initial T and waits, the accelerations with each
/// driver's T(t), and the redraws of eq. (12), for p = 0 (no redraw, no wait drawn), 1 (a
/// redraw every step, no wait drawn), and values on each of the engine's three redraw paths
/// (p < 0.25, 0.25 ≤ p < 0.65, p ≥ 0.65), with platoons shorter and longer than its blocks.
#[test]
fn two_d_idm_redraws_t_when_its_wait_runs_out() {
    for p_redraw in [0.0, 0.015, 0.1, 0.3, 0.8, 1.0] {
        for n in [3, 12, 70] {
            let p = TwoDIdmParams {
                p: p_redraw,
                ..TwoDIdmParams::default()
            };
            let m = TwoDIdm::new(p);
            let (x, v) = two_d_platoon(n);
            let seed = 100 + n as u64;
            let (mut draws, mut r) = (rng(seed), rng(seed));
            let mut hand = TwoDHand::init(&p, &x, &v, &mut draws);
            let mut pl = PlatoonState {
                x,
                v,
                drivers: TwoDIdmDrivers {
                    time_gap: vec![0.0; n],
                    wait: vec![1; n],
                    a: vec![0.0; n],
                },
            };
            m.init(&mut pl, &mut r);
            let what = format!("p {p_redraw}, {n} cars");
            assert_eq!(pl.drivers.time_gap, hand.t, "{what}: initial T");
            assert_eq!(pl.drivers.wait, hand.wait, "{what}: initial waits");
            assert!(hand.t.iter().all(|&t| (p.t1..p.t1 + p.t2).contains(&t)));
            let mut redraws = 0;
            for s in 0..25 {
                redraws += hand.step(&p, &mut draws, cmd(V38, false));
                m.step(&mut pl, cmd(V38, false), &mut r);
                let at = format!("{what}, step {}", s + 1);
                same_state(&at, &pl.x, &pl.v, &hand.x, &hand.v);
                assert_eq!(pl.drivers.time_gap, hand.t, "{at}: T");
                assert_eq!(pl.drivers.wait, hand.wait, "{at}: waits");
            }
            assert_eq!(r, draws, "{what}: the same draws");
            match p_redraw {
                0.0 => assert_eq!(redraws, 0),
                1.0 => assert_eq!(redraws, 25 * (n - 1)),
                _ if n == 70 && p_redraw >= 0.1 => assert!(redraws > 0),
                _ => {}
            }
        }
    }
}

/// Eq. (12)'s probability: over n·steps driver-steps the number of redraws (each changes T)
/// is binomial with mean n·steps·p; 5 s.e. √(N p(1 − p)). The new T's are uniform on
/// [T1, T1 + T2): their mean within 5 s.e. (T2/√(12 m)) of T1 + T2/2.
#[test]
fn two_d_idm_redraws_with_probability_p_per_step() {
    for (p_redraw, steps) in [(0.015, 500), (0.3, 40), (0.8, 20)] {
        let p = TwoDIdmParams {
            p: p_redraw,
            ..TwoDIdmParams::default()
        };
        let m = TwoDIdm::new(p);
        let n = 2001;
        let mut pl = PlatoonState {
            x: (0..n).map(|k| -200.0 * k as f64).collect(),
            v: vec![10.0; n],
            drivers: TwoDIdmDrivers {
                time_gap: vec![0.0; n],
                wait: vec![1; n],
                a: vec![0.0; n],
            },
        };
        let mut r = rng(77);
        m.init(&mut pl, &mut r);
        let (mut count, mut sum_t) = (0usize, 0.0);
        for _ in 0..steps {
            let before = pl.drivers.time_gap.clone();
            m.step(&mut pl, cmd(10.0, true), &mut r);
            for (&t, &t_before) in pl.drivers.time_gap[1..].iter().zip(&before[1..]) {
                if t != t_before {
                    count += 1;
                    sum_t += t;
                }
            }
            assert_eq!(pl.drivers.time_gap[0], before[0], "the leader keeps its T");
        }
        let trials = ((n - 1) * steps) as f64;
        let se = (trials * p_redraw * (1.0 - p_redraw)).sqrt();
        let want = trials * p_redraw;
        assert!(
            (count as f64 - want).abs() < 5.0 * se,
            "p {p_redraw}: {count} redraws, want {want} ± {}",
            5.0 * se
        );
        let mean_t = sum_t / count as f64;
        let se_t = p.t2 / (12.0 * count as f64).sqrt();
        assert!(
            (mean_t - (p.t1 + p.t2 / 2.0)).abs() < 5.0 * se_t,
            "p {p_redraw}: mean new T {mean_t}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The run loop

/// A run of 4 cars for 3 steps through `sim::run` (Start::Moving, trajectories every step) is
/// the hand steps from the same state: the leader commanded to v_l in model units, not exact;
/// the generator seeded with the run's seed and used first by the model's init (2D-IDM), then
/// by the steps; KKW's cells turned into metres.
#[test]
fn a_run_is_the_hand_steps_from_its_start() {
    let seed = 11;
    let (speed, spacing) = (8.0, 30.0);
    for m in MODELS {
        let spec = ModelSpec::preset(m.id).unwrap();
        let dt = spec.dt();
        let scenario = Scenario {
            n_vehicles: 4,
            duration: 3.0 * dt,
            window: (0.0, 3.0 * dt),
            start: Start::Moving { speed, spacing },
            trajectory_interval: dt,
            ..Scenario::default()
        };
        let res = run(&spec, &scenario, seed).unwrap();
        let tr = &res.trajectories;
        assert_eq!((tr.samples(), tr.cars), (4, 4), "{}", m.id);
        let mut draws = rng(seed);
        let unit = if let ModelSpec::Kkw(p) = &spec {
            p.l_cell
        } else {
            1.0
        };
        let x0: Vec<f64> = (0..4).map(|k| -(k as f64) * spacing / unit).collect();
        let v0 = vec![speed / unit; 4];
        let c = cmd(V38 / unit, false);
        let mut states = vec![(x0.clone(), v0.clone())];
        match &spec {
            ModelSpec::Ovm(p) => {
                let p = *p;
                let f =
                    |s: f64, v: f64, _: f64| p.kappa * (ov(p.v1, p.v2, p.c1, p.c2, p.l_c, s) - v);
                let free = |v: f64| p.kappa * (p.v1 + p.v2 - v);
                for _ in 0..3 {
                    let (x, v) = states.last().unwrap();
                    states.push(acceleration_step(x, v, f, free, dt, c));
                }
            }
            ModelSpec::Fvdm(p) => {
                let p = *p;
                let f = |s: f64, v: f64, vl: f64| {
                    p.kappa * (ov(p.v1, p.v2, p.c1, p.c2, p.l_c, s) - v) + p.lambda * (vl - v)
                };
                let free = |v: f64| p.kappa * (p.v1 + p.v2 - v);
                for _ in 0..3 {
                    let (x, v) = states.last().unwrap();
                    states.push(acceleration_step(x, v, f, free, dt, c));
                }
            }
            ModelSpec::Idm(p) => {
                let p = *p;
                let free = |v: f64| p.a_max * (1.0 - (v / p.v_max).powi(4));
                for _ in 0..3 {
                    let (x, v) = states.last().unwrap();
                    states.push(acceleration_step(x, v, idm_f(p), free, dt, c));
                }
            }
            ModelSpec::Newell(p) | ModelSpec::Sdam(p) => {
                let (mut x, mut v) = (x0, v0);
                for _ in 0..3 {
                    let mut z = [0.0; 4];
                    if p.sigma > 0.0 {
                        for zk in z[1..].iter_mut().rev() {
                            *zk = StandardNormal.sample(&mut draws);
                        }
                    }
                    sdam_hand_step(p, &mut x, &mut v, &z, c, &mut [0; 5]);
                    states.push((x.clone(), v.clone()));
                }
            }
            ModelSpec::TwoDIdm(p) => {
                let mut hand = TwoDHand::init(p, &x0, &v0, &mut draws);
                for _ in 0..3 {
                    hand.step(p, &mut draws, c);
                    states.push((hand.x.clone(), hand.v.clone()));
                }
            }
            ModelSpec::Kkw(p) => {
                let (mut x, mut v) = (x0, v0);
                for _ in 0..3 {
                    kkw_hand_step(p, &mut x, &mut v, &mut draws, c);
                    states.push((x.clone(), v.clone()));
                }
            }
            ModelSpec::Insensitive(p) => {
                let (mut x, mut v, mut a) = (x0, v0, vec![0.0; 4]);
                for _ in 0..3 {
                    let mut u = [0.0; 4];
                    for uk in u[1..].iter_mut().rev() {
                        *uk = draws.random::<f64>();
                    }
                    let (xs, vs) = (x.clone(), v.clone());
                    for k in 1..4 {
                        let case = InsensitiveCase {
                            d: xs[k - 1] - xs[k],
                            v: vs[k],
                            v_ahead: vs[k - 1],
                            last_a: a[k],
                        };
                        let (dx, v1, a1, _) = insensitive_hand(p, &case, u[k]);
                        (x[k], v[k], a[k]) = (xs[k] + dx, v1, a1);
                    }
                    let vl = leader_ref(vs[0] + p.kappa * (p.v_max - vs[0]) * p.dt, c);
                    (x[0], v[0], a[0]) =
                        (xs[0] + 0.5 * (vs[0] + vl) * p.dt, vl, (vl - vs[0]) / p.dt);
                    states.push((x.clone(), v.clone()));
                }
            }
        }
        for (s, (x, v)) in states.iter().enumerate() {
            near(tr.t[s], s as f64 * dt, 1e-12, "sample time");
            for k in 0..4 {
                let what = format!("{} run, t = {}, car {}", m.id, tr.t[s], k + 1);
                near(tr.x[s * 4 + k], x[k] * unit, 1e-9, &format!("{what}: x"));
                near(tr.v[s * 4 + k], v[k] * unit, 1e-9, &format!("{what}: v"));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Vehicle lengths

/// Gap = spacing − vehicle length (docs/MODELS.md#conventions): a run's smallest gap is its
/// smallest spacing less the model's length parameter (l_c for the OVM and FVDM, l_veh for the
/// IDM), and the linear analysis's equilibrium gap is its equilibrium spacing less the same
/// length. Lengths away from the presets, so a length taken from anywhere else shows.
#[test]
fn the_deterministic_models_gap_is_the_spacing_less_their_length_parameter() {
    let scenario = Scenario {
        n_vehicles: 6,
        duration: 60.0,
        window: (10.0, 60.0),
        ..Scenario::default()
    };
    let cases = [
        (
            ModelSpec::Ovm(OvmParams {
                l_c: 4.25,
                ..OvmParams::default()
            }),
            4.25,
        ),
        (
            ModelSpec::Fvdm(FvdmParams {
                l_c: 3.75,
                ..FvdmParams::default()
            }),
            3.75,
        ),
        (
            ModelSpec::Idm(IdmParams {
                l_veh: 4.5,
                ..IdmParams::default()
            }),
            4.5,
        ),
    ];
    for (spec, length) in cases {
        let r = run(&spec, &scenario, 1).expect("run");
        assert!(
            (r.min_spacing - r.min_gap - length).abs() < 1e-9,
            "{}: smallest spacing {} and gap {}: length {} where the parameter is {length}",
            spec.id(),
            r.min_spacing,
            r.min_gap,
            r.min_spacing - r.min_gap
        );
        let model = spec.acceleration_model().expect("a deterministic model");
        let s = platoon_lab::analysis::stability(model.as_ref(), V38).expect("stability");
        assert!(
            (s.equilibrium_spacing - s.equilibrium_gap - length).abs() < 1e-9,
            "{}: equilibrium spacing {} and gap {}",
            spec.id(),
            s.equilibrium_spacing,
            s.equilibrium_gap
        );
    }
}
