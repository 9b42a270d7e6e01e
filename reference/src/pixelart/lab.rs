//! CIELAB colours for pixel art: sRGB ↔ L*a*b* (D65) through the `palette` crate, the CIE76
//! colour difference ΔE*ab, and the area-average downsampling of an image in Lab that the
//! grader compares pixel art with.
//!
//! References: CIE 15:2004 *Colorimetry*, §8.2.1 (CIELAB) and §8.2.1.3 (ΔE*ab);
//! IEC 61966-2-1 (sRGB); `palette` 0.7 documentation (`Srgb`, `LinSrgb`, `Lab<D65>`).

use ndarray::{Array2, Array3, ArrayView3};
use palette::white_point::D65;
use palette::{FromColor, Lab, LinSrgb, Srgb};

/// A colour as three numbers: `[L, a, b]` in CIELAB, or any other 3-channel space.
pub type Color = [f64; 3];

/// sRGB in [0, 1] (gamma-encoded, as stored in a PNG divided by 255) to CIELAB `[L, a, b]`
/// under D65: L in [0, 100], a and b roughly in [−128, 128]. Same as scikit-image's
/// `rgb2lab` (default illuminant D65, observer 2°) to within 0.01 (the two round the D65
/// white point differently).
///
/// References: CIE 15:2004 §8.2.1; IEC 61966-2-1.
pub fn srgb_to_lab(rgb: Color) -> Color {
    let linear: LinSrgb<f64> = Srgb::new(rgb[0], rgb[1], rgb[2]).into_linear();
    let lab = Lab::<D65, f64>::from_color(linear);
    [lab.l, lab.a, lab.b]
}

/// CIELAB `[L, a, b]` (D65) to 8-bit sRGB: each channel clamped to [0, 1] (colours outside the
/// sRGB gamut are clipped), times 255, rounded.
pub fn lab_to_srgb8(lab: Color) -> [u8; 3] {
    let linear = LinSrgb::<f64>::from_color(Lab::<D65, f64>::new(lab[0], lab[1], lab[2]));
    let rgb: Srgb<f64> = Srgb::from_linear(linear);
    [rgb.red, rgb.green, rgb.blue].map(crate::formats::png::to_u8)
}

/// CIE76 colour difference ΔE*ab = ‖c1 − c2‖ (Euclidean distance in Lab). About 2.3 is a
/// just-noticeable difference.
///
/// References: CIE 15:2004 §8.2.1.3.
pub fn delta_e(c1: Color, c2: Color) -> f64 {
    ((c1[0] - c2[0]).powi(2) + (c1[1] - c2[1]).powi(2) + (c1[2] - c2[2]).powi(2)).sqrt()
}

/// An `(H, W, 3)` sRGB image in [0, 1] (what [`crate::formats::png::read_rgb`] gives) as an
/// `(H, W, 3)` CIELAB image.
pub fn image_to_lab(rgb: ArrayView3<'_, f64>) -> Array3<f64> {
    let (h, w, _) = rgb.dim();
    let mut lab = Array3::zeros((h, w, 3));
    for y in 0..h {
        for x in 0..w {
            let c = srgb_to_lab([rgb[[y, x, 0]], rgb[[y, x, 1]], rgb[[y, x, 2]]]);
            for (k, v) in c.into_iter().enumerate() {
                lab[[y, x, k]] = v;
            }
        }
    }
    lab
}

/// The output cell `⌊i · n_out / n_in⌋` that input row or column `i` falls in when `n_in`
/// pixels are divided into `n_out` equal cells (the superpixels' starting grid).
pub fn cell_of(i: usize, n_in: usize, n_out: usize) -> usize {
    (i * n_out / n_in).min(n_out.saturating_sub(1))
}

/// Area-average downsampling of an `(H, W, C)` image to `(out_h, out_w, C)`: every output
/// pixel is the mean of the input pixels whose cell ([`cell_of`]) it is. Done in Lab, this is
/// the "input downsampled" that pixel art is compared with. When the output is larger than
/// the image (`out_w > W` or `out_h > H`), a cell that holds no pixel takes the pixel at its
/// corner `(⌊gy·H/out_h⌋, ⌊gx·W/out_w⌋)`, as an empty superpixel does.
pub fn box_downsample(img: ArrayView3<'_, f64>, out_w: usize, out_h: usize) -> Array3<f64> {
    let (h, w, c) = img.dim();
    let mut sums = Array3::<f64>::zeros((out_h, out_w, c));
    let mut counts = Array2::<f64>::zeros((out_h, out_w));
    for y in 0..h {
        let gy = cell_of(y, h, out_h);
        for x in 0..w {
            let gx = cell_of(x, w, out_w);
            counts[[gy, gx]] += 1.0;
            for k in 0..c {
                sums[[gy, gx, k]] += img[[y, x, k]];
            }
        }
    }
    for ((gy, gx, k), v) in sums.indexed_iter_mut() {
        let n = counts[[gy, gx]];
        if n > 0.0 {
            *v /= n;
        } else {
            *v = img[[gy * h / out_h, gx * w / out_w, k]];
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    /// scikit-image 0.2x `rgb2lab` values (D65, 2°), see
    /// `reference/tests/data/pixelart/make_lab.py`.
    #[test]
    fn lab_matches_scikit_image() {
        let text = include_str!("../../tests/data/pixelart/rgb2lab.txt");
        let mut n = 0;
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            let lab = srgb_to_lab([v[0] / 255.0, v[1] / 255.0, v[2] / 255.0]);
            for k in 0..3 {
                assert!((lab[k] - v[3 + k]).abs() < 1e-2, "{line}: {lab:?}");
            }
            assert_eq!(lab_to_srgb8(lab), [v[0] as u8, v[1] as u8, v[2] as u8]);
            n += 1;
        }
        assert!(n >= 8);
    }

    #[test]
    fn delta_e_is_euclidean() {
        // 3-4-12 gives 13.
        assert_eq!(delta_e([50.0, 3.0, 4.0], [50.0 + 12.0, 0.0, 0.0]), 13.0);
    }

    #[test]
    fn box_downsample_averages_cells() {
        // 4×2 one-channel image into 2×1: means of the left and right halves.
        let img = array![[1.0, 3.0, 10.0, 20.0], [5.0, 7.0, 30.0, 40.0]]
            .into_shape_with_order((2, 4, 1))
            .unwrap();
        let d = box_downsample(img.view(), 2, 1);
        assert_eq!(d.dim(), (1, 2, 1));
        assert_eq!(d[[0, 0, 0]], 4.0);
        assert_eq!(d[[0, 1, 0]], 25.0);
        assert_eq!(cell_of(255, 256, 22), 21);
        assert_eq!(cell_of(11, 256, 22), 0);
        assert_eq!(cell_of(12, 256, 22), 1);
    }

    #[test]
    fn box_downsample_of_an_enlargement_repeats_pixels() {
        // 2×1 into 4×1: cells 0 and 2 hold pixels 0 and 1 (⌊c·4/2⌋), cells 1 and 3 are empty
        // and take the pixel at their corner, ⌊1·2/4⌋ = 0 and ⌊3·2/4⌋ = 1.
        let img = array![[1.0, 7.0]].into_shape_with_order((1, 2, 1)).unwrap();
        let d = box_downsample(img.view(), 4, 1);
        assert_eq!(d.into_raw_vec_and_offset().0, vec![1.0, 1.0, 7.0, 7.0]);
    }
}
