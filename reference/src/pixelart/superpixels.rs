//! Superpixels for pixel art: one step of the modified SLIC of Gerstner et al. 2012 (§4.2).
//!
//! Each output pixel s of an out_w × out_h grid owns a superpixel with a position p_s (input
//! pixels, x = column, y = row, pixel centres at +0.5) and a mean colour m_s. One step
//! ([`Superpixels::step`]):
//!
//! 1. **Assignment** (SLIC, Achanta et al. 2012, §3.1, with the paper's Eq. 1): every input
//!    pixel i within `range` = √(M/N) px (in x and in y) of a superpixel s is given to the s that
//!    minimises d(i, s) = d_c + m·√(N/M)·d_p, where d_c = ‖Lab_i − c_s‖ is the distance to the
//!    *palette colour c_s the superpixel is currently drawn with*, d_p = ‖xy_i − p_s‖, N the
//!    number of output pixels and M of input pixels. Ties go to the superpixel of lower index
//!    (row-major); a pixel no window covers goes to the superpixel of its starting cell.
//! 2. **Update**: p_s and m_s become the mean position and colour of the pixels assigned to s;
//!    P(p_s) is the fraction of input pixels it holds. An empty superpixel keeps its position
//!    and takes the colour of the input pixel at its cell's corner.
//! 3. **Laplacian smoothing** of positions: p_s moves `smooth_position` (0.4) of the way to
//!    the mean of its 4-neighbours on the output grid, not across the grid's border (x is not
//!    smoothed in the first and last columns, y in the first and last rows).
//! 4. **Bilateral filter** of the colours on the output grid: m_s becomes the mean of its 3×3
//!    neighbours m_t weighted by G(‖m_s − m_t‖, σ_c)·G(‖s − t‖, σ_p), G(d, σ) = exp(−d²/2σ²).
//!
//! The photo's colours are kept as three `f32` planes: distances of step 1 are computed in
//! single precision (vectorised, SLIC's per-superpixel scan of its window over a per-pixel best
//! distance), the sums of step 2 in double precision, per band of input rows in parallel and
//! added in band order. Every step is a pure function of the previous state: the result is the
//! same on any number of threads.
//!
//! References: T. Gerstner, D. DeCarlo, M. Alexa, A. Finkelstein, Y. Gingold, A. Nealen,
//! "Pixelated Image Abstraction", NPAR 2012, §4.2 and Eq. 1; R. Achanta et al., "SLIC
//! Superpixels Compared to State-of-the-Art Superpixel Methods", IEEE TPAMI 34(11), 2012,
//! Algorithm 1; constants (smoothing 0.4, σ = 0.87) from the authors' implementation
//! (github.com/timgerst/pix).

use rayon::prelude::*;

use super::lab::{cell_of, Color};

/// Input rows assigned together by one thread in [`Superpixels::step`].
const BAND: usize = 16;

/// The state of the superpixels between steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Superpixels {
    /// Output width (superpixels per row).
    pub out_w: usize,
    /// Output height (superpixel rows).
    pub out_h: usize,
    /// Position `(x, y)` of superpixel `s = row · out_w + col`, input pixels.
    pub position: Vec<[f64; 2]>,
    /// Mean colour m_s after smoothing.
    pub color: Vec<Color>,
    /// P(p_s): the fraction of input pixels assigned to s (sums to 1).
    pub weight: Vec<f64>,
    /// Input width W.
    pub width: usize,
    /// Input height H.
    pub height: usize,
    /// The superpixel each input pixel is assigned to, row-major `(H, W)`.
    pub labels: Vec<u32>,
    /// The superpixel of each input pixel's starting cell, for pixels no window reaches.
    home: Vec<u32>,
    /// The image as three `f32` planes (L, a, b), row-major `(H, W)` each.
    planes: [Vec<f32>; 3],
}

