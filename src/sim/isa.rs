//! Which instructions the run loop is compiled for, chosen at run time.
//!
//! The engine is built for the baseline x86-64 target (SSE2), which every x86-64 CPU runs. The
//! run loop is compiled a second time with x86-64-v3's instructions (AVX2, FMA, BMI1/2, ...),
//! and [`Instructions::for_runs`] picks that copy when the CPU has them — once per slice of
//! steps, never per car. The results are the same bits: Rust never fuses `a * b + c` into an
//! FMA (only an explicit `mul_add` does, and the engine calls none), never reorders
//! floating-point sums, and `minsd`/`vminsd`, `sqrtsd`/`vsqrtsd`, `roundsd` and SSE2's `floor`
//! all round exactly alike (tests/engine.rs compares both copies bit for bit for every model).
//!
//! `PLATOON_LAB_INSTRUCTIONS=baseline` in the environment makes every run of the process use
//! the baseline copy (the browser/native ratio of `./lab bench` is measured against it);
//! [`crate::sim::Simulation::with_instructions`] chooses per run.
//!
//! This is the crate's only `unsafe` (module `v3`): calling a `#[target_feature]` function,
//! sound because `x86_64_v3_available` has checked every feature it enables just before.

use serde::Serialize;

enum_with_all! {
    /// An instruction set the run loop is compiled for.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
    pub enum Instructions {
        /// The build's own target: SSE2 on x86-64, simd128 in wasm32.
        #[serde(rename = "baseline")]
        Baseline,
        /// x86-64-v3: AVX, AVX2, BMI1, BMI2, F16C, FMA, LZCNT, MOVBE and the SSE3/SSSE3/SSE4
        /// levels below them (Haswell, Zen and later).
        #[serde(rename = "x86-64-v3")]
        X86_64V3,
    }
}

/// The environment variable that forces the baseline copy for a whole process.
pub const INSTRUCTIONS_ENV: &str = "PLATOON_LAB_INSTRUCTIONS";

impl Instructions {
    /// The name used by the CLI's output and [`INSTRUCTIONS_ENV`].
    pub fn name(self) -> &'static str {
        match self {
            Instructions::Baseline => "baseline",
            Instructions::X86_64V3 => "x86-64-v3",
        }
    }

    /// Whether this CPU runs this copy.
    pub fn available(self) -> bool {
        match self {
            Instructions::Baseline => true,
            Instructions::X86_64V3 => x86_64_v3_available(),
        }
    }

    /// The best copy this CPU runs.
    pub fn detected() -> Instructions {
        if x86_64_v3_available() {
            Instructions::X86_64V3
        } else {
            Instructions::Baseline
        }
    }

    /// What [`crate::sim::run`] and [`crate::sim::Simulation::new`] use: [`Self::detected`],
    /// unless [`INSTRUCTIONS_ENV`] is `baseline` (read once per process).
    pub fn for_runs() -> Instructions {
        #[cfg(not(target_arch = "wasm32"))]
        {
            static CHOICE: std::sync::OnceLock<Instructions> = std::sync::OnceLock::new();
            *CHOICE.get_or_init(|| match std::env::var(INSTRUCTIONS_ENV) {
                Ok(v) if v == Instructions::Baseline.name() => Instructions::Baseline,
                _ => Instructions::detected(),
            })
        }
        #[cfg(target_arch = "wasm32")]
        Instructions::Baseline
    }
}

/// Work that [`run`] executes with the chosen instructions. The implementation must be
/// `#[inline(always)]`, and so must what it calls in the hot loop, so that it is compiled into
/// each copy rather than called from it.
pub(crate) trait Kernel {
    type Output;
    fn run(&mut self) -> Self::Output;
}

/// Runs `kernel` compiled for `instructions` (which the caller has checked are
/// [`Instructions::available`]; an unavailable choice runs the baseline).
#[inline(always)]
pub(crate) fn run<K: Kernel>(instructions: Instructions, kernel: &mut K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if instructions == Instructions::X86_64V3 && x86_64_v3_available() {
        return v3::run(kernel);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = instructions;
    kernel.run()
}

/// The one place that may use `unsafe` (Cargo.toml denies it everywhere else).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod v3 {
    use super::Kernel;

    /// Runs `kernel` compiled with x86-64-v3's features. Callers check
    /// [`super::x86_64_v3_available`] first.
    #[inline(always)]
    pub(super) fn run<K: Kernel>(kernel: &mut K) -> K::Output {
        debug_assert!(super::x86_64_v3_available());
        // SAFETY: the only caller, `super::run`, has just seen `x86_64_v3_available()` confirm
        // that the CPU (and the OS, for the AVX registers) supports every feature
        // `with_features` is compiled with.
        unsafe { with_features(kernel) }
    }

    /// `kernel.run()` compiled with the features `-C target-cpu=x86-64-v3` enables (less
    /// `cmpxchg16b` and `xsave`, which compiled code does not use). `unsafe fn` because
    /// executing it on a CPU without them is undefined behaviour.
    #[target_feature(
        enable = "avx,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe,popcnt,sse3,ssse3,sse4.1,sse4.2"
    )]
    unsafe fn with_features<K: Kernel>(kernel: &mut K) -> K::Output {
        kernel.run()
    }
}

/// Whether the CPU has every feature of [`run_x86_64_v3`] (std caches the detection).
fn x86_64_v3_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        has!("avx")
            && has!("avx2")
            && has!("bmi1")
            && has!("bmi2")
            && has!("f16c")
            && has!("fma")
            && has!("lzcnt")
            && has!("movbe")
            && has!("popcnt")
            && has!("sse3")
            && has!("ssse3")
            && has!("sse4.1")
            && has!("sse4.2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}
