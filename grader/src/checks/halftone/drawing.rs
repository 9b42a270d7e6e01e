//! The line styles of a halftone submission judged against the student's **own** geometry
//! (Ahmed, NPAR 2014, Sec. 4): the grader draws the student's regions (edges, tiles, loops) or
//! tour (path) with the reference's renderer and correlates the two images after a blur at the
//! line-width scale, so that another antialiasing renderer (a supersampled box filter, analytic
//! coverage) or another line width does not matter, and a subdivision that differs from the
//! canonical one is judged by its own drawing.

use ndarray::{Array2, ArrayView2};
use npar_ref::halftone::{render, Cut, Polyline, Region};

use crate::metrics;

/// A style the grader can redraw from the student's files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Every region's outline.
    Edges,
    /// Left and bottom edges, inset.
    Tiles,
    /// Loops around the cuts (the course's reading or the seed paper's).
    Loops,
    /// The closed tour.
    Path,
}

impl Style {
    /// The style of a file name (`edges.png` → edges).
    pub fn of_file(name: &str) -> Option<Self> {
        match name.strip_suffix(".png")? {
            "edges" => Some(Style::Edges),
            "tiles" => Some(Style::Tiles),
            "loops" => Some(Style::Loops),
            "path" => Some(Style::Path),
            _ => None,
        }
    }
}

/// The student's regions as the reference's [`Region`]s, each with the cut that separated it
/// from its sibling.
pub fn as_regions(regions: &[[f64; 4]], cuts: &[Option<Cut>]) -> Vec<Region> {
    regions
        .iter()
        .zip(cuts)
        .map(|(r, &last_cut)| Region {
            x0: r[0],
            y0: r[1],
            x1: r[2],
            y1: r[3],
            last_cut,
        })
        .collect()
}

/// The drawings the student's image may match, by name: one for most styles, the course's
/// and the seed paper's reading for loops.
pub fn expected_drawings(
    style: Style,
    regions: &[Region],
    path: &[(f64, f64)],
    inset: f64,
) -> Vec<(&'static str, Vec<Polyline>)> {
    match style {
        Style::Edges => vec![("the outlines of your regions", render::edges(regions))],
        Style::Tiles => vec![(
            "the left and bottom edges of your regions",
            render::tiles(regions, inset),
        )],
        Style::Loops => vec![
            (
                "one loop around each cut of your regions (the handout's reading)",
                render::loops(regions, inset),
            ),
            (
                "both inset edges parallel to each of your regions' cuts with connectors across the cuts (the seed paper's reading)",
                render::loops_per_region(regions, inset),
            ),
        ],
        Style::Path => vec![(
            "your tour.npy through your points.npy",
            vec![Polyline {
                points: path.to_vec(),
                closed: true,
            }],
        )],
    }
}

/// Pearson correlation of the ink of `submitted` and `drawn` after a Gaussian blur of `sigma`
/// px. An image of one value (nothing drawn) correlates with nothing: 0.
pub fn correlation(
    submitted: ArrayView2<'_, f64>,
    drawn: ArrayView2<'_, f64>,
    sigma: f64,
) -> Result<f64, String> {
    let blur = |a: ArrayView2<'_, f64>| -> Result<Array2<f64>, String> {
        metrics::gaussian_blur(a, sigma).map_err(|e| e.to_string())
    };
    let (a, b) = (blur(submitted)?, blur(drawn)?);
    match metrics::block_density_correlation(a.view(), b.view(), 1) {
        Ok(r) => Ok(r),
        Err(metrics::MetricError::Undefined { .. }) => Ok(0.0),
        Err(e) => Err(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drawing_correlates_with_itself_and_not_with_a_shifted_one() {
        let r = |x0, x1| Region {
            x0,
            y0: 0.0,
            x1,
            y1: 16.0,
            last_cut: Some(Cut::Vertical),
        };
        let regions = [r(0.0, 7.0), r(7.0, 16.0)];
        let drawn = |rs: &[Region]| render::render_lines(&render::edges(rs), 0.5, 16, 16).unwrap();
        let own = drawn(&regions);
        assert!((correlation(own.view(), own.view(), 1.0).unwrap() - 1.0).abs() < 1e-12);
        // The cut moved by 4 px: the outline of the image still matches, the cut does not.
        let moved = drawn(&[r(0.0, 3.0), r(3.0, 16.0)]);
        let c = correlation(moved.view(), own.view(), 1.0).unwrap();
        assert!(c < 0.8, "{c}");
        let white = Array2::from_elem((16, 16), 1.0);
        assert_eq!(correlation(white.view(), own.view(), 1.0).unwrap(), 0.0);
        assert_eq!(Style::of_file("loops.png"), Some(Style::Loops));
        assert_eq!(Style::of_file("dots.png"), None);
    }
}
