//! Image artifacts of a report: one PNG per [`Picture`] of a check (expected, submitted,
//! difference), drawn as its [`Look`] says, the file names they are written under beside the
//! report, and the small legend PNGs (colour bars, the orientation wheel) the HTML page shows
//! beside them.
//!
//! Colours: gray and RGB pictures as they are; similarity maps as the heat map of
//! [`heat_color`], which follows the usual reading of SSIM maps (Wang et al., "Image quality
//! assessment: from error visibility to structural similarity", IEEE TIP 2004, Fig. 5): dark
//! where the images agree, bright where they differ; arrays with the perceptually uniform
//! viridis map and differences with inferno (both from the `colorous` crate, so no colour
//! table is copied by hand), black = identical; tangent fields as an orientation wheel (hue
//! = angle mod 180°, from `colorous`'s cyclic sinebow); ink differences in the two
//! colour-blind-safe colours [`INK_MISSING`] (blue) and [`INK_EXTRA`] (vermillion) of Okabe
//! and Ito's palette ("Color Universal Design", 2002).

use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

use super::{CheckResult, Look, Picture, Report, ReportError};

/// The three images a check may carry, each written as one artifact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArtifactKind {
    /// The canonical image or array, drawn as its [`Look`] says.
    Expected,
    /// The submitted image or array.
    Submitted,
    /// Where they differ.
    Difference,
}

impl ArtifactKind {
    /// Every kind, in the order the artifacts are written and shown.
    pub const ALL: [ArtifactKind; 3] = [
        ArtifactKind::Expected,
        ArtifactKind::Submitted,
        ArtifactKind::Difference,
    ];

    /// What the Markdown table heads the image with: `expected`, `submitted`, `difference`.
    pub fn label(self) -> &'static str {
        match self {
            ArtifactKind::Expected => "expected",
            ArtifactKind::Submitted => "submitted",
            ArtifactKind::Difference => "difference",
        }
    }

    /// The end of the artifact's file name: `expected.png`, `submitted.png`, `diff.png`.
    pub fn suffix(self) -> &'static str {
        match self {
            ArtifactKind::Expected => "expected.png",
            ArtifactKind::Submitted => "submitted.png",
            ArtifactKind::Difference => "diff.png",
        }
    }

    /// The artifact's file name for the check `id`: `<safe id>.<suffix>`, e.g.
    /// `astronaut_lines.ssim.diff.png` for `astronaut/lines.ssim`.
    pub fn file_name(self, id: &str) -> String {
        format!("{}.{}", safe_file_stem(id), self.suffix())
    }

    /// The check's picture of this kind, if it carries one.
    pub fn image(self, check: &CheckResult) -> Option<&Picture> {
        let images = check.images.as_deref()?;
        match self {
            ArtifactKind::Expected => images.expected.as_ref(),
            ArtifactKind::Submitted => images.submitted.as_ref(),
            ArtifactKind::Difference => images.difference.as_ref(),
        }
    }
}

/// A file-name stem made from a check id: ASCII letters, digits, `.`, `-` and `_` are kept,
/// every other character (`/`, spaces, `\`, `:`, non-ASCII, ...) becomes `_`, leading dots
/// become `_` (no hidden files, no `..`), and an empty id gives `check`.
///
/// `astronaut/lines.ssim` → `astronaut_lines.ssim`. Distinct ids can give the same stem
/// (`a/b` and `a_b`); [`super::render`] rejects a report where that happens.
pub fn safe_file_stem(id: &str) -> String {
    let mut leading = true;
    let stem: String = id
        .chars()
        .map(|c| {
            let keep = c.is_ascii_alphanumeric() || c == '-' || c == '_' || (c == '.' && !leading);
            leading &= c == '.';
            if keep {
                c
            } else {
                '_'
            }
        })
        .collect();
    if stem.is_empty() {
        "check".to_owned()
    } else {
        stem
    }
}

