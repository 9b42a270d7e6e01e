//! SVG output of the line styles, for pen plotters: one `<path>` per polyline, black strokes on
//! no fill, in the shared [`crate::formats::svg`] document.
//!
//! References: W3C, Scalable Vector Graphics (SVG) 1.1, Sec. 8.3 (path data).

use std::fmt::Write;

use super::render::Polyline;
use crate::formats::svg::{document, num};

/// The SVG document of `lines` stroked `line_width` px wide on a white `width` × `height`
/// canvas (`viewBox` in pixels, so 1 user unit = 1 input pixel).
pub fn to_svg(lines: &[Polyline], line_width: f64, width: usize, height: usize) -> String {
    let group = format!(
        "fill=\"none\" stroke=\"black\" stroke-width=\"{}\" stroke-linecap=\"butt\" \
         stroke-linejoin=\"miter\"",
        num(line_width)
    );
    let mut s = String::new();
    for line in lines {
        let mut d = String::new();
        for (i, &(x, y)) in line.points.iter().enumerate() {
            let cmd = if i == 0 { 'M' } else { 'L' };
            let _ = write!(
                d,
                "{}{cmd}{} {}",
                if i == 0 { "" } else { " " },
                num(x),
                num(y)
            );
        }
        if d.is_empty() {
            continue;
        }
        if line.closed {
            d.push_str(" Z");
        }
        // Writing into a String cannot fail.
        let _ = writeln!(s, "<path d=\"{d}\"/>");
    }
    document(width, height, &group, &s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_one_path_per_polyline() {
        let lines = [
            Polyline {
                points: vec![(0.0, 0.5), (2.25, -0.0001)],
                closed: false,
            },
            Polyline {
                points: vec![(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)],
                closed: true,
            },
        ];
        let svg = to_svg(&lines, 0.5, 4, 3);
        let expected = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"3\" viewBox=\"0 0 4 3\">\n\
<rect width=\"4\" height=\"3\" fill=\"white\"/>\n\
<g fill=\"none\" stroke=\"black\" stroke-width=\"0.500\" stroke-linecap=\"butt\" stroke-linejoin=\"miter\">\n\
<path d=\"M0.000 0.500 L2.250 0.000\"/>\n\
<path d=\"M1.000 1.000 L2.000 1.000 L2.000 2.000 Z\"/>\n\
</g>\n</svg>\n";
        assert_eq!(svg, expected);
    }
}
