//! Checks of Assignment 3, coherent line drawing (Kang, Lee, Chui, NPAR 2007): the submitted
//! edge tangent flow is unit-length where the canonical one is defined and has its
//! orientation (sign-free, tangents having no direction); the black lines of the drawing match
//! the canonical lines within a distance tolerance (precision, recall, F-measure). The FDoG
//! response is checked by the generic `block_correlation` (block 1) and `lines.png` also by
//! the generic `ssim`; the generic `fmeasure` does not apply: it takes white (> 0.5) as the
//! line.

use ndarray::{ArrayView2, ArrayViewD, Ix3};

use super::{describe_range, fmt_num, image, images, numeric, same_shape, Files, Measurement};
use crate::metrics;
use crate::rubric::CheckSpec;

super::metric_family! {
    /// Metrics of the coherent line drawing assignment.
    pub enum Metric {
        /// Fraction of the pixels where the canonical ETF is non-zero at which the submitted
        /// vector has length 1 within `options.tolerance` (default 0.01) (higher is better).
        EtfUnitLength = "etf_unit_length", higher;
        /// Mean |cos| of the angle between submitted and canonical tangents over the pixels
        /// where the canonical ETF is non-zero; 0 where the submitted vector is zero
        /// (higher is better).
        EtfOrientation = "etf_orientation", higher;
        /// F-measure of the black (< 0.5) pixels of two drawings, a pixel matched when the
        /// other drawing has a black pixel within `tolerance` px (higher is better).
        LineFmeasure = "line_fmeasure", higher;
    }
}

/// Side in px of the blocks in which messages look for the worst place.
const BLOCK: usize = 16;

/// Measures one check of the family. An `Err` is a file that cannot be measured.
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let submitted = files.submitted(&spec.file)?;
    let expected = files.against(spec)?;
    let range = describe_range(spec);
    match metric {
        Metric::EtfUnitLength | Metric::EtfOrientation => {
            let (s, e) = (numeric(&submitted)?, numeric(&expected)?);
            same_shape(s.shape(), e.shape())?;
            let (s, e) = (field(&s)?, field(&e)?);
            if metric == Metric::EtfUnitLength {
                let tolerance = spec.option_f64("tolerance", 0.01)?;
                unit_length(s, e, tolerance, &range)
            } else {
                orientation(s, e, &range)
            }
        }
        Metric::LineFmeasure => {
            let (s, e) = (image(&submitted)?, image(&expected)?);
            same_shape(s.shape(), e.shape())?;
            line_fmeasure(s, e, spec.tolerance, &range)
        }
    }
}

fn line_fmeasure(
    s: ArrayView2<'_, f64>,
    e: ArrayView2<'_, f64>,
    tolerance: f64,
    range: &str,
) -> Result<Measurement, String> {
    let (fs, fe) = (s.mapv(|v| v < 0.5), e.mapv(|v| v < 0.5));
    let pr = metrics::fmeasure(fs.view(), fe.view(), tolerance).map_err(|e| e.to_string())?;
    let mut summary = format!(
        "F-measure {} of the black lines within {} px ({range}): precision {} ({} of your {} black pixels are near a canonical line pixel), recall {} (of the {} canonical line pixels)",
        fmt_num(pr.fmeasure),
        fmt_num(tolerance),
        fmt_num(pr.precision),
        (pr.precision * pr.found_count as f64).round(),
        pr.found_count,
        fmt_num(pr.recall),
        pr.truth_count
    );
    let share = |n: usize| n as f64 / fs.len().max(1) as f64;
    summary.push_str(if share(pr.found_count) > 0.5 {
        ". Most of your image is black: lines are black (0) on white (255), black where H < 0 and 1 + tanh(H) < τ."
    } else if pr.precision + 0.1 < pr.recall {
        ". You draw lines where the canonical drawing has none: is your DoG taken across the flow and smoothed along it, and is your threshold Eq. 10?"
    } else if pr.recall + 0.1 < pr.precision {
        ". Canonical lines are missing from yours: check τ and the flow-curve length (σ_m)."
    } else {
        "."
    });
    // 1 where the two drawings agree, 0 where they differ.
    let agree = ndarray::Zip::from(&fs)
        .and(&fe)
        .map_collect(|a, b| if a == b { 1.0 } else { 0.0 });
    Ok(Measurement {
        value: pr.fmeasure,
        summary,
        images: Some(images(e, s, agree.view())),
    })
}