/// The file names of the artifacts the writers draw for `check`, one per image it carries, in
/// the order expected, submitted, difference (`<safe id>.expected.png`, `.submitted.png`,
/// `.diff.png`); empty for a check without images. The engine may store these in
/// [`CheckResult::artifacts`]; [`Report::fill_artifacts`] does so.
pub fn artifact_names(check: &CheckResult) -> Vec<String> {
    ArtifactKind::ALL
        .into_iter()
        .filter(|kind| kind.image(check).is_some())
        .map(|kind| kind.file_name(&check.id))
        .collect()
}

/// The heat-map colour of one value of a similarity map, as 8-bit sRGB `[r, g, b]`.
///
/// Parameters: `similarity` in [0, 1], 1 = identical; values outside are clamped and NaN is
/// drawn as 0 (unknown counts as different). The ramp runs over `t = 1 − similarity` through
/// four stops, linearly between them, each channel rounded:
///
/// | t   | similarity | colour                  |
/// |-----|------------|-------------------------|
/// | 0   | 1          | (0, 0, 64) dark blue    |
/// | 0.4 | 0.6        | (192, 0, 0) red         |
/// | 0.7 | 0.3        | (255, 128, 0) orange    |
/// | 1   | 0          | (255, 255, 0) yellow    |
///
/// Its luminance rises with `t`, so the map also reads in gray.
pub fn heat_color(similarity: f64) -> [u8; 3] {
    const STOPS: [(f64, [f64; 3]); 4] = [
        (0.0, [0.0, 0.0, 64.0]),
        (0.4, [192.0, 0.0, 0.0]),
        (0.7, [255.0, 128.0, 0.0]),
        (1.0, [255.0, 255.0, 0.0]),
    ];
    let t = if similarity.is_nan() {
        1.0
    } else {
        1.0 - similarity.clamp(0.0, 1.0)
    };
    let upper = STOPS
        .iter()
        .position(|&(at, _)| t <= at)
        .unwrap_or(STOPS.len() - 1)
        .max(1);
    let (t0, c0) = STOPS[upper - 1];
    let (t1, c1) = STOPS[upper];
    let w = (t - t0) / (t1 - t0);
    std::array::from_fn(|i| (c0[i] + w * (c1[i] - c0[i])).round() as u8)
}

/// Draws every image of every check as PNG, named by [`artifact_names`], in report order.
pub(super) fn render_artifacts(report: &Report) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    let mut artifacts = Vec::new();
    for check in &report.checks {
        for kind in ArtifactKind::ALL {
            let Some(image) = kind.image(check) else {
                continue;
            };
            let png = encode(image).map_err(|problem| ReportError::Check {
                id: check.id.clone(),
                problem: format!("{} image: {problem}", kind.label()),
            })?;
            artifacts.push((kind.file_name(&check.id), png));
        }
    }
    Ok(artifacts)
}

/// The colour of a pixel where the expected image has ink and the submitted one has none
/// (Okabe–Ito blue).
pub const INK_MISSING: [u8; 3] = [0, 114, 178];
/// The colour of a pixel where the submitted image has ink the expected one has not
/// (Okabe–Ito vermillion).
pub const INK_EXTRA: [u8; 3] = [213, 94, 0];
/// Ink in both images.
const INK_BOTH: [u8; 3] = [64, 64, 64];
/// Ink in neither.
const INK_NONE: [u8; 3] = [255, 255, 255];
/// A value that is not a finite number, in an array picture.
const NOT_A_NUMBER: [u8; 3] = [128, 128, 128];

/// `v` in [0, 1] (clamped, NaN → 0) on a `colorous` gradient.
fn on_gradient(gradient: colorous::Gradient, v: f64) -> [u8; 3] {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let c = gradient.eval_continuous(v);
    [c.r, c.g, c.b]
}

/// Steps of the colour maps of arrays and differences: `t` is drawn at the nearest of
/// `LEVELS + 1` evenly spaced colours. The eye tells no more apart, and flat runs of one
/// colour keep the PNGs small (a continuous map of a noisy array compresses as noise).
const LEVELS: f64 = 64.0;

/// `t` rounded to the nearest of the map's steps ([`LEVELS`]).
fn stepped(t: f64) -> f64 {
    (t * LEVELS).round() / LEVELS
}

