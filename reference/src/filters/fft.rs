//! Correlation by the discrete Fourier transform, for large kernels that are not rank 1.
//!
//! The direct sum costs `mh · nh` multiply-adds per output; the transform costs
//! `O(log(M · N))` per pixel whatever the kernel, so above a kernel size (measured in
//! `benches/filters.rs`, see [`worth_it`]) it is faster, as OpenCV's `filter2D` switches to a
//! DFT for large kernels. The result equals the direct sum to rounding: within 1e-12 of the
//! largest output in magnitude (the tests assert it).
//!
//! Correlation over the "valid" positions is a circular convolution of the zero-extended
//! image with the kernel rotated by 180°, read from row `mh − 1` and column `nh − 1`: those
//! outputs never wrap around. Both real operands travel in one complex transform (image in
//! the real part, kernel in the imaginary part) and are separated by the transform's
//! symmetry, so the product needs two complex 2-D transforms of size `M × N` (`M ≥ mp`,
//! `N ≥ np`, lengths with factors 2, 3 and 5 only).
//!
//! rustfft's scalar planner is used on purpose: its auto-detecting planner picks AVX or SSE
//! code by the CPU, and the rounding would then differ between machines; the course's
//! outputs are byte-identical everywhere. Rows and columns go over rayon's threads; each
//! transform is the same computation whatever thread runs it.

use std::sync::Arc;

use rayon::prelude::*;

use super::convolve::Padded;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlannerScalar};

/// Kernel taps (`mh · nh`) from which the transform may pay; [`worth_it`] also weighs the
/// image size. Measured with `cargo bench -p npar-ref --bench filters -- crossover` on a
/// shared 2-core machine: on 1024² the transform takes 118 ms whatever the kernel, the direct
/// sum 55 ms at 15 × 15 and 115 ms at 21 × 21; on 256² 3.1 ms against 3.4 ms at 15 × 15.
const MIN_TAPS: usize = 225;

/// Whether correlating a `mp × np` image with a `mh × nh` kernel (not rank 1) is cheaper by
/// the transform than by the direct sum: the direct path costs `mo · no · mh · nh`
/// multiply-adds, the transform about [`FFT_COST`] · `M · N · log2(M · N)`.
pub fn worth_it((mp, np): (usize, usize), (mh, nh): (usize, usize)) -> bool {
    if mh * nh < MIN_TAPS {
        return false;
    }
    let (mo, no) = (mp + 1 - mh, np + 1 - nh);
    let (m, n) = (fast_len(mp), fast_len(np));
    let size = (m * n) as f64;
    let direct = (mo * no * mh * nh) as f64;
    direct > FFT_COST * size * size.log2()
}

/// The transform's cost per `M · N · log2(M · N)` relative to one direct multiply-add (two
/// complex 2-D transforms, the spectra's separation and product): 21 on 1024², 12.5 on 256²
/// in the benchmark above; 16 puts the switch at about 19 × 19 on 1024².
const FFT_COST: f64 = 16.0;

/// The smallest length `≥ n` whose only prime factors are 2, 3 and 5.
fn fast_len(n: usize) -> usize {
    (n.max(1)..)
        .find(|&k| {
            let mut k = k;
            for p in [2, 3, 5] {
                while k % p == 0 {
                    k /= p;
                }
            }
            k == 1
        })
        .expect("a 5-smooth number exists above any n")
}

/// [`correlate_valid`] of a padded image.
pub fn correlate_padded(p: &Padded<'_>, hs: &[f64], kernel: (usize, usize)) -> Vec<f64> {
    let (mp, np) = p.dim();
    let mut ps = vec![0.0; mp * np];
    p.fill_rows(0, &mut ps);
    correlate_valid(&ps, (mp, np), hs, kernel)
}

/// `out(i, j) = Σ_k Σ_l h(k, l) · p(i + k, j + l)` over the valid positions, for row-major
/// `p` (`mp × np`) and `h` (`mh × nh`, no larger than `p`); row-major `(mp − mh + 1) ×
/// (np − nh + 1)`.
pub fn correlate_valid(
    ps: &[f64],
    (mp, np): (usize, usize),
    hs: &[f64],
    (mh, nh): (usize, usize),
) -> Vec<f64> {
    let (mo, no) = (mp + 1 - mh, np + 1 - nh);
    let (m, n) = (fast_len(mp), fast_len(np));
    let mut planner = FftPlannerScalar::<f64>::new();
    let rows = Transform2::new(&mut planner, m, n);

    // z = p + i·g, g the kernel rotated by 180° at the origin.
    let mut z = vec![Complex64::new(0.0, 0.0); m * n];
    for (r, row) in ps.chunks_exact(np).enumerate() {
        for (c, &v) in row.iter().enumerate() {
            z[r * n + c].re = v;
        }
    }
    for k in 0..mh {
        for l in 0..nh {
            z[k * n + l].im = hs[(mh - 1 - k) * nh + (nh - 1 - l)];
        }
    }
    rows.forward(&mut z);

    // P(u) = (Z(u) + conj Z(−u)) / 2, G(u) = (Z(u) − conj Z(−u)) / 2i, Y = P · G: each
    // output row u needs input rows u and −u, so rows are taken in pairs.
    let product = |a: Complex64, b: Complex64| {
        let b = b.conj();
        ((a + b) * 0.5) * ((a - b) * Complex64::new(0.0, -0.5))
    };
    let pair = |row: &mut [Complex64], mirror: &mut [Complex64]| {
        let (a, b) = (row.to_vec(), mirror.to_vec());
        for v in 0..n {
            row[v] = product(a[v], b[(n - v) % n]);
            mirror[v] = product(b[v], a[(n - v) % n]);
        }
    };
    let self_pair = |row: &mut [Complex64]| {
        let a = row.to_vec();
        for v in 0..n {
            row[v] = product(a[v], a[(n - v) % n]);
        }
    };
    // Row 0 (and row m / 2 for even m) is its own mirror; rows u and m − u pair up.
    let (first, rest) = z.split_at_mut(n);
    self_pair(first);
    let half = (m - 1) / 2;
    let (low, high) = rest.split_at_mut(half * n);
    let (middle, high) = if m % 2 == 0 {
        let (mid, high) = high.split_at_mut(n);
        (Some(mid), high)
    } else {
        (None, high)
    };
    if let Some(mid) = middle {
        self_pair(mid);
    }
    low.par_chunks_mut(n)
        .zip(high.par_chunks_mut(n).rev())
        .for_each(|(row, mirror)| pair(row, mirror));
    rows.inverse(&mut z);

    let scale = 1.0 / (m * n) as f64;
    let mut out = vec![0.0; mo * no];
    out.par_chunks_mut(no).enumerate().for_each(|(i, row)| {
        let src = &z[(i + mh - 1) * n + (nh - 1)..][..no];
        for (o, y) in row.iter_mut().zip(src) {
            *o = y.re * scale;
        }
    });
    out
}