/// The constants of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlicOptions {
    /// Compactness m of Eq. 1 (default 45).
    pub m: f64,
    /// Laplacian smoothing factor of positions (default 0.4).
    pub smooth_position: f64,
    /// σ_c of the bilateral filter, Lab units (default 0.87).
    pub sigma_color: f64,
    /// σ_p of the bilateral filter, output pixels (default 0.87).
    pub sigma_position: f64,
}

impl Superpixels {
    /// Superpixels at the centres of an `out_w × out_h` grid over `image` (`W × H` colours,
    /// row-major), each holding the input pixels of its cell ([`cell_of`]), with their mean
    /// colours (smoothed as in step 4). `out_w ≤ W`, `out_h ≤ H`, both ≥ 1 and
    /// `image.len() = W·H` (checked by the caller).
    pub fn new(
        image: &[Color],
        (w, h): (usize, usize),
        (out_w, out_h): (usize, usize),
        opts: &SlicOptions,
    ) -> Self {
        let position = (0..out_h * out_w)
            .map(|s| {
                let (gy, gx) = (s / out_w, s % out_w);
                [
                    (gx as f64 + 0.5) * w as f64 / out_w as f64,
                    (gy as f64 + 0.5) * h as f64 / out_h as f64,
                ]
            })
            .collect();
        let columns: Vec<usize> = (0..w).map(|x| cell_of(x, w, out_w)).collect();
        let labels: Vec<u32> = (0..h)
            .flat_map(|y| {
                let row = cell_of(y, h, out_h) * out_w;
                columns.iter().map(move |&gx| (row + gx) as u32)
            })
            .collect();
        let mut sp = Self {
            out_w,
            out_h,
            position,
            color: vec![[0.0; 3]; out_w * out_h],
            weight: vec![0.0; out_w * out_h],
            width: w,
            height: h,
            home: labels.clone(),
            labels,
            planes: [0, 1, 2].map(|k| image.iter().map(|c| c[k] as f32).collect()),
        };
        let sums = sp
            .labels
            .par_chunks(BAND * w)
            .enumerate()
            .map(|(band, labels)| BandSums::of(labels, &sp.planes, band * BAND, w))
            .collect();
        sp.update_means(sums, opts);
        sp
    }

    /// Half-width of the search window: √(M/N) = √((W/out_w)·(H/out_h)) input pixels, the
    /// SLIC grid interval S.
    pub fn range(&self) -> f64 {
        let (h, w) = (self.height, self.width);
        ((w as f64 / self.out_w as f64) * (h as f64 / self.out_h as f64)).sqrt()
    }

    /// One step of modified SLIC (assignment, update, smoothing; see the module docs), with
    /// `drawn[s]` the palette colour c_s superpixel s is currently drawn with.
    pub fn step(&mut self, drawn: &[Color], opts: &SlicOptions) {
        let sums = self.assign(drawn, opts.m);
        self.update_means(sums, opts);
    }

