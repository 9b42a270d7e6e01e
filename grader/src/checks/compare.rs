//! Comparison metrics: one submitted file against its fixture (or the input photo), value by
//! value or image by image, with a message that says what was measured and where the
//! difference is.

use ndarray::{ArrayView2, ArrayViewD, Axis, CowArray, Dimension, Ix2};

use super::{
    array_images, describe_range, error_picture, fmt_num, image, images, ink_images, numeric,
    picture, picture3, rgb, same_shape, Files, Measurement,
};
use crate::metrics;
use crate::report::{CheckImages, Look};
use crate::rubric::{Against, CheckSpec};
use crate::submission::Loaded;

/// Pixels within this distance of the border count as "border" in relative-error messages.
const BORDER: usize = 3;

super::metric_family! {
    /// Metrics that compare a submitted file with the same file of the fixture (or, with
    /// `against = "input"`, with the input photo).
    pub enum Metric {
        /// `max|S − E| / max|E|` over the array (lower is better).
        RelativeError = "relative_error", lower;
        /// Largest angle difference in degrees, taken mod 360, where the mask array exceeds
        /// `mask_below` (lower is better).
        AngleError = "angle_error", lower;
        /// F-measure of two binary maps within `tolerance` px (higher is better).
        Fmeasure = "fmeasure", higher;
        /// SSIM (Wang et al. 2004) of two gray images, or the mean over R, G, B of two RGB
        /// images (higher is better).
        Ssim = "ssim", higher;
        /// SSIM after a Gaussian blur of `sigma` px of both images (higher is better).
        LowpassSsim = "lowpass_ssim", higher;
        /// Largest relative difference of the numbers of two JSON documents of the same
        /// structure (lower is better).
        JsonRelativeError = "json_relative_error", lower;
        /// Pearson correlation of the file's block means with the other image's (option
        /// `block`, px, default 8; 1 = pixel by pixel). Against the input it measures tone:
        /// ink (1 − intensity) against density give the same r (higher is better).
        BlockCorrelation = "block_correlation", higher;
    }
}

/// Measures the check's file against what it is compared with. An `Err` is a file that
/// cannot be compared (e.g. a shape that differs from the fixture's).
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let submitted = files.submitted(&spec.file)?;
    let expected = files.against(spec)?;
    let mask = match &spec.mask {
        Some((name, below)) => Some((files.expected(name)?, *below)),
        None => None,
    };
    let (submitted, expected) = (&*submitted, &*expected);
    let mask = mask.as_ref().map(|(m, b)| (&**m, *b));
    let range = describe_range(spec);
    match metric {
        Metric::RelativeError => {
            let (s, e) = (numeric(submitted)?, numeric(expected)?);
            same_shape(s.shape(), e.shape())?;
            relative_error(&s, &e, &range, spec.threshold.full_at)
        }
        Metric::AngleError => {
            let (s, e) = (numeric(submitted)?, numeric(expected)?);
            same_shape(s.shape(), e.shape())?;
            let mask = match mask {
                Some((m, below)) => {
                    let m = numeric(m)?;
                    same_shape(m.shape(), e.shape())?;
                    Some(m.mapv(|v| v.abs() > below))
                }
                None => None,
            };
            angle_error(&s, &e, mask.as_ref().map(|m| m.view()).as_ref(), &range)
        }
        Metric::Fmeasure => {
            let (s, e) = (image(submitted)?, image(expected)?);
            same_shape(s.shape(), e.shape())?;
            let (fs, fe) = (s.mapv(|v| v > 0.5), e.mapv(|v| v > 0.5));
            let pr = metrics::fmeasure(fs.view(), fe.view(), spec.tolerance)
                .map_err(|e| e.to_string())?;
            let summary = format!(
                "F-measure {:.4} within {} px ({range}): precision {:.4} ({} of your {} edge pixels are near a canonical one), recall {:.4} (of {} canonical pixels).",
                pr.fmeasure,
                spec.tolerance,
                pr.precision,
                (pr.precision * pr.found_count as f64).round(),
                pr.found_count,
                pr.recall,
                pr.truth_count
            );
            Ok(Measurement {
                value: pr.fmeasure,
                summary,
                images: super::loses_points(spec, pr.fmeasure)
                    .then(|| ink_images(e, s, fe.view(), fs.view())),
            })
        }
        Metric::Ssim | Metric::LowpassSsim => {
            if let (Loaded::Rgb(_), Loaded::Rgb(_)) = (submitted, expected) {
                return rgb_ssim(metric, spec, submitted, expected, &range);
            }
            let (s, e) = (image(submitted)?, image(expected)?);
            same_shape(s.shape(), e.shape())?;
            let map = ssim_map(metric, spec, s, e)?;
            let measured = Measurement {
                value: map.mean,
                summary: format!(
                    "{} {:.4} ({range}); the difference image shows where the structure differs.",
                    ssim_what(metric, spec),
                    map.mean
                ),
                images: super::loses_points(spec, map.mean).then(|| images(e, s, map.map.view())),
            };
            let fixture = match &spec.against {
                Against::Fixture(name) => Some(name.clone()),
                Against::Input => None,
            };
            Ok(super::in_colour(measured, spec, files, fixture.as_deref()))
        }
        Metric::BlockCorrelation => {
            let (s, e) = (image(submitted)?, image(expected)?);
            same_shape(s.shape(), e.shape())?;
            let block = spec.option_f64("block", 8.0)?;
            if !(block >= 1.0 && block.fract() == 0.0) {
                return Err(format!("rubric problem, tell your instructor: option block = {block} of check '{}' must be a whole number of px ≥ 1", spec.id));
            }
            block_correlation(s, e, block as usize, &spec.against, &range)
        }
        Metric::JsonRelativeError => {
            let (Loaded::Json(s), Loaded::Json(e)) = (submitted, expected) else {
                return Err("this check compares JSON files".into());
            };
            json_relative_error(s, e, &range)
        }
    }
}