/// The viridis colour of `v` on the scale `lo` (darkest) .. `hi` (brightest); gray for a
/// value that is not finite. A scale of zero width draws everything at its middle.
pub fn scalar_color(v: f64, lo: f64, hi: f64) -> [u8; 3] {
    if !v.is_finite() {
        return NOT_A_NUMBER;
    }
    let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    on_gradient(colorous::VIRIDIS, stepped(t.clamp(0.0, 1.0)))
}

/// The inferno colour of a difference `d` ≥ 0 on the scale 0 (black) .. `hi`; NaN counts as
/// the largest difference.
pub fn error_color(d: f64, hi: f64) -> [u8; 3] {
    let t = if d.is_nan() {
        1.0
    } else if hi > 0.0 {
        d / hi
    } else if d > 0.0 {
        1.0
    } else {
        0.0
    };
    on_gradient(colorous::INFERNO, stepped(t.clamp(0.0, 1.0)))
}

/// The orientation-wheel colour of the tangent `(x, y)`: hue from the angle mod 180° (so
/// `(x, y)` and `(−x, −y)` share it) in steps of 5°, brightness the length clamped to [0, 1]
/// in steps of 1/8 (steps keep the PNGs small, as [`LEVELS`] does).
pub fn orientation_color(x: f64, y: f64) -> [u8; 3] {
    let length = x.hypot(y);
    if !length.is_finite() || length == 0.0 {
        return [0, 0, 0];
    }
    let turn = y.atan2(x).rem_euclid(std::f64::consts::PI) / std::f64::consts::PI;
    let hue = on_gradient(colorous::SINEBOW, ((turn * 36.0).round() / 36.0) % 1.0);
    let k = (length.min(1.0) * 8.0).round() / 8.0;
    hue.map(|c| (f64::from(c) * k).round() as u8)
}

/// The colour of a pixel with `expected` and `submitted` ink in [0, 1] (clamped, NaN → 0):
/// the bilinear blend of ink in neither (white), in both (dark gray), missing
/// ([`INK_MISSING`]) and extra ([`INK_EXTRA`]).
pub fn ink_color(expected: f64, submitted: f64) -> [u8; 3] {
    let unit = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let (e, s) = (unit(expected), unit(submitted));
    std::array::from_fn(|i| {
        let c = (1.0 - e) * (1.0 - s) * f64::from(INK_NONE[i])
            + e * s * f64::from(INK_BOTH[i])
            + e * (1.0 - s) * f64::from(INK_MISSING[i])
            + (1.0 - e) * s * f64::from(INK_EXTRA[i]);
        c.round() as u8
    })
}

/// The RGB colour of one pixel's values `v` of a picture drawn as `look`.
fn pixel_color(look: Look, v: &[f64]) -> [u8; 3] {
    match look {
        Look::Gray => [gray_byte(v[0]); 3],
        Look::Rgb | Look::Strokes => [gray_byte(v[0]), gray_byte(v[1]), gray_byte(v[2])],
        Look::Similarity => heat_color(v[0]),
        Look::Scalar { lo, hi } => scalar_color(v[0], lo, hi),
        Look::Error { hi } => error_color(v[0], hi),
        Look::Orientation => orientation_color(v[0], v[1]),
        Look::Ink => ink_color(v[0], v[1]),
    }
}

/// One picture as 8-bit PNG: gray `round(255 · v)` (v clamped to [0, 1], NaN → 0) for
/// [`Look::Gray`], RGB in the colours of its look otherwise.
pub(super) fn encode(image: &Picture) -> Result<Vec<u8>, String> {
    let channels = image.look.channels();
    let size = image
        .width
        .checked_mul(image.height)
        .and_then(|n| n.checked_mul(channels));
    if size != Some(image.values.len()) {
        return Err(format!(
            "{} values for a {} × {} image of {channels} value{} per pixel",
            image.values.len(),
            image.width,
            image.height,
            if channels == 1 { "" } else { "s" }
        ));
    }
    if image.values.is_empty() {
        return Err(format!("is empty ({} × {})", image.width, image.height));
    }
    let too_large = || format!("{} × {} is too large for PNG", image.width, image.height);
    let width = u32::try_from(image.width).map_err(|_| too_large())?;
    let height = u32::try_from(image.height).map_err(|_| too_large())?;
    let (bytes, color): (Vec<u8>, _) = match image.look {
        Look::Gray => (
            image.values.iter().map(|&v| gray_byte(v)).collect(),
            ExtendedColorType::L8,
        ),
        look => (
            image
                .values
                .chunks_exact(channels)
                .flat_map(|v| pixel_color(look, v))
                .collect(),
            ExtendedColorType::Rgb8,
        ),
    };
    png_bytes(&bytes, width, height, color)
}

