//! What the filter benches share: their deterministic test images.

use ndarray::Array2;

/// Deterministic values in [0, 1) (a 64-bit LCG), row-major.
pub fn noise(shape: (usize, usize), seed: u64) -> Array2<f64> {
    let mut state = seed;
    Array2::from_shape_simple_fn(shape, || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    })
}
