//! Stroke placement (Litwinowicz 1997, Sec. 3): centres on a regular grid, the paper's random
//! perturbations, orientation perpendicular to the gradient of the smoothed image (Sec. 3.4),
//! growth from the centre clipped at edges (Sec. 3.3), a seeded random paint order (Sec. 3.1).
//!
//! References: Peter Litwinowicz, "Processing Images and Video for an Impressionist Effect",
//! Proceedings of SIGGRAPH 97, pp. 407–414, doi:10.1145/258734.258893.

use ndarray::{Array2, ArrayView2, ArrayView3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{ImpressionistParams, Stroke, StrokeList};
use crate::filters::{
    fspecial, imfilter, imgradientxy, Boundary, GradientMethod, ImfilterOptions, Kernel,
};

/// The gradient of the Gaussian-smoothed intensity image, in MATLAB's conventions
/// ([`imgradientxy`]: `gx` grows to the right, `gy` downwards, Sobel, 'replicate' borders).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeField {
    /// Sobel `Gx` of the smoothed image, `(H, W)`.
    pub gx: Array2<f64>,
    /// Sobel `Gy` of the smoothed image, `(H, W)`.
    pub gy: Array2<f64>,
    /// The edge magnitude `hypot(gx, gy)`, `(H, W)`.
    pub magnitude: Array2<f64>,
}

impl EdgeField {
    /// The stroke orientation at pixel (r, c) before perturbation: the gradient direction
    /// `atan2(−Gy, Gx)` plus 90°, in degrees counter-clockwise with y up (the README's Conventions).
    pub fn stroke_angle_deg(&self, r: usize, c: usize) -> f64 {
        (-self.gy[(r, c)]).atan2(self.gx[(r, c)]).to_degrees() + 90.0
    }
}

/// Smooths the gray image with a Gaussian of `sigma` px (`fspecial('gaussian', 2⌈2σ⌉ + 1, σ)`,
/// 'replicate' borders), then takes its Sobel gradients ([`imgradientxy`]).
///
/// `sigma` ≤ 0 skips the smoothing. Returns the [`EdgeField`] of the shape of `gray`.
///
/// References: Litwinowicz 1997, Sec. 3.3 ("the image is blurred … then Sobel filtered");
/// MATLAB documentation, `fspecial`, `imfilter`, `imgradientxy`.
pub fn edge_field(gray: ArrayView2<'_, f64>, sigma: f64) -> EdgeField {
    let smooth = if sigma > 0.0 {
        let n = 2 * (2.0 * sigma).ceil() as usize + 1;
        let kernel = fspecial(&Kernel::Gaussian {
            hsize: (n, n),
            sigma,
        });
        match kernel {
            Ok(k) => imfilter(
                gray,
                k.view(),
                &ImfilterOptions {
                    boundary: Boundary::Replicate,
                    ..Default::default()
                },
            ),
            Err(_) => gray.to_owned(),
        }
    } else {
        gray.to_owned()
    };
    let (gx, gy) = imgradientxy(smooth.view(), GradientMethod::Sobel);
    let magnitude = ndarray::Zip::from(&gx)
        .and(&gy)
        .map_collect(|a, b| a.hypot(*b));
    EdgeField { gx, gy, magnitude }
}

/// `v` rounded to the nearest multiple of `1 / scale`.
fn round_to(v: f64, scale: f64) -> f64 {
    (v * scale).round() / scale
}

/// How the edge magnitude is read at a point of a growing stroke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// The pixel holding the point (the reference's reading).
    Nearest,
    /// Bilinear between the four pixel centres around the point, borders replicated (the
    /// other reading a correct solution may make; the grader accepts both).
    Bilinear,
}

/// The edge magnitude at the point `(x, y)` in pixels read as `sampling`, or `None` outside
/// the image.
pub fn magnitude_at(
    magnitude: ArrayView2<'_, f64>,
    x: f64,
    y: f64,
    sampling: Sampling,
) -> Option<f64> {
    let (h, w) = magnitude.dim();
    if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
        return None;
    }
    Some(match sampling {
        Sampling::Nearest => magnitude[(y as usize, x as usize)],
        Sampling::Bilinear => {
            let (fx, fy) = ((x - 0.5).max(0.0), (y - 0.5).max(0.0));
            let (c0, r0) = ((fx as usize).min(w - 1), (fy as usize).min(h - 1));
            let (c1, r1) = ((c0 + 1).min(w - 1), (r0 + 1).min(h - 1));
            let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
            let top = magnitude[(r0, c0)] * (1.0 - tx) + magnitude[(r0, c1)] * tx;
            let bottom = magnitude[(r1, c0)] * (1.0 - tx) + magnitude[(r1, c1)] * tx;
            top * (1.0 - ty) + bottom * ty
        }
    })
}

