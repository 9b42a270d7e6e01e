//! Directional gradients, gradient magnitude and direction: MATLAB's `imgradientxy` and
//! `imgradient`.
//!
//! Conventions (MATLAB's): `Gx` grows to the right (increasing column), `Gy` grows
//! downwards (increasing row); the direction `Gdir = atan2(−Gy, Gx)` in degrees is
//! counter-clockwise from the positive x axis with y pointing up.
//!
//! References: MATLAB documentation, `imgradientxy` and `imgradient` (Image Processing
//! Toolbox); MATLAB's `imgradient` computes `Gdir = atan2(-Gy,Gx)*180/pi`. GNU Octave
//! (image 2.14) computes the same values inside the image but zero-pads at the border
//! instead of MATLAB's `'replicate'`; MATLAB is followed.

use ndarray::{array, s, Array2, ArrayView2, Axis};

use super::convolve::{imfilter, Boundary, ImfilterOptions};

/// The gradient operator of [`imgradientxy`] / [`imgradient`] (MATLAB's `method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientMethod {
    /// Sobel: `Gx` correlates with `[−1 0 1; −2 0 2; −1 0 1]`, `Gy` with its transpose
    /// (MATLAB's default).
    #[default]
    Sobel,
    /// Prewitt: `Gx` correlates with `[−1 0 1; −1 0 1; −1 0 1]`, `Gy` with its transpose.
    Prewitt,
    /// Central differences `(I(x+1) − I(x−1)) / 2`, one-sided differences on the first and
    /// last row / column (MATLAB's `gradient`); 0 along an axis of length 1.
    Central,
    /// Forward differences `I(x+1) − I(x)`; 0 in the last column (Gx) / row (Gy).
    Intermediate,
}