/// Pearson correlation of `s` with `e` over `block`×`block` block means (pixel by pixel for
/// 1). Against the input photo it is tone: the file's ink (1 − intensity) against the photo's
/// density, which is the same r; against a fixture the message also names the largest
/// difference.
fn block_correlation(
    s: ArrayView2<'_, f64>,
    e: ArrayView2<'_, f64>,
    block: usize,
    against: &Against,
    range: &str,
) -> Result<Measurement, String> {
    // Pearson r is unchanged by v ↦ 1 − v on both sides: ink and density give the same value.
    let r = metrics::block_density_correlation(s, e, block).map_err(|err| match err {
        metrics::MetricError::Undefined { .. } => {
            "one of the two images is constant, so their correlation is undefined: is your file all one value?".to_string()
        }
        other => other.to_string(),
    })?;
    let mut summary = match against {
        Against::Input => format!(
            "the ink of {block}×{block} px blocks correlates with the photo's density at r = {r:.4} ({range})"
        ),
        Against::Fixture(_) => {
            let what = match block {
                1 => "pixel by pixel".to_string(),
                b => format!("over {b}×{b} block means"),
            };
            let mut text = format!("correlation {} with the canonical file, {what} ({range})", fmt_num(r));
            let worst = e
                .indexed_iter()
                .map(|(at, &v)| ((s[at] - v).abs(), at))
                .fold(None::<(f64, (usize, usize))>, |w, x| match w {
                    Some(best) if best.0 >= x.0 => Some(best),
                    _ => Some(x),
                });
            if let Some((d, (row, col))) = worst.filter(|(d, _)| *d > 0.0) {
                text.push_str(&format!(
                    "; largest difference {} at row {row}, column {col}: expected {}, found {}",
                    fmt_num(d),
                    fmt_num(e[[row, col]]),
                    fmt_num(s[[row, col]])
                ));
            }
            text
        }
    };
    if r < 0.0 {
        summary.push_str(match against {
            Against::Input => ": more ink where the photo is light; the density is 1 − intensity",
            Against::Fixture(_) => ". The sign is flipped",
        });
    }
    summary.push('.');
    Ok(Measurement::new(r, summary))
}

/// "SSIM" or "SSIM after a Gaussian blur of σ = 2 px".
fn ssim_what(metric: Metric, spec: &CheckSpec) -> String {
    match metric {
        Metric::LowpassSsim => format!("SSIM after a Gaussian blur of σ = {} px", spec.sigma),
        _ => "SSIM".to_string(),
    }
}

