//! Statistics of halftones and stipplings: how well local ink follows the target density
//! (block correlation; tone gain, ink proportional to the density after a blur), how alike
//! two tone distributions are (histogram distance), and how even a set of values is
//! (coefficient of variation, e.g. of Voronoi cell areas or nearest-neighbour distances of
//! stipple dots).
//!
//! References: R. Ulichney, "Digital Halftoning", MIT Press, 1987 (local average ink must
//! equal the gray level); A. Secord, "Weighted Voronoi Stippling", NPAR 2002 (density-
//! proportional dots); scikit-image / SciPy `scipy.stats.pearsonr`, `scipy.stats.variation`.

use image::GrayImage;
use image_compare::Metric;
use ndarray::ArrayView2;

use super::{all_finite, gaussian_blur, same_shape, MetricError};

/// Means of the complete `block`×`block` tiles of `img`, in row-major tile order.
fn block_means(img: &ArrayView2<'_, f64>, block: usize) -> Vec<f64> {
    let (h, w) = img.dim();
    let area = (block * block) as f64;
    let mut means = Vec::with_capacity((h / block) * (w / block));
    for by in 0..h / block {
        for bx in 0..w / block {
            let tile = img.slice(ndarray::s![
                by * block..(by + 1) * block,
                bx * block..(bx + 1) * block
            ]);
            means.push(tile.sum() / area);
        }
    }
    means
}