/// Directional gradients of a grayscale image, MATLAB's `[Gx, Gy] = imgradientxy(I, method)`.
///
/// `Sobel` / `Prewitt` filter `a` with `imfilter(I, −fspecial(method)', 'replicate')` (Gx)
/// and `imfilter(I, −fspecial(method), 'replicate')` (Gy), i.e. correlation with 'replicate'
/// borders; `Central` and `Intermediate` are finite differences (see [`GradientMethod`]).
/// Gx is positive where intensity grows to the right, Gy where it grows downwards.
///
/// Returns `(Gx, Gy)`, each `f64` of the shape of `a`.
///
/// # References
/// MATLAB documentation, `imgradientxy`; `fspecial` for the Sobel and Prewitt kernels;
/// `gradient` for central differences.
pub fn imgradientxy(a: ArrayView2<'_, f64>, method: GradientMethod) -> (Array2<f64>, Array2<f64>) {
    match method {
        GradientMethod::Sobel | GradientMethod::Prewitt => {
            // −fspecial('sobel') / −fspecial('prewitt'): rows grow downwards.
            let hy = if method == GradientMethod::Sobel {
                array![[-1.0, -2.0, -1.0], [0.0, 0.0, 0.0], [1.0, 2.0, 1.0]]
            } else {
                array![[-1.0, -1.0, -1.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
            };
            let opts = ImfilterOptions {
                boundary: Boundary::Replicate,
                ..Default::default()
            };
            let gx = imfilter(a, hy.t(), &opts);
            let gy = imfilter(a, hy.view(), &opts);
            (gx, gy)
        }
        GradientMethod::Central => (central(a, Axis(1)), central(a, Axis(0))),
        GradientMethod::Intermediate => (forward(a, Axis(1)), forward(a, Axis(0))),
    }
}

/// Gradient magnitude and direction, MATLAB's `[Gmag, Gdir] = imgradient(I, method)`.
///
/// `Gmag = hypot(Gx, Gy)` and `Gdir = atan2(−Gy, Gx) · 180 / π` in degrees, counter-clockwise
/// from the positive x axis with y up, in (−180, 180], with `(Gx, Gy)` from
/// [`imgradientxy`]. A zero gradient has direction 0. MATLAB returns −180 where `Gy` is +0
/// and `Gx < 0` (its `−Gy` is −0); this returns 180 there, keeping the project's
/// (−180, 180] convention.
///
/// Returns `(Gmag, Gdir)`, each `f64` of the shape of `a`.
///
/// # References
/// MATLAB documentation, `imgradient`.
pub fn imgradient(a: ArrayView2<'_, f64>, method: GradientMethod) -> (Array2<f64>, Array2<f64>) {
    let (gx, gy) = imgradientxy(a, method);
    imgradient_from_xy(gx.view(), gy.view())
}

/// Gradient magnitude and direction from given directional gradients, MATLAB's
/// `[Gmag, Gdir] = imgradient(Gx, Gy)`.
///
/// MATLAB's documentation: `Gmag = sqrt(Gx.^2 + Gy.^2)` and `Gdir = atan2(-Gy, Gx) * 180 / pi`,
/// "assuming that `Gx` and `Gy` were computed with `imgradientxy`" (x to the right, y
/// downwards). Computed as `hypot(Gx, Gy)` and in (−180, 180] as [`imgradient`] explains; a
/// zero gradient has direction 0.
///
/// # Panics
/// If `gx` and `gy` differ in shape (MATLAB refuses them too).
///
/// # References
/// MATLAB documentation, `imgradient` (syntax `imgradient(Gx,Gy)`).
pub fn imgradient_from_xy(
    gx: ArrayView2<'_, f64>,
    gy: ArrayView2<'_, f64>,
) -> (Array2<f64>, Array2<f64>) {
    let magnitude = ndarray::Zip::from(&gx)
        .and(&gy)
        .map_collect(|x, y| x.hypot(*y));
    // `0.0 - y` is −y except that it turns −0 into +0, so atan2 never returns −π.
    let direction = ndarray::Zip::from(&gx)
        .and(&gy)
        .map_collect(|x, y| (0.0 - y).atan2(*x) * 180.0 / std::f64::consts::PI);
    (magnitude, direction)
}

/// MATLAB's `gradient` along `axis`: central differences inside, one-sided at both ends.
fn central(a: ArrayView2<'_, f64>, axis: Axis) -> Array2<f64> {
    let n = a.len_of(axis);
    let mut g = Array2::zeros(a.dim());
    if n < 2 {
        return g;
    }
    let lane = |i: usize| a.index_axis(axis, i);
    g.index_axis_mut(axis, 0).assign(&(&lane(1) - &lane(0)));
    g.index_axis_mut(axis, n - 1)
        .assign(&(&lane(n - 1) - &lane(n - 2)));
    for i in 1..n - 1 {
        g.index_axis_mut(axis, i)
            .assign(&((&lane(i + 1) - &lane(i - 1)) / 2.0));
    }
    g
}

/// Forward differences along `axis`, 0 in the last lane.
fn forward(a: ArrayView2<'_, f64>, axis: Axis) -> Array2<f64> {
    let n = a.len_of(axis);
    let mut g = Array2::zeros(a.dim());
    if n < 2 {
        return g;
    }
    let (head, tail) = match axis {
        Axis(0) => (a.slice(s![..n - 1, ..]), a.slice(s![1.., ..])),
        _ => (a.slice(s![.., ..n - 1]), a.slice(s![.., 1..])),
    };
    let diff = &tail - &head;
    match axis {
        Axis(0) => g.slice_mut(s![..n - 1, ..]).assign(&diff),
        _ => g.slice_mut(s![.., ..n - 1]).assign(&diff),
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobel_on_a_ramp() {
        // I(r, c) = c: Gx = Σ weights of the right column − left column = 1 + 2 + 1 times
        // 2 (the step from c − 1 to c + 1) = 8 inside; at the left/right border 'replicate'
        // repeats the edge column, halving the step: 4. Gy = 0 everywhere.
        let a = Array2::from_shape_fn((4, 5), |(_, c)| c as f64);
        let (gx, gy) = imgradientxy(a.view(), GradientMethod::Sobel);
        for row in gx.rows() {
            assert_eq!(row.to_vec(), vec![4.0, 8.0, 8.0, 8.0, 4.0]);
        }
        assert!(gy.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn gy_points_down() {
        // I(r, c) = r (brighter downwards): Gy > 0 (Prewitt: 3 × 2 = 6 inside), Gx = 0;
        // direction atan2(−6, 0) = −90°.
        let a = Array2::from_shape_fn((5, 4), |(r, _)| r as f64);
        let (gx, gy) = imgradientxy(a.view(), GradientMethod::Prewitt);
        assert!(gx.iter().all(|&v| v == 0.0));
        assert_eq!(gy.column(1).to_vec(), vec![3.0, 6.0, 6.0, 6.0, 3.0]);
        let (mag, dir) = imgradient(a.view(), GradientMethod::Prewitt);
        assert_eq!(mag[(2, 2)], 6.0);
        assert_eq!(dir[(2, 2)], -90.0);
    }

    #[test]
    fn direction_range_and_zero() {
        // Brighter to the left: Gx < 0, Gy = +0 → 180 (not −180); flat image → 0.
        let a = Array2::from_shape_fn((3, 3), |(_, c)| -(c as f64));
        let (_, dir) = imgradient(a.view(), GradientMethod::Sobel);
        assert!(dir.iter().all(|&d| d == 180.0));
        let (mag, dir) = imgradient(Array2::zeros((3, 3)).view(), GradientMethod::Sobel);
        assert!(mag.iter().chain(dir.iter()).all(|&v| v == 0.0));
        // Up-right diagonal (brighter towards the top-right): 45°.
        let a = array![[1.0, 2.0, 3.0], [0.0, 1.0, 2.0], [-1.0, 0.0, 1.0]];
        let (_, dir) = imgradient(a.view(), GradientMethod::Sobel);
        assert!((dir[(1, 1)] - 45.0).abs() < 1e-12);
    }

    #[test]
    fn central_and_intermediate_differences() {
        // Row [1 4 9 16]: gradient = [3, (9−1)/2, (16−4)/2, 7] = [3 4 6 7];
        // diff with trailing 0 = [3 5 7 0]. Along the single row Gy = 0.
        let a = array![[1.0, 4.0, 9.0, 16.0]];
        let (gx, gy) = imgradientxy(a.view(), GradientMethod::Central);
        assert_eq!(gx, array![[3.0, 4.0, 6.0, 7.0]]);
        assert_eq!(gy, Array2::<f64>::zeros((1, 4)));
        let (gx, gy) = imgradientxy(a.view(), GradientMethod::Intermediate);
        assert_eq!(gx, array![[3.0, 5.0, 7.0, 0.0]]);
        assert_eq!(gy, Array2::<f64>::zeros((1, 4)));
        let col = a.t().to_owned();
        let (gx, gy) = imgradientxy(col.view(), GradientMethod::Intermediate);
        assert_eq!(gy, array![[3.0], [5.0], [7.0], [0.0]]);
        assert_eq!(gx, Array2::<f64>::zeros((4, 1)));
    }

    #[test]
    fn imgradient_of_given_gx_gy() {
        // Gx = [3 0 -1 0], Gy = [4 -2 0 0]: magnitudes hypot = [5 2 1 0]; directions
        // atan2(-Gy, Gx) = atan2(-4, 3) = -53.13°, atan2(2, 0) = 90°, atan2(0, -1) = 180°,
        // and 0 for the zero gradient.
        let gx = array![[3.0, 0.0, -1.0, 0.0]];
        let gy = array![[4.0, -2.0, 0.0, 0.0]];
        let (mag, dir) = imgradient_from_xy(gx.view(), gy.view());
        assert_eq!(mag, array![[5.0, 2.0, 1.0, 0.0]]);
        assert!((dir[(0, 0)] + 53.130_102_354_155_98).abs() < 1e-9);
        assert_eq!(dir.slice(s![.., 1..]), array![[90.0, 180.0, 0.0]]);
        // The same as imgradient on the image the gradients came from.
        let a = array![[1.0, 2.0, 4.0], [0.0, 3.0, 9.0], [5.0, 1.0, 2.0]];
        let (gx, gy) = imgradientxy(a.view(), GradientMethod::Sobel);
        assert_eq!(
            imgradient_from_xy(gx.view(), gy.view()),
            imgradient(a.view(), GradientMethod::Sobel)
        );
    }

    #[test]
    fn empty_image() {
        let a = Array2::<f64>::zeros((0, 3));
        for method in [
            GradientMethod::Sobel,
            GradientMethod::Prewitt,
            GradientMethod::Central,
            GradientMethod::Intermediate,
        ] {
            let (gx, gy) = imgradient(a.view(), method);
            assert_eq!((gx.dim(), gy.dim()), ((0, 3), (0, 3)));
        }
    }
}
