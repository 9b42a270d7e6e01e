//! `imfilter`'s correlation against the path it replaced, in the same run.
//!
//! - `direct_<N>/{baseline,new}/<k>x<k>`: a random (full-rank) `k × k` kernel on an `N²` image,
//!   by the direct sum: `baseline` is the previous release's path (kept here, and only here:
//!   `LANES = 8` outputs of a row per block, each kernel row added into the output row in
//!   turn, rows over rayon's threads), `new` is `Method::Direct` (`filters::direct`).
//! - `separable_<N>/{baseline,new}/<k>x<k>`: a `k × k` Gaussian (rank 1), the previous
//!   release's two passes against today's.
//! - `crossover_<N>/{direct,fourier}/<k>`: the direct sum against the transform for random
//!   kernels, which sets `filters::fft`'s rule.
//!
//! `cargo bench -p npar-ref --bench filters -- --warm-up-time 1 --measurement-time 3`; the
//! comparison with OpenCV and SciPy is the `peers` bench.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ndarray::ArrayView2;
use npar_ref::filters::{correlate_valid_by, fspecial, pad, Boundary, Kernel, Method};
use rayon::prelude::*;
use std::hint::black_box;

mod support;
use support::noise;

/// The previous release's direct and separable paths, the baseline of this bench.
mod baseline {
    use super::*;

    const LANES: usize = 8;
    const PARALLEL_WORK: usize = 1 << 17;
    const STRIP: usize = 32;

    /// `out[j] += Σ_l w[l] · src[j + l]`, `LANES` outputs per block.
    fn correlate_row(out: &mut [f64], src: &[f64], w: &[f64]) {
        let mut blocks = out.chunks_exact_mut(LANES);
        let mut j = 0;
        for block in &mut blocks {
            let mut acc = [0.0; LANES];
            acc.copy_from_slice(block);
            for (l, &wl) in w.iter().enumerate() {
                let s = &src[j + l..j + l + LANES];
                for (a, x) in acc.iter_mut().zip(s) {
                    *a += wl * x;
                }
            }
            block.copy_from_slice(&acc);
            j += LANES;
        }
        for (t, o) in blocks.into_remainder().iter_mut().enumerate() {
            for (l, &wl) in w.iter().enumerate() {
                *o += wl * src[j + t + l];
            }
        }
    }

    /// `out[j] = Σ_k w[k] · rows[k · width + j]`, `LANES` outputs per block.
    fn weighted_rows(out: &mut [f64], rows: &[f64], width: usize, w: &[f64]) {
        let mut blocks = out.chunks_exact_mut(LANES);
        let mut j = 0;
        for block in &mut blocks {
            let mut acc = [0.0; LANES];
            for (k, &wk) in w.iter().enumerate() {
                let s = &rows[k * width + j..k * width + j + LANES];
                for (a, x) in acc.iter_mut().zip(s) {
                    *a += wk * x;
                }
            }
            block.copy_from_slice(&acc);
            j += LANES;
        }
        for (t, o) in blocks.into_remainder().iter_mut().enumerate() {
            let mut acc = 0.0;
            for (k, &wk) in w.iter().enumerate() {
                acc += wk * rows[k * width + j + t];
            }
            *o = acc;
        }
    }

    /// The direct sum, one output row at a time, rows over rayon's threads.
    pub fn direct(p: ArrayView2<'_, f64>, h: ArrayView2<'_, f64>) -> Vec<f64> {
        let (ps, hs) = (p.as_slice().unwrap(), h.as_slice().unwrap());
        let ((mp, np), (mh, nh)) = (p.dim(), h.dim());
        let (mo, no) = (mp + 1 - mh, np + 1 - nh);
        let mut out = vec![0.0; mo * no];
        let f = |(i, row): (usize, &mut [f64])| {
            for k in 0..mh {
                correlate_row(
                    row,
                    &ps[(i + k) * np..(i + k + 1) * np],
                    &hs[k * nh..(k + 1) * nh],
                );
            }
        };
        if mo * no * mh * nh >= PARALLEL_WORK {
            out.par_chunks_mut(no).enumerate().for_each(f);
        } else {
            out.chunks_mut(no).enumerate().for_each(f);
        }
        out
    }