/// Where a growing stroke half stops ([`grow`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// At this distance (px) an edge stopped it: the magnitude there is at least the
    /// threshold and starts to fall.
    Edge(f64),
    /// At this distance the next point (or the centre itself, at 0) is outside the image.
    Border(f64),
    /// It reached its half length, which this holds.
    Full(f64),
}

impl Stop {
    /// The length the half grew to, px.
    pub fn length(self) -> f64 {
        match self {
            Stop::Edge(k) | Stop::Border(k) | Stop::Full(k) => k,
        }
    }
}

/// How a stroke half grows from `centre` along the unit direction `dir` (Litwinowicz 1997,
/// Sec. 3.3), the magnitude read as `sampling`.
///
/// The line is walked in steps of 1 px, `p_k = centre + k · dir`; with `m_k` the edge
/// magnitude at `p_k`, growth stops at `k` when `m_k ≥ edge_threshold` and `m_{k+1} < m_k`
/// (the magnitude starts to fall: an edge was reached), or when `p_{k+1}` is outside the
/// image; otherwise it goes on until `k + 1 > half_length`.
pub fn grow(
    magnitude: ArrayView2<'_, f64>,
    centre: (f64, f64),
    dir: (f64, f64),
    half_length: f64,
    edge_threshold: f64,
    sampling: Sampling,
) -> Stop {
    let read = |x: f64, y: f64| magnitude_at(magnitude, x, y, sampling);
    let Some(mut here) = read(centre.0, centre.1) else {
        return Stop::Border(0.0);
    };
    let mut k = 0.0;
    loop {
        let next = k + 1.0;
        if next > half_length {
            return Stop::Full(half_length);
        }
        let Some(m) = read(centre.0 + next * dir.0, centre.1 + next * dir.1) else {
            return Stop::Border(k);
        };
        if here >= edge_threshold && m < here {
            return Stop::Edge(k);
        }
        here = m;
        k = next;
    }
}

/// How far a stroke grows from `centre` along the unit direction `dir` before it is clipped:
/// at most `half_length` px (Litwinowicz 1997, Sec. 3.3): [`grow`] with the magnitude of the
/// pixel holding each point ([`Sampling::Nearest`]).
///
/// Returns the length in px, in `[0, half_length]`.
pub fn clipped_length(
    magnitude: ArrayView2<'_, f64>,
    centre: (f64, f64),
    dir: (f64, f64),
    half_length: f64,
    edge_threshold: f64,
) -> f64 {
    grow(
        magnitude,
        centre,
        dir,
        half_length,
        edge_threshold,
        Sampling::Nearest,
    )
    .length()
}

