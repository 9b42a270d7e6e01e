//! Correlation by the discrete Fourier transform, tile by tile (overlap-save), for large
//! kernels that are not rank 1.
//!
//! The direct sum costs `mh · nh` multiply-adds per output; a tile's transform costs
//! `O(log(TM · TN))` per pixel whatever the kernel, so above a kernel size (measured in
//! `benches/filters.rs`, see [`worth_it`]) it is faster, as OpenCV's `filter2D` switches to a
//! DFT for large kernels.
//!
//! **Formula.** The valid correlation `out(i, j) = Σ_k Σ_l h(k, l) · p(i + k, j + l)` is cut
//! into tiles of `UM × UN` outputs (`UM = TM − mh + 1`, `UN = TN − nh + 1`); a tile reads the
//! `TM × TN` inputs from its first output's position, zero beyond the image. On a tile `x` the
//! correlation is the circular convolution `y = F⁻¹(F(x − c) ⊙ F g) / (TM · TN)` read from row
//! `mh − 1` and column `nh − 1` (those outputs never wrap around), plus `c · Σh`: `g` is the
//! kernel rotated by 180° at the origin, and `c` the tile's midrange `(min x + max x) / 2`,
//! subtracted so that the transform carries only the image's variation and not its mean (a
//! 0–255 photo's constant part is what made the error large before). Two tiles travel in one
//! complex transform, `z = (x₁ − c₁) + i (x₂ − c₂)`: `g` is real, so the real part of the
//! result is tile 1's and the imaginary part tile 2's, with no separation step. `F g` is
//! computed once, on its own.
//!
//! **Error bound** (`error_bound`, asserted by the tests). With `n = TM · TN`, `M` the
//! largest `|x − c|` over the tiles, `‖h‖₁ = Σ|h|` and `γ_k = k u / (1 − k u)` (`u = 2⁻⁵³`):
//! each transform of `n` points errs by at most `γ_F ‖z‖₁` in every entry, `γ_F = γ_{5 log₂ n}`
//! (the componentwise bound of a radix FFT: every stage adds one rounded complex multiply-add
//! whose coefficients have modulus 1; Higham, *Accuracy and Stability of Numerical
//! Algorithms*, §24.1), so the product of the spectra errs by `(2γ_F + γ₃) ‖z‖₁ ‖h‖₁` and the
//! inverse adds `γ_F ‖z‖₁ ‖h‖₁`: with `‖z‖₁ ≤ √2 n M`, every output is within
//! `(3γ_F + γ₅) √2 n M ‖h‖₁ + γ_{mh·nh+1} |c| ‖h‖₁` of the exact sum, and the direct sum within
//! `γ_{mh·nh} ‖h‖₁ max|p|` of it. This holds for any image magnitude and any kernel, and is a
//! worst case: measured errors are some 10⁻⁵ of it (a 0–255 image and `fspecial('log', 31, 5)`
//! at 4096², in the tests: within 2e-15 of the largest output; it was 9e-6 with one transform
//! of the whole image, the kernel in its imaginary part).
//!
//! **Determinism.** rustfft's scalar planner is used on purpose: its auto-detecting planner
//! picks AVX or SSE code by the CPU, and the rounding would then differ between machines; the
//! course's outputs are byte-identical everywhere. Tile pairs go over rayon's threads; each is
//! the same computation whatever thread runs it. A non-finite input makes its whole tile
//! non-finite (the direct sum keeps it to the outputs whose window holds it).

use rayon::prelude::*;

use super::convolve::Padded;
use super::direct;

/// Kernel taps (`mh · nh`) from which the transform may pay; [`worth_it`] also weighs the
/// image size. Measured with `cargo bench -p npar-ref --bench filters -- crossover` (see there).
const MIN_TAPS: usize = 225;

/// Whether correlating a `mp × np` image with a `mh × nh` kernel (not rank 1) is cheaper by
/// the transform than by the direct sum: the direct path costs `mo · no · mh · nh`
/// multiply-adds, the transform about [`FFT_COST`] per tile point and `log2` of the tile size.
pub fn worth_it((mp, np): (usize, usize), (mh, nh): (usize, usize)) -> bool {
    if mh * nh < MIN_TAPS {
        return false;
    }
    let (mo, no) = (mp + 1 - mh, np + 1 - nh);
    let tiles = Tiles::choose((mo, no), (mh, nh));
    let direct = (mo * no * mh * nh) as f64;
    direct > FFT_COST * tiles.cost()
}