    /// Step 1: every input pixel to the superpixel minimising Eq. 1, and the sums of step 2
    /// per band. Within each band of [`BAND`] input rows (bands run in parallel) superpixels
    /// are visited in index order over the pixels of their window and take a pixel only with
    /// a strictly smaller distance, so ties go to the lower index whatever the number of
    /// threads. Distances are computed in `f32` ([`nearer`]).
    fn assign(&mut self, drawn: &[Color], m: f64) -> Vec<BandSums> {
        let (h, w) = (self.height, self.width);
        let range = self.range();
        let spatial = (m / range) as f32;
        // The pixels whose centre c + 0.5 lies within `range` of p: [lo, hi], clipped.
        let span = |p: f64, n: usize| {
            let lo = (p - range - 0.5).ceil().max(0.0);
            let hi = (p + range - 0.5).floor().min(n as f64 - 1.0);
            // Whole numbers in [0, n − 1] when lo ≤ hi.
            (lo <= hi).then_some((lo as usize, hi as usize))
        };
        let windows: Vec<Option<[usize; 4]>> = self
            .position
            .iter()
            .map(|&[px, py]| match (span(px, w), span(py, h)) {
                (Some((x0, x1)), Some((y0, y1))) => Some([x0, x1, y0, y1]),
                _ => None,
            })
            .collect();
        let mut bands: Vec<Vec<usize>> = vec![Vec::new(); h.div_ceil(BAND)];
        for (s, win) in windows.iter().enumerate() {
            if let Some([_, _, y0, y1]) = *win {
                for band in &mut bands[y0 / BAND..y1 / BAND + 1] {
                    band.push(s);
                }
            }
        }
        let (position, planes, home) = (&self.position, &self.planes, &self.home);
        self.labels
            .par_chunks_mut(BAND * w)
            .zip(bands.par_iter())
            .enumerate()
            .map(|(band, (labels, members))| {
                let first_row = band * BAND;
                let last_row = first_row + labels.len() / w; // exclusive
                labels.copy_from_slice(&home[first_row * w..][..labels.len()]);
                let mut best = vec![f32::INFINITY; labels.len()];
                let mut dx2: Vec<f32> = Vec::new();
                for &s in members {
                    let Some([x0, x1, y0, y1]) = windows[s] else {
                        continue;
                    };
                    let [px, py] = position[s];
                    let c = drawn[s].map(|v| v as f32);
                    dx2.clear();
                    dx2.extend((x0..x1 + 1).map(|x| (x as f64 + 0.5 - px).powi(2) as f32));
                    for y in y0.max(first_row)..(y1 + 1).min(last_row) {
                        let dy2 = (y as f64 + 0.5 - py).powi(2) as f32;
                        let (i, j) = (y * w + x0, (y - first_row) * w + x0);
                        let n = dx2.len();
                        nearer(
                            planes.each_ref().map(|p| &p[i..i + n]),
                            c,
                            (&dx2, dy2, spatial),
                            s as u32,
                            (&mut best[j..j + n], &mut labels[j..j + n]),
                        );
                    }
                }
                BandSums::of(labels, planes, first_row, w)
            })
            .collect()
    }

    /// Steps 2–4 from the sums of step 2 per band (added in band order): means, P(p_s),
    /// position smoothing, bilateral colour filter.
    fn update_means(&mut self, bands: Vec<BandSums>, opts: &SlicOptions) {
        let (h, w) = (self.height, self.width);
        let n = self.out_w * self.out_h;
        let mut sums = vec![[0.0f64; 5]; n];
        let mut counts = vec![0usize; n];
        for band in bands {
            for (i, (part, count)) in band.sums.iter().zip(&band.counts).enumerate() {
                let acc = &mut sums[band.first + i];
                for k in 0..5 {
                    acc[k] += part[k];
                }
                counts[band.first + i] += count;
            }
        }
        let total = (h * w) as f64;
        for s in 0..n {
            let c = counts[s];
            self.weight[s] = c as f64 / total;
            if c == 0 {
                let (gy, gx) = (s / self.out_w, s % self.out_w);
                let (y, x) = (gy * h / self.out_h, gx * w / self.out_w);
                self.color[s] = self.planes.each_ref().map(|p| p[y * w + x] as f64);
            } else {
                let a = sums[s].map(|v| v / c as f64);
                self.color[s] = [a[0], a[1], a[2]];
                self.position[s] = [a[3], a[4]];
            }
        }
        self.smooth_positions(opts.smooth_position);
        self.smooth_colors(opts.sigma_color, opts.sigma_position);
    }