/// Raw 8-bit pixels as PNG.
fn png_bytes(
    bytes: &[u8],
    width: u32,
    height: u32,
    color: ExtendedColorType,
) -> Result<Vec<u8>, String> {
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(bytes, width, height, color)
        .map_err(|e| format!("cannot encode as PNG: {e}"))?;
    Ok(png)
}

/// How the colours of a picture drawn as `look` read, in one sentence for text legends
/// (Markdown); `None` for plain gray or colour pictures.
pub fn legend_text(look: Look) -> Option<String> {
    let number = super::format_value;
    Some(match look {
        Look::Gray | Look::Rgb => return None,
        Look::Similarity => "dark blue where the images agree, red, orange, yellow where they differ more and more".to_string(),
        Look::Scalar { lo, hi } => format!(
            "viridis from {} (dark purple) to {} (yellow), values outside clamped, gray where not a number",
            number(lo),
            number(hi)
        ),
        Look::Error { hi } => format!(
            "inferno from 0 (black, no difference) to {} (pale yellow)",
            number(hi)
        ),
        Look::Orientation => "hue = tangent direction mod 180°, dark = short, black = zero".to_string(),
        Look::Ink => "missing ink (expected, absent) in blue, extra ink (not expected) in vermillion, ink in both dark gray".to_string(),
        Look::Strokes => "the photo in light gray, the strokes the check blames in vermillion, what it expected in blue".to_string(),
    })
}

/// Height in px of a colour bar ([`colour_bar_png`]).
pub const BAR_HEIGHT: u32 = 128;
/// Width in px of a colour bar.
pub const BAR_WIDTH: u32 = 14;

/// A vertical colour bar for the pictures drawn as `look` ([`Look::Similarity`],
/// [`Look::Scalar`], [`Look::Error`]): [`BAR_WIDTH`] × [`BAR_HEIGHT`] px, the top row the
/// brightest end of the scale (`hi`, or "differ" for similarity), the bottom row its other
/// end; `None` for looks without a scale.
pub fn colour_bar_png(look: Look) -> Option<Vec<u8>> {
    let color = |t: f64| -> Option<[u8; 3]> {
        match look {
            Look::Similarity => Some(heat_color(1.0 - t)),
            Look::Scalar { .. } => Some(on_gradient(colorous::VIRIDIS, t)),
            Look::Error { .. } => Some(on_gradient(colorous::INFERNO, t)),
            _ => None,
        }
    };
    let mut bytes = Vec::new();
    for row in 0..BAR_HEIGHT {
        let t = 1.0 - f64::from(row) / f64::from(BAR_HEIGHT - 1);
        let c = color(t)?;
        for _ in 0..BAR_WIDTH {
            bytes.extend_from_slice(&c);
        }
    }
    png_bytes(&bytes, BAR_WIDTH, BAR_HEIGHT, ExtendedColorType::Rgb8).ok()
}

/// Side in px of the orientation wheel ([`wheel_png`]).
pub const WHEEL_SIDE: u32 = 65;

