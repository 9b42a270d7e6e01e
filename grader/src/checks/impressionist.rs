//! Assignment 6's structural checks (Litwinowicz 1997): the student's `strokes.json` against
//! its schema, against the input photo (orientation perpendicular to the gradient, colour at the
//! centre, clipping at edges), against itself (shuffled paint order, canvas coverage), and
//! against the student's own `painting.png` (re-rendered by the reference renderer).
//!
//! References: Peter Litwinowicz, "Processing Images and Video for an Impressionist Effect",
//! SIGGRAPH 97, Sec. 3.1–3.5; JSON Schema 2020-12 (`strokes.schema.json` beside this file).

use std::rc::Rc;
use std::sync::OnceLock;

use ndarray::{Array3, ArrayView2};
use npar_ref::formats::png::rgb_to_gray;
use npar_ref::impressionist::{
    clipped_length, coverage, edge_field, grow, magnitude_at, render, EdgeField, Sampling, Stop,
    Stroke, StrokeList,
};
use serde::Deserialize;

use super::overlay::{stroke_overlay, Role, Segment};
use super::{describe_range, fmt_num, image, images, picture3, Files, Measurement};
use crate::metrics;
use crate::report::{CheckImages, Look};
use crate::rubric::CheckSpec;
use crate::submission::{Loaded, StrokeDocument};

/// The JSON Schema of `strokes.json` (handed out with Assignment 6).
pub const STROKES_SCHEMA: &str = include_str!("strokes.schema.json");

/// Most strokes a file may hold: one per pixel of the photo (the reference's grid at spacing
/// 3 has one per 9 pixels).
pub fn max_strokes(height: usize, width: usize) -> usize {
    height * width
}

/// Most pixels the strokes' bounding boxes may cover in total, inside the canvas, as a
/// multiple of the photo's pixels (the reference's strokes cover about 8 ×): what bounds the
/// cost of rendering and sampling a file by the photo.
pub const MAX_PAINTED_AREA: usize = 64;

super::metric_family! {
    /// Assignment 6: structural checks of the strokes (Litwinowicz 1997).
    pub enum Metric {
        /// Number of places where `strokes.json` breaks its schema or the image size differs
        /// from the photo's (lower is better).
        StrokesSchema = "strokes_schema", lower;
        /// Mean sign-free angle (degrees, in [0, 90]) between each stroke and the perpendicular
        /// to the smoothed photo's gradient at its centre (lower is better).
        StrokeDirection = "stroke_direction", lower;
        /// Mean |stroke colour − photo at the centre pixel| over strokes and channels, in
        /// levels of 255 (lower is better).
        StrokeColour = "stroke_colour", lower;
        /// How much of the colour's departure from the centre pixel follows the photo's change
        /// towards one end rather than the other: |β₁ − β₂|, β the least-squares slopes of
        /// (colour − I(centre)) on both (I(end) − I(centre)) at once; 0 when sampled at the
        /// centre (or symmetrically about it), about 1 when sampled at an end (lower is better).
        StrokeColourSite = "stroke_colour_site", lower;
        /// Percentage of the strokes reaching an edge with a half that runs past it: longer than
        /// the clipping rule's distance from the centre to the edge (lower is better).
        StrokeClipping = "stroke_clipping", lower;
        /// Percentage of strokes whose halves break the growth rule: the centre off the segment,
        /// a half shorter than both max(the other half, L_min / 2) and its clipping distance, or
        /// longer than L_max / 2 (lower is better).
        StrokeLength = "stroke_length", lower;
        /// Mean distance between strokes painted one after the other, over the mean distance
        /// between random pairs of the same centres: about 1 when shuffled, near 0 in raster
        /// order (higher is better).
        PaintOrder = "paint_order", higher;
        /// Fraction of pixels that the strokes cover at least half (higher is better).
        CanvasCoverage = "canvas_coverage", higher;
        /// SSIM of the submitted painting (gray) against the reference's rendering of the
        /// submitted strokes (higher is better).
        PaintingFromStrokes = "painting_from_strokes", higher;
    }
}

/// Measures one Assignment 6 check on the check's file (`strokes.json`, or `painting.png` for
/// `painting_from_strokes`, which reads `strokes.json` too).
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let range = describe_range(spec);
    match metric {
        Metric::StrokesSchema => {
            let loaded = files.submitted(&spec.file)?;
            let (h, w) = input_size(files)?;
            schema(&loaded, &spec.file, h, w, &range)
        }
        Metric::StrokeDirection => {
            let list = stroke_list(files, &spec.file)?;
            let gray = files.input()?;
            direction(&list, image(&gray)?, spec, &range)
        }
        Metric::StrokeColour | Metric::StrokeColourSite => {
            let list = stroke_list(files, &spec.file)?;
            let rgb = files.input_rgb()?;
            let Loaded::Rgb(rgb) = &*rgb else {
                return Err("fixture problem, tell your instructor: the photo is not RGB".into());
            };
            if metric == Metric::StrokeColour {
                colour(&list, rgb, spec, &range)
            } else {
                colour_site(&list, rgb, spec, &range)
            }
        }
        Metric::StrokeClipping => {
            let list = stroke_list(files, &spec.file)?;
            let gray = files.input()?;
            clipping(&list, image(&gray)?, spec, &range)
        }
        Metric::StrokeLength => {
            let list = stroke_list(files, &spec.file)?;
            let gray = files.input()?;
            length(&list, image(&gray)?, spec, &range)
        }
        Metric::PaintOrder => paint_order(&*stroke_list(files, &spec.file)?, &range),
        Metric::CanvasCoverage => {
            let list = stroke_list(files, &spec.file)?;
            let cov = coverage(&list)?;
            let covered = cov.iter().filter(|&&v| v >= 0.5).count();
            let value = covered as f64 / cov.len().max(1) as f64;
            Ok(Measurement::new(
                value,
                format!(
                    "the strokes cover {:.2} % of the canvas ({} of {} pixels at least half; {range}){}",
                    100.0 * value,
                    covered,
                    cov.len(),
                    if value < 0.99 {
                        ". Gaps mean too few or too small strokes: a stroke centre every few pixels, radius ≥ 1.5 px, and a clipped stroke still paints a dot of its radius."
                    } else {
                        "."
                    }
                ),
            ))
        }
        Metric::PaintingFromStrokes => {
            let list = stroke_list(files, "strokes.json")?;
            let painting = files.submitted(&spec.file)?;
            let painting = image(&painting)?;
            let mut measured =
                super::in_colour(rerender(&list, painting, spec)?, spec, files, None);
            // The renderer's painting of your strokes in colour too.
            let colour_shown = measured
                .images
                .as_ref()
                .and_then(|i| i.submitted.as_ref())
                .is_some_and(|p| p.look == Look::Rgb);
            if colour_shown {
                if let (Some(images), Ok(ours)) = (&mut measured.images, render(&list)) {
                    images.expected = picture3(ours.view(), Look::Rgb).or(images.expected.take());
                }
            }
            Ok(measured)
        }
    }
}

fn input_size(files: &mut dyn Files) -> Result<(usize, usize), String> {
    let gray = files.input()?;
    Ok(image(&gray)?.dim())
}

