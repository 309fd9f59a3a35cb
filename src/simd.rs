//! Run-time choice of the instruction set for the crate's hot loops (the annealers' and the key
//! optimiser's), in one module: [`with_simd!`] for functions generic over the dimension,
//! [`run_widest`] for loops written as a [`WideLoop`]; their calls of the AVX2 and AVX-512
//! copies, and [`prefetch`]'s hint, are the core's only `unsafe`.
//!
//! The inner loops (`terms`, `delta`) are written as plain lane loops that the compiler
//! vectorises for whatever the build targets; the default x86-64 target only has SSE2 (4 `f32`
//! lanes). [`with_simd!`] compiles a hot loop twice more, with AVX2 (8 lanes per instruction)
//! and with AVX-512F (16), and picks the widest copy the CPU supports at run time. Every copy
//! performs the same IEEE operations in the same order (no fused multiply-adds, fixed lane
//! order), so all give bit-identical masks; the choice only changes speed. The `unsafe` calls
//! are each guarded by the CPU check made just before them.

use std::sync::atomic::{AtomicU8, Ordering};

/// An instruction-set level of the hot loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// As built (SSE2 on x86-64).
    Baseline = 0,
    /// AVX2.
    Avx2 = 1,
    /// AVX-512F.
    Avx512 = 2,
}

impl std::fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        })
    }
}

static MAX_LEVEL: AtomicU8 = AtomicU8::new(SimdLevel::Avx512 as u8);

/// Caps the instruction set of the hot loops for the whole process (the benchmarks compare
/// levels this way). Masks do not depend on it.
pub fn set_simd_max(level: SimdLevel) {
    MAX_LEVEL.store(level as u8, Ordering::Relaxed);
}

/// The widest level this CPU supports, ignoring the cap.
pub fn simd_supported() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return SimdLevel::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::Baseline
}

/// The level the hot loops run with now: the supported one, capped by [`set_simd_max`].
pub fn simd_level() -> SimdLevel {
    let cap = MAX_LEVEL.load(Ordering::Relaxed);
    let supported = simd_supported();
    if (supported as u8) <= cap {
        supported
    } else if cap >= SimdLevel::Avx2 as u8 {
        SimdLevel::Avx2
    } else {
        SimdLevel::Baseline
    }
}

/// Defines `fn $name<const D: usize, const TOR: bool>(args) -> ret` that runs `$body` (an
/// `#[inline(always)]` generic function with the same signature) compiled for the widest
/// instruction set of [`simd_level`]. It writes the three copies itself rather than handing
/// [`run_widest`] a closure: a closure's body is not inlined into the target-feature copies, and
/// the hot loops then ran at the baseline's speed (measured: 1.0× the SSE2 build, against 1.9×).
macro_rules! with_simd {
    ($(#[$meta:meta])* $vis:vis fn $name:ident = $body:ident (
        $($arg:ident : $ty:ty),* $(,)?
    ) -> $ret:ty) => {
        $(#[$meta])*
        $vis fn $name<const D: usize, const TOR: bool>($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn avx2_copy<const D: usize, const TOR: bool>($($arg: $ty),*) -> $ret {
                    $body::<D, TOR>($($arg),*)
                }
                #[target_feature(enable = "avx512f")]
                fn avx512_copy<const D: usize, const TOR: bool>($($arg: $ty),*) -> $ret {
                    $body::<D, TOR>($($arg),*)
                }
                match $crate::simd::simd_level() {
                    // SAFETY: `simd_level()` only returns Avx512 when the CPU supports
                    // AVX-512F, the only requirement of calling a function compiled with it.
                    #[allow(unsafe_code)]
                    $crate::simd::SimdLevel::Avx512 => {
                        return unsafe { avx512_copy::<D, TOR>($($arg),*) }
                    }
                    // SAFETY: likewise for AVX2.
                    #[allow(unsafe_code)]
                    $crate::simd::SimdLevel::Avx2 => {
                        return unsafe { avx2_copy::<D, TOR>($($arg),*) }
                    }
                    $crate::simd::SimdLevel::Baseline => {}
                }
            }
            $body::<D, TOR>($($arg),*)
        }
    };
}
pub(crate) use with_simd;

/// A hot loop that [`run_widest`] compiles for each instruction set. `run` must be
/// `#[inline(always)]`, and so must what it calls in its inner loops, so that they are built
/// into each copy.
pub(crate) trait WideLoop {
    /// What the loop returns.
    type Output;
    /// The loop.
    fn run(self) -> Self::Output;
}

/// Runs `job` compiled for the widest instruction set of [`simd_level`] (as [`with_simd!`]
/// does for functions generic over the dimension). The same IEEE operations run in the same
/// order in every copy, so the result does not depend on the level.
pub(crate) fn run_widest<L: WideLoop>(job: L) -> L::Output {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2_copy<L: WideLoop>(job: L) -> L::Output {
            job.run()
        }
        #[target_feature(enable = "avx512f")]
        fn avx512_copy<L: WideLoop>(job: L) -> L::Output {
            job.run()
        }
        match simd_level() {
            // SAFETY: `simd_level()` only returns Avx512 when the CPU supports AVX-512F, the
            // only requirement of calling a function compiled with it.
            #[allow(unsafe_code)]
            SimdLevel::Avx512 => return unsafe { avx512_copy(job) },
            // SAFETY: likewise for AVX2.
            #[allow(unsafe_code)]
            SimdLevel::Avx2 => return unsafe { avx2_copy(job) },
            SimdLevel::Baseline => {}
        }
    }
    job.run()
}

/// Asks the CPU to bring the cache line that holds `*value` into its first-level cache, ahead of
/// a read that depends on loads still to come (x86-64's `prefetcht0`; nothing elsewhere). A
/// hint only: it returns at once, reads nothing the program sees and changes no result.
#[inline(always)]
pub(crate) fn prefetch<T>(value: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `prefetcht0` is part of SSE, which every x86-64 CPU has; it has no architectural
    // effect and cannot fault whatever the address (here a valid reference's).
    #[allow(unsafe_code)]
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((value as *const T).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = value;
}