/// The transform's cost per tile point and `log2` of the tile size relative to one direct
/// multiply-add, measured as for [`MIN_TAPS`].
const FFT_COST: f64 = 6.0;

/// Tile sides tried (powers of two, the transform's lengths).
const TILE_SIDES: [usize; 7] = [16, 32, 64, 128, 256, 512, 1024];

/// Tile points (`tm · tn`) up to which a pair's two complex buffers (32 bytes a point, 512 KiB)
/// stay in the core's L2 cache.
const CACHE_POINTS: usize = 16 * 1024;

/// The cost per point of a tile whose buffers do not stay in cache, relative to one whose do:
/// measured 1.1–1.3 ns per point and `log2` point up to 128 × 128, 2.1–2.9 ns from 192 × 192.
const OUT_OF_CACHE: f64 = 2.2;

/// A tiling of the output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Tiles {
    /// Tile rows and columns of inputs (the transform's size).
    tm: usize,
    tn: usize,
    /// Outputs per tile, `tm − mh + 1` by `tn − nh + 1`.
    um: usize,
    un: usize,
    /// Tiles down and across.
    down: usize,
    across: usize,
}

impl Tiles {
    /// The tiling of `mo × no` outputs for a `mh × nh` kernel that needs the fewest transform
    /// operations (tile pairs × points × log2 points, plus the per-point copies).
    fn choose((mo, no): (usize, usize), (mh, nh): (usize, usize)) -> Tiles {
        let side = |t: usize, k: usize, outputs: usize| {
            let u = t + 1 - k;
            (t, u, outputs.div_ceil(u))
        };
        // The listed sides that hold the kernel, and a power of two twice its size (for
        // kernels larger than the list).
        let sides = |k: usize| {
            let extra = (2 * k).next_power_of_two();
            TILE_SIDES
                .into_iter()
                .chain([extra])
                .filter(move |&t| t >= k.max(2))
        };
        let mut best: Option<Tiles> = None;
        for tm in sides(mh) {
            for tn in sides(nh) {
                let ((tm, um, down), (tn, un, across)) = (side(tm, mh, mo), side(tn, nh, no));
                let t = Tiles {
                    tm,
                    tn,
                    um,
                    un,
                    down,
                    across,
                };
                if best.is_none_or(|b| t.cost() < b.cost()) {
                    best = Some(t);
                }
            }
        }
        best.expect("a power of two above the kernel is always a candidate")
    }

    /// Operations of the transforms: tile pairs × `n · (log2 n + 4)`, `n = tm · tn`, and
    /// [`OUT_OF_CACHE`] times that when a pair's two buffers exceed [`CACHE_POINTS`].
    fn cost(&self) -> f64 {
        let n = self.tm * self.tn;
        let memory = if n > CACHE_POINTS { OUT_OF_CACHE } else { 1.0 };
        let n = n as f64;
        (self.down * self.across.div_ceil(2)) as f64 * n * (n.log2() + 4.0) * memory
    }
}

#[cfg(test)]
/// `γ_k = k u / (1 − k u)`, `u = 2⁻⁵³` (Higham's notation for `k` rounding errors).
fn gamma(k: f64) -> f64 {
    let ku = k * f64::EPSILON / 2.0;
    ku / (1.0 - ku)
}

#[cfg(test)]
/// The bound of the module documentation on `|fft − direct|` at every output, for tiles of
/// `n` points, a kernel of `taps` entries and `‖h‖₁ = h_l1`, an image whose values lie in
/// `[lo, hi]` (so `M ≤ (hi − lo) / 2` and `|c|, max|p| ≤ max(|lo|, |hi|)`).
pub fn error_bound(n: usize, taps: usize, h_l1: f64, (lo, hi): (f64, f64)) -> f64 {
    let (n, taps) = (n as f64, taps as f64);
    let spread = (hi - lo) / 2.0;
    let largest = lo.abs().max(hi.abs());
    let transform = (3.0 * gamma(5.0 * n.log2()) + gamma(5.0)) * 2f64.sqrt() * n * spread;
    (transform + (gamma(taps + 1.0) + gamma(taps)) * largest) * h_l1
}