/// The SSIM map of two gray images, both blurred by `sigma` first for `lowpass_ssim`.
fn ssim_map<'a>(
    metric: Metric,
    spec: &CheckSpec,
    s: ArrayView2<'a, f64>,
    e: ArrayView2<'a, f64>,
) -> Result<metrics::SsimMap, String> {
    let (bs, be) = match metric {
        Metric::LowpassSsim => {
            let blur = |a: ArrayView2<'_, f64>| {
                metrics::gaussian_blur(a, spec.sigma)
                    .map(CowArray::from)
                    .map_err(|e| e.to_string())
            };
            (blur(s)?, blur(e)?)
        }
        _ => (CowArray::from(s), CowArray::from(e)),
    };
    metrics::ssim_map(bs.view(), be.view(), 1.0).map_err(|e| e.to_string())
}

/// SSIM of two RGB images: the mean of the R, G and B channels' SSIM.
pub(super) fn rgb_ssim(
    metric: Metric,
    spec: &CheckSpec,
    submitted: &Loaded,
    expected: &Loaded,
    range: &str,
) -> Result<Measurement, String> {
    let (s, e) = (rgb(submitted)?, rgb(expected)?);
    same_shape(s.shape(), e.shape())?;
    let maps = (0..3)
        .map(|k| {
            ssim_map(
                metric,
                spec,
                s.index_axis(Axis(2), k),
                e.index_axis(Axis(2), k),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let value = maps.iter().map(|m| m.mean).sum::<f64>() / 3.0;
    let per: Vec<String> = maps.iter().map(|m| format!("{:.4}", m.mean)).collect();
    Ok(Measurement {
        value,
        summary: format!(
            "{} {value:.4}, the mean of R, G, B ({}) ({range}); the difference image shows where the images differ.",
            ssim_what(metric, spec),
            per.join(", ")
        ),
        images: super::loses_points(spec, value).then(|| CheckImages {
            expected: picture3(e, Look::Rgb),
            submitted: picture3(s, Look::Rgb),
            difference: Some(picture(
                ((&maps[0].map + &maps[1].map + &maps[2].map) / 3.0).view(),
                Look::Similarity,
            )),
        }),
    })
}

fn index_text(index: &[usize]) -> String {
    match index {
        [r, c] => format!("row {r}, column {c}"),
        other => format!("index {other:?}"),
    }
}

/// `max|S − E| / max|E|` with the worst element named. Above `full_at` (where the message
/// has something to explain) a 2-D message also says whether only the border differs or the
/// interior too, and whether the interior is the canonical one shifted by one row or column
/// (a kernel centre or crop start off by one).
pub(crate) fn relative_error(
    s: &ArrayViewD<f64>,
    e: &ArrayViewD<f64>,
    range: &str,
    full_at: f64,
) -> Result<Measurement, String> {
    let scale = e
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let (max_abs, worst) = array_diff(s, e, None, Compare::Values)?;
    let value = max_abs / scale;
    let mut summary = format!("max relative error {} ({range})", fmt_num(value));
    match worst.filter(|_| max_abs > 0.0) {
        None => summary.push('.'),
        Some(at) => {
            let at = at.as_slice();
            summary.push_str(&format!(
                "; worst at {}: expected {}, found {}",
                index_text(at),
                fmt_num(e[at]),
                fmt_num(s[at])
            ));
            let s2 = s.view().into_dimensionality::<Ix2>().ok();
            let e2 = e.view().into_dimensionality::<Ix2>().ok();
            match (s2, e2) {
                (Some(s2), Some(e2)) if value > full_at => {
                    summary.push_str(&where_it_differs(s2, e2, scale));
                }
                _ => summary.push('.'),
            }
        }
    }
    let s2 = s.view().into_dimensionality::<Ix2>().ok();
    let e2 = e.view().into_dimensionality::<Ix2>().ok();
    Ok(Measurement {
        value,
        summary,
        images: s2.zip(e2).map(|(s2, e2)| array_images(e2, s2)),
    })
}

/// Relative differences at or below this count as "equal" when the message locates the
/// difference (float64 rounding is ~1e-16, float32 ~1e-7).
const EQUAL: f64 = 1e-6;

/// ". Only the border differs ...", ". The interior is shifted by one row ..." or ". The
/// interior differs too ...": where a failing 2-D array differs from the canonical one.
fn where_it_differs(s: ArrayView2<'_, f64>, e: ArrayView2<'_, f64>, scale: f64) -> String {
    let (h, w) = e.dim();
    if h <= 2 * BORDER || w <= 2 * BORDER {
        return ".".into();
    }
    // Largest relative difference of s(r, c) and e(r + dr, c + dc) over the interior.
    let interior = |dr: isize, dc: isize| {
        let mut max = 0.0f64;
        for r in BORDER..h - BORDER {
            for c in BORDER..w - BORDER {
                let (rr, cc) = ((r as isize + dr) as usize, (c as isize + dc) as usize);
                max = max.max((s[[r, c]] - e[[rr, cc]]).abs());
            }
        }
        max / scale
    };
    let inner = interior(0, 0);
    if inner <= EQUAL {
        return format!(
            ". Pixels more than {BORDER} px from the border match; only the border differs: look at the boundary rule."
        );
    }
    for (dr, dc) in [
        (-1, 0),
        (1, 0),
        (0, -1),
        (0, 1),
        (-1, -1),
        (-1, 1),
        (1, -1),
        (1, 1),
    ] {
        if interior(dr, dc) <= EQUAL {
            let mut moves = Vec::new();
            if dr != 0 {
                moves.push(if dr > 0 {
                    "up by one row"
                } else {
                    "down by one row"
                });
            }
            if dc != 0 {
                moves.push(if dc > 0 {
                    "left by one column"
                } else {
                    "right by one column"
                });
            }
            let at = |name: &str, d: isize| match d {
                0 => name.to_string(),
                d if d < 0 => format!("{name} − {}", d.unsigned_abs()),
                d => format!("{name} + {d}"),
            };
            return format!(
                ". The interior is the canonical array shifted {}: your value at (r, c) is the canonical one at ({}, {}). The kernel centre or the crop start is off by one: MATLAB's centre of a p-tap kernel is floor((p + 1) / 2) (1-based), (p − 1) // 2 0-based, e.g. row 1 of a 4-row kernel.",
                moves.join(" and "),
                at("r", dr),
                at("c", dc),
            );
        }
    }
    format!(
        ". The interior differs too (relative error {}).",
        fmt_num(inner)
    )
}

pub(crate) fn angle_error(
    s: &ArrayViewD<f64>,
    e: &ArrayViewD<f64>,
    mask: Option<&ArrayViewD<bool>>,
    range: &str,
) -> Result<Measurement, String> {
    let compared = mask.map_or(e.len(), |m| m.iter().filter(|&&b| b).count());
    let (max_deg, worst) = array_diff(s, e, mask, Compare::AnglesDeg)?;
    let mut summary = format!(
        "max angle difference {} degrees over {compared} pixels with a non-negligible gradient ({range})",
        fmt_num(max_deg),
    );
    match worst.filter(|_| max_deg > 0.0) {
        None => summary.push('.'),
        Some(at) => {
            let at = at.as_slice();
            summary.push_str(&format!(
                "; worst at {}: expected {}°, found {}°.",
                index_text(at),
                fmt_num(e[at]),
                fmt_num(s[at])
            ));
            summary.push_str(&angle_mistake(s, e, mask));
        }
    }
    Ok(Measurement {
        value: max_deg,
        summary,
        images: angle_images(s, e, mask),
    })
}

/// A mistake of [`ANGLE_MISTAKES`]: the student's angle as a function of the canonical one,
/// and what it means.
type AngleMistake = (fn(f64) -> f64, &'static str);

/// The mistakes of a direction atan2(−Gy, Gx) that map every angle θ to one other angle.
const ANGLE_MISTAKES: [AngleMistake; 7] = [
    (|t| -90.0 - t, "Gx and Gy swapped: atan2(−Gx, Gy)"),
    (|t| 90.0 + t, "Gx and Gy swapped: atan2(Gx, Gy)"),
    (|t| t - 90.0, "Gx and Gy swapped: atan2(−Gx, −Gy)"),
    (|t| 90.0 - t, "Gx and Gy swapped: atan2(Gx, −Gy)"),
    (
        |t| t + 180.0,
        "the opposite direction: Gx and Gy both with the wrong sign",
    ),
    (|t| -t, "Gy with the wrong sign: atan2(Gy, Gx)"),
    (|t| 180.0 - t, "Gx with the wrong sign: atan2(−Gy, −Gx)"),
];

/// Fraction of the compared angles a mistake of [`ANGLE_MISTAKES`] must explain within 1°.
const MISTAKE_FIT: f64 = 0.99;

/// " 100 % of your directions are, within 1°, what Gx and Gy swapped: atan2(−Gx, Gy) gives":
/// the one mistake of [`ANGLE_MISTAKES`] that explains at least [`MISTAKE_FIT`] of the
/// compared angles (degrees), or nothing. Several explain the same angle at a few directions
/// (45° is −135° both swapped and reversed), never all of them.
fn angle_mistake(
    s: &ArrayViewD<f64>,
    e: &ArrayViewD<f64>,
    mask: Option<&ArrayViewD<bool>>,
) -> String {
    if s.shape() != e.shape() || mask.is_some_and(|m| m.shape() != e.shape()) {
        return String::new();
    }
    let keep: Vec<bool> = match mask {
        Some(m) => m.iter().copied().collect(),
        None => vec![true; e.len()],
    };
    let pairs: Vec<(f64, f64)> = s
        .iter()
        .zip(e.iter())
        .zip(keep)
        .filter(|&((a, b), k)| k && a.is_finite() && b.is_finite())
        .map(|((&a, &b), _)| (a, b))
        .collect();
    if pairs.is_empty() {
        return String::new();
    }
    let apart = |a: f64, b: f64| ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs();
    let fit = |f: fn(f64) -> f64| {
        pairs
            .iter()
            .filter(|&&(a, b)| apart(a, f(b)) <= 1.0)
            .count() as f64
            / pairs.len() as f64
    };
    let fits: Vec<(f64, &str)> = ANGLE_MISTAKES
        .iter()
        .map(|(f, what)| (fit(*f), *what))
        .filter(|&(fraction, _)| fraction >= MISTAKE_FIT)
        .collect();
    match fits.as_slice() {
        [(fraction, what)] => format!(
            " {} % of your directions are, within 1°, what {what} gives (the handout's direction is atan2(−Gy, Gx) in degrees, Gx along the columns, Gy down the rows).",
            fmt_num(100.0 * fraction)
        ),
        _ => String::new(),
    }
}

/// For 2-D angle arrays in degrees: both on the scale −180° .. 180°, gray where they are not
/// compared (NaN: a negligible gradient has no direction), and the angle between them (0° ..
/// 180°) where they are compared (0 elsewhere) as an error map.
fn angle_images(
    s: &ArrayViewD<f64>,
    e: &ArrayViewD<f64>,
    mask: Option<&ArrayViewD<bool>>,
) -> Option<CheckImages> {
    let s = s.view().into_dimensionality::<Ix2>().ok()?;
    let e = e.view().into_dimensionality::<Ix2>().ok()?;
    let mask = match mask {
        Some(m) => Some(m.view().into_dimensionality::<Ix2>().ok()?),
        None => None,
    };
    let look = Look::Scalar {
        lo: -180.0,
        hi: 180.0,
    };
    let difference = ndarray::Array2::from_shape_fn(e.dim(), |at| {
        if mask.as_ref().is_some_and(|m| !m[at]) {
            return 0.0;
        }
        let d = (s[at] - e[at]).rem_euclid(360.0);
        d.min(360.0 - d)
    });
    let shown = |a: ArrayView2<'_, f64>| {
        let masked = ndarray::Array2::from_shape_fn(a.dim(), |at| {
            if mask.as_ref().is_some_and(|m| !m[at]) {
                f64::NAN
            } else {
                a[at]
            }
        });
        picture(masked.view(), look)
    };
    Some(CheckImages {
        expected: Some(shown(e)),
        submitted: Some(shown(s)),
        difference: Some(error_picture(difference.view())),
    })
}

/// What [`array_diff`] compares.
#[derive(Clone, Copy)]
enum Compare {
    /// Plain differences.
    Values,
    /// Angle differences in degrees, mod 360.
    AnglesDeg,
}

/// The largest difference and where it is, on 2-D views when the arrays are 2-D (fast
/// indexing) and on dynamic-rank views otherwise.
fn array_diff(
    s: &ArrayViewD<f64>,
    e: &ArrayViewD<f64>,
    mask: Option<&ArrayViewD<bool>>,
    compare: Compare,
) -> Result<(f64, Option<Vec<usize>>), String> {
    let err = |e: metrics::MetricError| e.to_string();
    let s2 = s.view().into_dimensionality::<Ix2>().ok();
    let e2 = e.view().into_dimensionality::<Ix2>().ok();
    let mask2 = mask.map(|m| m.view().into_dimensionality::<Ix2>().ok());
    if let (Some(s2), Some(e2), None | Some(Some(_))) = (s2, e2, &mask2) {
        let m2 = mask2.flatten();
        let (max, at) = match compare {
            Compare::Values => {
                let d = metrics::compare_arrays(s2, e2, m2).map_err(err)?;
                (d.max_abs, d.worst_index)
            }
            Compare::AnglesDeg => {
                let d = metrics::compare_angles_deg(s2, e2, m2).map_err(err)?;
                (d.max_deg, d.worst_index)
            }
        };
        return Ok((max, at.map(|(r, c)| vec![r, c])));
    }
    let m = mask.map(|m| m.view());
    let (max, at) = match compare {
        Compare::Values => {
            let d = metrics::compare_arrays(s.view(), e.view(), m).map_err(err)?;
            (d.max_abs, d.worst_index)
        }
        Compare::AnglesDeg => {
            let d = metrics::compare_angles_deg(s.view(), e.view(), m).map_err(err)?;
            (d.max_deg, d.worst_index)
        }
    };
    Ok((max, at.map(|i| i.slice().to_vec())))
}

fn json_relative_error(
    s: &serde_json::Value,
    e: &serde_json::Value,
    range: &str,
) -> Result<Measurement, String> {
    let mut pairs = Vec::new();
    collect_numbers(s, e, String::new(), &mut pairs)?;
    let worst = pairs
        .iter()
        .map(|(path, a, b)| (path, (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)))
        .fold(None::<(&String, f64)>, |w, (p, r)| match w {
            Some((_, best)) if best >= r => w,
            _ => Some((p, r)),
        });
    let (value, summary) = match worst {
        None => (0.0, format!("no numbers to compare ({range}).")),
        Some((path, r)) => (
            r,
            format!(
                "largest relative difference {} at {path} over {} numbers ({range}).",
                fmt_num(r),
                pairs.len()
            ),
        ),
    };
    Ok(Measurement {
        value,
        summary,
        images: None,
    })
}

/// Pairs up the numbers of `s` and `e` by their path (`thresholds.canny[1]`), skipping the
/// `format` / `version` header. A key or element `e` has that `s` lacks is an error naming it.
fn collect_numbers(
    s: &serde_json::Value,
    e: &serde_json::Value,
    path: String,
    out: &mut Vec<(String, f64, f64)>,
) -> Result<(), String> {
    use serde_json::Value;
    match (s, e) {
        (_, Value::Number(b)) => {
            let a = s
                .as_f64()
                .ok_or_else(|| format!("{path} should be a number"))?;
            out.push((path, a, b.as_f64().unwrap_or(f64::NAN)));
        }
        (Value::Object(so), Value::Object(eo)) => {
            for (k, ev) in eo {
                if path.is_empty() && (k == "format" || k == "version") {
                    continue;
                }
                let child = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let sv = so
                    .get(k)
                    .ok_or_else(|| format!("missing the key {child}"))?;
                collect_numbers(sv, ev, child, out)?;
            }
        }
        (Value::Array(sa), Value::Array(ea)) => {
            if sa.len() != ea.len() {
                return Err(format!(
                    "{path} has {} elements, expected {}",
                    sa.len(),
                    ea.len()
                ));
            }
            for (i, (sv, ev)) in sa.iter().zip(ea).enumerate() {
                collect_numbers(sv, ev, format!("{path}[{i}]"), out)?;
            }
        }
        (_, Value::Object(_)) => {
            return Err(format!("{} should be an object", display_path(&path)))
        }
        (_, Value::Array(_)) => return Err(format!("{} should be a list", display_path(&path))),
        _ => {}
    }
    Ok(())
}

fn display_path(path: &str) -> &str {
    if path.is_empty() {
        "the document"
    } else {
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array2};

    #[test]
    fn relative_error_locates_the_worst_pixel_and_the_border() {
        let e = Array2::<f64>::from_elem((8, 8), 2.0).into_dyn();
        let mut s = e.clone();
        s[[0, 5]] = 2.5;
        let m = relative_error(&s.view(), &e.view(), "r", 1e-6).unwrap();
        assert_eq!(m.value, 0.25);
        assert!(
            m.summary
                .contains("worst at row 0, column 5: expected 2, found 2.5"),
            "{}",
            m.summary
        );
        assert!(
            m.summary.contains("only the border differs"),
            "{}",
            m.summary
        );
        s[[4, 4]] = 1.0;
        let m = relative_error(&s.view(), &e.view(), "r", 1e-6).unwrap();
        assert_eq!(m.value, 0.5);
        assert!(
            m.summary
                .contains("The interior differs too (relative error 0.5)"),
            "{}",
            m.summary
        );
    }

    #[test]
    fn a_passing_array_gets_no_diagnosis_and_a_shifted_one_is_named() {
        // 3e-16 off in the border only: passes, so nothing is said about boundary rules.
        let e = Array2::from_shape_fn((12, 12), |(r, c)| (r * 12 + c) as f64).into_dyn();
        let mut s = e.clone();
        s[[0, 0]] += 3e-14;
        let m = relative_error(&s.view(), &e.view(), "r", 1e-6).unwrap();
        assert!(m.value < 1e-15, "{}", m.summary);
        assert!(!m.summary.contains("border"), "{}", m.summary);
        // The interior one row down: s(r, c) = e(r − 1, c).
        let e = Array2::from_shape_fn((12, 12), |(r, c)| ((r * 7 + c * 3) % 11) as f64);
        let s = Array2::from_shape_fn((12, 12), |(r, c)| e[[r.saturating_sub(1), c]]);
        let m = relative_error(&s.into_dyn().view(), &e.into_dyn().view(), "r", 1e-6).unwrap();
        assert!(
            m.summary.contains(
                "shifted down by one row: your value at (r, c) is the canonical one at (r − 1, c)"
            ),
            "{}",
            m.summary
        );
    }

    #[test]
    fn swapped_gradients_are_named_not_taken_for_a_sign_flip() {
        // Directions all round the circle; swapped Gx / Gy gives −90° − θ, which is also
        // θ + 180° at θ = 45° (the worst pixel can read like a sign flip).
        let e =
            Array2::from_shape_fn((8, 9), |(r, c)| -175.0 + 5.0 * (r * 9 + c) as f64).into_dyn();
        let swapped = e.mapv(|t| ((-90.0 - t + 180.0f64).rem_euclid(360.0)) - 180.0);
        let m = angle_error(&swapped.view(), &e.view(), None, "r").unwrap();
        assert!(
            m.summary.contains(" 100 % of your directions are, within 1°, what Gx and Gy swapped: atan2(−Gx, Gy) gives"),
            "{}",
            m.summary
        );
        assert!(!m.summary.contains("wrong sign"), "{}", m.summary);
        let reversed = e.mapv(|t| ((t + 360.0f64).rem_euclid(360.0)) - 180.0);
        let m = angle_error(&reversed.view(), &e.view(), None, "r").unwrap();
        assert!(
            m.summary
                .contains("what the opposite direction: Gx and Gy both with the wrong sign gives"),
            "{}",
            m.summary
        );
        // A field that is no one mistake: no cause named.
        let noise =
            Array2::from_shape_fn((8, 9), |(r, c)| ((r * 37 + c * 91) % 360) as f64 - 180.0)
                .into_dyn();
        let m = angle_error(&noise.view(), &e.view(), None, "r").unwrap();
        assert!(!m.summary.contains("of your directions"), "{}", m.summary);
    }

    #[test]
    fn identical_rgb_images_have_ssim_1_and_a_changed_channel_lowers_it() {
        let a = ndarray::Array3::from_shape_fn((16, 16, 3), |(r, c, ch)| {
            ((r * 7 + c * 3 + ch) % 11) as f64 / 10.0
        });
        let spec = crate::rubric::Rubric::parse(
            std::path::Path::new("t.toml"),
            "[assignment]\nid = \"a4\"\ntitle = \"T\"\n[[files]]\nname = \"m.png\"\nkind = \"rgb\"\n[[checks]]\nid = \"s\"\nname = \"S\"\nmetric = \"ssim\"\nfile = \"m.png\"\nzero_at = 0.5\nfull_at = 0.9\npoints = 1\n",
        )
        .unwrap()
        .checks
        .remove(0);
        let same = rgb_ssim(
            Metric::Ssim,
            &spec,
            &Loaded::Rgb(a.clone()),
            &Loaded::Rgb(a.clone()),
            "r",
        )
        .unwrap();
        assert!((same.value - 1.0).abs() < 1e-12, "{}", same.summary);
        let mut b = a.clone();
        b.index_axis_mut(Axis(2), 1).fill(0.5);
        let changed = rgb_ssim(Metric::Ssim, &spec, &Loaded::Rgb(b), &Loaded::Rgb(a), "r").unwrap();
        // R and B still agree: the mean is (1 + s_G + 1) / 3 with s_G < 1.
        assert!(
            changed.value < 1.0 && changed.value > 2.0 / 3.0,
            "{}",
            changed.summary
        );
        assert!(
            changed.summary.contains("the mean of R, G, B (1.0000, "),
            "{}",
            changed.summary
        );
    }

    #[test]
    fn a_negated_array_correlates_at_minus_one_and_a_constant_one_is_an_error() {
        // e = [[0, 1], [2, 3]]: s = −e correlates at −1 pixel by pixel.
        let e = array![[0.0, 1.0], [2.0, 3.0]];
        let s = e.mapv(|v| -v);
        let fixture = Against::Fixture("f.npy".into());
        let m = block_correlation(s.view(), e.view(), 1, &fixture, "r").unwrap();
        assert!((m.value + 1.0).abs() < 1e-12);
        assert!(m.summary.contains("sign is flipped"), "{}", m.summary);
        assert!(
            m.summary
                .contains("largest difference 6 at row 1, column 1"),
            "{}",
            m.summary
        );
        let zeros = Array2::<f64>::zeros((2, 2));
        assert!(block_correlation(zeros.view(), e.view(), 1, &fixture, "r")
            .unwrap_err()
            .contains("constant"));
    }

    #[test]
    fn angles_wrap_around_360() {
        let e = array![[179.0, -90.0]].into_dyn();
        let s = array![[-179.0, 270.0]].into_dyn();
        assert_eq!(
            angle_error(&s.view(), &e.view(), None, "r").unwrap().value,
            2.0
        );
        let mask = array![[false, true]].into_dyn();
        assert_eq!(
            angle_error(&s.view(), &e.view(), Some(&mask.view()), "r")
                .unwrap()
                .value,
            0.0
        );
    }

    #[test]
    fn json_numbers_pair_by_path() {
        let e = serde_json::json!({"format": "x", "version": 1, "thresholds": {"canny": [0.1, 0.25], "sobel": [0.5]}});
        let s = serde_json::json!({"format": "x", "version": 1, "thresholds": {"canny": [0.1, 0.2], "sobel": [0.5]}});
        let m = json_relative_error(&s, &e, "r").unwrap();
        assert!((m.value - 0.2).abs() < 1e-12);
        assert!(
            m.summary.contains("thresholds.canny[1] over 3 numbers"),
            "{}",
            m.summary
        );
        let missing = serde_json::json!({"thresholds": {"canny": [0.1, 0.25]}});
        assert_eq!(
            json_relative_error(&missing, &e, "r").unwrap_err(),
            "missing the key thresholds.sobel"
        );
    }
}