/// The schema's validators: of the whole document, and of one stroke (the schema's `items` of
/// `"strokes"`, with its `$defs`), for a [`StrokeDocument`] whose strokes are validated one by
/// one. Compiled as draft 7, whose meaning of every keyword the schema uses (`type`, `const`,
/// `required`, `properties`, `additionalProperties`, `items`, `minItems`, `maxItems`,
/// `minimum`, `maximum`, `exclusiveMinimum`, `$ref` to a JSON pointer) is 2020-12's: compiling
/// against the 2020-12 meta-schema costs 26 MB of heap for the process (heaptrack), more than
/// the rest of grading a 512² photo; a test checks both drafts agree.
struct Validators {
    document: jsonschema::Validator,
    stroke: jsonschema::Validator,
}

fn validators() -> Result<&'static Validators, String> {
    static VALIDATORS: OnceLock<Result<Validators, String>> = OnceLock::new();
    VALIDATORS
        .get_or_init(|| {
            let schema: serde_json::Value =
                serde_json::from_str(STROKES_SCHEMA).map_err(|e| e.to_string())?;
            let mut stroke = schema["properties"]["strokes"]["items"].clone();
            let Some(items) = stroke.as_object_mut() else {
                return Err("the schema has no properties.strokes.items".into());
            };
            items.insert("$defs".into(), schema["$defs"].clone());
            Ok(Validators {
                document: jsonschema::draft7::new(&schema).map_err(|e| e.to_string())?,
                stroke: jsonschema::draft7::new(&stroke).map_err(|e| e.to_string())?,
            })
        })
        .as_ref()
        .map_err(|e| format!("internal error: the strokes schema does not compile: {e}"))
}

/// An error naming `name` when the file holds more strokes than [`max_strokes`].
fn check_count(count: usize, name: &str, h: usize, w: usize) -> Result<(), String> {
    let limit = max_strokes(h, w);
    if count > limit {
        return Err(format!(
            "{name}: {count} strokes, above the grader's limit of {limit} (one per pixel of the {w}×{h} photo; the paper's grid at spacing 3 has about {})",
            limit / 9
        ));
    }
    Ok(())
}

/// Most schema problems a message counts.
const MAX_PROBLEMS: usize = 1000;

/// `at '/strokes/3/radius': ...` for one validation error, `prefix` before its path.
fn problem(prefix: &str, e: &jsonschema::ValidationError<'_>) -> String {
    let at = format!("{prefix}{}", e.instance_path);
    format!("at '{}': {e}", if at.is_empty() { "/" } else { &at })
}

fn schema(
    loaded: &Loaded,
    name: &str,
    h: usize,
    w: usize,
    range: &str,
) -> Result<Measurement, String> {
    let validators = validators()?;
    let (mut problems, header): (Vec<String>, &serde_json::Map<_, _>) = match loaded {
        Loaded::Strokes(doc) => {
            check_count(doc.len(), name, h, w)?;
            let mut problems: Vec<String> = validators
                .document
                .iter_errors(&doc.without_strokes())
                .map(|e| problem("", &e))
                .collect();
            for (i, text) in doc.strokes().enumerate() {
                if problems.len() > MAX_PROBLEMS {
                    break;
                }
                // Each item is JSON: the loader found it so.
                let stroke: serde_json::Value =
                    serde_json::from_str(text).map_err(|e| format!("{name}: stroke {i}: {e}"))?;
                let prefix = format!("/strokes/{i}");
                problems.extend(
                    validators
                        .stroke
                        .iter_errors(&stroke)
                        .map(|e| problem(&prefix, &e)),
                );
            }
            (problems, &doc.header)
        }
        Loaded::Json(value) => {
            let count = value
                .get("strokes")
                .and_then(|s| s.as_array())
                .map_or(0, Vec::len);
            check_count(count, name, h, w)?;
            let problems = validators
                .document
                .iter_errors(value)
                .map(|e| problem("", &e))
                .collect();
            let Some(header) = value.as_object() else {
                return Err(format!("{name}: the top level must be an object"));
            };
            (problems, header)
        }
        _ => return Err("this check reads a JSON file".into()),
    };
    problems.truncate(MAX_PROBLEMS + 1);
    let size = (
        header.get("width").and_then(|v| v.as_u64()),
        header.get("height").and_then(|v| v.as_u64()),
    );
    if let (Some(fw), Some(fh)) = size {
        if (fw, fh) != (w as u64, h as u64) {
            problems.push(format!(
                "width × height is {fw}×{fh}, but the photo is {w}×{h}"
            ));
        }
    }
    let count = problems.len();
    let mut summary = format!(
        "{}{} schema problems in {name} ({range})",
        count.min(MAX_PROBLEMS),
        if count > MAX_PROBLEMS { "+" } else { "" }
    );
    if count == 0 {
        summary.push_str(": valid against strokes.schema.json.");
    } else {
        let shown: Vec<&str> = problems.iter().take(3).map(String::as_str).collect();
        summary.push_str(&format!("; first: {}.", shown.join("; ")));
    }
    Ok(Measurement::new(count as f64, summary))
}

/// The submitted strokes, validated against the photo and the grader's limits, parsed once per
/// file and kept for the input's later checks ([`Files::derived`]), so that the file itself
/// (about as large as the list) need not be.
fn stroke_list(files: &mut dyn Files, name: &str) -> Result<Rc<StrokeList>, String> {
    let key = format!("stroke list of {name}");
    if let Some(kept) = files.derived(&key) {
        if let Some(parsed) = kept.downcast_ref::<Result<Rc<StrokeList>, String>>() {
            return parsed.clone();
        }
    }
    let loaded = files.submitted(name)?;
    let (h, w) = input_size(files)?;
    let parsed = parse(&loaded, name, h, w).map(Rc::new);
    drop(loaded);
    files.keep_derived(&key, Rc::new(parsed.clone()));
    parsed
}

/// The radius the checks other than the schema give a stroke whose radius is not positive: it
/// paints nothing visible.
const MIN_RADIUS: f64 = 1e-6;

/// The top-level members of a stroke file besides `"strokes"`.
const HEADER: [&str; 4] = ["format", "version", "width", "height"];

