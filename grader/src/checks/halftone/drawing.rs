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

/// The Dice overlap of the ink of `submitted` and `drawn` (ink = 1 − intensity), pixel for
/// pixel, unblurred: `2 Σ min(a, b) / (Σ a + Σ b)`, 1 for the same dots, lower for dots of
/// another size or shape or at other places; and the ink ratio `Σ a / Σ b`. Both blank: 1.
pub fn ink_overlap(submitted: ArrayView2<'_, f64>, drawn: ArrayView2<'_, f64>) -> (f64, f64) {
    let (mut both, mut a, mut b) = (0.0, 0.0, 0.0);
    for (&s, &d) in submitted.iter().zip(drawn.iter()) {
        let (s, d) = ((1.0 - s).clamp(0.0, 1.0), (1.0 - d).clamp(0.0, 1.0));
        both += s.min(d);
        a += s;
        b += d;
    }
    if a + b <= 0.0 {
        return (1.0, 1.0);
    }
    (2.0 * both / (a + b), a / b.max(1e-12))
}

/// A pixel of the grader's drawing is on a line where its ink is at least this: with
/// `line_width` 0.5 the pixels a line crosses near its middle, and where lines overlap; the
/// thinner flanks are left out, where an aliased renderer (PIL's lines on a 4× canvas, box
/// downsampled) legitimately puts little ink.
const LINE_INK: f64 = 0.35;
/// A line pixel is a hole where the student's ink is below this fraction of the grader's.
const HOLE: f64 = 0.35;

/// Holes in the student's lines: among the pixels the grader's drawing inks at least
/// [`LINE_INK`] and next to which (8-neighbours) the student's drawing has ink, the fraction
/// where the student's ink is below [`HOLE`] of the grader's, after scaling the grader's by `scale`
/// (the median ratio of the two inks on the line pixels, clamped to [0.5, 2]: a darker or
/// lighter renderer is not a hole). A drawing on a uint8 canvas that wraps past 255 turns the
/// pixels where lines overlap light; an empty drawing is all holes. Returns (fraction,
/// pixels counted, scale).
pub fn holes(submitted: ArrayView2<'_, f64>, drawn: ArrayView2<'_, f64>) -> (f64, usize, f64) {
    let (h, w) = drawn.dim();
    let ink = |a: ArrayView2<'_, f64>, r: usize, c: usize| (1.0 - a[(r, c)]).clamp(0.0, 1.0);
    let mut ratios: Vec<f64> = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let e = ink(drawn, r, c);
            if e >= LINE_INK {
                ratios.push(ink(submitted, r, c) / e);
            }
        }
    }
    if ratios.is_empty() {
        return (0.0, 0, 1.0);
    }
    ratios.sort_by(f64::total_cmp);
    let scale = ratios[ratios.len() / 2].clamp(0.5, 2.0);
    let (mut counted, mut holes) = (0usize, 0usize);
    for r in 0..h {
        for c in 0..w {
            let e = ink(drawn, r, c);
            if e < LINE_INK {
                continue;
            }
            let want = HOLE * scale * e;
            let mut near = false;
            for (dr, dc) in [
                (-1i64, -1i64),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                if rr >= 0
                    && cc >= 0
                    && (rr as usize) < h
                    && (cc as usize) < w
                    && ink(submitted, rr as usize, cc as usize) >= want
                {
                    near = true;
                    break;
                }
            }
            if !near {
                continue;
            }
            counted += 1;
            if ink(submitted, r, c) < want {
                holes += 1;
            }
        }
    }
    if counted == 0 {
        return (1.0, 0, scale);
    }
    (holes as f64 / counted as f64, counted, scale)
}