/// An `(H, W, 2)` vector field.
fn field<'a>(a: &'a ArrayViewD<'_, f64>) -> Result<ndarray::ArrayView3<'a, f64>, String> {
    let v = a.view().into_dimensionality::<Ix3>().map_err(|_| {
        format!(
            "expected an (H, W, 2) vector field, found shape {:?}",
            a.shape()
        )
    })?;
    if v.dim().2 != 2 {
        return Err(format!(
            "expected an (H, W, 2) vector field, found shape {:?}",
            a.shape()
        ));
    }
    Ok(v)
}

fn length(f: &ndarray::ArrayView3<'_, f64>, r: usize, c: usize) -> f64 {
    f[[r, c, 0]].hypot(f[[r, c, 1]])
}

fn unit_length(
    s: ndarray::ArrayView3<'_, f64>,
    e: ndarray::ArrayView3<'_, f64>,
    tolerance: f64,
    range: &str,
) -> Result<Measurement, String> {
    let (h, w, _) = e.dim();
    let (mut defined, mut good, mut zero, mut short) = (0usize, 0usize, 0usize, 0usize);
    let mut worst: Option<(f64, usize, usize, f64)> = None;
    for r in 0..h {
        for c in 0..w {
            if length(&e, r, c) == 0.0 {
                continue;
            }
            defined += 1;
            let n = length(&s, r, c);
            let off = (n - 1.0).abs();
            if off <= tolerance {
                good += 1;
                continue;
            }
            if n == 0.0 {
                zero += 1;
            } else if n < 1.0 {
                short += 1;
            }
            if worst.is_none_or(|(o, ..)| off > o) {
                worst = Some((off, r, c, n));
            }
        }
    }
    if defined == 0 {
        return Err("the canonical ETF is zero everywhere (a flat photo): nothing to check".into());
    }
    let value = good as f64 / defined as f64;
    let mut summary = format!(
        "{} % of the {defined} pixels where the canonical ETF is defined hold a unit tangent (|‖t‖ − 1| ≤ {}) ({range})",
        fmt_num(100.0 * value),
        fmt_num(tolerance)
    );
    match worst {
        None => summary.push('.'),
        Some((_, r, c, n)) => {
            let bad = defined - good;
            summary.push_str(&format!(
                "; worst at row {r}, column {c}: length {}. Of the {bad} others, {zero} are zero vectors and {short} are shorter than 1",
                fmt_num(n)
            ));
            summary.push_str(if zero * 2 > bad {
                ": the tangent is missing where the gradient is not zero (is t⁰ = g⁰ rotated by 90° and divided by ‖g⁰‖ everywhere ‖g⁰‖ > 0?)."
            } else {
                ": normalise every tangent after each refinement pass (the 1/k of Eq. 1) and at the start (t⁰ = g⁰ / ‖g⁰‖ rotated)."
            });
        }
    }
    Ok(Measurement::new(value, summary))
}

/// |cos| of the angle between the vectors at (r, c); 0 when either is zero.
fn abs_cos(
    s: &ndarray::ArrayView3<'_, f64>,
    e: &ndarray::ArrayView3<'_, f64>,
    r: usize,
    c: usize,
) -> f64 {
    let (ns, ne) = (length(s, r, c), length(e, r, c));
    if ns == 0.0 || ne == 0.0 {
        return 0.0;
    }
    let dot = s[[r, c, 0]] * e[[r, c, 0]] + s[[r, c, 1]] * e[[r, c, 1]];
    (dot / (ns * ne)).abs().min(1.0)
}