/// The stroke list of a stroke file (its `format` and `version` ignored), each stroke parsed
/// from its text; the message names the first member or stroke that is not as the schema
/// describes.
pub(crate) fn strokes_of(doc: &StrokeDocument) -> Result<StrokeList, String> {
    if let Some(key) = doc.header.keys().find(|k| !HEADER.contains(&k.as_str())) {
        return Err(format!(
            "unknown field `{key}`, expected one of {}",
            HEADER.map(|k| format!("`{k}`")).join(", ")
        ));
    }
    let size = |key: &str| {
        let value = doc
            .header
            .get(key)
            .ok_or_else(|| format!("missing field `{key}`"))?;
        usize::deserialize(value).map_err(|e| format!("{key}: {e}"))
    };
    let (width, height) = (size("width")?, size("height")?);
    let strokes = doc
        .strokes()
        .enumerate()
        .map(|(i, text)| {
            serde_json::from_str::<Stroke>(text).map_err(|_| {
                // Read again without the position in the stroke's own text, which would
                // mislead: the message names the stroke.
                let e = serde_json::from_str::<serde_json::Value>(text)
                    .map_err(|e| e.to_string())
                    .and_then(|v| Stroke::deserialize(v).map_err(|e| e.to_string()))
                    .err()
                    .unwrap_or_default();
                format!("stroke {i}: {e}")
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(StrokeList {
        width,
        height,
        strokes,
    })
}

fn parse(loaded: &Loaded, name: &str, h: usize, w: usize) -> Result<StrokeList, String> {
    let Loaded::Strokes(doc) = loaded else {
        return Err(format!(
            "{name}: not a stroke list (\"strokes\" must be an array); see strokes.schema.json"
        ));
    };
    check_count(doc.len(), name, h, w)?;
    let file = strokes_of(doc)
        .map_err(|e| format!("{name}: not a stroke list ({e}); see strokes.schema.json"))?;
    // One mistake costs one check: a colour outside [0, 1] or a radius that is not positive is
    // the schema check's to charge (`strokes.schema` names it); the other checks read the
    // strokes with colours clamped into [0, 1] and such radii as a dot of no width, so a few
    // strokes at 1.05 do not block every check of the file.
    let strokes = file
        .strokes
        .into_iter()
        .map(|mut s| {
            s.colour = s
                .colour
                .map(|v| if v.is_nan() { v } else { v.clamp(0.0, 1.0) });
            if s.radius <= 0.0 {
                s.radius = MIN_RADIUS;
            }
            s
        })
        .collect();
    let list = StrokeList {
        width: file.width,
        height: file.height,
        strokes,
    };
    list.validate().map_err(|e| format!("{name}: {e}"))?;
    if (list.width, list.height) != (w, h) {
        return Err(format!(
            "{name}: width × height is {}×{}, but the photo is {w}×{h}",
            list.width, list.height
        ));
    }
    if list.strokes.is_empty() {
        return Err(format!("{name}: there are no strokes"));
    }
    let area: f64 = list.strokes.iter().map(|s| box_area(s, h, w)).sum();
    let limit = (MAX_PAINTED_AREA * h * w) as f64;
    if area > limit {
        return Err(format!(
            "{name}: the strokes' bounding boxes cover {} pixels of the canvas in total, above the grader's limit of {} ({MAX_PAINTED_AREA} × the {w}×{h} photo; the paper's strokes, radius ≤ 2 px and length ≤ 10 px on a 3-px grid, cover about 8 ×): radii or lengths far beyond the paper's",
            fmt_num(area),
            fmt_num(limit)
        ));
    }
    Ok(list)
}

/// Pixels of the canvas inside the stroke's bounding box (its segment grown by the radius).
fn box_area(s: &Stroke, h: usize, w: usize) -> f64 {
    let [[ax, ay], [bx, by]] = s.endpoints;
    let side = |lo: f64, hi: f64, n: usize| {
        ((hi + s.radius + 1.0).min(n as f64) - (lo - s.radius - 1.0).max(0.0)).max(0.0)
    };
    side(ax.min(bx), ax.max(bx), w) * side(ay.min(by), ay.max(by), h)
}

/// The pixel (row, column) holding the point (x, y), clamped into the image.
fn pixel(x: f64, y: f64, h: usize, w: usize) -> (usize, usize) {
    let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
    (clamp(y, h), clamp(x, w))
}

/// Stroke direction in degrees, counter-clockwise with y up, from the second endpoint to the
/// first; `None` for a stroke shorter than 1 px.
fn stroke_angle(s: &Stroke) -> Option<f64> {
    let [[x1, y1], [x2, y2]] = s.endpoints;
    ((x1 - x2).hypot(y1 - y2) >= 1.0).then(|| (-(y1 - y2)).atan2(x1 - x2).to_degrees())
}

/// |a − b| for orientations (degrees), sign-free: in [0, 90].
fn orientation_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(180.0);
    d.min(180.0 - d)
}

/// Fraction of the photo's pixels whose edge magnitude is at least `at`.
fn fraction_at_least(field: &EdgeField, at: f64) -> f64 {
    let n = field.magnitude.iter().filter(|&&m| m >= at).count();
    n as f64 / field.magnitude.len().max(1) as f64
}

fn direction(
    list: &StrokeList,
    gray: ArrayView2<'_, f64>,
    spec: &CheckSpec,
    range: &str,
) -> Result<Measurement, String> {
    let field = edge_field(gray, spec.sigma);
    let min_magnitude = spec.option_f64("min_magnitude", 0.1)?;
    let textured = fraction_at_least(&field, min_magnitude);
    if textured < 0.005 {
        return Err(format!(
            "only {:.2} % of this photo's pixels have a gradient magnitude ≥ {} (photo smoothed with σ = {} px), too few to tell the strokes' direction",
            100.0 * textured,
            fmt_num(min_magnitude),
            fmt_num(spec.sigma)
        ));
    }
    let (h, w) = gray.dim();
    let (mut sum, mut n, mut along) = (0.0, 0usize, 0usize);
    // Strokes more than OFF_BY degrees off the expected direction, for the overlay.
    let mut off: Vec<(f64, &Stroke, f64)> = Vec::new();
    for s in &list.strokes {
        let Some(angle) = stroke_angle(s) else {
            continue;
        };
        let (r, c) = pixel(s.centre[0], s.centre[1], h, w);
        if field.magnitude[(r, c)] < min_magnitude {
            continue;
        }
        let expected = field.stroke_angle_deg(r, c);
        let e = orientation_difference(angle, expected);
        sum += e;
        n += 1;
        if e > 60.0 {
            along += 1;
        }
        if e > OFF_BY {
            off.push((e, s, expected));
        }
    }
    if n == 0 {
        return Err(format!("strokes.json: no stroke of 1 px or more lies where the photo has a gradient (magnitude ≥ {}, {:.1} % of its pixels): cannot measure directions", fmt_num(min_magnitude), 100.0 * textured));
    }
    let mean = sum / n as f64;
    let mut summary = format!(
        "mean angle {}° between your {n} strokes (of length ≥ 1 px, where the gradient magnitude ≥ {}) and the perpendicular to the gradient of the photo smoothed with σ = {} px ({range}); the paper's ±15° jitter alone gives about 7.5°",
        fmt_num(mean),
        fmt_num(min_magnitude),
        fmt_num(spec.sigma)
    );
    if along * 2 > n {
        summary.push_str(&format!(". {along} strokes are within 30° of the gradient itself: strokes run perpendicular to the gradient (θ = atan2(−Gy, Gx) + 90°)."));
    } else {
        summary.push('.');
    }
    // The worst first, so the overlay's cap keeps them.
    off.sort_by(|a, b| b.0.total_cmp(&a.0));
    let segments: Vec<Segment> = off
        .iter()
        .flat_map(|&(_, s, expected)| {
            let [p1, p2] = s.endpoints;
            let half = (0.5 * (p1[0] - p2[0]).hypot(p1[1] - p2[1])).max(2.0);
            let (dx, dy) = (expected.to_radians().cos(), -expected.to_radians().sin());
            let [cx, cy] = s.centre;
            [
                Segment {
                    from: [cx - half * dx, cy - half * dy],
                    to: [cx + half * dx, cy + half * dy],
                    role: Role::Expected,
                },
                Segment {
                    from: p1,
                    to: p2,
                    role: Role::Found,
                },
            ]
        })
        .collect();
    Ok(Measurement {
        images: overlay_images(gray, &segments),
        ..Measurement::new(mean, summary)
    })
}

/// A stroke whose direction is off the expected one by more than this (degrees) is drawn in
/// the direction check's overlay.
const OFF_BY: f64 = 30.0;

/// The overlay of `segments` on the photo as a check's only picture (none without segments).
fn overlay_images(gray: ArrayView2<'_, f64>, segments: &[Segment]) -> Option<CheckImages> {
    if segments.is_empty() {
        return None;
    }
    Some(CheckImages {
        expected: None,
        submitted: stroke_overlay(gray, segments),
        difference: None,
    })
}

/// The photo's colour at the pixel holding `p`.
fn photo_at(rgb: &Array3<f64>, p: [f64; 2]) -> [f64; 3] {
    let (h, w, _) = rgb.dim();
    let (r, c) = pixel(p[0], p[1], h, w);
    std::array::from_fn(|k| rgb[(r, c, k)])
}

/// Mean |I − mean(I)| over pixels and channels, in levels of 255: how much the photo's colours
/// vary.
fn colour_spread(rgb: &Array3<f64>) -> f64 {
    let n = (rgb.len() / 3).max(1) as f64;
    let mean: [f64; 3] = std::array::from_fn(|k| rgb.index_axis(ndarray::Axis(2), k).sum() / n);
    rgb.indexed_iter()
        .map(|((_, _, k), v)| (v - mean[k]).abs())
        .sum::<f64>()
        * 255.0
        / (3.0 * n)
}

fn colour(
    list: &StrokeList,
    rgb: &Array3<f64>,
    spec: &CheckSpec,
    range: &str,
) -> Result<Measurement, String> {
    let min_spread = spec.option_f64("min_spread", 8.0)?;
    let mut sum = 0.0;
    let mut worst = (0.0, 0usize);
    for (i, s) in list.strokes.iter().enumerate() {
        let at = photo_at(rgb, s.centre);
        let d: f64 = (0..3).map(|k| (s.colour[k] - at[k]).abs()).sum::<f64>() * 255.0 / 3.0;
        sum += d;
        if d > worst.0 {
            worst = (d, i);
        }
    }
    let mean = sum / list.strokes.len() as f64;
    let spread = colour_spread(rgb);
    if spread < min_spread {
        return Err(format!(
            "the photo's colours vary by {} levels of 255 on average, under {}: too little beside the paper's perturbations (±15 levels, intensity ×[0.85, 1.15]) to tell where a colour was sampled (the strokes differ from their centre pixel by {} levels)",
            fmt_num(spread),
            fmt_num(min_spread),
            fmt_num(mean)
        ));
    }
    let s = &list.strokes[worst.1];
    Ok(Measurement::new(
        mean,
        format!(
            "mean |stroke colour − photo at the stroke's centre pixel| = {} levels of 255 ({range}; the thresholds follow the reference's own strokes on this photo, whose perturbations, ±15 levels and intensity ×[0.85, 1.15], give about 10). Largest: strokes[{}] at ({}, {}) differs by {} levels. A large value: sample the photo at row y, column x (rgb[y, x], not rgb[x, y]) of the centre.",
            fmt_num(mean),
            worst.1,
            fmt_num(s.centre[0]),
            fmt_num(s.centre[1]),
            fmt_num(worst.0)
        ),
    ))
}

fn colour_site(
    list: &StrokeList,
    rgb: &Array3<f64>,
    spec: &CheckSpec,
    range: &str,
) -> Result<Measurement, String> {
    let max_error = spec.option_f64("max_standard_error", 0.1)?;
    // Least squares of r = colour − I(centre) on both Δ_e = I(end e) − I(centre) at once (the
    // two share −I(centre), so each alone would pick up half of the other's slope):
    // the sums Σ Δ_e Δ_f, Σ r Δ_e and Σ r².
    let (mut s11, mut s22, mut s12) = (0.0f64, 0.0f64, 0.0f64);
    let (mut r1, mut r2, mut rr, mut n) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for s in &list.strokes {
        if stroke_angle(s).is_none() {
            continue;
        }
        let centre = photo_at(rgb, s.centre);
        let ends = s.endpoints.map(|p| photo_at(rgb, p));
        for k in 0..3 {
            let r = s.colour[k] - centre[k];
            let (d1, d2) = (ends[0][k] - centre[k], ends[1][k] - centre[k]);
            s11 += d1 * d1;
            s22 += d2 * d2;
            s12 += d1 * d2;
            r1 += r * d1;
            r2 += r * d2;
            rr += r * r;
        }
        n += 1;
    }
    let det = s11 * s22 - s12 * s12;
    let samples = 3 * n;
    // Standard error of β₁ − β₂: σ² (A₁₁ + A₂₂ − 2 A₁₂) with A = (ΔᵀΔ)⁻¹.
    let (beta, error) = if det > 1e-12 * (s11 * s22).max(f64::MIN_POSITIVE) && samples > 2 {
        let beta = [(s22 * r1 - s12 * r2) / det, (s11 * r2 - s12 * r1) / det];
        let residual = (rr - beta[0] * r1 - beta[1] * r2).max(0.0) / (samples - 2) as f64;
        (beta, (residual * (s11 + s22 + 2.0 * s12) / det).sqrt())
    } else {
        ([0.0; 2], f64::INFINITY)
    };
    // The standard error a correct solution's colours would give on these strokes: the
    // handout's jitters (±15 levels, intensity ×[0.85, 1.15]) scatter a colour by about
    // NOMINAL_SCATTER around the photo. Above max_error even so, the photo cannot tell; below
    // it, the student's own colours scatter too much to tell.
    const NOMINAL_SCATTER: f64 = 0.05;
    let photo_error = if det > 1e-12 * (s11 * s22).max(f64::MIN_POSITIVE) && samples > 2 {
        NOMINAL_SCATTER * ((s11 + s22 + 2.0 * s12) / det).sqrt()
    } else {
        f64::INFINITY
    };
    if photo_error.is_nan() || photo_error > max_error {
        return Err(format!(
            "the photo changes too little between the {n} strokes' centres and ends to tell where their colours were sampled (standard error of the measure {} with the handout's colour jitters, above {})",
            fmt_num(photo_error),
            fmt_num(max_error)
        ));
    }
    if error.is_nan() || error > max_error {
        let scatter = (rr / samples.max(1) as f64).sqrt();
        return Ok(Measurement::new(
            0.0,
            format!(
                "Neutral for your strokes (full marks): their colours scatter around the photo at the centre by {} levels of 255 (root mean square over channels; the handout's jitters, ±15 levels and intensity ×[0.85, 1.15], give about {}), so much that where they were sampled cannot be told (standard error of the measure {}, above {}; {range}). strokes.colour measures how far they are from the photo: check that the colour jitter is divided by 255 before it is added to colours on 0..1.",
                fmt_num(255.0 * scatter),
                fmt_num(255.0 * NOMINAL_SCATTER),
                fmt_num(error),
                fmt_num(max_error)
            ),
        ));
    }
    let value = (beta[0] - beta[1]).abs();
    let mut summary = format!(
        "(colour − photo at the centre) follows the photo's change towards the first end with slope {} and towards the second with slope {} (fitted together): they differ by {} ± {} ({range}; 0 when colours are sampled at the centre, or symmetrically about it, about 1 at an end)",
        fmt_num(beta[0]),
        fmt_num(beta[1]),
        fmt_num(value),
        fmt_num(error)
    );
    if value >= 0.5 {
        let end = if beta[0] > beta[1] { "first" } else { "second" };
        summary.push_str(&format!(". Your colours look sampled near the {end} endpoint: take the colour of the pixel holding the centre, where the stroke grows from."));
    } else {
        summary.push('.');
    }
    Ok(Measurement::new(value, summary))
}

fn clipping(
    list: &StrokeList,
    gray: ArrayView2<'_, f64>,
    spec: &CheckSpec,
    range: &str,
) -> Result<Measurement, String> {
    let field = edge_field(gray, spec.sigma);
    let length_max = spec.option_f64("length_max", 10.0)?;
    let threshold = spec.option_f64("edge_threshold", 0.5)?;
    let tolerance = spec.option_f64("tolerance", 1.0)?;
    let min_touching = spec.option_f64("min_touching", 20.0)?;
    let length_min = spec.option_f64("length_min", 4.0)?;
    // Endpoints are written to 0.01 px: halves within this of each other are equal.
    const ROUNDING: f64 = 0.05;
    let mag = field.magnitude.view();
    let cap = 0.5 * length_max;
    let (mut crossing, mut touching, mut worst) = (0usize, 0usize, None::<(f64, f64, usize)>);
    // Strokes that stop before an edge (the magnitude still rising where a half ends), and the
    // first of them: (stroke, half, its length).
    let (mut early, mut first_early) = (0usize, None::<(usize, usize, f64)>);
    // Each stroke that runs past an edge: how far past, the kept part and the part past it.
    let mut past_edges: Vec<(f64, [Segment; 2])> = Vec::new();
    for (i, s) in list.strokes.iter().enumerate() {
        let c = (s.centre[0], s.centre[1]);
        let [p1, p2] = s.endpoints;
        let (dx, dy) = (p1[0] - p2[0], p1[1] - p2[1]);
        let len = dx.hypot(dy);
        // A dot (no length) runs past no edge; it reaches one along the photo's stroke
        // direction at its centre (the rule's, without jitter), so it counts among the strokes
        // that reach an edge.
        let (d, halves) = if len < 0.5 {
            let (r, col) = pixel(c.0, c.1, gray.nrows(), gray.ncols());
            let t = field.stroke_angle_deg(r, col).to_radians();
            ((t.cos(), -t.sin()), [0.0, 0.0])
        } else {
            let d = (dx / len, dy / len);
            let along = (c.0 - p2[0]) * d.0 + (c.1 - p2[1]) * d.1;
            (d, [len - along, along])
        };
        let mut reached = false;
        let mut past = None::<(f64, f64)>;
        let mut past_dir = d;
        for (k, half) in halves.into_iter().enumerate() {
            let dir = if k == 0 { d } else { (-d.0, -d.1) };
            // Where the rule stops this half at an edge, by the more lenient reading of the
            // magnitude; `None` when neither reading meets an edge within L_max / 2.
            let stop = match (
                edge_stop(mag, c, dir, cap, threshold, Sampling::Nearest),
                edge_stop(mag, c, dir, cap, threshold, Sampling::Bilinear),
            ) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            if let Some(stop) = stop {
                reached = true;
                if half > stop + tolerance && past.is_none_or(|(h, e)| half - stop > h - e) {
                    past = Some((half, stop));
                    past_dir = dir;
                }
            }
        }
        if !reached {
            continue;
        }
        touching += 1;
        // A half shorter than the other (L is shared by both halves) or than L_min / 2 was
        // stopped by an edge or the border: it must end where the magnitude starts to fall or
        // where the next point leaves the canvas. Still rising there by both readings (the
        // pixel holding each point, and bilinear), it stopped before the edge.
        let early_half = (0..2).find(|&k| {
            let (half, other) = (halves[k], halves[1 - k]);
            // Shorter than the other half or than L_min / 2 (beyond the endpoints' rounding):
            // not L / 2, so an edge or the border stopped it, at a whole number of steps.
            // A dot's direction is the photo's guess, not the stroke's own: not judged here.
            let stopped = half < other - ROUNDING || half < 0.5 * length_min - ROUNDING;
            if len < 0.5 || !stopped || (half - half.round()).abs() > ROUNDING {
                return false;
            }
            let dir = if k == 0 { d } else { (-d.0, -d.1) };
            let at = |t: f64| (c.0 + t * dir.0, c.1 + t * dir.1);
            let k0 = half.round();
            let (here, next) = (at(k0), at(k0 + 1.0));
            [Sampling::Nearest, Sampling::Bilinear]
                .iter()
                .all(|&sampling| {
                    match (
                        magnitude_at(mag, here.0, here.1, sampling),
                        magnitude_at(mag, next.0, next.1, sampling),
                    ) {
                        (Some(m0), Some(m1)) => m1 > m0 + 1e-9,
                        _ => false,
                    }
                })
        });
        if past.is_none() {
            if let Some(k) = early_half {
                early += 1;
                crossing += 1;
                if first_early.is_none() {
                    first_early = Some((i, k, halves[k]));
                }
                continue;
            }
        }
        if let Some((half, stop)) = past {
            let at = |t: f64| [c.0 + t * past_dir.0, c.1 + t * past_dir.1];
            past_edges.push((
                half - stop,
                [
                    Segment {
                        from: at(0.0),
                        to: at(stop),
                        role: Role::Expected,
                    },
                    Segment {
                        from: at(stop),
                        to: at(half),
                        role: Role::Found,
                    },
                ],
            ));
            crossing += 1;
            if worst.is_none_or(|(h, e, _)| half - stop > h - e) {
                worst = Some((half, stop, i));
            }
        }
    }
    if (touching as f64) < min_touching {
        let dots = list
            .strokes
            .iter()
            .filter(|s| {
                let [p1, p2] = s.endpoints;
                (p1[0] - p2[0]).hypot(p1[1] - p2[1]) < 0.5
            })
            .count();
        if dots * 2 > list.strokes.len() {
            return Ok(Measurement::new(
                0.0,
                format!(
                    "Neutral for your strokes (full marks): only {touching} of them reach an edge within L_max / 2 = {} px of their centre, too few to tell whether they stop at edges, and {dots} of your {} strokes have no length (endpoints within 0.5 px of each other): strokes.length checks how long they are ({range}).",
                    fmt_num(cap),
                    list.strokes.len()
                ),
            ));
        }
        return Err(format!(
            "only {touching} of the strokes reach an edge within L_max / 2 = {} px of their centre (where the edge magnitude of the photo smoothed with σ = {} px starts to fall above {}), fewer than {}: too few to tell whether strokes stop at edges",
            fmt_num(cap),
            fmt_num(spec.sigma),
            fmt_num(threshold),
            fmt_num(min_touching)
        ));
    }
    let value = 100.0 * crossing as f64 / touching as f64;
    let mut summary = format!(
        "{} % of your strokes that reach an edge ({crossing} of {touching}) do not stop at it: {} run more than {} px past it (a half longer than the distance from the centre to where the edge magnitude of the photo smoothed with σ = {} px starts to fall above {}, the longer of two readings: the pixel holding each point, or bilinear) and {early} stop before it (a half shorter than the other ends where the magnitude still rises, by both readings; {range})",
        fmt_num(value),
        crossing - early,
        fmt_num(tolerance),
        fmt_num(spec.sigma),
        fmt_num(threshold)
    );
    if let Some((i, k, half)) = first_early {
        if 2 * early >= crossing {
            let s = &list.strokes[i];
            summary.push_str(&format!(
                "; the first that stops early: the half of strokes[{i}] centred at ({}, {}) towards its {} endpoint ends at {} px where the magnitude still rises. Stop a half at k only when m_k ≥ edge_threshold and m_(k+1) < m_k (the magnitude starts to fall), not as soon as m_k reaches the threshold",
                fmt_num(s.centre[0]),
                fmt_num(s.centre[1]),
                if k == 0 { "first" } else { "second" },
                fmt_num(half)
            ));
        }
    }
    match worst {
        Some((half, stop, i)) => {
            let s = &list.strokes[i];
            summary.push_str(&format!(
                "; the farthest: a half of strokes[{i}] centred at ({}, {}) is {} px long where the edge stops it at {} px. Grow each half from the centre one pixel at a time and stop where the edge magnitude starts to fall.",
                fmt_num(s.centre[0]),
                fmt_num(s.centre[1]),
                fmt_num(half),
                fmt_num(stop)
            ));
        }
        None => summary.push('.'),
    }
    past_edges.sort_by(|a, b| b.0.total_cmp(&a.0));
    let segments: Vec<Segment> = past_edges.into_iter().flat_map(|(_, s)| s).collect();
    Ok(Measurement {
        images: overlay_images(gray, &segments),
        ..Measurement::new(value, summary)
    })
}

/// The clipping rule ([`grow`]) along `dir` from `centre`, the magnitude read as `sampling`:
/// the distance (px) at which an edge stops the half, or `None` when it reaches `half_length`
/// or leaves the canvas first (no edge stops it).
fn edge_stop(
    m: ArrayView2<'_, f64>,
    centre: (f64, f64),
    dir: (f64, f64),
    half_length: f64,
    threshold: f64,
    sampling: Sampling,
) -> Option<f64> {
    match grow(m, centre, dir, half_length, threshold, sampling) {
        Stop::Edge(k) => Some(k),
        Stop::Border(_) | Stop::Full(_) => None,
    }
}

/// Why one stroke's halves break the growth rule, if they do.
enum LengthProblem {
    /// The centre is this far (px) from the segment.
    OffCentre(f64),
    /// A half (0 = towards the first endpoint) is this long, shorter than the rule's least.
    Short(usize, f64, f64),
    /// A half is this long, longer than L_max / 2.
    Long(usize, f64),
}

fn length(
    list: &StrokeList,
    gray: ArrayView2<'_, f64>,
    spec: &CheckSpec,
    range: &str,
) -> Result<Measurement, String> {
    let field = edge_field(gray, spec.sigma);
    let length_min = spec.option_f64("length_min", 4.0)?;
    let length_max = spec.option_f64("length_max", 10.0)?;
    let threshold = spec.option_f64("edge_threshold", 0.5)?;
    let tolerance = spec.option_f64("tolerance", 1.0)?;
    let (h, w) = gray.dim();
    let mag = field.magnitude.view();
    let cap = 0.5 * length_max + tolerance;
    // The clipping distance along `d`: the smaller of the rule's two readings of the magnitude
    // (the pixel holding each point, or bilinear), at most `cap`; a half may stop at either.
    let clip = |c: (f64, f64), d: (f64, f64)| {
        let nearest = clipped_length(mag, c, d, cap, threshold);
        nearest.min(grow(mag, c, d, cap, threshold, Sampling::Bilinear).length())
    };
    let mut bad = 0usize;
    let mut first: Option<(usize, LengthProblem)> = None;
    for (i, s) in list.strokes.iter().enumerate() {
        let c = (s.centre[0], s.centre[1]);
        let [p1, p2] = s.endpoints;
        let (dx, dy) = (p1[0] - p2[0], p1[1] - p2[1]);
        let len = dx.hypot(dy);
        let problem = if len < 0.5 {
            // A dot: both halves must be clipped at once along the photo's stroke direction.
            let (r, col) = pixel(c.0, c.1, h, w);
            let t = field.stroke_angle_deg(r, col).to_radians();
            let d = (t.cos(), -t.sin());
            let off = (p1[0] - c.0).hypot(p1[1] - c.1);
            let least = clip(c, d).min(clip(c, (-d.0, -d.1))).min(0.5 * length_min);
            if off > tolerance {
                Some(LengthProblem::OffCentre(off))
            } else if least > tolerance {
                Some(LengthProblem::Short(0, 0.0, least))
            } else {
                None
            }
        } else {
            let d = (dx / len, dy / len);
            let along = (c.0 - p2[0]) * d.0 + (c.1 - p2[1]) * d.1;
            let off = ((c.0 - p2[0]) * d.1 - (c.1 - p2[1]) * d.0).abs();
            let halves = [len - along, along];
            if off > tolerance || along < -tolerance || along > len + tolerance {
                Some(LengthProblem::OffCentre(off.max(-along).max(along - len)))
            } else if let Some(k) = (0..2).find(|&k| halves[k] > 0.5 * length_max + tolerance) {
                Some(LengthProblem::Long(k, halves[k]))
            } else {
                (0..2).find_map(|k| {
                    let dir = if k == 0 { d } else { (-d.0, -d.1) };
                    let other = halves[1 - k].clamp(0.5 * length_min, 0.5 * length_max);
                    let least = other.min(clip(c, dir));
                    (halves[k] < least - tolerance)
                        .then_some(LengthProblem::Short(k, halves[k], least))
                })
            }
        };
        if let Some(p) = problem {
            bad += 1;
            if first.is_none() {
                first = Some((i, p));
            }
        }
    }
    let n = list.strokes.len();
    let value = 100.0 * bad as f64 / n as f64;
    let mut summary = format!(
        "{} % of your strokes ({bad} of {n}) break the growth rule: the centre on the segment, each half min(L / 2, the distance to where the edge magnitude of the photo smoothed with σ = {} px starts to fall above {}), L in [{}, {}] shared by both halves, ± {} px ({range})",
        fmt_num(value),
        fmt_num(spec.sigma),
        fmt_num(threshold),
        fmt_num(length_min),
        fmt_num(length_max),
        fmt_num(tolerance)
    );
    if let Some((i, p)) = first {
        let s = &list.strokes[i];
        let at = format!(
            "strokes[{i}] centred at ({}, {})",
            fmt_num(s.centre[0]),
            fmt_num(s.centre[1])
        );
        let end = |k: usize| if k == 0 { "first" } else { "second" };
        summary.push_str(&match p {
            LengthProblem::OffCentre(d) => format!(
                "; first: {at} is {} px off its segment: the centre is the point both halves grow from, between the endpoints.",
                fmt_num(d)
            ),
            LengthProblem::Short(k, l, least) => format!(
                "; first: the half of {at} towards its {} endpoint is {} px long where the rule gives at least {} px: grow both halves from the centre, each to L / 2 unless an edge stops it.",
                end(k),
                fmt_num(l),
                fmt_num(least)
            ),
            LengthProblem::Long(k, l) => format!(
                "; first: the half of {at} towards its {} endpoint is {} px long, more than L_max / 2 = {} px: each half is at most L / 2.",
                end(k),
                fmt_num(l),
                fmt_num(0.5 * length_max)
            ),
        });
    } else {
        summary.push('.');
    }
    Ok(Measurement::new(value, summary))
}

fn paint_order(list: &StrokeList, range: &str) -> Result<Measurement, String> {
    let n = list.strokes.len();
    if n < 2 {
        return Err("strokes.json: fewer than 2 strokes, no paint order to check".into());
    }
    let dist =
        |a: &Stroke, b: &Stroke| (a.centre[0] - b.centre[0]).hypot(a.centre[1] - b.centre[1]);
    let consecutive = list
        .strokes
        .windows(2)
        .map(|p| dist(&p[0], &p[1]))
        .sum::<f64>()
        / (n - 1) as f64;
    // Order-free reference: centres sorted row by row, paired with a fixed scattered partner.
    let mut sorted: Vec<&Stroke> = list.strokes.iter().collect();
    sorted.sort_by(|a, b| {
        a.centre[1]
            .total_cmp(&b.centre[1])
            .then(a.centre[0].total_cmp(&b.centre[0]))
    });
    const STRIDE: usize = 7919;
    let random_pairs = (0..n)
        .map(|j| dist(sorted[j], sorted[(j * STRIDE + n / 2) % n]))
        .sum::<f64>()
        / n as f64;
    let value = if random_pairs > 0.0 {
        consecutive / random_pairs
    } else {
        0.0
    };
    let mut summary = format!(
        "strokes painted one after the other are {} px apart on average, {} of the {} px between scattered pairs of the same centres ({range})",
        fmt_num(consecutive),
        fmt_num(value),
        fmt_num(random_pairs)
    );
    if value < 0.5 {
        summary.push_str(". Neighbours are painted in sequence: shuffle the strokes (seeded) before painting, so that no grid order shows.");
    } else {
        summary.push('.');
    }
    Ok(Measurement::new(value, summary))
}

fn rerender(
    list: &StrokeList,
    painting: ArrayView2<'_, f64>,
    spec: &CheckSpec,
) -> Result<Measurement, String> {
    let range = describe_range(spec);
    let ours = rgb_to_gray(&render(list)?);
    if ours.dim() != painting.dim() {
        return Err(format!(
            "painting.png is {}×{}, the strokes are for a {}×{} image",
            painting.ncols(),
            painting.nrows(),
            list.width,
            list.height
        ));
    }
    let map = metrics::ssim_map(painting, ours.view(), 1.0).map_err(|e| e.to_string())?;
    Ok(Measurement {
        value: map.mean,
        summary: format!(
            "SSIM {:.4} between your painting.png and the reference renderer's painting of your strokes.json ({range}); the difference image shows where they disagree. A low value: paint every stroke of strokes.json, in its order, as a round-ended segment 2·radius wide in its colour on a white canvas, antialiased (with PIL: draw at 4× size, a line plus a disc at each end, then resize with Image.BOX).",
            map.mean
        ),
        images: super::loses_points(spec, map.mean)
            .then(|| images(ours.view(), painting, map.map.view())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientations_are_compared_without_sign() {
        assert_eq!(orientation_difference(10.0, 190.0), 0.0);
        assert_eq!(orientation_difference(0.0, 90.0), 90.0);
        assert_eq!(orientation_difference(-80.0, 80.0), 20.0);
        assert_eq!(orientation_difference(179.0, 1.0), 2.0);
    }

    #[test]
    fn strokes_that_stop_before_an_edge_are_counted_with_those_that_run_past_it() {
        // A vertical step edge at x = 32 (black left of it). Strokes centred at x = 28.5 point
        // at it along +x: the rule grows the +x half to where the magnitude peaks; the early
        // stop ends it at the first pixel above the threshold, where it still rises.
        let gray =
            ndarray::Array2::from_shape_fn((64, 64), |(_, c)| if c < 32 { 0.0 } else { 1.0 });
        let field = edge_field(gray.view(), 2.0);
        let m = field.magnitude.view();
        let row: Vec<f64> = (0..64).map(|c| m[(20, c)]).collect();
        let first = (28..64).find(|&c| row[c] >= 0.5).unwrap();
        let peak = (first..63).find(|&c| row[c + 1] < row[c]).unwrap();
        assert!(first < peak, "first {first}, peak {peak}: {row:?}");
        let spec = crate::rubric::Rubric::parse(
            std::path::Path::new("t.toml"),
            "[assignment]\nid = \"a6\"\ntitle = \"T\"\n[[files]]\nname = \"strokes.json\"\nkind = \"json\"\n[[checks]]\nid = \"c\"\nname = \"C\"\nmetric = \"stroke_clipping\"\nfile = \"strokes.json\"\nzero_at = 4.5\nfull_at = 2\npoints = 1\nsigma = 2.0\noptions = { length_min = 4.0, length_max = 10.0, edge_threshold = 0.5, tolerance = 1.0 }\n",
        )
        .unwrap()
        .checks
        .remove(0);
        let strokes = |plus: f64| StrokeList {
            width: 64,
            height: 64,
            strokes: (0..30)
                .map(|k| {
                    let y = 2.0 * k as f64 + 2.5;
                    Stroke {
                        centre: [28.5, y],
                        endpoints: [[28.5 + plus, y], [28.5 - 4.0, y]],
                        radius: 2.0,
                        colour: [0.5; 3],
                    }
                })
                .collect(),
        };
        let rule = clipping(&strokes(peak as f64 - 28.0), gray.view(), &spec, "").unwrap();
        assert_eq!(rule.value, 0.0, "{}", rule.summary);
        let early = clipping(&strokes(first as f64 - 28.0), gray.view(), &spec, "").unwrap();
        assert_eq!(early.value, 100.0, "{}", early.summary);
        assert!(
            early.summary.contains("30 stop before it"),
            "{}",
            early.summary
        );
        assert!(
            early
                .summary
                .contains("not as soon as m_k reaches the threshold"),
            "{}",
            early.summary
        );
    }

    #[test]
    fn a_half_stops_where_the_magnitude_starts_to_fall_above_the_threshold() {
        // One row, magnitudes rising to a ridge at column 4 (x = 4.5), then falling.
        let m = ndarray::Array2::from_shape_vec(
            (1, 9),
            vec![0.1, 0.2, 0.4, 0.6, 0.9, 0.7, 0.3, 0.2, 0.1],
        )
        .unwrap();
        let stop = |x: f64, dir: f64, half: f64, reading| {
            edge_stop(m.view(), (x, 0.5), (dir, 0.0), half, 0.5, reading)
        };
        assert_eq!(stop(0.5, 1.0, 5.0, Sampling::Nearest), Some(4.0));
        assert_eq!(stop(0.5, 1.0, 3.0, Sampling::Nearest), None);
        // Bilinear from x = 1.0: 0.15, 0.3, 0.5, 0.75, 0.8, then 0.5 < 0.8 at x = 6.0.
        assert_eq!(stop(1.0, 1.0, 5.0, Sampling::Bilinear), Some(4.0));
        assert_eq!(stop(1.0, 1.0, 4.0, Sampling::Bilinear), None);
        // Leaving the canvas is no edge.
        assert_eq!(stop(7.5, 1.0, 5.0, Sampling::Nearest), None);
        assert_eq!(stop(4.5, -1.0, 5.0, Sampling::Nearest), Some(0.0));
    }

    fn document(value: &serde_json::Value) -> Loaded {
        Loaded::Strokes(StrokeDocument::parse(value.to_string()).unwrap())
    }

    #[test]
    fn the_schema_compiles_and_refuses_a_bad_stroke() {
        let v = &validators().unwrap().document;
        let good = serde_json::json!({"format": "npar-strokes", "version": 1, "width": 4, "height": 4,
            "strokes": [{"centre": [1.5, 1.5], "endpoints": [[1.0, 1.5], [2.0, 1.5]], "radius": 1.5, "colour": [0.1, 0.2, 0.3]}]});
        assert!(v.is_valid(&good));
        let mut bad = good.clone();
        bad["strokes"][0]["colour"] = serde_json::json!([0.1, 2.0, 0.3]);
        assert!(!v.is_valid(&bad));
        // The document validated whole and stroke by stroke finds the same problems.
        for loaded in [Loaded::Json(bad.clone()), document(&bad)] {
            let m = schema(&loaded, "strokes.json", 4, 4, "r").unwrap();
            assert_eq!(m.value, 1.0);
            assert!(
                m.summary.contains("at '/strokes/0/colour/1'"),
                "{}",
                m.summary
            );
        }
        assert_eq!(
            schema(&document(&good), "strokes.json", 5, 4, "r")
                .unwrap()
                .value,
            1.0
        );
        let mut extra = good.clone();
        extra["strokes"][0]["width"] = serde_json::json!(2);
        extra["painter"] = serde_json::json!("me");
        let m = schema(&document(&extra), "strokes.json", 4, 4, "r").unwrap();
        assert_eq!(m.value, 2.0, "{}", m.summary);
        assert!(m.summary.contains("at '/strokes/0'"), "{}", m.summary);
    }

    #[test]
    fn the_draft_7_validators_agree_with_the_schemas_own_draft() {
        let schema: serde_json::Value = serde_json::from_str(STROKES_SCHEMA).unwrap();
        assert_eq!(
            schema["$schema"],
            "https://json-schema.org/draft/2020-12/schema"
        );
        let own = jsonschema::draft202012::new(&schema).unwrap();
        let ours = validators().unwrap();
        let good = serde_json::json!({"format": "npar-strokes", "version": 1, "width": 4, "height": 4,
            "strokes": [{"centre": [1.5, 1.5], "endpoints": [[1.0, 1.5], [2.0, 1.5]], "radius": 1.5, "colour": [0.1, 0.2, 0.3]}]});
        let stroke_bugs = [
            ("colour", serde_json::json!([0.1, 2.0, 0.3])),
            ("colour", serde_json::json!([0.1, 0.2])),
            ("radius", serde_json::json!(0)),
            ("radius", serde_json::json!("1")),
            ("centre", serde_json::json!([1.5])),
            ("centre", serde_json::json!(["1", 2])),
            ("endpoints", serde_json::json!([[1.0, 1.5]])),
            (
                "endpoints",
                serde_json::json!([[1.0, 1.5], [2.0, 1.5], [3.0, 1.0]]),
            ),
            ("width", serde_json::json!(2)),
        ];
        let mut documents = vec![good.clone()];
        for (key, value) in stroke_bugs {
            let mut d = good.clone();
            d["strokes"][0][key] = value;
            documents.push(d);
        }
        for (key, value) in [
            ("format", serde_json::json!("strokes")),
            ("version", serde_json::json!(2)),
            ("width", serde_json::json!(0)),
            ("height", serde_json::json!(2.5)),
            ("painter", serde_json::json!("me")),
            ("strokes", serde_json::json!({})),
        ] {
            let mut d = good.clone();
            d[key] = value;
            documents.push(d);
        }
        let mut without_radius = good.clone();
        without_radius["strokes"][0]
            .as_object_mut()
            .unwrap()
            .remove("radius");
        documents.push(without_radius);
        for d in &documents {
            assert_eq!(own.is_valid(d), ours.document.is_valid(d), "{d}");
            let own_count = own.iter_errors(d).count();
            assert_eq!(own_count, ours.document.iter_errors(d).count(), "{d}");
            if let Some(strokes) = d["strokes"].as_array() {
                let per_stroke: usize = strokes
                    .iter()
                    .map(|s| ours.stroke.iter_errors(s).count())
                    .sum();
                let mut header = d.clone();
                header["strokes"] = serde_json::json!([]);
                assert_eq!(
                    own_count,
                    per_stroke + ours.document.iter_errors(&header).count(),
                    "{d}"
                );
            }
        }
        assert_eq!(documents.iter().filter(|d| own.is_valid(d)).count(), 1);
    }

    #[test]
    fn a_stroke_document_parses_stroke_by_stroke_and_names_a_bad_one() {
        let mut v = serde_json::json!({"format": "npar-strokes", "version": 1, "width": 4, "height": 3,
            "strokes": [{"centre": [1.5, 1.5], "endpoints": [[1.0, 1.5], [2.0, 1.5]], "radius": 1.5, "colour": [0.1, 0.2, 0.3]},
                        {"centre": [2.5, 1.0], "endpoints": [[2.5, 0.0], [2.5, 2.0]], "radius": 1.0, "colour": [1.0, 0.0, 0.5]}]});
        let Loaded::Strokes(doc) = document(&v) else {
            unreachable!()
        };
        let list = strokes_of(&doc).unwrap();
        assert_eq!((list.width, list.height, list.strokes.len()), (4, 3, 2));
        assert_eq!(list.strokes[1].endpoints, [[2.5, 0.0], [2.5, 2.0]]);
        assert_eq!(list.strokes[1].colour, [1.0, 0.0, 0.5]);
        v["strokes"][1]["radius"] = serde_json::json!("wide");
        let Loaded::Strokes(doc) = document(&v) else {
            unreachable!()
        };
        let e = strokes_of(&doc).unwrap_err();
        assert!(
            e.starts_with("stroke 1: invalid type: string \"wide\""),
            "{e}"
        );
        assert!(!e.contains("line"), "{e}");
        v["author"] = serde_json::json!("me");
        let Loaded::Strokes(doc) = document(&v) else {
            unreachable!()
        };
        assert!(strokes_of(&doc)
            .unwrap_err()
            .starts_with("unknown field `author`"));
    }
}