/// How much of the gaps the inset leaves the student's drawing fills: over the pixels where
/// the grader's tiles drawn without inset (`full`) ink at least 0.1 more than with it
/// (`inset`), `Σ (a / scale − inset) / Σ (full − inset)` (ink = 1 − intensity), 0 when the
/// gaps are as empty as the grader's, 1 when they are inked as without inset. `None` when there
/// is no gap (every edge too short to shorten, or none).
pub fn inset_fill(
    submitted: ArrayView2<'_, f64>,
    inset: ArrayView2<'_, f64>,
    full: ArrayView2<'_, f64>,
    scale: f64,
) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for ((&s, &i), &f) in submitted.iter().zip(inset.iter()).zip(full.iter()) {
        let (s, i, f) = (1.0 - s, 1.0 - i, 1.0 - f);
        if f - i >= 0.1 {
            num += s.clamp(0.0, 1.0) / scale - i;
            den += f - i;
        }
    }
    (den > 0.0).then(|| (num / den).max(0.0))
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

    #[test]
    fn dots_are_measured_by_size_shape_and_place() {
        let points = [(5.0, 5.0), (12.0, 6.0), (6.0, 12.0)];
        let own = render::render_dots(&points, 1.5, 18, 18).unwrap();
        let (dice, ratio) = ink_overlap(own.view(), own.view());
        assert!((dice - 1.0).abs() < 1e-12 && (ratio - 1.0).abs() < 1e-12);
        // One black pixel per point: the place is right, the size is not.
        let mut one = Array2::from_elem((18, 18), 1.0);
        for &(x, y) in &points {
            one[(y as usize, x as usize)] = 0.0;
        }
        let (dice, ratio) = ink_overlap(one.view(), own.view());
        assert!(dice < 0.5 && ratio < 0.5, "{dice} {ratio}");
        // A blob covering the dots and their surroundings (a thresholded photo).
        let blob =
            Array2::from_shape_fn((18, 18), |(r, c)| if r < 14 && c < 14 { 0.0 } else { 1.0 });
        let (dice, ratio) = ink_overlap(blob.view(), own.view());
        assert!(dice < 0.4 && ratio > 3.0, "{dice} {ratio}");
        let white = Array2::from_elem((18, 18), 1.0);
        assert_eq!(ink_overlap(white.view(), white.view()), (1.0, 1.0));
        assert_eq!(ink_overlap(white.view(), own.view()).0, 0.0);
    }

    #[test]
    fn wrapped_ink_is_a_hole_and_a_darker_renderer_is_not() {
        let line = [Polyline {
            points: vec![(2.0, 8.2), (14.0, 8.2), (14.0, 2.0)],
            closed: false,
        }];
        // 1 px wide: its pixels hold at least LINE_INK (tiny-skia's 0.5 px hairlines spread
        // thinner over two rows).
        let drawn = render::render_lines(&line, 1.0, 16, 16).unwrap();
        let (value, counted, scale) = holes(drawn.view(), drawn.view());
        assert_eq!(value, 0.0);
        assert!(
            counted >= 10 && (scale - 1.0).abs() < 1e-12,
            "{counted} {scale}"
        );
        // Twice as dark everywhere (clipped): no holes.
        let dark = drawn.mapv(|v| (1.0 - 2.0 * (1.0 - v)).max(0.0));
        assert_eq!(holes(dark.view(), drawn.view()).0, 0.0);
        // Every other line pixel turned white: about half are holes.
        let mut k = 0;
        let holed = drawn.mapv(|v| {
            if v <= 0.65 {
                k += 1;
                if k % 2 == 0 {
                    return 1.0;
                }
            }
            v
        });
        let (value, _, _) = holes(holed.view(), drawn.view());
        assert!((0.4..=0.75).contains(&value), "{value}");
        // Nothing drawn: all holes.
        let white = Array2::from_elem((16, 16), 1.0);
        assert_eq!(holes(white.view(), drawn.view()).0, 1.0);
    }

    #[test]
    fn tiles_without_the_inset_fill_its_gaps() {
        let r = |x0, y0, x1, y1| Region {
            x0,
            y0,
            x1,
            y1,
            last_cut: Some(Cut::Vertical),
        };
        let regions = [
            r(0.0, 0.0, 8.0, 8.0),
            r(8.0, 0.0, 16.0, 8.0),
            r(0.0, 8.0, 8.0, 16.0),
            r(8.0, 8.0, 16.0, 16.0),
        ];
        let with = render::render_lines(&render::tiles(&regions, 0.5), 0.5, 16, 16).unwrap();
        let without = render::render_lines(&render::tiles(&regions, 0.0), 0.5, 16, 16).unwrap();
        let own = inset_fill(with.view(), with.view(), without.view(), 1.0).unwrap();
        let full = inset_fill(without.view(), with.view(), without.view(), 1.0).unwrap();
        assert!(own < 1e-9 && (full - 1.0).abs() < 1e-9, "{own} {full}");
        assert_eq!(inset_fill(with.view(), with.view(), with.view(), 1.0), None);
    }
}