/// The orientation wheel: a [`WHEEL_SIDE`]² disc whose pixel at angle θ from the centre (x
/// right, y down, as the pictures' tangents) has the colour of a unit tangent at θ
/// ([`orientation_color`]); white outside the disc.
pub fn wheel_png() -> Vec<u8> {
    let c = f64::from(WHEEL_SIDE - 1) / 2.0;
    let mut bytes = Vec::new();
    for y in 0..WHEEL_SIDE {
        for x in 0..WHEEL_SIDE {
            let (dx, dy) = (f64::from(x) - c, f64::from(y) - c);
            let r = dx.hypot(dy);
            let colour = if r > c || r == 0.0 {
                [255, 255, 255]
            } else {
                orientation_color(dx / r, dy / r)
            };
            bytes.extend_from_slice(&colour);
        }
    }
    png_bytes(&bytes, WHEEL_SIDE, WHEEL_SIDE, ExtendedColorType::Rgb8)
        .expect("a fixed-size wheel encodes")
}

/// `round(255 · v)` for v clamped to [0, 1]; NaN → 0.
fn gray_byte(v: f64) -> u8 {
    if v.is_nan() {
        0
    } else {
        (255.0 * v.clamp(0.0, 1.0)).round() as u8
    }
}

/// The shortest long side a picture is shrunk to: smaller, a difference map is unreadable, so
/// pictures are left out (those of the checks that lost the fewest points first) rather than
/// shrunk further.
pub const MIN_PICTURE_SIDE: usize = 256;

/// `report` with every picture shrunk by `factor` ([`super::Picture::downscaled`]).
fn scaled(report: &Report, factor: usize) -> Report {
    let mut model = report.clone();
    for check in &mut model.checks {
        if let Some(images) = &mut check.images {
            for image in [
                &mut images.expected,
                &mut images.submitted,
                &mut images.difference,
            ]
            .into_iter()
            .flatten()
            {
                *image = image.downscaled(factor);
            }
        }
    }
    model
}

/// Whether every picture of `report` keeps a long side of at least [`MIN_PICTURE_SIDE`] when
/// shrunk by `factor`.
fn shrinkable(report: &Report, factor: usize) -> bool {
    report
        .checks
        .iter()
        .filter_map(|c| c.images.as_deref())
        .flat_map(|i| [&i.expected, &i.submitted, &i.difference])
        .flatten()
        .all(|p| p.width.max(p.height) / factor >= MIN_PICTURE_SIDE)
}

/// A writer's rendering of a report with a note after its summary.
pub(super) type RenderWithNote<'a> =
    &'a dyn Fn(&Report, Option<String>) -> Result<Vec<u8>, ReportError>;

