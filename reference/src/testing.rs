//! Test support shared by the technique modules' unit tests.

use std::path::Path;

use ndarray::Array2;

/// Deterministic values in [−0.5, 0.5) (a 64-bit LCG), row-major: test images and kernels
/// that neither side of a comparison can split or special-case.
pub(crate) fn noise(shape: (usize, usize), seed: u64) -> Array2<f64> {
    let mut state = seed;
    Array2::from_shape_simple_fn(shape, || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    })
}

/// Runs `run` into two fresh folders and asserts that each of `files` was written, non-empty
/// and byte-identical both times (the determinism every reference output promises). Returns
/// the first folder for further checks.
pub(crate) fn run_twice_identically(files: &[&str], run: impl Fn(&Path)) -> tempfile::TempDir {
    let dirs = [
        tempfile::tempdir().expect("temporary folder"),
        tempfile::tempdir().expect("temporary folder"),
    ];
    for d in &dirs {
        run(d.path());
    }
    for f in files {
        let a = std::fs::read(dirs[0].path().join(f)).unwrap_or_default();
        let b = std::fs::read(dirs[1].path().join(f)).unwrap_or_default();
        assert!(
            !a.is_empty() && a == b,
            "{f} is missing, empty or differs between runs"
        );
    }
    let [first, _] = dirs;
    first
}