#[cfg(test)]
/// The tile size [`correlate_padded`] uses for a `mp × np` padded image and a `mh × nh`
/// kernel, as `tm · tn` points (for [`error_bound`]).
pub fn tile_points((mp, np): (usize, usize), (mh, nh): (usize, usize)) -> usize {
    let t = Tiles::choose((mp + 1 - mh, np + 1 - nh), (mh, nh));
    t.tm * t.tn
}

/// `out(i, j) = Σ_k Σ_l h(k, l) · p(i + k, j + l)` over the valid positions of the padded
/// image `p` (`mp × np`) and the row-major `hs` (`mh × nh`, no larger), tile by tile (see the
/// module documentation); row-major `(mp − mh + 1) × (np − nh + 1)`.
pub fn correlate_padded(p: &Padded<'_>, hs: &[f64], (mh, nh): (usize, usize)) -> Vec<f64> {
    let (mp, np) = p.dim();
    let (mo, no) = (mp + 1 - mh, np + 1 - nh);
    let tiles = Tiles::choose((mo, no), (mh, nh));
    let plan = Plan::new(tiles, hs, (mh, nh));
    // A tile row of outputs per task, its pairs in turn with one set of buffers.
    let mut out = direct::output(mo * no);
    out.par_chunks_mut(tiles.um * no).enumerate().for_each_init(
        || Work::new(&plan),
        |work, (down, band)| {
            for first in (0..tiles.across).step_by(2) {
                plan.pair(work, p, down, first, band);
            }
        },
    );
    out
}

/// A tiling's transforms and the kernel's spectrum.
struct Plan {
    tiles: Tiles,
    mh: usize,
    nh: usize,
    /// `W_N^j` for the larger tile side `N`.
    twiddles: Twiddles,
    /// `F g` (real and imaginary planes), transposed and in bit-reversed order: the layout of
    /// a tile's spectrum after [`Plan::forward`].
    spectrum: (Vec<f64>, Vec<f64>),
    /// `Σ h`, summed in row-major order.
    sum: f64,
}

/// One thread's buffers for [`Plan::pair`]: a tile pair's real and imaginary planes, as
/// `tm × tn` and transposed.
struct Work {
    real: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
    tre: Vec<f64>,
    tim: Vec<f64>,
}

impl Work {
    fn new(plan: &Plan) -> Work {
        let n = plan.tiles.tm * plan.tiles.tn;
        Work {
            real: vec![0.0; n],
            re: vec![0.0; n],
            im: vec![0.0; n],
            tre: vec![0.0; n],
            tim: vec![0.0; n],
        }
    }
}

impl Plan {
    fn new(tiles: Tiles, hs: &[f64], (mh, nh): (usize, usize)) -> Plan {
        let tn = tiles.tn;
        let mut plan = Plan {
            tiles,
            mh,
            nh,
            twiddles: Twiddles::new(tiles.tm.max(tiles.tn)),
            spectrum: (Vec::new(), Vec::new()),
            sum: hs.iter().fold(0.0, |a, &x| a + x),
        };
        let mut work = Work::new(&plan);
        // g(k, l) = h(mh − 1 − k, nh − 1 − l).
        for k in 0..mh {
            for l in 0..nh {
                work.re[k * tn + l] = hs[(mh - 1 - k) * nh + (nh - 1 - l)];
            }
        }
        plan.forward(&mut work);
        plan.spectrum = (work.tre, work.tim);
        plan
    }

    /// The planes `re`, `im` (`tm × tn`) → their 2-D transform, transposed and in bit-reversed
    /// order, in `tre`, `tim`.
    fn forward(&self, work: &mut Work) {
        let Tiles { tm, tn, .. } = self.tiles;
        dif(&mut work.re, &mut work.im, tm, tn, &self.twiddles);
        transpose::transpose(&work.re, &mut work.tre, tn, tm);
        transpose::transpose(&work.im, &mut work.tim, tn, tm);
        dif(&mut work.tre, &mut work.tim, tn, tm, &self.twiddles);
    }