/// The strokes of one painting of the RGB photo `rgb` (`(H, W, 3)` in [0, 1]), in paint order.
///
/// 1. Stroke centres at the pixel centres `(c + 0.5, r + 0.5)` of every `spacing`-th row and
///    column, starting at `spacing / 2` (integer division), visited row by row.
/// 2. For each, in that order, from one seeded generator (ChaCha8, `seed`): length
///    `L ~ U[length_min, length_max]`, radius `R ~ U[radius_min, radius_max]`, angle jitter
///    `Δθ ~ U[−angle_jitter, angle_jitter]`°, colour jitter `δ_r, δ_g, δ_b ~
///    U[−colour_jitter, colour_jitter] / 255`, intensity scale `s ~ U[1 − intensity_jitter,
///    1 + intensity_jitter]`, drawn in this order.
/// 3. Orientation θ = [`EdgeField::stroke_angle_deg`] + Δθ at the centre pixel of the smoothed
///    gray image's gradient; direction `d = (cos θ, −sin θ)` in image coordinates.
/// 4. Endpoints `centre + l₁·d` and `centre − l₂·d` with `l₁, l₂` from [`clipped_length`]
///    (half length `L / 2`, `edge_threshold`).
/// 5. Colour `clamp(s · (I(r, c) + δ), 0, 1)` per channel, `I(r, c)` the photo at the centre
///    pixel (row r, column c).
/// 6. Endpoints and radius are rounded to 0.01 px, colours to 0.001 (what `strokes.json`
///    holds; the painting is rendered from the rounded values).
/// 7. The list is shuffled (Fisher–Yates, `rand`'s `shuffle`) with the same generator.
///
/// References: Litwinowicz 1997, Sec. 3.1 (grid, random order), 3.2 (perturbations), 3.3
/// (clipping), 3.4 (orientation).
pub fn place_strokes(rgb: ArrayView3<'_, f64>, params: &ImpressionistParams) -> StrokeList {
    let (h, w, _) = rgb.dim();
    let gray = crate::formats::png::rgb_to_gray(&rgb.to_owned());
    let field = edge_field(gray.view(), params.sigma);
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let spacing = params.spacing.max(1);
    let mut strokes = Vec::with_capacity((h / spacing + 1) * (w / spacing + 1));
    // Parameters are validated (lo ≤ hi, jitters ≥ 0), so every range is non-empty.
    let between = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| rng.random_range(lo..=hi);
    let jitter = |rng: &mut ChaCha8Rng, a: f64| rng.random_range(-a..=a);
    for r in (spacing / 2..h).step_by(spacing) {
        for c in (spacing / 2..w).step_by(spacing) {
            let length = between(&mut rng, params.length_min, params.length_max);
            let radius = between(&mut rng, params.radius_min, params.radius_max);
            let dtheta = jitter(&mut rng, params.angle_jitter);
            let delta: [f64; 3] =
                std::array::from_fn(|_| jitter(&mut rng, params.colour_jitter) / 255.0);
            let scale = 1.0 + jitter(&mut rng, params.intensity_jitter);
            let theta = (field.stroke_angle_deg(r, c) + dtheta).to_radians();
            let dir = (theta.cos(), -theta.sin());
            let centre = (c as f64 + 0.5, r as f64 + 0.5);
            let mag = field.magnitude.view();
            let half = 0.5 * length;
            let l1 = clipped_length(mag, centre, dir, half, params.edge_threshold);
            let l2 = clipped_length(mag, centre, (-dir.0, -dir.1), half, params.edge_threshold);
            let colour = std::array::from_fn(|k| {
                round_to((scale * (rgb[(r, c, k)] + delta[k])).clamp(0.0, 1.0), 1e3)
            });
            let at = |l: f64| {
                [
                    round_to(centre.0 + l * dir.0, 1e2),
                    round_to(centre.1 + l * dir.1, 1e2),
                ]
            };
            strokes.push(Stroke {
                centre: [centre.0, centre.1],
                endpoints: [at(l1), at(-l2)],
                radius: round_to(radius, 1e2),
                colour,
            });
        }
    }
    strokes.shuffle(&mut rng);
    StrokeList {
        width: w,
        height: h,
        strokes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, Array3};

    #[test]
    fn growth_stops_where_the_magnitude_starts_to_fall() {
        // One row, magnitudes 0 1 2 3 2 1 0 …: from x = 0.5 going right the magnitude rises to
        // 3 at pixel 3 (k = 3), then falls: the stroke stops at k = 3 when 3 ≥ threshold.
        let m =
            Array2::from_shape_vec((1, 8), vec![0.0, 1.0, 2.0, 3.0, 2.0, 1.0, 0.0, 0.0]).unwrap();
        assert_eq!(
            clipped_length(m.view(), (0.5, 0.5), (1.0, 0.0), 10.0, 0.5),
            3.0
        );
        // Below the threshold the fall is not an edge: it grows to the image border (k = 7).
        assert_eq!(
            clipped_length(m.view(), (0.5, 0.5), (1.0, 0.0), 10.0, 5.0),
            7.0
        );
        // The maximum length wins when it comes first.
        assert_eq!(
            clipped_length(m.view(), (0.5, 0.5), (1.0, 0.0), 2.5, 0.5),
            2.5
        );
        // Starting on the far side of the edge, the magnitude falls at once: length 0.
        assert_eq!(
            clipped_length(m.view(), (3.5, 0.5), (1.0, 0.0), 10.0, 0.5),
            0.0
        );
    }

    #[test]
    fn strokes_run_along_a_vertical_edge() {
        // Left half dark, right half bright: the gradient points along +x, so strokes are
        // vertical (θ = 90°, direction (0, −1)) and keep the colour of their centre.
        let rgb = Array3::from_shape_fn((16, 16, 3), |(_, c, _)| if c < 8 { 0.2 } else { 0.8 });
        let params = ImpressionistParams {
            spacing: 2,
            angle_jitter: 0.0,
            colour_jitter: 0.0,
            intensity_jitter: 0.0,
            ..Default::default()
        };
        let list = place_strokes(rgb.view(), &params);
        assert_eq!((list.width, list.height, list.strokes.len()), (16, 16, 64));
        for s in &list.strokes {
            let [[x1, _], [x2, _]] = s.endpoints;
            assert!((x1 - s.centre[0]).abs() < 1e-9 && (x2 - s.centre[0]).abs() < 1e-9);
            let expected = if s.centre[0] < 8.0 { 0.2 } else { 0.8 };
            assert_eq!(s.colour, [expected; 3]);
        }
    }
}