    /// Row pass with `u`, column pass with `v`, `STRIP` output rows at a time.
    pub fn separable(p: ArrayView2<'_, f64>, v: &[f64], u: &[f64]) -> Vec<f64> {
        let ps = p.as_slice().unwrap();
        let (mp, np) = p.dim();
        let (mh, nh) = (v.len(), u.len());
        let (mo, no) = (mp + 1 - mh, np + 1 - nh);
        let mut out = vec![0.0; mo * no];
        out.par_chunks_mut(STRIP * no)
            .enumerate()
            .for_each(|(s, block)| {
                let (i0, rows) = (s * STRIP, block.len() / no);
                let mut pass = vec![0.0; (rows + mh - 1) * no];
                for (r, row) in pass.chunks_exact_mut(no).enumerate() {
                    correlate_row(row, &ps[(i0 + r) * np..(i0 + r + 1) * np], u);
                }
                for (i, row) in block.chunks_exact_mut(no).enumerate() {
                    weighted_rows(row, &pass[i * no..(i + mh) * no], no, v);
                }
            });
        out
    }
}

fn direct(c: &mut Criterion) {
    for size in [512, 2048] {
        let mut group = c.benchmark_group(format!("direct_{size}"));
        group.sample_size(10);
        for k in [3, 7, 15] {
            let h = noise((k, k), 2) - 0.5;
            let c = (k - 1) / 2;
            let p = pad(
                noise((size, size), 1).view(),
                (c, c),
                (c, c),
                Boundary::Replicate,
            );
            let label = format!("{k}x{k}");
            let new = correlate_valid_by(p.view(), h.view(), Method::Direct);
            assert_eq!(
                new.as_slice().unwrap(),
                baseline::direct(p.view(), h.view()),
                "the same bytes as the baseline"
            );
            group.bench_with_input(BenchmarkId::new("baseline", &label), &h, |b, h| {
                b.iter(|| baseline::direct(black_box(p.view()), h.view()))
            });
            group.bench_with_input(BenchmarkId::new("new", &label), &h, |b, h| {
                b.iter(|| correlate_valid_by(black_box(p.view()), h.view(), Method::Direct))
            });
        }
        group.finish();
    }
}

fn separable(c: &mut Criterion) {
    for size in [512, 2048] {
        let mut group = c.benchmark_group(format!("separable_{size}"));
        group.sample_size(10);
        for k in [7, 31] {
            let h = fspecial(&Kernel::Gaussian {
                hsize: (k, k),
                sigma: k as f64 / 6.0,
            })
            .expect("a Gaussian");
            // The split the library makes: the column of the largest entry, the row divided
            // by it (the centre, for a Gaussian).
            let centre = (k - 1) / 2;
            let v = h.column(centre).to_vec();
            let u: Vec<f64> = h
                .row(centre)
                .iter()
                .map(|x| x / h[(centre, centre)])
                .collect();
            let c = (k - 1) / 2;
            let p = pad(
                noise((size, size), 3).view(),
                (c, c),
                (c, c),
                Boundary::Replicate,
            );
            let label = format!("{k}x{k}");
            assert_eq!(
                correlate_valid_by(p.view(), h.view(), Method::Direct)
                    .as_slice()
                    .unwrap(),
                baseline::separable(p.view(), &v, &u),
                "the same bytes as the baseline"
            );
            group.bench_with_input(BenchmarkId::new("baseline", &label), &h, |b, _| {
                b.iter(|| baseline::separable(black_box(p.view()), &v, &u))
            });
            group.bench_with_input(BenchmarkId::new("new", &label), &h, |b, h| {
                b.iter(|| correlate_valid_by(black_box(p.view()), h.view(), Method::Direct))
            });
        }
        group.finish();
    }
}

/// Direct sum against the transform for random (full-rank) kernels of growing size.
fn crossover(c: &mut Criterion) {
    for size in [512, 2048] {
        let image = noise((size, size), 3);
        let mut group = c.benchmark_group(format!("crossover_{size}"));
        group.sample_size(10);
        for k in [15, 19, 23, 31] {
            let h = noise((k, k), 4) - 0.5;
            for (name, method) in [("direct", Method::Direct), ("fourier", Method::Fourier)] {
                group.bench_with_input(BenchmarkId::new(name, k), &h, |b, h| {
                    b.iter(|| correlate_valid_by(black_box(image.view()), h.view(), method))
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, direct, separable, crossover);
criterion_main!(benches);