/// What `render` makes of `report` (given a note to put after its summary), at most `budget`
/// bytes unless the text alone is larger: the pictures (only checks that lost points carry
/// them) are first halved while they stay at least [`MIN_PICTURE_SIDE`] px on their long side,
/// then the pictures of the checks that lost the fewest points are left out, one check at a
/// time (ties: the later check first), so the checks that cost most keep readable pictures.
/// The note says which, naming the limit as `under` ("PrairieLearn's 1 MB limit") and where
/// the left-out pictures are as `elsewhere` (a sentence).
pub(super) fn fit_pictures(
    report: &Report,
    budget: usize,
    under: &str,
    elsewhere: &str,
    render: RenderWithNote,
) -> Result<Vec<u8>, ReportError> {
    let mut factor = 1;
    let mut model = report.clone();
    let mut size;
    let shown = |factor: usize| {
        (factor > 1).then(|| {
            format!(
                " Pictures are shown at 1/{factor} of their size to keep this result under {under}."
            )
        })
    };
    loop {
        let bytes = render(&model, shown(factor))?;
        if bytes.len() <= budget {
            return Ok(bytes);
        }
        size = bytes.len();
        if !shrinkable(report, factor * 2) {
            break;
        }
        factor *= 2;
        model = scaled(report, factor);
    }
    // The checks whose pictures go first: least points lost, then the later one.
    let mut order: Vec<usize> = (0..model.checks.len())
        .filter(|&i| model.checks[i].images.is_some())
        .collect();
    let lost = |i: usize| model.checks[i].max_score - model.checks[i].score;
    order.sort_by(|&a, &b| lost(a).total_cmp(&lost(b)).then(b.cmp(&a)));
    // Each check's pictures cost about their PNGs in base64 (plus the label): drop until the
    // estimate fits, then check the real size and drop more while it does not.
    let pngs = render_artifacts(&model)?;
    let costs: Vec<usize> = model
        .checks
        .iter()
        .map(|check| {
            ArtifactKind::ALL
                .into_iter()
                .filter_map(|kind| {
                    let name = kind.file_name(&check.id);
                    pngs.iter()
                        .find(|(n, _)| *n == name)
                        .map(|(_, p)| p.len() * 4 / 3 + 200)
                })
                .sum()
        })
        .collect();
    // Scaled to what the pictures really cost in this format (the HTML page adds the input
    // photo beside each check's pictures): the size with them minus the size without.
    let mut bare = model.clone();
    for check in &mut bare.checks {
        check.images = None;
    }
    let text = render(&bare, None)?.len();
    let scale = size.saturating_sub(text) as f64 / costs.iter().sum::<usize>().max(1) as f64;
    let costs: Vec<usize> = costs
        .into_iter()
        .map(|c| (c as f64 * scale) as usize)
        .collect();
    let mut excess = size - budget;
    let mut dropped = 0;
    let mut queue = order.into_iter();
    loop {
        while excess > 0 {
            let Some(i) = queue.next() else { break };
            excess = excess.saturating_sub(costs[i]);
            model.checks[i].images = None;
            dropped += 1;
        }
        let note = format!(
            "{} The pictures of the {dropped} check{} that lost the fewest points are left out to keep this result under {under}. {elsewhere}",
            shown(factor).unwrap_or_default(),
            if dropped == 1 { "" } else { "s" }
        );
        let bytes = render(&model, Some(note))?;
        if bytes.len() <= budget || model.checks.iter().all(|c| c.images.is_none()) {
            return Ok(bytes);
        }
        excess = bytes.len() - budget;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_stems() {
        assert_eq!(
            safe_file_stem("astronaut/lines.ssim"),
            "astronaut_lines.ssim"
        );
        assert_eq!(safe_file_stem("a b\\c:d*é"), "a_b_c_d__");
        assert_eq!(safe_file_stem("../x"), "___x");
        assert_eq!(safe_file_stem(".hidden.x"), "_hidden.x");
        assert_eq!(safe_file_stem(""), "check");
    }

    #[test]
    fn heat_ramp_stops_and_midpoints() {
        assert_eq!(heat_color(1.0), [0, 0, 64]);
        assert_eq!(heat_color(0.6), [192, 0, 0]);
        assert_eq!(heat_color(0.3), [255, 128, 0]);
        assert_eq!(heat_color(0.0), [255, 255, 0]);
        // similarity 0.8 → t = 0.2, halfway from (0, 0, 64) to (192, 0, 0).
        assert_eq!(heat_color(0.8), [96, 0, 32]);
        // Clamped and NaN.
        assert_eq!(heat_color(1.5), [0, 0, 64]);
        assert_eq!(heat_color(-0.4), [255, 255, 0]);
        assert_eq!(heat_color(f64::NAN), [255, 255, 0]);
    }

    #[test]
    fn heat_ramp_luminance_rises_as_similarity_falls() {
        let luma = |[r, g, b]: [u8; 3]| 0.299 * r as f64 + 0.587 * g as f64 + 0.114 * b as f64;
        let values: Vec<f64> = (0..=100)
            .map(|i| luma(heat_color(1.0 - i as f64 / 100.0)))
            .collect();
        assert!(values.windows(2).all(|w| w[1] >= w[0]), "{values:?}");
    }

    /// The RGB pixels of a PNG, row-major.
    fn decoded(png: &[u8]) -> (u32, u32, Vec<[u8; 3]>) {
        let img = image::load_from_memory(png).unwrap().to_rgb8();
        let (w, h) = img.dimensions();
        (w, h, img.pixels().map(|p| p.0).collect())
    }

    fn picture(width: usize, height: usize, look: Look, values: Vec<f64>) -> Picture {
        Picture {
            width,
            height,
            look,
            values,
        }
    }

    #[test]
    fn ink_difference_tells_missing_from_extra() {
        // (expected ink, submitted ink): missing, extra, both, neither.
        let ink = picture(4, 1, Look::Ink, vec![1., 0., 0., 1., 1., 1., 0., 0.]);
        let (_, _, pixels) = decoded(&encode(&ink).unwrap());
        assert_eq!(pixels, [INK_MISSING, INK_EXTRA, INK_BOTH, INK_NONE]);
        assert_ne!(INK_MISSING, INK_EXTRA);
    }

    #[test]
    fn arrays_are_colour_mapped_and_the_bar_runs_from_hi_at_the_top() {
        let viridis = |t: f64| {
            let c = colorous::VIRIDIS.eval_continuous(t);
            [c.r, c.g, c.b]
        };
        let scalar = picture(
            4,
            1,
            Look::Scalar { lo: -2.0, hi: 2.0 },
            vec![-2.0, 2.0, 9.0, f64::NAN],
        );
        let (_, _, pixels) = decoded(&encode(&scalar).unwrap());
        assert_eq!(
            pixels,
            [viridis(0.0), viridis(1.0), viridis(1.0), NOT_A_NUMBER]
        );
        let bar = colour_bar_png(Look::Scalar { lo: -2.0, hi: 2.0 }).unwrap();
        let (w, h, pixels) = decoded(&bar);
        assert_eq!((w, h), (BAR_WIDTH, BAR_HEIGHT));
        assert_eq!(pixels[0], viridis(1.0));
        assert_eq!(pixels[pixels.len() - 1], viridis(0.0));
        assert!(colour_bar_png(Look::Gray).is_none());
        // Errors: black where there is none.
        assert_eq!(error_color(0.0, 5.0), {
            let c = colorous::INFERNO.eval_continuous(0.0);
            [c.r, c.g, c.b]
        });
    }

    #[test]
    fn tangents_share_a_colour_with_their_opposite_and_average_as_doubled_angles() {
        assert_eq!(orientation_color(1.0, 0.0), orientation_color(-1.0, 0.0));
        assert_eq!(orientation_color(0.6, 0.8), orientation_color(-0.6, -0.8));
        assert_ne!(orientation_color(1.0, 0.0), orientation_color(0.0, 1.0));
        assert_eq!(orientation_color(0.0, 0.0), [0, 0, 0]);
        // Half length: half as bright.
        let (full, half) = (orientation_color(0.0, 1.0), orientation_color(0.0, 0.5));
        for k in 0..3 {
            assert!((i32::from(full[k]) - 2 * i32::from(half[k])).abs() <= 1);
        }
        // A block of (1, 0) and (−1, 0) is one horizontal tangent, not zero.
        let field = picture(2, 1, Look::Orientation, vec![1.0, 0.0, -1.0, 0.0]);
        let small = field.downscaled(2);
        assert_eq!((small.width, small.height), (1, 1));
        assert!(
            (small.values[0].abs() - 1.0).abs() < 1e-12,
            "{:?}",
            small.values
        );
        assert!(small.values[1].abs() < 1e-12);
        // The wheel: white outside the disc, coloured inside.
        let (w, h, pixels) = decoded(&wheel_png());
        assert_eq!((w, h), (WHEEL_SIDE, WHEEL_SIDE));
        assert_eq!(pixels[0], [255, 255, 255]);
        let right = pixels[(WHEEL_SIDE / 2 * WHEEL_SIDE + WHEEL_SIDE - 2) as usize];
        assert_eq!(right, orientation_color(1.0, 0.0));
    }

    #[test]
    fn colour_pictures_stay_in_colour_and_value_counts_are_checked() {
        let rgb = picture(1, 1, Look::Rgb, vec![1.0, 0.5, 0.0]);
        let (_, _, pixels) = decoded(&encode(&rgb).unwrap());
        assert_eq!(pixels, [[255, 128, 0]]);
        let short = picture(2, 1, Look::Rgb, vec![1.0, 0.5, 0.0]);
        assert_eq!(
            encode(&short).unwrap_err(),
            "3 values for a 2 × 1 image of 3 values per pixel"
        );
    }

    #[test]
    fn gray_bytes() {
        assert_eq!(
            [0.0, 0.5, 1.0, -1.0, 2.0, f64::NAN].map(gray_byte),
            [0, 128, 255, 0, 255, 0]
        );
    }
}