    /// Step 3: Laplacian smoothing of positions over the 4-neighbours.
    fn smooth_positions(&mut self, factor: f64) {
        let (ow, oh) = (self.out_w, self.out_h);
        let old = self.position.clone();
        for gy in 0..oh {
            for gx in 0..ow {
                let neighbours = [
                    (gx > 0).then(|| gy * ow + gx - 1),
                    (gx + 1 < ow).then(|| gy * ow + gx + 1),
                    (gy > 0).then(|| (gy - 1) * ow + gx),
                    (gy + 1 < oh).then(|| (gy + 1) * ow + gx),
                ];
                let (mut sum, mut count) = ([0.0, 0.0], 0.0);
                for t in neighbours.into_iter().flatten() {
                    sum[0] += old[t][0];
                    sum[1] += old[t][1];
                    count += 1.0;
                }
                if count == 0.0 {
                    continue;
                }
                let s = gy * ow + gx;
                if gx > 0 && gx + 1 < ow {
                    self.position[s][0] = (1.0 - factor) * old[s][0] + factor * sum[0] / count;
                }
                if gy > 0 && gy + 1 < oh {
                    self.position[s][1] = (1.0 - factor) * old[s][1] + factor * sum[1] / count;
                }
            }
        }
    }

    /// Step 4: 3×3 bilateral filter of the colours on the output grid. G is symmetric, so the
    /// colour weight of each pair of neighbours is computed once (for the edges from s to its
    /// neighbours after it in raster order, [`AFTER`]) and the spatial weights once for
    /// ‖s − t‖² = 0, 1, 2.
    fn smooth_colors(&mut self, sigma_color: f64, sigma_position: f64) {
        let (ow, oh) = (self.out_w, self.out_h);
        let gauss = |d2: f64, sigma: f64| {
            let x = -d2 / (2.0 * sigma * sigma);
            // exp(x) is 0 below ln(2⁻¹⁰⁷⁵) ≈ −745.13; libm's underflow path is slow.
            if x < -746.0 {
                0.0
            } else {
                x.exp()
            }
        };
        let spatial = [0.0, 1.0, 2.0].map(|d2| gauss(d2, sigma_position));
        let old = &self.color;
        let edges: Vec<[f64; 4]> = (0..ow * oh)
            .into_par_iter()
            .map(|s| {
                let (gy, gx) = (s / ow, s % ow);
                AFTER.map(|(dy, dx)| {
                    let (ny, nx) = (gy + dy, (gx + dx).wrapping_sub(1));
                    if ny < oh && nx < ow {
                        gauss(squared_distance(old[s], old[ny * ow + nx]), sigma_color)
                    } else {
                        0.0
                    }
                })
            })
            .collect();
        let smoothed: Vec<Color> = (0..ow * oh)
            .into_par_iter()
            .map(|s| {
                let (gy, gx) = (s / ow, s % ow);
                let (mut sum, mut weight) = ([0.0; 3], 0.0);
                for ny in gy.saturating_sub(1)..(gy + 2).min(oh) {
                    for nx in gx.saturating_sub(1)..(gx + 2).min(ow) {
                        let t = ny * ow + nx;
                        // (dy, dx + 1) from s to t, or from t to s, is in AFTER; else t = s.
                        let colour = if t > s {
                            edges[s][after_index((ny - gy, nx + 1 - gx))]
                        } else if t < s {
                            edges[t][after_index((gy - ny, gx + 1 - nx))]
                        } else {
                            1.0
                        };
                        let dp2 = nx.abs_diff(gx) + ny.abs_diff(gy);
                        let wt = colour * spatial[dp2];
                        let cn = old[t];
                        for k in 0..3 {
                            sum[k] += wt * cn[k];
                        }
                        weight += wt;
                    }
                }
                // The centre's own weight is 1, so weight ≥ 1.
                sum.map(|v| v / weight)
            })
            .collect();
        self.color = smoothed;
    }
}

/// The neighbours t of s after it in raster order, as (dy, dx + 1): right, below-left, below,
/// below-right.
const AFTER: [(usize, usize); 4] = [(0, 2), (1, 0), (1, 1), (1, 2)];

