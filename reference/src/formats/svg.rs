//! The SVG documents the reference writes (A2's line styles, A5's stipples): one group of
//! shapes on a white canvas whose `viewBox` is in pixels (1 user unit = 1 input pixel), numbers
//! with 3 decimals so that the text is deterministic.
//!
//! Written by hand: a document is a fixed header and one element per shape, and a writer crate
//! would add nothing but a dependency and less control over the number format.
//!
//! References: W3C, Scalable Vector Graphics (SVG) 1.1, Sec. 5.1 (the `svg` element), 8.3
//! (path data), 9.3 (circle).

/// The document of `shapes` (whole elements, one per line, each ending in `\n`) in one `<g>`
/// with attributes `group` (e.g. `fill="black"`) on a white `width` × `height` canvas.
pub fn document(width: usize, height: usize, group: &str, shapes: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\">\n\
         <rect width=\"{width}\" height=\"{height}\" fill=\"white\"/>\n\
         <g {group}>\n{shapes}</g>\n</svg>\n"
    )
}

/// `v` with 3 decimals, negative zero written as `0.000`.
pub fn num(v: f64) -> String {
    let t = format!("{v:.3}");
    if t == "-0.000" {
        "0.000".into()
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_decimals_and_no_negative_zero() {
        assert_eq!(num(2.25), "2.250");
        assert_eq!(num(-0.0001), "0.000");
        assert_eq!(num(-1.5), "-1.500");
    }

    #[test]
    fn a_document_is_a_white_canvas_with_one_group() {
        assert_eq!(
            document(4, 3, "fill=\"black\"", "<circle cx=\"1\" cy=\"2\" r=\"1\"/>\n"),
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"3\" viewBox=\"0 0 4 3\">\n\
             <rect width=\"4\" height=\"3\" fill=\"white\"/>\n\
             <g fill=\"black\">\n\
             <circle cx=\"1\" cy=\"2\" r=\"1\"/>\n\
             </g>\n\
             </svg>\n"
        );
    }
}
