//! Drawing the results: the Voronoi mosaic (each cell filled with the mean colour of the photo
//! over its pixels) and the stipples as SVG circles. The stipples raster is
//! [`crate::halftone::render::render_dots`], the same antialiased black disks as A2's dots.
//!
//! References: A. Secord, "Weighted Voronoi Stippling", NPAR 2002, Sec. 4 (stipples of one
//! radius); W3C, Scalable Vector Graphics (SVG) 1.1, Sec. 9.3 (`circle`).

use std::fmt::Write;

use crate::formats::svg::{document, num};
use ndarray::{Array3, ArrayView2, ArrayView3};

/// The mean colour of `rgb` (`(H, W, 3)`) over each label's pixels: entry `l` is the mean over
/// the pixels where `labels` (`(H, W)`) is `l`, `None` for a label with no pixel. The vector is
/// as long as the largest label + 1. Sums run in row-major pixel order.
///
/// Pixels outside the `(H, W)` the two arrays have in common are left out.
pub fn cell_colours(
    labels: ArrayView2<'_, usize>,
    rgb: ArrayView3<'_, f64>,
) -> Vec<Option<[f64; 3]>> {
    let (h, w) = labels.dim();
    let (h, w) = (h.min(rgb.dim().0), w.min(rgb.dim().1));
    let n = labels.iter().max().map_or(0, |&m| m + 1);
    let mut sums = vec![[0.0f64; 4]; n];
    for r in 0..h {
        for c in 0..w {
            let s = &mut sums[labels[(r, c)]];
            for k in 0..3 {
                s[k] += rgb[(r, c, k)];
            }
            s[3] += 1.0;
        }
    }
    sums.into_iter()
        .map(|[r, g, b, k]| (k > 0.0).then(|| [r / k, g / k, b / k]))
        .collect()
}

/// The Voronoi mosaic: an `(H, W, 3)` RGB image in [0, 1] where every pixel has the mean colour
/// of its cell ([`cell_colours`]); `labels` is `(H, W)`, `rgb` `(H, W, 3)`.
pub fn mosaic(labels: ArrayView2<'_, usize>, rgb: ArrayView3<'_, f64>) -> Array3<f64> {
    let colours = cell_colours(labels, rgb);
    let (h, w) = labels.dim();
    Array3::from_shape_fn((h, w, 3), |(r, c, k)| {
        colours[labels[(r, c)]].map_or(0.0, |m| m[k])
    })
}

/// The SVG document of black disks of `radius` px at `sites` (`(x, y)` px) on a white
/// `width` × `height` canvas, `viewBox` in pixels, coordinates with 3 decimals.
pub fn stipples_svg(sites: &[[f64; 2]], radius: f64, width: usize, height: usize) -> String {
    let r = num(radius);
    let mut s = String::new();
    for p in sites {
        // Writing into a String cannot fail.
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\"/>",
            num(p[0]),
            num(p[1])
        );
    }
    document(width, height, "fill=\"black\" stroke=\"none\"", &s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array3};

    #[test]
    fn mosaic_fills_each_cell_with_its_mean() {
        // Cell 0 = left column (red 1 and 0.5: mean 0.75), cell 2 = right column; label 1 has
        // no pixel.
        let labels = array![[0usize, 2], [0, 2]];
        let mut rgb = Array3::zeros((2, 2, 3));
        rgb[(0, 0, 0)] = 1.0;
        rgb[(1, 0, 0)] = 0.5;
        rgb[(0, 1, 2)] = 0.2;
        let colours = cell_colours(labels.view(), rgb.view());
        assert_eq!(
            colours,
            vec![Some([0.75, 0.0, 0.0]), None, Some([0.0, 0.0, 0.1])]
        );
        let m = mosaic(labels.view(), rgb.view());
        assert_eq!(m[(1, 0, 0)], 0.75);
        assert_eq!(m[(1, 1, 2)], 0.1);
    }

    #[test]
    fn svg_has_one_circle_per_site() {
        let svg = stipples_svg(&[[1.0, 2.5], [3.25, -0.0001]], 1.0, 4, 3);
        assert!(svg.contains("<circle cx=\"1.000\" cy=\"2.500\" r=\"1.000\"/>\n"));
        assert!(svg.contains("<circle cx=\"3.250\" cy=\"0.000\" r=\"1.000\"/>\n"));
        assert_eq!(svg.matches("<circle").count(), 2);
        assert!(
            svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"3\"")
        );
    }
}