    /// `tre`, `tim` (a spectrum as [`Plan::forward`] leaves it) → the unnormalised inverse
    /// 2-D transform in `re`, `im`.
    fn inverse(&self, work: &mut Work) {
        let Tiles { tm, tn, .. } = self.tiles;
        dit_inverse(&mut work.tre, &mut work.tim, tn, tm, &self.twiddles);
        transpose::transpose(&work.tre, &mut work.re, tm, tn);
        transpose::transpose(&work.tim, &mut work.im, tm, tn);
        dit_inverse(&mut work.re, &mut work.im, tm, tn, &self.twiddles);
    }

    /// The outputs of tiles `first` and `first + 1` of the tile row `down` (the second may
    /// lie beyond the image), read from `p`, written into `band` (the tile row's outputs).
    fn pair(&self, work: &mut Work, p: &Padded<'_>, down: usize, first: usize, band: &mut [f64]) {
        let Tiles { tm, tn, um, un, .. } = self.tiles;
        let (mp, np) = p.dim();
        let (mo, no) = (mp + 1 - self.mh, np + 1 - self.nh);
        let i0 = down * um;
        let rows_out = um.min(mo - i0);
        let rows_in = (rows_out + self.mh - 1).min(mp - i0);
        work.re.fill(0.0);
        work.im.fill(0.0);
        let mut offsets = [0.0; 2];
        let mut widths = [0; 2];
        for t in 0..2 {
            let j0 = (first + t) * un;
            if j0 >= no {
                continue;
            }
            widths[t] = un.min(no - j0);
            let cols = j0..(j0 + tn).min(np);
            let block = &mut work.real[..rows_in * cols.len()];
            p.fill_block(i0, cols.clone(), block);
            let (lo, hi) = block
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            let c = (lo + hi) / 2.0;
            offsets[t] = c;
            let plane = if t == 0 { &mut work.re } else { &mut work.im };
            for (dst, row) in plane
                .chunks_exact_mut(tn)
                .zip(block.chunks_exact(cols.len()))
            {
                dst.iter_mut().zip(row).for_each(|(d, &x)| *d = x - c);
            }
        }
        self.forward(work);
        multiply(
            &mut work.tre,
            &mut work.tim,
            &self.spectrum.0,
            &self.spectrum.1,
        );
        self.inverse(work);
        let scale = 1.0 / (tm * tn) as f64;
        let (a, b) = (offsets[0] * self.sum, offsets[1] * self.sum);
        let j0 = first * un;
        for (r, row) in band.chunks_exact_mut(no).enumerate().take(rows_out) {
            let at = (r + self.mh - 1) * tn + self.nh - 1;
            let (one, two) = row[j0..j0 + widths[0] + widths[1]].split_at_mut(widths[0]);
            let (re, im) = (&work.re[at..], &work.im[at..]);
            one.iter_mut().zip(re).for_each(|(o, y)| *o = y * scale + a);
            two.iter_mut().zip(im).for_each(|(o, y)| *o = y * scale + b);
        }
    }
}

/// `W_N^j = exp(−2πi j / N)` for `j < N / 2`, `N` a power of two, computed by a fixed
/// sequence of IEEE operations (a Taylor series on the first octant, exact symmetries for the
/// rest; no libm), so that the same bits come out on every machine.
struct Twiddles {
    n: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Twiddles {
    fn new(n: usize) -> Twiddles {
        assert!(n.is_power_of_two(), "tile sides are powers of two");
        // θ_j = 2π j / N; for j ≤ N / 8 directly, the other octants by the exact symmetries
        // θ = π/2 − x, π/2 + x and π − x with 0 ≤ x ≤ π/4.
        let angle = |j: usize| j as f64 * (std::f64::consts::TAU / n as f64);
        let (re, im) = (0..n / 2)
            .map(|j| {
                let (c, s) = if 8 * j <= n {
                    cos_sin(angle(j))
                } else if 4 * j <= n {
                    let (c, s) = cos_sin(angle(n / 4 - j));
                    (s, c)
                } else if 8 * j <= 3 * n {
                    let (c, s) = cos_sin(angle(j - n / 4));
                    (-s, c)
                } else {
                    let (c, s) = cos_sin(angle(n / 2 - j));
                    (-c, s)
                };
                (c, -s)
            })
            .unzip();
        Twiddles { n, re, im }
    }
}

/// `(cos x, sin x)` for `0 ≤ x ≤ π/4` by their Taylor series to the term in `x²¹` (below
/// 10⁻²⁰), in Horner form: within an ulp or two.
fn cos_sin(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let (mut c, mut s) = (0.0, 0.0);
    // From the highest term down: c = Σ (−1)^k x^2k / (2k)!, s = x Σ (−1)^k x^2k / (2k + 1)!.
    for k in (0..=10).rev() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let (even, odd) = (factorial(2 * k), factorial(2 * k + 1));
        c = c * x2 + sign / even;
        s = s * x2 + sign / odd;
    }
    (c, s * x)
}

