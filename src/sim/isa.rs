//! Which instructions the run loop is compiled for, chosen at run time.
//!
//! The engine is built for the baseline x86-64 target (SSE2), which every x86-64 CPU runs. The
//! run loop is compiled twice more: with x86-64-v3's instructions (AVX2, FMA, BMI1/2, ...) and
//! with x86-64-v4's (those and AVX-512), and [`Instructions::for_model`] picks the copy for a
//! run — once per slice of steps, never per car. The results are the same bits: Rust never
//! fuses `a * b + c` into an FMA (only an explicit `mul_add` does, and the engine calls none),
//! never reorders floating-point sums, and `minsd`/`vminsd`, `sqrtsd`/`vsqrtsd`, `roundsd` and
//! SSE2's `floor` all round exactly alike, whatever the vector width (tests/instructions.rs
//! compares every copy with the baseline bit for bit for every model).
//!
//! AVX-512 pays only where a model's step is one vectorised pass over the cars
//! ([`crate::models::CarFollowing::WIDE_VECTORS`]: the IDM, OVM and FVDM); the other models
//! take x86-64-v3 on an AVX-512 CPU, their scalar parts running slower at the lower clock the
//! wide vectors bring.
//!
//! `PLATOON_LAB_INSTRUCTIONS=baseline` (or `x86-64-v3`, `x86-64-v4`) in the environment makes
//! every run of the process use that copy, if the CPU has it (the browser/native ratio of
//! `./lab bench` is measured against the baseline);
//! [`crate::sim::Simulation::with_instructions`] chooses per run.
//!
//! This is the crate's only `unsafe` (module `wide`): calling a `#[target_feature]` function,
//! sound because the detection has checked every feature it enables just before.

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
        /// x86-64-v4: x86-64-v3 and AVX-512 F, CD, BW, DQ and VL (Skylake-SP, Ice Lake, Zen 4
        /// and later).
        #[serde(rename = "x86-64-v4")]
        X86_64V4,
    }
}

/// The environment variable that forces one copy for a whole process.
pub const INSTRUCTIONS_ENV: &str = "PLATOON_LAB_INSTRUCTIONS";

impl Instructions {
    /// The name used by the CLI's output and [`INSTRUCTIONS_ENV`].
    pub fn name(self) -> &'static str {
        match self {
            Instructions::Baseline => "baseline",
            Instructions::X86_64V3 => "x86-64-v3",
            Instructions::X86_64V4 => "x86-64-v4",
        }
    }

    /// Whether this CPU runs this copy.
    pub fn available(self) -> bool {
        match self {
            Instructions::Baseline => true,
            Instructions::X86_64V3 => x86_64_v3_available(),
            Instructions::X86_64V4 => x86_64_v4_available(),
        }
    }

    /// The widest copy this CPU runs.
    pub fn detected() -> Instructions {
        if x86_64_v4_available() {
            Instructions::X86_64V4
        } else if x86_64_v3_available() {
            Instructions::X86_64V3
        } else {
            Instructions::Baseline
        }
    }

    /// The copy [`INSTRUCTIONS_ENV`] names, when the CPU has it (read once per process).
    pub fn forced() -> Option<Instructions> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            static CHOICE: std::sync::OnceLock<Option<Instructions>> = std::sync::OnceLock::new();
            *CHOICE.get_or_init(|| {
                let named = std::env::var(INSTRUCTIONS_ENV).ok()?;
                Instructions::ALL
                    .iter()
                    .copied()
                    .find(|i| i.name() == named && i.available())
            })
        }
        #[cfg(target_arch = "wasm32")]
        None
    }

    /// Whether runs with this copy pad their platoons with ghost cars
    /// ([`crate::models::CarFollowing::FOLLOWER_BLOCK`]): the wide copies, whose loops take 16
    /// cars per iteration; not the baseline, whose two-lane leftovers cost less than the
    /// ghosts would.
    pub fn pads_platoons(self) -> bool {
        self != Instructions::Baseline
    }

    /// What [`crate::sim::run`] and [`crate::sim::Simulation::new`] use for a model: the copy
    /// [`INSTRUCTIONS_ENV`] names, else the widest the CPU has — x86-64-v3 rather than v4
    /// unless the model's step is one vectorised pass (`wide_vectors`, the model's
    /// [`crate::models::CarFollowing::WIDE_VECTORS`]).
    pub fn for_model(wide_vectors: bool) -> Instructions {
        if let Some(forced) = Self::forced() {
            return forced;
        }
        match Self::detected() {
            Instructions::X86_64V4 if !wide_vectors => Instructions::X86_64V3,
            best => best,
        }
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
    match instructions {
        Instructions::X86_64V4 if x86_64_v4_available() => return wide::run_v4(kernel),
        Instructions::X86_64V3 if x86_64_v3_available() => return wide::run_v3(kernel),
        _ => {}
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = instructions;
    kernel.run()
}

/// The one place that may use `unsafe` (Cargo.toml denies it everywhere else).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod wide {
    use super::Kernel;

    /// Runs `kernel` compiled with x86-64-v3's features. Callers check
    /// [`super::x86_64_v3_available`] first.
    #[inline(always)]
    pub(super) fn run_v3<K: Kernel>(kernel: &mut K) -> K::Output {
        debug_assert!(super::x86_64_v3_available());
        // SAFETY: the only caller, `super::run`, has just seen `x86_64_v3_available()` confirm
        // that the CPU (and the OS, for the AVX registers) supports every feature
        // `with_v3` is compiled with.
        unsafe { with_v3(kernel) }
    }

    /// Runs `kernel` compiled with x86-64-v4's features. Callers check
    /// [`super::x86_64_v4_available`] first.
    #[inline(always)]
    pub(super) fn run_v4<K: Kernel>(kernel: &mut K) -> K::Output {
        debug_assert!(super::x86_64_v4_available());
        // SAFETY: the only caller, `super::run`, has just seen `x86_64_v4_available()` confirm
        // that the CPU (and the OS, for the AVX-512 registers) supports every feature
        // `with_v4` is compiled with.
        unsafe { with_v4(kernel) }
    }

    /// `kernel.run()` compiled with the features `-C target-cpu=x86-64-v3` enables (less
    /// `cmpxchg16b` and `xsave`, which compiled code does not use). `unsafe fn` because
    /// executing it on a CPU without them is undefined behaviour.
    #[target_feature(
        enable = "avx,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe,popcnt,sse3,ssse3,sse4.1,sse4.2"
    )]
    unsafe fn with_v3<K: Kernel>(kernel: &mut K) -> K::Output {
        kernel.run()
    }

    /// The same with x86-64-v4's features: x86-64-v3's and AVX-512 F, CD, BW, DQ, VL.
    #[target_feature(
        enable = "avx,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe,popcnt,sse3,ssse3,sse4.1,sse4.2,avx512f,avx512cd,avx512bw,avx512dq,avx512vl"
    )]
    unsafe fn with_v4<K: Kernel>(kernel: &mut K) -> K::Output {
        kernel.run()
    }
}

/// Whether the CPU has every feature of x86-64-v3's copy (std caches the detection).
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

/// Whether the CPU has every feature of x86-64-v4's copy.
fn x86_64_v4_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        x86_64_v3_available()
            && has!("avx512f")
            && has!("avx512cd")
            && has!("avx512bw")
            && has!("avx512dq")
            && has!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}