/// The index in [`AFTER`] of an offset (dy, dx + 1) that is in it.
fn after_index(offset: (usize, usize)) -> usize {
    match offset {
        (0, _) => 0,
        (_, dx1) => 1 + dx1,
    }
}

/// ‖c1 − c2‖².
fn squared_distance(c1: Color, c2: Color) -> f64 {
    (c1[0] - c2[0]).powi(2) + (c1[1] - c2[1]).powi(2) + (c1[2] - c2[2]).powi(2)
}

/// The sums of step 2 over the pixels of one band of input rows: for the superpixels
/// `first..first + counts.len()` (those the band's pixels are assigned to), the sums of L, a,
/// b, x + 0.5 and y + 0.5 over their pixels (row by row, each row's run of pixels of one
/// superpixel summed first), and their pixel counts.
struct BandSums {
    first: usize,
    sums: Vec<[f64; 5]>,
    counts: Vec<usize>,
}

impl BandSums {
    /// Of whole rows `first_row..` of width `w`, assigned `labels`, colours in `planes` (all
    /// rows).
    fn of(labels: &[u32], planes: &[Vec<f32>; 3], first_row: usize, w: usize) -> Self {
        let first = labels.iter().copied().min().unwrap_or(0) as usize;
        let last = labels.iter().copied().max().unwrap_or(0) as usize;
        let mut sums = vec![[0.0; 5]; last + 1 - first];
        let mut counts = vec![0; last + 1 - first];
        for (y, labels) in (first_row..).zip(labels.chunks(w)) {
            let yc = y as f64 + 0.5;
            // Runs of one label: colours summed over the run, positions in closed form (sums
            // of half-integers, exact).
            let mut x0 = 0;
            for run in labels.chunk_by(|p, q| p == q) {
                let (x1, i) = (x0 + run.len(), run[0] as usize - first);
                let [l, a, b] = planes.each_ref().map(|p| &p[y * w + x0..y * w + x1]);
                let mut run_sum = [0.0f64; 3];
                for ((&l, &a), &b) in l.iter().zip(a).zip(b) {
                    run_sum[0] += l as f64;
                    run_sum[1] += a as f64;
                    run_sum[2] += b as f64;
                }
                let acc = &mut sums[i];
                for k in 0..3 {
                    acc[k] += run_sum[k];
                }
                acc[3] += ((x0 + x1) * run.len()) as f64 / 2.0;
                acc[4] += yc * run.len() as f64;
                counts[i] += run.len();
                x0 = x1;
            }
        }
        Self {
            first,
            sums,
            counts,
        }
    }
}

