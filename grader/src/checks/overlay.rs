//! Stroke overlays for the report: the input photo, faded to light gray, with the strokes a
//! check blames drawn over it in the colours of [`crate::report::Look::Strokes`] (what was
//! found in vermillion, what the check expected in blue), so that a student sees where the
//! strokes go wrong instead of a number. Drawn with `tiny-skia` (antialiased, round caps),
//! at most [`MAX_SEGMENTS`] segments, at the photo's size (the engine shrinks the picture to
//! the report's size later).

use ndarray::ArrayView2;
use tiny_skia::{Color, LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::report::{Look, Picture, INK_EXTRA, INK_MISSING};

/// The most segments an overlay draws (the worst first, as the caller orders them).
pub const MAX_SEGMENTS: usize = 2000;

/// What a segment of an overlay shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The student's stroke (or the part of it the check blames), in vermillion.
    Found,
    /// What the check expected there, in blue.
    Expected,
}

/// One straight segment `[x, y]` → `[x, y]` (px, x right, y down) of an overlay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Where it starts.
    pub from: [f64; 2],
    /// Where it ends.
    pub to: [f64; 2],
    /// What it shows.
    pub role: Role,
}

/// The photo `gray` (in [0, 1]) faded to `0.6 + 0.4 · gray`, with `segments` drawn over it,
/// the first [`MAX_SEGMENTS`] only, each 1.5 px wide with round caps (a zero-length segment
/// is a dot): an RGB picture ([`Look::Strokes`]). `None` for an empty photo.
pub fn stroke_overlay(gray: ArrayView2<'_, f64>, segments: &[Segment]) -> Option<Picture> {
    let (height, width) = gray.dim();
    let mut pixmap = Pixmap::new(u32::try_from(width).ok()?, u32::try_from(height).ok()?)?;
    for (pixel, &v) in pixmap.pixels_mut().iter_mut().zip(gray.iter()) {
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        let level = (255.0 * (0.6 + 0.4 * v)).round() as u8;
        *pixel = tiny_skia::ColorU8::from_rgba(level, level, level, 255).premultiply();
    }
    let stroke = Stroke {
        width: 1.5,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    for role in [Role::Expected, Role::Found] {
        let mut pb = PathBuilder::new();
        for s in segments
            .iter()
            .take(MAX_SEGMENTS)
            .filter(|s| s.role == role)
        {
            let finite = s.from.iter().chain(&s.to).all(|v| v.is_finite());
            if !finite {
                continue;
            }
            pb.move_to(s.from[0] as f32, s.from[1] as f32);
            pb.line_to(s.to[0] as f32, s.to[1] as f32);
        }
        let Some(path) = pb.finish() else {
            continue;
        };
        let [r, g, b] = match role {
            Role::Found => INK_EXTRA,
            Role::Expected => INK_MISSING,
        };
        let mut paint = Paint::default();
        paint.set_color(Color::from_rgba8(r, g, b, 255));
        paint.anti_alias = true;
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    let values = pixmap
        .pixels()
        .iter()
        .flat_map(|p| {
            // Opaque throughout, so premultiplied equals straight colour.
            [p.red(), p.green(), p.blue()].map(|c| f64::from(c) / 255.0)
        })
        .collect();
    Some(Picture {
        width,
        height,
        look: Look::Strokes,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn found_strokes_are_vermillion_expected_ones_blue_on_the_faded_photo() {
        let photo = ndarray::Array2::zeros((20, 30));
        let picture = stroke_overlay(
            photo.view(),
            &[
                Segment {
                    from: [2.0, 5.0],
                    to: [27.0, 5.0],
                    role: Role::Found,
                },
                Segment {
                    from: [2.0, 15.0],
                    to: [27.0, 15.0],
                    role: Role::Expected,
                },
            ],
        )
        .unwrap();
        assert_eq!((picture.width, picture.height), (30, 20));
        let at = |x: usize, y: usize| -> [u8; 3] {
            let i = 3 * (y * 30 + x);
            std::array::from_fn(|k| (picture.values[i + k] * 255.0).round() as u8)
        };
        // A black photo faded to 0.6 · 255 = 153; the line centres in their colours.
        assert_eq!(at(15, 10), [153, 153, 153]);
        let (found, expected) = (at(15, 5), at(15, 15));
        assert!(found[0] > found[2] + 100, "{found:?}");
        assert!(expected[2] > expected[0] + 100, "{expected:?}");
        // Deterministic.
        assert_eq!(
            stroke_overlay(photo.view(), &[]).unwrap().values,
            stroke_overlay(photo.view(), &[]).unwrap().values
        );
    }
}
