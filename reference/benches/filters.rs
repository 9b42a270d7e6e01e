//! `imfilter` speed on a 512×512 image, 'symmetric' boundary, with 5×5 and 15×15 random
//! (direct path) and Gaussian (separable path) kernels, against the unoptimised textbook loop
//! (`baseline/*`) run in the same process; and the crossover of the direct sum and the
//! discrete Fourier transform for kernels that are not rank 1 (`crossover_<size>/direct|fourier/<k>`),
//! which sets `filters::fft`'s rule; and a 15×15 kernel on 2048² (`imfilter_2048`), the size
//! compared with OpenCV's `filter2D`.
//!
//! `cargo bench -p npar-ref --bench filters -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ndarray::{Array2, ArrayView2};
use npar_ref::filters::{
    correlate_valid_by, fspecial, imfilter, pad, Boundary, ImfilterOptions, Kernel, Method,
};
use std::hint::black_box;

const SIZE: usize = 512;

/// Deterministic values in [0, 1) (a 64-bit LCG).
fn noise(shape: (usize, usize), seed: u64) -> Array2<f64> {
    let mut state = seed;
    Array2::from_shape_simple_fn(shape, || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    })
}

/// The unoptimised direct loop (the first version of `imfilter`'s 'same' correlation):
/// pad, then an indexed quadruple loop.
fn baseline(a: ArrayView2<'_, f64>, h: ArrayView2<'_, f64>, boundary: Boundary) -> Array2<f64> {
    let (mh, nh) = h.dim();
    let c = ((mh - 1) / 2, (nh - 1) / 2);
    let p = pad(a, c, (mh - 1 - c.0, nh - 1 - c.1), boundary);
    let mut out = Array2::zeros(a.dim());
    for ((i, j), v) in out.indexed_iter_mut() {
        let mut acc = 0.0;
        for k in 0..mh {
            for l in 0..nh {
                acc += h[(k, l)] * p[(i + k, j + l)];
            }
        }
        *v = acc;
    }
    out
}

fn bench(c: &mut Criterion) {
    let image = noise((SIZE, SIZE), 1);
    let opts = ImfilterOptions {
        boundary: Boundary::Symmetric,
        ..Default::default()
    };
    let mut group = c.benchmark_group("imfilter_512");
    group.sample_size(10);
    for n in [5, 15] {
        let random = noise((n, n), 2) - 0.5;
        let gaussian = fspecial(&Kernel::Gaussian {
            hsize: (n, n),
            sigma: n as f64 / 6.0,
        })
        .expect("valid gaussian");
        let label = format!("{n}x{n}");
        group.bench_with_input(BenchmarkId::new("random", &label), &random, |b, h| {
            b.iter(|| imfilter(black_box(image.view()), h.view(), &opts))
        });
        group.bench_with_input(BenchmarkId::new("gaussian", &label), &gaussian, |b, h| {
            b.iter(|| imfilter(black_box(image.view()), h.view(), &opts))
        });
        group.bench_with_input(BenchmarkId::new("baseline", &label), &random, |b, h| {
            b.iter(|| baseline(black_box(image.view()), h.view(), Boundary::Symmetric))
        });
    }
    group.finish();
}

/// Direct sum against the transform for random (full-rank) kernels of growing size.
fn crossover(c: &mut Criterion) {
    for size in [256, 1024] {
        let image = noise((size, size), 3);
        let mut group = c.benchmark_group(format!("crossover_{size}"));
        group.sample_size(10);
        for k in [5, 7, 9, 11, 15, 21] {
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

/// A 15×15 full-rank kernel on a 2048² image, 'replicate' boundary: the case issue 20 measured
/// against OpenCV's `filter2D` (which switches to a DFT for large kernels), whose figure the
/// README records beside this one.
fn large(c: &mut Criterion) {
    let image = noise((2048, 2048), 5);
    let h = noise((15, 15), 6) - 0.5;
    let opts = ImfilterOptions {
        boundary: Boundary::Replicate,
        ..Default::default()
    };
    let mut group = c.benchmark_group("imfilter_2048");
    group.sample_size(10);
    group.bench_function("random/15x15", |b| {
        b.iter(|| imfilter(black_box(image.view()), h.view(), &opts))
    });
    group.bench_function("direct/15x15", |b| {
        b.iter(|| correlate_valid_by(black_box(image.view()), h.view(), Method::Direct))
    });
    group.finish();
}

criterion_group!(benches, bench, crossover, large);
criterion_main!(benches);