/// One row of a superpixel's window in the assignment (Eq. 1, in `f32`): pixel j, of colour
/// `(lab[0][j], lab[1][j], lab[2][j])`, is at distance d_j = ‖lab_j − c‖ + spatial·√(dx2_j + dy2)
/// from the superpixel `s` of drawn colour `c`, and goes to `s` (`labels[j] = s`, `best[j] = d_j`)
/// when d_j < best[j]. All slices are at least as long as `dx2`.
fn nearer(
    lab: [&[f32]; 3],
    c: [f32; 3],
    (dx2, dy2, spatial): (&[f32], f32, f32),
    s: u32,
    (best, labels): (&mut [f32], &mut [u32]),
) {
    let n = dx2.len();
    let (l, a, b) = (&lab[0][..n], &lab[1][..n], &lab[2][..n]);
    let (best, labels) = (&mut best[..n], &mut labels[..n]);
    // Branch-free, over slices of one length, so that the loop vectorises.
    for j in 0..n {
        let (dl, da, db) = (l[j] - c[0], a[j] - c[1], b[j] - c[2]);
        let d = (dl * dl + da * da + db * db).sqrt() + spatial * (dx2[j] + dy2).sqrt();
        let mask = ((d < best[j]) as u32).wrapping_neg();
        best[j] = f32::from_bits(d.to_bits() & mask | best[j].to_bits() & !mask);
        labels[j] = s & mask | labels[j] & !mask;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPTS: SlicOptions = SlicOptions {
        m: 45.0,
        smooth_position: 0.4,
        sigma_color: 0.87,
        sigma_position: 0.87,
    };

    /// A 4×8 image, left half black (L = 0), right half L = 100, cut between columns 3 and 4.
    fn halves() -> Vec<Color> {
        (0..32)
            .map(|i| [if i % 8 >= 4 { 100.0 } else { 0.0 }, 0.0, 0.0])
            .collect()
    }

    #[test]
    fn starting_grid_holds_each_cell() {
        let img = halves();
        let sp = Superpixels::new(&img, (8, 4), (2, 1), &OPTS);
        // Two 4×4 cells: centres (2, 2) and (6, 2); their colours L = 0 and 100.
        assert_eq!(sp.position, vec![[2.0, 2.0], [6.0, 2.0]]);
        assert_eq!(sp.color[0][0], 0.0);
        assert_eq!(sp.color[1][0], 100.0);
        assert_eq!(sp.weight, vec![0.5, 0.5]);
        assert_eq!(sp.range(), 4.0);
    }

    #[test]
    fn colour_term_moves_pixels_to_the_superpixel_drawn_like_them() {
        let img = halves();
        let mut sp = Superpixels::new(&img, (8, 4), (2, 1), &OPTS);
        // Drawn the other way round with m = 0, every pixel within reach of both goes to the
        // superpixel drawn in its colour: columns 2..=5 are in both windows (|dx| ≤ 4).
        let m0 = SlicOptions { m: 0.0, ..OPTS };
        sp.step(&[[100.0, 0.0, 0.0], [0.0, 0.0, 0.0]], &m0);
        assert_eq!(sp.labels[..8], [0, 0, 1, 1, 0, 0, 1, 1]);
        // Drawn with their own colours and m = 45, the cells stay as they are.
        let mut sp = Superpixels::new(&img, (8, 4), (2, 1), &OPTS);
        sp.step(&[[0.0; 3], [100.0, 0.0, 0.0]], &OPTS);
        assert_eq!(sp.labels[..8], [0, 0, 0, 0, 1, 1, 1, 1]);
    }

    #[test]
    fn laplacian_smoothing_keeps_the_border_fixed() {
        let img = vec![[0.0; 3]; 81];
        let mut sp = Superpixels::new(&img, (9, 9), (3, 3), &OPTS);
        sp.position[4] = [6.0, 6.0];
        sp.smooth_positions(0.4);
        // Centre moves 0.4 of the way to its neighbours' mean (4.5, 4.5): 6 − 0.4·1.5 = 5.4.
        assert!((sp.position[4][0] - 5.4).abs() < 1e-12);
        assert!((sp.position[4][1] - 5.4).abs() < 1e-12);
        // Corner (0,0) stays; edge (1,0) moves only in x (to its neighbours' mean x).
        assert_eq!(sp.position[0], [1.5, 1.5]);
        assert_eq!(sp.position[1][1], 1.5);
    }

    #[test]
    fn nearer_is_eq_1_with_strict_improvement() {
        // Superpixel 7 drawn L = 50 at spatial weight 2 over three pixels with dy² = 0:
        // pixel 0: L 53, a 4, dx² 0 → d = 5 + 0 = 5, beats 6;
        // pixel 1: L 50, dx² 9 → d = 0 + 2·3 = 6, does not beat 6 (ties keep the old label);
        // pixel 2: L 50, b 12, dx² 16 → d = 12 + 8 = 20, does not beat 19.
        let lab: [&[f32]; 3] = [&[53.0, 50.0, 50.0], &[4.0, 0.0, 0.0], &[0.0, 0.0, 12.0]];
        let mut best = [6.0, 6.0, 19.0];
        let mut labels = [1, 1, 1];
        let straightforward: Vec<f64> = (0..3)
            .map(|j| {
                let c = [lab[0][j] as f64, lab[1][j] as f64, lab[2][j] as f64];
                let dx2 = [0.0, 9.0, 16.0][j];
                super::super::lab::delta_e(c, [50.0, 0.0, 0.0]) + 2.0 * f64::sqrt(dx2)
            })
            .collect();
        assert_eq!(straightforward, [5.0, 6.0, 20.0]);
        nearer(
            lab,
            [50.0, 0.0, 0.0],
            (&[0.0, 9.0, 16.0], 0.0, 2.0),
            7,
            (&mut best, &mut labels),
        );
        assert_eq!(best, [5.0, 6.0, 19.0]);
        assert_eq!(labels, [7, 1, 1]);
    }

    #[test]
    fn band_sums_are_the_sums_over_each_label() {
        // Two rows of width 4 starting at row 2: labels 5 5 6 5 / 6 6 6 5, L = 1..8.
        let labels = [5, 5, 6, 5, 6, 6, 6, 5];
        let l: Vec<f32> = (0..16).map(|i| i as f32 - 7.0).collect(); // rows 2, 3: L = 1..8
        let planes = [l, vec![0.0; 16], vec![2.0; 16]];
        let sums = BandSums::of(&labels, &planes, 2, 4);
        assert_eq!(sums.first, 5);
        assert_eq!(sums.counts, [4, 4]);
        // Label 5: pixels (0,2) (1,2) (3,2) (3,3): L 1 + 2 + 4 + 8, x + 0.5: 0.5 + 1.5 + 3.5 + 3.5,
        // y + 0.5: 2.5·3 + 3.5.
        assert_eq!(sums.sums[0], [15.0, 0.0, 8.0, 9.0, 11.0]);
        // Label 6: (2,2) (0,3) (1,3) (2,3): L 3 + 5 + 6 + 7, x: 2.5 + 0.5 + 1.5 + 2.5, y: 2.5 + 3.5·3.
        assert_eq!(sums.sums[1], [21.0, 0.0, 8.0, 7.0, 13.0]);
    }

    #[test]
    fn bilateral_filter_equals_the_straightforward_sum() {
        // A 3×2 grid of colours; the filter with every weight computed from its definition.
        let colors: Vec<Color> = vec![
            [50.0, 0.0, 0.0],
            [50.5, 0.3, 0.0],
            [52.0, 0.0, -1.0],
            [49.0, 1.0, 0.5],
            [80.0, 0.0, 0.0],
            [50.2, -0.4, 0.1],
        ];
        let img = vec![[0.0; 3]; 6];
        let mut sp = Superpixels::new(&img, (3, 2), (3, 2), &OPTS);
        sp.color = colors.clone();
        sp.smooth_colors(0.87, 0.87);
        let g = |d2: f64| (-d2 / (2.0 * 0.87 * 0.87)).exp();
        for s in 0..6 {
            let (gy, gx) = ((s / 3) as f64, (s % 3) as f64);
            let (mut sum, mut weight) = ([0.0; 3], 0.0);
            for t in 0..6 {
                let (ty, tx) = ((t / 3) as f64, (t % 3) as f64);
                if (ty - gy).abs() > 1.0 || (tx - gx).abs() > 1.0 {
                    continue;
                }
                let dc = super::super::lab::delta_e(colors[s], colors[t]);
                let wt = g(dc * dc) * g((tx - gx).powi(2) + (ty - gy).powi(2));
                for k in 0..3 {
                    sum[k] += wt * colors[t][k];
                }
                weight += wt;
            }
            for (got, sum) in sp.color[s].iter().zip(sum) {
                assert!((got - sum / weight).abs() < 1e-12, "{s}: {:?}", sp.color[s]);
            }
        }
    }
}
