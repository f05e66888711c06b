//! Section 3's linear stability (eq. 1–10) of the OVM, FVDM and IDM against closed forms written
//! in the test: the equilibrium spacing G(v0), the partial derivatives f^d, f^v, f^{v+1} of each
//! model at [v0, G(v0)] (eq. 3–8), |H(jω)| of eq. (10) by complex arithmetic, its supremum from
//! the stationary point of |H|², and the string-stability criterion, compared with the crate's
//! numerical analysis (`analysis::stability`, which differentiates numerically and searches the
//! peak on a grid).
//!
//! Eq. (10): H(s) = (f^d + s·f^{v+1}) / (s² − s·f^v + f^d), so at s = jω
//! H(jω) = (f^d + jω f^{v+1}) / ((f^d − ω²) − jω f^v) and
//! |H|² = (f^d² + u f^{v+1}²) / ((f^d − u)² + u f^v²), u = ω².
//! d|H|²/du = 0 gives f^{v+1}² u² + 2 f^d² u − f^d² (f^{v+1}² − c) = 0 with c = f^v² − 2f^d:
//! |H| rises above H(0) = 1 (a positive root u*) exactly when f^{v+1}² > c, i.e. the platoon is
//! string-unstable iff f^v² − f^{v+1}² − 2f^d < 0 — for the OVM κ < 2V'(G), for the FVDM
//! κ(κ + 2λ − 2V') < 0, i.e. V'(G) > κ/2 + λ.

mod models_common;

use models_common::*;
use platoon_lab::analysis::{
    stability, stability_on, transfer_magnitude, FrequencyGrid, Stability,
};
use platoon_lab::models::{AccelerationModel, Fvdm, FvdmParams, Idm, IdmParams, Ovm, OvmParams};

const V38: f64 = 38.0 / 3.6;

/// The closed-form analysis of one model at one speed.
#[derive(Debug, Clone, Copy)]
struct Closed {
    spacing: f64,
    fd: f64,
    fv: f64,
    fl: f64,
}

/// OVM/FVDM (κ, λ; λ = 0 for the OVM) with V(Δx) = V1 + V2·tanh(C1(Δx − l_c) − C2):
/// V(G) = v0 gives tanh(·) = z = (v0 − V1)/V2, G = l_c + (artanh z + C2)/C1, and
/// V'(G) = V2·C1·(1 − z²); f = κ(V − v) + λ(v_ahead − v) has f^d = κV', f^v = −κ − λ,
/// f^{v+1} = λ.
#[allow(clippy::too_many_arguments)]
fn ov_closed(
    v1: f64,
    v2: f64,
    c1: f64,
    c2: f64,
    l_c: f64,
    kappa: f64,
    lambda: f64,
    v0: f64,
) -> Closed {
    let z = (v0 - v1) / v2;
    let v_prime = v2 * c1 * (1.0 - z * z);
    Closed {
        spacing: l_c + (z.atanh() + c2) / c1,
        fd: kappa * v_prime,
        fv: -kappa - lambda,
        fl: lambda,
    }
}

fn ovm_closed(p: &OvmParams, v0: f64) -> Closed {
    ov_closed(p.v1, p.v2, p.c1, p.c2, p.l_c, p.kappa, 0.0, v0)
}

fn fvdm_closed(p: &FvdmParams, v0: f64) -> Closed {
    ov_closed(p.v1, p.v2, p.c1, p.c2, p.l_c, p.kappa, p.lambda, v0)
}

/// IDM, eq. (11) with constant T: at equal speeds s* = d0 + v0·T and the equilibrium gap is
/// g = s*/√(1 − (v0/v_max)⁴). With f = a(1 − (v/v_max)⁴ − (s*(v, v_ahead)/g)²),
/// ∂s*/∂v = T + v0/(2√(ab)) and ∂s*/∂v_ahead = −v0/(2√(ab)) at Δv = 0:
/// f^d = 2a·s*²/g³, f^v = −a(4v0³/v_max⁴ + 2s*(T + v0/(2√(ab)))/g²),
/// f^{v+1} = a·s*·v0/(√(ab)·g²).
fn idm_closed(p: &IdmParams, v0: f64) -> Closed {
    let sab = (p.a_max * p.b).sqrt();
    let s_star = p.d0 + v0 * p.t;
    let g = s_star / (1.0 - (v0 / p.v_max).powi(4)).sqrt();
    Closed {
        spacing: g + p.l_veh,
        fd: 2.0 * p.a_max * s_star * s_star / g.powi(3),
        fv: -p.a_max
            * (4.0 * v0.powi(3) / p.v_max.powi(4)
                + 2.0 * s_star * (p.t + v0 / (2.0 * sab)) / (g * g)),
        fl: p.a_max * s_star * v0 / (sab * g * g),
    }
}