/// A 2-D transform of a row-major `m × n` complex array: every row, then every column
/// (through a transposed copy, so that each column is contiguous).
struct Transform2 {
    m: usize,
    n: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
}

impl Transform2 {
    fn new(planner: &mut FftPlannerScalar<f64>, m: usize, n: usize) -> Self {
        Self {
            m,
            n,
            row_fwd: planner.plan_fft_forward(n),
            row_inv: planner.plan_fft_inverse(n),
            col_fwd: planner.plan_fft_forward(m),
            col_inv: planner.plan_fft_inverse(m),
        }
    }

    fn forward(&self, z: &mut [Complex64]) {
        self.apply(z, &self.row_fwd, &self.col_fwd);
    }

    /// The unnormalised inverse (the caller divides by `m · n`).
    fn inverse(&self, z: &mut [Complex64]) {
        self.apply(z, &self.row_inv, &self.col_inv);
    }

    fn apply(&self, z: &mut [Complex64], rows: &Arc<dyn Fft<f64>>, cols: &Arc<dyn Fft<f64>>) {
        let (m, n) = (self.m, self.n);
        each(z, n, rows);
        // Columns through a transposed copy (the `transpose` crate's cache-blocked copy), so
        // that each column is contiguous for the transform.
        let mut t = vec![Complex64::new(0.0, 0.0); m * n];
        transpose::transpose(z, &mut t, n, m);
        each(&mut t, m, cols);
        transpose::transpose(&t, z, m, n);
    }
}

/// Transforms every contiguous run of `len` values of `data` in place.
fn each(data: &mut [Complex64], len: usize, fft: &Arc<dyn Fft<f64>>) {
    let scratch = fft.get_inplace_scratch_len();
    data.par_chunks_mut(len).for_each_init(
        || vec![Complex64::new(0.0, 0.0); scratch],
        |buf, chunk| fft.process_with_scratch(chunk, buf),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook sum.
    fn direct(
        ps: &[f64],
        (mp, np): (usize, usize),
        hs: &[f64],
        (mh, nh): (usize, usize),
    ) -> Vec<f64> {
        let (mo, no) = (mp + 1 - mh, np + 1 - nh);
        let mut out = vec![0.0; mo * no];
        for i in 0..mo {
            for j in 0..no {
                let mut acc = 0.0;
                for k in 0..mh {
                    for l in 0..nh {
                        acc += hs[k * nh + l] * ps[(i + k) * np + j + l];
                    }
                }
                out[i * no + j] = acc;
            }
        }
        out
    }

    fn noise(len: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..len)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn equals_the_direct_sum_within_1e_12_of_the_largest_output() {
        // Odd, even and prime sizes (7 × 13 is padded to 8 × 15), kernels up to the image.
        for &((mp, np), (mh, nh)) in &[
            ((64, 48), (15, 15)),
            ((37, 23), (9, 12)),
            ((31, 29), (31, 29)),
            ((7, 13), (3, 8)),
            ((50, 1), (11, 1)),
        ] {
            let p = noise(mp * np, 1);
            let h = noise(mh * nh, 2);
            let want = direct(&p, (mp, np), &h, (mh, nh));
            let got = correlate_valid(&p, (mp, np), &h, (mh, nh));
            assert_eq!(got.len(), want.len());
            let largest = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let worst = got
                .iter()
                .zip(&want)
                .fold(0.0f64, |a, (g, w)| a.max((g - w).abs()));
            assert!(
                worst <= 1e-12 * largest,
                "{mp}×{np} * {mh}×{nh}: {worst:e} of {largest:e}"
            );
        }
    }

    #[test]
    fn fast_lengths_have_factors_two_three_five_only() {
        let got: Vec<usize> = [1, 7, 11, 13, 17, 97, 256, 257].map(fast_len).to_vec();
        assert_eq!(got, [1, 8, 12, 15, 18, 100, 256, 270]);
    }

    #[test]
    fn small_kernels_stay_direct_and_large_ones_on_large_images_switch() {
        // The measured crossover: direct at 15 × 15 on 1024² (55 ms against 118 ms), the
        // transform from about 21 × 21 (115 ms against 120 ms) and beyond.
        assert!(!worth_it((2048, 2048), (5, 5)));
        assert!(!worth_it((1024, 1024), (15, 15)));
        assert!(worth_it((1024, 1024), (25, 25)));
        assert!(worth_it((2048, 2048), (31, 31)));
        assert!(!worth_it((40, 40), (31, 31)));
    }
}