/// `k!` as an `f64` (exact up to 22!).
fn factorial(k: usize) -> f64 {
    (1..=k).fold(1.0, |f, i| f * i as f64)
}

/// In place, the transform along the first axis of the `len × width` planes `re`, `im`
/// (`len` a power of two): decimation in frequency, radix 2, natural order in, bit-reversed
/// order out. Each butterfly combines two whole rows, so the loop over the `width` columns is
/// what the compiler vectorises.
fn dif(re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles) {
    dispatch!(
        dif_rows,
        dif_avx2,
        (re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles)
    );
}

#[inline(always)]
fn dif_rows(re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles) {
    let mut l = len;
    while l >= 2 {
        let (h, step) = (l / 2, tw.n / l);
        for b in (0..len).step_by(l) {
            for i in 0..h {
                let (wr, wi) = (tw.re[i * step], tw.im[i * step]);
                let (a, c) = ((b + i) * width, (b + i + h) * width);
                let (re_a, re_c) = re.split_at_mut(c);
                let (im_a, im_c) = im.split_at_mut(c);
                let rows = re_a[a..a + width]
                    .iter_mut()
                    .zip(&mut im_a[a..a + width])
                    .zip(re_c[..width].iter_mut().zip(&mut im_c[..width]));
                for ((ar, ai), (cr, ci)) in rows {
                    let (dr, di) = (*ar - *cr, *ai - *ci);
                    *ar += *cr;
                    *ai += *ci;
                    *cr = dr * wr - di * wi;
                    *ci = dr * wi + di * wr;
                }
            }
        }
        l = h;
    }
}

/// The unnormalised inverse of [`dif`]: decimation in time with the conjugate twiddles,
/// bit-reversed order in, natural order out.
fn dit_inverse(re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles) {
    dispatch!(
        dit_rows,
        dit_avx2,
        (re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles)
    );
}

#[inline(always)]
fn dit_rows(re: &mut [f64], im: &mut [f64], len: usize, width: usize, tw: &Twiddles) {
    let mut l = 2;
    while l <= len {
        let (h, step) = (l / 2, tw.n / l);
        for b in (0..len).step_by(l) {
            for i in 0..h {
                let (wr, wi) = (tw.re[i * step], -tw.im[i * step]);
                let (a, c) = ((b + i) * width, (b + i + h) * width);
                let (re_a, re_c) = re.split_at_mut(c);
                let (im_a, im_c) = im.split_at_mut(c);
                let rows = re_a[a..a + width]
                    .iter_mut()
                    .zip(&mut im_a[a..a + width])
                    .zip(re_c[..width].iter_mut().zip(&mut im_c[..width]));
                for ((ar, ai), (cr, ci)) in rows {
                    let (tr, ti) = (*cr * wr - *ci * wi, *cr * wi + *ci * wr);
                    *cr = *ar - tr;
                    *ci = *ai - ti;
                    *ar += tr;
                    *ai += ti;
                }
            }
        }
        l *= 2;
    }
}

/// `(re + i im) ·= (gr + i gi)`, elementwise.
fn multiply(re: &mut [f64], im: &mut [f64], gr: &[f64], gi: &[f64]) {
    dispatch!(
        multiply_planes,
        multiply_avx2,
        (re: &mut [f64], im: &mut [f64], gr: &[f64], gi: &[f64])
    );
}