/// |H(jω)| of eq. (10) by complex division: H = N/D, N = f^d + jω f^{v+1},
/// D = (f^d − ω²) − jω f^v; H = N·conj(D)/|D|².
fn h_abs(c: &Closed, omega: f64) -> f64 {
    let (nr, ni) = (c.fd, omega * c.fl);
    let (dr, di) = (c.fd - omega * omega, -omega * c.fv);
    let d2 = dr * dr + di * di;
    let (hr, hi) = ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2);
    hr.hypot(hi)
}

/// ‖H‖∞ and the ω it is reached at, from the positive root of
/// f^{v+1}² u² + 2f^d² u − f^d²(f^{v+1}² − c) = 0 (module doc); (1, 0) when there is none.
fn peak(c: &Closed) -> (f64, f64) {
    let cc = c.fv * c.fv - 2.0 * c.fd;
    let (a, b, k) = (
        c.fl * c.fl,
        2.0 * c.fd * c.fd,
        -c.fd * c.fd * (c.fl * c.fl - cc),
    );
    if c.fl * c.fl <= cc {
        return (1.0, 0.0);
    }
    let u = if a == 0.0 {
        -k / b
    } else {
        // The positive root, written to avoid cancellation: 2k/(−b − √(b² − 4ak)).
        2.0 * k / (-b - (b * b - 4.0 * a * k).sqrt())
    };
    let w = u.sqrt();
    (h_abs(c, w), w)
}