fn orientation(
    s: ndarray::ArrayView3<'_, f64>,
    e: ndarray::ArrayView3<'_, f64>,
    range: &str,
) -> Result<Measurement, String> {
    let (h, w, _) = e.dim();
    let (mut total, mut defined) = (0.0, 0usize);
    let mut worst: Option<(f64, usize, usize)> = None;
    for br in (0..h).step_by(BLOCK) {
        for bc in (0..w).step_by(BLOCK) {
            let (mut sum, mut n) = (0.0, 0usize);
            for r in br..(br + BLOCK).min(h) {
                for c in bc..(bc + BLOCK).min(w) {
                    if length(&e, r, c) > 0.0 {
                        sum += abs_cos(&s, &e, r, c);
                        n += 1;
                    }
                }
            }
            total += sum;
            defined += n;
            // Blocks with few defined pixels say little about where the field goes wrong.
            if n * 4 >= BLOCK * BLOCK {
                let mean = sum / n as f64;
                if worst.is_none_or(|(m, ..)| mean < m) {
                    worst = Some((mean, br, bc));
                }
            }
        }
    }
    if defined == 0 {
        return Err("the canonical ETF is zero everywhere (a flat photo): nothing to check".into());
    }
    let value = total / defined as f64;
    let degrees = |cos: f64| cos.clamp(0.0, 1.0).acos().to_degrees();
    let mut summary = format!(
        "mean |cos| between your tangents and the canonical ones {} (a typical angle of {}°, sign ignored) over the {defined} pixels where the canonical ETF is defined ({range})",
        fmt_num(value),
        fmt_num(degrees(value))
    );
    if let Some((mean, br, bc)) = worst {
        summary.push_str(&format!(
            "; the worst {BLOCK}×{BLOCK} block, rows {br}–{}, columns {bc}–{}, has mean |cos| {} ({}°)",
            (br + BLOCK).min(h) - 1,
            (bc + BLOCK).min(w) - 1,
            fmt_num(mean),
            fmt_num(degrees(mean))
        ));
    }
    summary.push_str(if value < 0.5 {
        ". Your field is closer to perpendicular than parallel: tangents are the gradient rotated by 90°, t = (−g_y, g_x) / ‖g‖, with x = column, y = row (down)."
    } else {
        "."
    });
    Ok(Measurement::new(value, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, Array3};

    fn rubric_range() -> String {
        "full marks at ≥ 0.99, none at ≤ 0.9".into()
    }

    #[test]
    fn unit_length_counts_defined_pixels_only() {
        // Canonical: (1, 0) in 3 of 4 pixels, zero in the last. Submitted: unit, unit,
        // length 0.5, anything (2, 0) where the canonical is zero → 2 of 3 = 0.667.
        let e = Array3::from_shape_vec((1, 4, 2), vec![1., 0., 1., 0., 1., 0., 0., 0.]).unwrap();
        let s = Array3::from_shape_vec((1, 4, 2), vec![0., 1., 0.6, 0.8, 0.5, 0., 2., 0.]).unwrap();
        let m = unit_length(s.view(), e.view(), 0.01, &rubric_range()).unwrap();
        assert!((m.value - 2.0 / 3.0).abs() < 1e-12);
        assert!(
            m.summary.contains("row 0, column 2: length 0.5"),
            "{}",
            m.summary
        );
        assert!(m.summary.contains("1/k of Eq. 1"));
    }

    #[test]
    fn orientation_ignores_sign_and_catches_a_rotation() {
        // Opposite vectors agree (|cos| = 1); perpendicular ones score 0.
        let e = Array3::from_shape_fn((4, 4, 2), |(_, _, k)| if k == 0 { 1.0 } else { 0.0 });
        let flipped = e.mapv(|v| -v);
        let m = orientation(flipped.view(), e.view(), &rubric_range()).unwrap();
        assert_eq!(m.value, 1.0);
        let rotated = Array3::from_shape_fn((4, 4, 2), |(_, _, k)| if k == 1 { 1.0 } else { 0.0 });
        let m = orientation(rotated.view(), e.view(), &rubric_range()).unwrap();
        assert_eq!(m.value, 0.0);
        assert!(m.summary.contains("rotated by 90°"), "{}", m.summary);
    }

    #[test]
    fn line_fmeasure_reads_black_as_line() {
        // Canonical: one black pixel at (1, 1) of a white 3 × 3; submitted: black at (1, 2),
        // 1 px away: matched within 1 px, not within 0.5 px.
        let mut e = Array2::from_elem((3, 3), 1.0);
        e[[1, 1]] = 0.0;
        let mut s = Array2::from_elem((3, 3), 1.0);
        s[[1, 2]] = 0.0;
        assert_eq!(
            line_fmeasure(s.view(), e.view(), 1.0, "").unwrap().value,
            1.0
        );
        assert_eq!(
            line_fmeasure(s.view(), e.view(), 0.5, "").unwrap().value,
            0.0
        );
        // The inverted drawing: 8 black pixels, none of them within 0.5 px of the line.
        let m = line_fmeasure(e.mapv(|v| 1.0 - v).view(), e.view(), 0.5, "").unwrap();
        assert!(
            m.summary.contains("Most of your image is black"),
            "{}",
            m.summary
        );
    }

    #[test]
    fn wrong_field_shapes_are_errors() {
        let a = ndarray::ArrayD::<f64>::zeros(vec![3, 3, 3]);
        assert!(field(&a.view()).unwrap_err().contains("(H, W, 2)"));
    }
}
