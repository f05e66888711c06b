//! Portable transcendental functions for the hot loops.
//!
//! Runs must be bit-identical on native and wasm32 (docs/ARCHITECTURE.md, "Invariants"), so the
//! engine cannot use the platform's `f64::exp`/`tanh`. The `libm` crate is portable but several
//! times slower per call, which alone would make it the OVM's and FVDM's bottleneck; these
//! versions use only IEEE-754 +, −, ×, ÷ and `floor` (exact on every target) and are cheap, with
//! errors of a few ulp (tested against `libm`).

const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
const LOG2_E: f64 = std::f64::consts::LOG2_E;

/// min(x, limit) for the hot loops: one `minsd`, where `f64::min` spends four instructions on
/// NaN rules. A NaN `x` is kept (so the recorder still reports it).
#[inline(always)]
pub fn min_to(x: f64, limit: f64) -> f64 {
    if x > limit {
        limit
    } else {
        x
    }
}

/// max(x, floor) for the hot loops; a NaN `x` is kept.
#[inline(always)]
pub fn max_to(x: f64, floor: f64) -> f64 {
    if x < floor {
        floor
    } else {
        x
    }
}

/// [`min_to`] for a choice the data decide (noise): the same value, and in wasm without a
/// branch. V8 compiles a scalar float `select` into a branch, which mispredicts about every
/// other time when noise decides; `f64x2.pmin` (`limit < x ? limit : x`, the same choice) is
/// one `minpd`. Natively `min_to` is already one `minsd`.
#[inline(always)]
pub fn min_to_branchless(x: f64, limit: f64) -> f64 {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        use core::arch::wasm32::{f64x2_extract_lane, f64x2_pmin, f64x2_splat};
        f64x2_extract_lane::<0>(f64x2_pmin(f64x2_splat(x), f64x2_splat(limit)))
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    min_to(x, limit)
}

/// [`max_to`] for a choice the data decide: `f64x2.pmax` in wasm (`x < floor ? floor : x`),
/// see [`min_to_branchless`].
#[inline(always)]
pub fn max_to_branchless(x: f64, floor: f64) -> f64 {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        use core::arch::wasm32::{f64x2_extract_lane, f64x2_pmax, f64x2_splat};
        f64x2_extract_lane::<0>(f64x2_pmax(f64x2_splat(x), f64x2_splat(floor)))
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    max_to(x, floor)
}

/// `if cond { a } else { b }` for a choice the data decide, without a branch in wasm either
/// (`v128.bitselect`; see [`min_to_branchless`]).
#[inline(always)]
pub fn pick_branchless(cond: bool, a: f64, b: f64) -> f64 {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        use core::arch::wasm32::{f64x2_extract_lane, f64x2_splat, i64x2_splat, v128_bitselect};
        let mask = i64x2_splat(i64::from(cond).wrapping_neg());
        f64x2_extract_lane::<0>(v128_bitselect(f64x2_splat(a), f64x2_splat(b), mask))
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    if cond {
        a
    } else {
        b
    }
}

/// 1.5·2⁵²: adding it to a float of magnitude < 2⁵¹ rounds it to an integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;
/// Taylor coefficients of tanh(x)/x − 1 over x² (x¹³ down to x³): 21844/6081075, ..., −1/3.
const TANH_SERIES: [f64; 6] = [
    0.003592128036572481,
    -0.008863235529902197,
    0.021869488536155203,
    -0.05396825396825397,
    0.13333333333333333,
    -0.3333333333333333,
];

/// e^x for |x| ≤ 700 (clamped outside): x = k·ln2 + r with |r| ≤ ln2/2, e^r by its Taylor polynomial of degree
/// 13 (truncation error < 0.35¹⁴/14! ≈ 4e-18) in Estrin's scheme (short dependency chains, so
/// consecutive cars' calls overlap in the CPU), 2^k by the exponent bits.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let x = min_to(max_to(x, -700.0), 700.0);
    // Adding 1.5·2⁵² rounds x·log2(e) to the nearest integer k and leaves k in the low bits,
    // so no float→int conversion is needed (keeps the function branch-free and vectorizable).
    let kk = x * LOG2_E + ROUNDER;
    let k = kk - ROUNDER;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q0 = r * 1.0 + 1.0;
    let q1 = r * 0.16666666666666666 + 0.5;
    let q2 = r * 0.008333333333333333 + 0.041666666666666664;
    let q3 = r * 0.0001984126984126984 + 0.001388888888888889;
    let q4 = r * 2.7557319223985893e-06 + 2.48015873015873e-05;
    let q5 = r * 2.505210838544172e-08 + 2.755731922398589e-07;
    let q6 = r * 1.6059043836821613e-10 + 2.08767569878681e-09;
    let s0 = q1 * r2 + q0;
    let s1 = q3 * r2 + q2;
    let s2 = q5 * r2 + q4;
    let t0 = s1 * r4 + s0;
    let t1 = q6 * r4 + s2;
    let scale = f64::from_bits(kk.to_bits().wrapping_add(1023) << 52);
    (t1 * r8 + t0) * scale
}

/// tanh(x), saturating to ±1 for |x| > 20 as tanh does in f64: (1 − e)/(1 + e) with
/// e = exp(−2|x|), and for |x| < 0.1 its Taylor series to x¹³ (error < 2e-17 relative), where
/// 1 − e would cancel. Both are computed and one selected, so loops over cars vectorize.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    let a = min_to(x.abs(), 20.0);
    let z = a * a;
    let p = TANH_SERIES[0];
    let p = p * z + TANH_SERIES[1];
    let p = p * z + TANH_SERIES[2];
    let p = p * z + TANH_SERIES[3];
    let p = p * z + TANH_SERIES[4];
    let p = p * z + TANH_SERIES[5];
    let series = a + a * z * p;
    let e = exp(-2.0 * a);
    let t = if a < 0.1 {
        series
    } else {
        (1.0 - e) / (1.0 + e)
    };
    let t = if a >= 20.0 { 1.0 } else { t };
    t.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(lo: f64, hi: f64, f: impl Fn(f64) -> f64, g: impl Fn(f64) -> f64) -> f64 {
        let mut worst: f64 = 0.0;
        let mut x = lo;
        while x < hi {
            let (a, b) = (f(x), g(x));
            worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            x += 0.000_731_3;
        }
        worst
    }

    #[test]
    fn exp_is_within_a_few_ulp_of_libm() {
        let worst = sweep(-60.0, 60.0, exp, libm::exp);
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn tanh_is_within_a_few_ulp_of_libm() {
        let worst = sweep(-25.0, 25.0, tanh, libm::tanh);
        assert!(worst < 2e-15, "worst relative error {worst:e}");
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(30.0), 1.0);
        assert_eq!(tanh(-30.0), -1.0);
    }
}