/// The string-stability criterion of the closed form: f^v² − f^{v+1}² − 2f^d ≥ 0.
fn stable(c: &Closed) -> bool {
    c.fv * c.fv - c.fl * c.fl - 2.0 * c.fd >= 0.0
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Every (model, v0) of the comparison, with the crate's analysis and the closed form.
fn cases() -> Vec<(String, Stability, Closed)> {
    let mut out = vec![];
    let ovm_other = OvmParams {
        kappa: 2.0,
        ..OvmParams::default()
    };
    let fvdm_other = FvdmParams {
        lambda: 0.2,
        ..FvdmParams::default()
    };
    let idm_other = IdmParams {
        a_max: 1.5,
        t: 1.0,
        ..IdmParams::default()
    };
    for p in [OvmParams::default(), ovm_other] {
        for v0 in [1.0, 3.0, 6.75, V38, 13.0, 14.0] {
            let s = stability(&Ovm::new(p), v0).unwrap();
            out.push((format!("ovm κ {} v0 {v0}", p.kappa), s, ovm_closed(&p, v0)));
        }
    }
    for p in [FvdmParams::default(), fvdm_other] {
        for v0 in [1.0, 3.0, 6.75, V38, 13.0, 14.0] {
            let s = stability(&Fvdm::new(p), v0).unwrap();
            out.push((
                format!("fvdm λ {} v0 {v0}", p.lambda),
                s,
                fvdm_closed(&p, v0),
            ));
        }
    }
    for p in [IdmParams::default(), idm_other] {
        for v0 in [0.5, 1.0, 5.0, V38, 20.0, 25.0, 30.0] {
            let s = stability(&Idm::new(p), v0).unwrap();
            out.push((format!("idm a {} v0 {v0}", p.a_max), s, idm_closed(&p, v0)));
        }
    }
    out
}

/// G(v0) and the partial derivatives of eq. (4): the crate's bisection and Richardson
/// differences against the closed forms (largest relative differences printed).
#[test]
fn equilibrium_and_partial_derivatives_are_the_closed_forms() {
    let (mut worst_g, mut worst_d) = (0.0f64, 0.0f64);
    for (what, s, c) in cases() {
        let dg = rel(s.equilibrium_spacing, c.spacing);
        assert!(
            dg < 1e-12,
            "{what}: G {} vs {}",
            s.equilibrium_spacing,
            c.spacing
        );
        worst_g = worst_g.max(dg);
        for (name, got, want) in [
            ("f^d", s.fd, c.fd),
            ("f^v", s.fv, c.fv),
            ("f^v+1", s.fl, c.fl),
        ] {
            if want == 0.0 {
                assert!(got.abs() < 1e-12, "{what}: {name} {got} vs 0");
                continue;
            }
            let d = rel(got, want);
            assert!(d < 1e-8, "{what}: {name} {got} vs {want}");
            worst_d = worst_d.max(d);
        }
    }
    println!("largest relative difference: G {worst_g:e}, partial derivatives {worst_d:e}");
}

/// |H(jω)| of eq. (10): the crate's grid and `Stability::magnitude` against the complex
/// division with the closed-form derivatives, and `transfer_magnitude` against the complex
/// division with the same derivatives.
#[test]
fn transfer_magnitude_is_eq_10() {
    let grid = FrequencyGrid::default();
    let mut worst = 0.0f64;
    for (what, s, c) in cases() {
        assert_eq!(s.grid.len(), grid.points, "{what}");
        for (i, &(w, h)) in s.grid.iter().enumerate() {
            // 300 log-spaced frequencies from 10⁻³ to 10 rad/s.
            let want_w = 1e-3 * 10f64.powf(4.0 * i as f64 / 299.0);
            assert!(rel(w, want_w) < 1e-12, "{what}: ω[{i}] {w} vs {want_w}");
            let d = rel(h, h_abs(&c, w));
            assert!(d < 1e-8, "{what}: |H({w})| {h} vs {}", h_abs(&c, w));
            worst = worst.max(d);
        }
        for w in [0.0, 0.05, 0.3, 1.0, 4.0, 50.0] {
            let d = rel(s.magnitude(w), h_abs(&c, w));
            assert!(d < 1e-8, "{what}: magnitude({w})");
            assert!(rel(transfer_magnitude(c.fd, c.fv, c.fl, w), h_abs(&c, w)) < 1e-14);
        }
        // H(0) = 1: a constant speed change passes unchanged (f^d > 0).
        assert!((h_abs(&c, 0.0) - 1.0).abs() < 1e-15);
    }
    println!("largest relative difference of |H(jω)| on the grid: {worst:e}");
}

/// ‖H‖∞ and its ω against the stationary point of |H|², and the string-stable flag against
/// the closed-form criterion. The FVDM with the paper's parameters is only marginally unstable
/// at 38 km/h: V'(G) = 0.7903 > κ/2 + λ = 0.705, ‖H‖∞ = 1.0054 at ω = 0.183 rad/s
/// (docs/MODELS.md#stability).
#[test]
fn hinf_and_the_string_stability_criterion_are_the_closed_form() {
    let (mut worst_h, mut worst_w) = (0.0f64, 0.0f64);
    let (mut n_stable, mut n_unstable) = (0, 0);
    for (what, s, c) in cases() {
        let (h, w) = peak(&c);
        let dh = rel(s.hinf, h);
        assert!(dh < 1e-8, "{what}: ‖H‖∞ {} vs {h}", s.hinf);
        worst_h = worst_h.max(dh);
        assert_eq!(s.string_stable, stable(&c), "{what}: {s:?}");
        if stable(&c) {
            n_stable += 1;
            assert_eq!((s.hinf, s.omega), (1.0, 0.0), "{what}");
        } else {
            n_unstable += 1;
            assert!(h > 1.0 && s.hinf > 1.0, "{what}");
            let dw = rel(s.omega, w);
            assert!(dw < 1e-5, "{what}: ω* {} vs {w}", s.omega);
            worst_w = worst_w.max(dw);
            // No frequency beats the peak (a check of the root, independent of the search).
            for k in 1..2000 {
                let om = w * k as f64 / 1000.0;
                assert!(
                    h_abs(&c, om) <= h * (1.0 + 1e-14),
                    "{what}: |H({om})| above the peak"
                );
            }
        }
    }
    assert!(
        n_stable >= 4 && n_unstable >= 10,
        "{n_stable} stable, {n_unstable} unstable cases"
    );
    println!("largest relative difference: ‖H‖∞ {worst_h:e}, its ω {worst_w:e}");
    let p = FvdmParams::default();
    let c = fvdm_closed(&p, V38);
    let v_prime = c.fd / p.kappa;
    assert!((v_prime - 0.7903).abs() < 1e-4 && v_prime > p.kappa / 2.0 + p.lambda);
    let (h, w) = peak(&c);
    assert!(
        (h - 1.0054).abs() < 1e-4 && (w - 0.183).abs() < 1e-3,
        "{h} {w}"
    );
    let s = stability(&Fvdm::new(p), V38).unwrap();
    assert!(rel(s.hinf, h) < 1e-8 && !s.string_stable);
}

/// The criterion's edge: κ = 2V'(G) for the OVM, V'(G) = κ/2 + λ for the FVDM, and the IDM's
/// speed where f^v² − f^{v+1}² − 2f^d changes sign (found by bisection of the closed form): 5 %
/// on the stable side the crate reports a stable string with ‖H‖∞ = 1, 5 % on the other an
/// unstable one.
#[test]
fn string_stability_flips_where_the_closed_form_says() {
    let ovm = OvmParams::default();
    let v_prime = ovm_closed(&ovm, V38).fd / ovm.kappa;
    for (factor, want) in [(1.05, true), (0.95, false)] {
        let p = OvmParams {
            kappa: factor * 2.0 * v_prime,
            ..ovm
        };
        let s = stability(&Ovm::new(p), V38).unwrap();
        assert_eq!(s.string_stable, want, "ovm κ = {factor}·2V'");
        assert_eq!(s.hinf > 1.0, !want);
    }
    let fvdm = FvdmParams::default();
    let v_prime = fvdm_closed(&fvdm, V38).fd / fvdm.kappa;
    for (factor, want) in [(1.05, true), (0.95, false)] {
        // κ/2 + λ = V'·factor.
        let p = FvdmParams {
            lambda: factor * v_prime - fvdm.kappa / 2.0,
            ..fvdm
        };
        let s = stability(&Fvdm::new(p), V38).unwrap();
        assert_eq!(s.string_stable, want, "fvdm κ/2 + λ = {factor}·V'");
    }
    let idm = IdmParams::default();
    let margin = |v: f64| {
        let c = idm_closed(&idm, v);
        c.fv * c.fv - c.fl * c.fl - 2.0 * c.fd
    };
    let (mut lo, mut hi) = (V38, 32.0);
    assert!(margin(lo) < 0.0 && margin(hi) > 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if margin(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let m = Idm::new(idm);
    assert!(!stability(&m, 0.95 * lo).unwrap().string_stable);
    assert!(stability(&m, 1.05 * lo).unwrap().string_stable);
    println!("IDM string-stable from v0 = {lo:.4} m/s");
}

/// The analysis works on the model as `ModelSpec::acceleration_model` hands it over (the page
/// and the CLI's path), with the same numbers as on the model itself; a narrower grid finds the
/// same peak.
#[test]
fn the_spec_path_and_another_grid_give_the_same_peak() {
    for id in ["ovm", "fvdm", "idm"] {
        let spec = platoon_lab::models::ModelSpec::preset(id).unwrap();
        let am: Box<dyn AccelerationModel> = spec.acceleration_model().unwrap();
        let s = stability(am.as_ref(), V38).unwrap();
        let c = match &spec {
            platoon_lab::models::ModelSpec::Ovm(p) => ovm_closed(p, V38),
            platoon_lab::models::ModelSpec::Fvdm(p) => fvdm_closed(p, V38),
            platoon_lab::models::ModelSpec::Idm(p) => idm_closed(p, V38),
            _ => unreachable!(),
        };
        let (h, w) = peak(&c);
        near_rel(s.hinf, h, 1e-8, id);
        let narrow = FrequencyGrid {
            omega_min: 0.5 * w,
            omega_max: 2.0 * w,
            points: 7,
        };
        let t = stability_on(am.as_ref(), V38, &narrow).unwrap();
        near_rel(t.hinf, h, 1e-8, &format!("{id}, 7-point grid"));
        near_rel(t.omega, w, 1e-5, &format!("{id}, 7-point grid ω"));
    }
}
