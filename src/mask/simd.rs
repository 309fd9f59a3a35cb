//! Run-time choice of the instruction set for the annealer's hot loops.
//!
//! The inner loops (`terms`, `delta`) are written as plain fixed-width lane loops that the
//! compiler vectorises for whatever the build targets; the default x86-64 target only has
//! SSE2 (4 `f32` lanes). [`with_simd!`] compiles a hot loop a second time with AVX2 enabled
//! (8 lanes per instruction) and picks that copy at run time when the CPU has AVX2. Both
//! copies perform the same IEEE operations in the same order (no fused multiply-adds, fixed
//! lane order), so they give bit-identical masks; the choice only changes speed. The one
//! `unsafe` call is guarded by the CPU check made just before it.

use std::sync::atomic::{AtomicBool, Ordering};

static DISABLED: AtomicBool = AtomicBool::new(false);

/// Turns the AVX2 copies of the hot loops off (`false`) or back on, for the whole process:
/// the benchmarks measure the baseline build this way. Masks do not depend on it.
pub fn set_simd_enabled(enabled: bool) {
    DISABLED.store(!enabled, Ordering::Relaxed);
}

/// The instruction set the hot loops run with now: `"avx2"` or `"baseline"`.
pub fn simd_level() -> &'static str {
    if avx2() {
        "avx2"
    } else {
        "baseline"
    }
}

/// Whether the AVX2 copies are allowed and the CPU has AVX2.
#[inline]
pub(crate) fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !DISABLED.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Defines `fn $name<const D: usize, const TOR: bool>(args) -> ret` that runs `$body` (an
/// `#[inline(always)]` generic function with the same signature) compiled with AVX2 when the
/// CPU has it, and as built otherwise.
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
                if $crate::mask::simd::avx2() {
                    // SAFETY: `avx2()` has just checked that this CPU supports AVX2, the only
                    // requirement of calling a function compiled with `target_feature(avx2)`.
                    #[allow(unsafe_code)]
                    return unsafe { avx2_copy::<D, TOR>($($arg),*) };
                }
            }
            $body::<D, TOR>($($arg),*)
        }
    };
}
pub(crate) use with_simd;