/// Pearson correlation of per-block mean ink with per-block mean target density: 1 when the
/// halftone's local ink follows the density exactly (up to scale and offset).
///
/// The images are cut into complete `block`×`block` tiles from the top-left (a partial row or
/// column of tiles at the right / bottom edge is left out); for tile k, x_k = mean of `dots`,
/// y_k = mean of `density`, and r = Σ(x−x̄)(y−ȳ) / sqrt(Σ(x−x̄)² Σ(y−ȳ)²).
///
/// - `dots`: `(H, W)` ink in [0, 1], 1 = black (density of the rendering: 1 − intensity).
/// - `density`: `(H, W)` target density in [0, 1] (1 − gray of the photo).
/// - `block`: tile side in pixels, ≥ 1 (8 is typical: larger than the dither's texture).
///
/// Returns r in [−1, 1]. Errors: shapes differ, `block` = 0, fewer than two complete tiles,
/// non-finite values, or either set of tile means constant (r undefined).
///
/// References: Ulichney, Digital Halftoning, 1987, Ch. 1; SciPy `scipy.stats.pearsonr`.
pub fn block_density_correlation(
    dots: ArrayView2<'_, f64>,
    density: ArrayView2<'_, f64>,
    block: usize,
) -> Result<f64, MetricError> {
    same_shape(
        "block_density_correlation: dots and density",
        dots.shape(),
        density.shape(),
    )?;
    all_finite("block_density_correlation: dots", dots.iter())?;
    all_finite("block_density_correlation: density", density.iter())?;
    let (h, w) = dots.dim();
    if block == 0 {
        return Err(MetricError::InvalidParameter {
            name: "block",
            value: 0.0,
            reason: "must be at least 1 pixel",
        });
    }
    if (h / block) * (w / block) < 2 {
        return Err(MetricError::TooSmall {
            metric: "block_density_correlation (two blocks)",
            height: h,
            width: w,
            min: block,
        });
    }
    let x = block_means(&dots, block);
    let y = block_means(&density, block);
    let n = x.len() as f64;
    let mean_x = x.iter().sum::<f64>() / n;
    let mean_y = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(&y) {
        let (dx, dy) = (xi - mean_x, yi - mean_y);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return Err(MetricError::Undefined {
            metric: "block_density_correlation",
            reason: "the block means of one image are all equal",
        });
    }
    Ok((sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// How much of a photo's tone a stippling reproduces: 1 − D / D_flat, where, after a Gaussian
/// blur of `sigma` px of both images and division of each by its own mean,
/// D = mean |ink − density| and D_flat = mean |1 − density| is the same error of a flat,
/// evenly inked page. Stipples carry tone by their spacing alone, so the ink is proportional
/// to the density, not equal to it (2,000 dots of radius 1 cover a tenth of a 256-px page):
/// dividing by the means makes the comparison independent of how much ink there is.
///
/// - `ink`: `(H, W)` ink in [0, 1], 1 = black (1 − intensity of the stipples).
/// - `density`: `(H, W)` target density ≥ 0 (1 − gray of the photo).
/// - `sigma`: blur in px, larger than the dot texture (3 px for dots 6 px apart).
///
/// Returns the gain, clamped to [−1, 1]: 1 when the blurred ink is exactly proportional to the
/// blurred density, 0 for a flat page (or one no closer), negative for ink that is worse than
/// flat (e.g. where the photo is light). A density with no variation after the blur (D_flat = 0)
/// gives 0: such a photo has no tone to reproduce. Errors: shapes differ, non-finite values, an
/// invalid `sigma`, no ink at all ([`MetricError::Undefined`]), or a density that is 0 everywhere.
///
/// References: A. Secord, "Weighted Voronoi Stippling", NPAR 2002, Sec. 1 (stipple density
/// proportional to the image's darkness); R. Ulichney, "Digital Halftoning", 1987, Ch. 1.
pub fn tone_gain(
    ink: ArrayView2<'_, f64>,
    density: ArrayView2<'_, f64>,
    sigma: f64,
) -> Result<f64, MetricError> {
    same_shape("tone_gain: ink and density", ink.shape(), density.shape())?;
    all_finite("tone_gain: ink", ink.iter())?;
    all_finite("tone_gain: density", density.iter())?;
    let (bi, bd) = (gaussian_blur(ink, sigma)?, gaussian_blur(density, sigma)?);
    let n = bi.len().max(1) as f64;
    let (mi, md) = (bi.sum() / n, bd.sum() / n);
    // Both means are finite (the inputs are), so `<= 0` covers every case without ink.
    if mi <= 0.0 {
        return Err(MetricError::Undefined {
            metric: "tone_gain",
            reason: "there is no ink",
        });
    }
    if md <= 0.0 {
        return Err(MetricError::Undefined {
            metric: "tone_gain",
            reason: "the density is 0 everywhere",
        });
    }
    let (mut d, mut flat) = (0.0, 0.0);
    for (&i, &r) in bi.iter().zip(&bd) {
        let r = r / md;
        d += (i / mi - r).abs();
        flat += (1.0 - r).abs();
    }
    // Relative to the flat page's error, so that noise of the order of 1e-12 on a uniform
    // photo does not count as tone.
    if flat <= 1e-9 * n {
        return Ok(0.0);
    }
    Ok((1.0 - d / flat).clamp(-1.0, 1.0))
}

/// Quantises gray values into `bins` levels stored as 8-bit pixel values 0..bins−1:
/// level = min(⌊v·bins⌋, bins − 1), values outside [0, 1] clamped.
fn quantised(img: &ArrayView2<'_, f64>, bins: usize) -> Option<GrayImage> {
    let (h, w) = img.dim();
    let top = bins as f64 - 1.0;
    let levels: Vec<u8> = img
        .iter()
        .map(|&v| (v * bins as f64).floor().clamp(0.0, top) as u8)
        .collect();
    GrayImage::from_raw(u32::try_from(w).ok()?, u32::try_from(h).ok()?, levels)
}

/// Hellinger distance between the gray-level histograms of two images:
/// d = sqrt(1 − Σᵢ sqrt(Hₐ(i)·H_b(i)) / sqrt(ΣHₐ · ΣH_b)), 0 for identical tone distributions,
/// 1 for disjoint ones. Spatial arrangement is ignored: it compares how much of each tone
/// there is (a halftone's blurred tones against the photo's, say).
///
/// - `a`, `b`: `(H, W)` gray images in [0, 1] of one shape (values outside are clamped).
/// - `bins`: number of equal-width bins over [0, 1], 1..=256 (256 = one per 8-bit level);
///   v goes to bin min(⌊v·bins⌋, bins − 1).
///
/// Computed with `image-compare`'s Hellinger histogram comparison
/// (`gray_similarity_histogram(Metric::Hellinger, ..)`) on the images quantised to `bins`
/// levels; that crate works on 8-bit images of one size, hence the bin limit and the shape
/// requirement. Unused levels are empty in both histograms and add nothing.
///
/// Returns d in [0, 1]. Errors: shapes differ, empty images, `bins` outside 1..=256,
/// non-finite values.
///
/// References: image-compare `Metric::Hellinger` (<https://docs.rs/image-compare>);
/// E. Hellinger, J. reine angew. Math. 136, 1909 (the distance).
pub fn histogram_distance(
    a: ArrayView2<'_, f64>,
    b: ArrayView2<'_, f64>,
    bins: usize,
) -> Result<f64, MetricError> {
    same_shape("histogram_distance: a and b", a.shape(), b.shape())?;
    if !(1..=256).contains(&bins) {
        return Err(MetricError::InvalidParameter {
            name: "bins",
            value: bins as f64,
            reason: "must be in 1..=256",
        });
    }
    all_finite("histogram_distance: a", a.iter())?;
    all_finite("histogram_distance: b", b.iter())?;
    let (h, w) = a.dim();
    let too_large = MetricError::TooSmall {
        metric: "histogram_distance (at most 2^32 − 1 per side)",
        height: h,
        width: w,
        min: 1,
    };
    if h == 0 || w == 0 {
        return Err(too_large);
    }
    let (Some(qa), Some(qb)) = (quantised(&a, bins), quantised(&b, bins)) else {
        return Err(too_large);
    };
    let distance =
        image_compare::gray_similarity_histogram(Metric::Hellinger, &qa, &qb).map_err(|_| {
            MetricError::Undefined {
                metric: "histogram_distance",
                reason: "a histogram is empty",
            }
        })?;
    // 1 − BC can round to a hair below 0 for proportional histograms, giving NaN; f64::max
    // maps NaN to 0.
    Ok(distance.max(0.0))
}

/// Coefficient of variation: population standard deviation over mean, σ/μ with
/// σ = sqrt(Σ(v − μ)² / n) (SciPy `scipy.stats.variation`, `ddof=0`). Small values mean the
/// values are even (e.g. stipple cell areas of a uniform region).
///
/// - `values`: any finite numbers.
///
/// Returns σ/μ: NaN for an empty slice or when σ = μ = 0, ±∞ when only μ = 0 (as SciPy).
///
/// References: SciPy `scipy.stats.variation`.
pub fn coefficient_of_variation(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    var.sqrt() / mean
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array2};

    #[test]
    fn block_correlation_on_a_literal() {
        // 2×4 image, 2×2 blocks → two tiles. dots tile means: 0.25, 0.75; density tile means
        // 0.2, 0.6: two points always lie on a line, r = 1. Reversed density gives r = −1.
        let dots = array![[0.0, 1.0, 1.0, 1.0], [0.0, 0.0, 1.0, 0.0]];
        let density = array![[0.2, 0.2, 0.6, 0.6], [0.2, 0.2, 0.6, 0.6]];
        let r = block_density_correlation(dots.view(), density.view(), 2).expect("valid");
        assert!((r - 1.0).abs() < 1e-12);
        let reversed = density.mapv(|d| 1.0 - d);
        let r = block_density_correlation(dots.view(), reversed.view(), 2).expect("valid");
        assert!((r + 1.0).abs() < 1e-12);
    }

    #[test]
    fn block_correlation_of_three_blocks() {
        // Tile means x = (0, 0.5, 1), y = (0, 1, 1): x̄ = 0.5, ȳ = 2/3;
        // Σdx·dy = (−0.5)(−2/3) + 0·(1/3) + (0.5)(1/3) = 0.5; Σdx² = 0.5;
        // Σdy² = 4/9 + 1/9 + 1/9 = 2/3; r = 0.5 / sqrt(0.5 · 2/3) = sqrt(3/4) = 0.8660254...
        let dots = array![[0.0, 0.5, 1.0]];
        let density = array![[0.0, 1.0, 1.0]];
        let r = block_density_correlation(dots.view(), density.view(), 1).expect("valid");
        assert!((r - 0.75f64.sqrt()).abs() < 1e-12, "{r}");
    }

    #[test]
    fn block_correlation_errors() {
        let a = Array2::<f64>::zeros((4, 4));
        let b = Array2::<f64>::zeros((4, 5));
        assert!(block_density_correlation(a.view(), b.view(), 2).is_err());
        assert!(block_density_correlation(a.view(), a.view(), 0).is_err());
        assert!(block_density_correlation(a.view(), a.view(), 4).is_err());
        assert!(matches!(
            block_density_correlation(a.view(), a.view(), 2),
            Err(MetricError::Undefined { .. })
        ));
    }

    #[test]
    fn histogram_distance_on_literals() {
        let a = array![[0.0, 0.1], [0.6, 0.9]];
        // Identical tones → 0, even if rearranged.
        let b = array![[0.9, 0.6], [0.1, 0.0]];
        assert_eq!(histogram_distance(a.view(), b.view(), 2), Ok(0.0));
        // 2 bins: a = (2, 2), c = (4, 0): BC = sqrt(8) / sqrt(4·4) = 0.7071..., so
        // d = sqrt(1 − 1/√2) = 0.5411961...
        let c = array![[0.0, 0.1], [0.2, 0.3]];
        let d = histogram_distance(a.view(), c.view(), 2).expect("valid");
        assert!((d - (1.0 - 0.5f64.sqrt()).sqrt()).abs() < 1e-12, "{d}");
        // Disjoint → 1.
        let white = Array2::from_elem((2, 2), 1.0);
        let black = Array2::zeros((2, 2));
        assert_eq!(histogram_distance(white.view(), black.view(), 256), Ok(1.0));
        assert!(histogram_distance(a.view(), a.view(), 0).is_err());
        assert!(histogram_distance(a.view(), a.view(), 257).is_err());
        assert!(histogram_distance(a.view(), white.t().slice(ndarray::s![..1, ..]), 2).is_err());
    }

    #[test]
    fn tone_gain_on_literals() {
        // Without blur: density (1, 3) has mean 2, normalised (0.5, 1.5), D_flat = mean(0.5,
        // 0.5) = 0.5. Ink (0.1, 0.3) is proportional: gain 1. Flat ink (0.2, 0.2): gain 0.
        // Ink (0.3, 0.1) normalised (1.5, 0.5): D = 1, gain 1 − 1 / 0.5 = −1.
        let density = array![[1.0, 3.0]];
        let gain = |ink: Array2<f64>| tone_gain(ink.view(), density.view(), 0.0).unwrap();
        assert!((gain(array![[0.1, 0.3]]) - 1.0).abs() < 1e-12);
        assert_eq!(gain(array![[0.2, 0.2]]), 0.0);
        assert!((gain(array![[0.3, 0.1]]) + 1.0).abs() < 1e-12);
        // Ink (0.2, 0.4): normalised (2/3, 4/3), D = mean(1/6, 1/6) = 1/6, gain 1 − 1/3.
        assert!((gain(array![[0.2, 0.4]]) - 2.0 / 3.0).abs() < 1e-12);
        // No ink, a white photo: undefined. A uniform photo has no tone: 0.
        assert!(tone_gain(Array2::zeros((1, 2)).view(), density.view(), 0.0).is_err());
        let ink = array![[0.1, 0.3]];
        assert!(tone_gain(ink.view(), Array2::zeros((1, 2)).view(), 0.0).is_err());
        let uniform = Array2::from_elem((1, 2), 0.7);
        assert_eq!(tone_gain(ink.view(), uniform.view(), 0.0), Ok(0.0));
        assert!(tone_gain(ink.view(), uniform.t(), 0.0).is_err());
    }

    #[test]
    fn coefficient_of_variation_on_literals() {
        // [1, 3]: mean 2, population std 1 → 0.5.
        assert_eq!(coefficient_of_variation(&[1.0, 3.0]), 0.5);
        assert_eq!(coefficient_of_variation(&[2.0, 2.0, 2.0]), 0.0);
        assert!(coefficient_of_variation(&[]).is_nan());
        assert!(coefficient_of_variation(&[-1.0, 1.0]).is_infinite());
    }
}
