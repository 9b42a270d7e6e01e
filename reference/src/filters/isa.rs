//! The instruction set the filters' loops are compiled for, chosen at run time.
//!
//! The loops are plain Rust that the compiler vectorises; [`dispatch!`] compiles a second copy
//! of each with AVX2 enabled (x86-64) and calls it when the running CPU has AVX2
//! ([`std::arch::is_x86_feature_detected`]). Only `avx2` is enabled, never `fma`, and Rust does
//! not contract `a * b + c` into a fused multiply-add, so both copies perform the same IEEE
//! multiplications and additions in the same order: the same bytes on every machine.

/// The instruction sets the loops are compiled for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Isa {
    /// The target's baseline (SSE2 on x86-64).
    Base,
    /// AVX2 without FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

/// The widest instruction set of [`Isa`] the CPU supports (detected once).
pub(super) fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        static DETECTED: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *DETECTED.get_or_init(|| {
            if std::arch::is_x86_feature_detected!("avx2") {
                Isa::Avx2
            } else {
                Isa::Base
            }
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    Isa::Base
}

/// Calls the `#[inline(always)]` function `$body` compiled for the detected [`Isa`], through
/// a `#[target_feature]` wrapper named `$avx2` that holds its AVX2 copy. With `<W>` the body
/// takes a block width, 16 for the baseline (eight SSE2 registers) and 32 for AVX2 (eight
/// AVX2 registers).
macro_rules! dispatch {
    ($body:ident::<W>, $avx2:ident, ($($arg:ident: $ty:ty),*)) => {
        dispatch!(@ $body::<16>, $body::<32>, $avx2, ($($arg: $ty),*))
    };
    ($body:ident, $avx2:ident, ($($arg:ident: $ty:ty),*)) => {
        dispatch!(@ $body, $body, $avx2, ($($arg: $ty),*))
    };
    (@ $base:expr, $wide:expr, $avx2:ident, ($($arg:ident: $ty:ty),*)) => {{
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn $avx2($($arg: $ty),*) {
            $wide($($arg),*)
        }

        use $crate::filters::isa::{isa, Isa};
        match isa() {
            Isa::Base => $base($($arg),*),
            // SAFETY: `isa()` returns `Avx2` only when the running CPU has AVX2, the one
            // feature the wrapper is compiled with; it takes and returns plain safe values.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { $avx2($($arg),*) },
        }
    }};
}