#[inline(always)]
fn multiply_planes(re: &mut [f64], im: &mut [f64], gr: &[f64], gi: &[f64]) {
    for ((r, i), (&a, &b)) in re.iter_mut().zip(im).zip(gr.iter().zip(gi)) {
        let (x, y) = (*r, *i);
        *r = x * a - y * b;
        *i = x * b + y * a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filters::convolve::Padded;
    use ndarray::{Array2, ArrayView2};

    /// The textbook sum.
    fn direct(p: ArrayView2<'_, f64>, h: ArrayView2<'_, f64>) -> Array2<f64> {
        let ((mp, np), (mh, nh)) = (p.dim(), h.dim());
        Array2::from_shape_fn((mp + 1 - mh, np + 1 - nh), |(i, j)| {
            let mut acc = 0.0;
            for k in 0..mh {
                for l in 0..nh {
                    acc += h[(k, l)] * p[(i + k, j + l)];
                }
            }
            acc
        })
    }

    fn noise(shape: (usize, usize), seed: u64) -> Array2<f64> {
        let mut s = seed;
        Array2::from_shape_simple_fn(shape, || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
    }

    fn by_fft(p: ArrayView2<'_, f64>, h: ArrayView2<'_, f64>) -> Array2<f64> {
        let ((mp, np), (mh, nh)) = (p.dim(), h.dim());
        let hs: Vec<f64> = h.iter().copied().collect();
        let out = correlate_padded(&Padded::unpadded(p), &hs, (mh, nh));
        Array2::from_shape_vec((mp + 1 - mh, np + 1 - nh), out).unwrap()
    }

    /// The largest `|a − b|` and the largest `|b|`.
    fn worst(a: &Array2<f64>, b: &Array2<f64>) -> (f64, f64) {
        assert_eq!(a.dim(), b.dim());
        a.iter().zip(b).fold((0.0f64, 0.0f64), |(d, m), (x, y)| {
            (d.max((x - y).abs()), m.max(y.abs()))
        })
    }

    #[test]
    fn equals_the_direct_sum_within_the_bound_at_any_magnitude() {
        // Odd, even and prime sizes, several tiles and one, kernels up to the image; values
        // around 0 and a photo's 0–255 with an offset of 1e6 (the midrange carries it).
        for &((mp, np), (mh, nh)) in &[
            ((64, 48), (15, 15)),
            ((37, 23), (9, 12)),
            ((31, 29), (31, 29)),
            ((7, 13), (3, 8)),
            ((50, 1), (11, 1)),
            ((300, 317), (25, 19)),
        ] {
            for (scale, offset) in [(1.0, 0.0), (255.0, 127.5), (255.0, 1e6)] {
                let p = noise((mp, np), 1) * scale + offset;
                let h = noise((mh, nh), 2);
                let (got, want) = (by_fft(p.view(), h.view()), direct(p.view(), h.view()));
                let (diff, largest) = worst(&got, &want);
                let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let h_l1 = h.iter().map(|x| x.abs()).sum();
                let n = tile_points((mp, np), (mh, nh));
                let bound = error_bound(n, mh * nh, h_l1, (lo, hi));
                assert!(
                    diff <= bound,
                    "{mp}×{np} * {mh}×{nh}: {diff:e} above the bound {bound:e}"
                );
                // What the bound does not say: measured, some 1e-15 of the largest output.
                assert!(
                    diff <= 1e-13 * largest,
                    "{mp}×{np} * {mh}×{nh}, {scale} + {offset}: {diff:e} of {largest:e}"
                );
            }
        }
    }

    #[test]
    fn tilings_cover_the_output_and_hold_the_kernel() {
        for (out, kernel) in [
            ((482, 482), (31, 31)),
            ((4096, 4096), (15, 15)),
            ((10, 3000), (5, 40)),
        ] {
            let t = Tiles::choose(out, kernel);
            assert_eq!((t.um, t.un), (t.tm + 1 - kernel.0, t.tn + 1 - kernel.1));
            assert!(
                t.um * t.down >= out.0 && t.um * (t.down - 1) < out.0,
                "{t:?}"
            );
            assert!(
                t.un * t.across >= out.1 && t.un * (t.across - 1) < out.1,
                "{t:?}"
            );
        }
        // A kernel larger than every listed side still gets a tile.
        let t = Tiles::choose((10, 10), (1100, 3));
        assert_eq!(t.tm, 4096);
    }

    #[test]
    fn small_kernels_stay_direct_and_large_ones_on_large_images_switch() {
        assert!(!worth_it((2048, 2048), (5, 5)));
        assert!(!worth_it((1024, 1024), (13, 13)));
        assert!(worth_it((2048, 2048), (31, 31)));
        assert!(worth_it((542, 542), (31, 31)));
        assert!(!worth_it((40, 40), (31, 31)));
    }
}
