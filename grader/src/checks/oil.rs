//! Assignment 7's checks (Hertzmann, "Fast Paint Texture", NPAR 2002): the student's normals
//! must be unit vectors and the normals of their own height field (recomputed by the grader
//! with the reference's four-quad rule, [`npar_ref::oil::normals`]); their height field is
//! compared with the canonical one made from the same handed-out strokes (the relief's SSIM is
//! the generic `ssim` metric on RGB images); and their
//! relief is re-shaded from their own normals with the canonical light, which catches a wrong
//! light direction or shading model independently of the height field.
//!
//! References: A. Hertzmann, "Fast Paint Texture", NPAR 2002, Sec. 3–4; B. T. Phong,
//! "Illumination for computer generated pictures", CACM 1975; Wang et al., "Image quality
//! assessment: from error visibility to structural similarity", IEEE TIP 2004.

use ndarray::{Array2, Array3, ArrayView3, Axis};
use npar_ref::impressionist::render;
use npar_ref::oil::{normals, shade, OilParams};
use serde::Deserialize;

use super::impressionist::strokes_of;
use super::{
    array_images, describe_range, error_picture, fmt_num, image, loses_points, picture3, Files,
    Measurement,
};
use crate::metrics;
use crate::report::{CheckImages, Look};
use crate::rubric::CheckSpec;
use crate::submission::Loaded;

/// The height field the normals must come from.
const HEIGHT: &str = "height.npy";
/// The normals the relief must be shaded with.
const NORMALS: &str = "normals.npy";

super::metric_family! {
    /// Assignment 7: the height field, its normals and the shaded relief (Hertzmann 2002).
    pub enum Metric {
        /// Fraction of pixels whose normal's length differs from 1 by more than `tolerance`
        /// (option, default 1e-3) (lower is better).
        NormalsUnit = "normals_unit", lower;
        /// Mean angle in degrees between the submitted normals and the normals of the
        /// submitted `height.npy` by the four-quad rule (lower is better).
        NormalsFromHeight = "normals_from_height", lower;
        /// Mean |H − H_canonical| over the mean |H_canonical| (lower is better).
        HeightError = "height_error", lower;
        /// Mean |relief − Phong shading of the canonical painting with the submitted normals
        /// and the canonical light|, in levels of 255 (lower is better).
        ReliefShading = "relief_shading", lower;
    }
}

/// Measures one Assignment 7 check on the check's file (`normals.npy`, `height.npy` or
/// `relief.png`); `normals_from_height` reads `height.npy` too, `relief_shading` reads
/// `normals.npy` and the fixture's `strokes.json` and `params.json`.
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let range = describe_range(spec);
    match metric {
        Metric::NormalsUnit => normals_unit(spec, files, &range),
        Metric::NormalsFromHeight => normals_from_height(spec, files, &range),
        Metric::HeightError => height_error(spec, files, &range),
        Metric::ReliefShading => relief_shading(spec, files, &range),
    }
}

/// An `(H, W, 3)` image (an RGB PNG or array), errors naming the file.
fn rgb<'a>(l: &'a Loaded, name: &str) -> Result<ArrayView3<'a, f64>, String> {
    super::rgb(l).map_err(|e| format!("{name}: {e}"))
}

/// `(row, col)` of the largest value of `a` (first on ties).
fn worst_of(a: &Array2<f64>) -> (usize, usize) {
    let mut best = ((0, 0), f64::NEG_INFINITY);
    for (i, &v) in a.indexed_iter() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Lengths of the per-pixel vectors of `n`, `(H, W)`.
fn lengths(n: ArrayView3<'_, f64>) -> Array2<f64> {
    n.map_axis(Axis(2), |v| v.dot(&v).sqrt())
}

fn normals_unit(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let tolerance = spec.option_f64("tolerance", 1e-3)?;
    let loaded = files.submitted(&spec.file)?;
    let n = rgb(&loaded, &spec.file)?;
    let len = lengths(n);
    let off = len.iter().filter(|&&l| (l - 1.0).abs() > tolerance).count();
    let fraction = off as f64 / len.len().max(1) as f64;
    let deviation = len.mapv(|l| (l - 1.0).abs());
    let (r, c) = worst_of(&deviation);
    let mean = len.mean().unwrap_or(0.0);
    Ok(Measurement {
        value: fraction,
        summary: format!(
            "{:.4} of your normals have a length off 1 by more than {} ({range}); mean length {}, farthest at (x {c}, y {r}): {}. \
             Divide each (−∂H/∂x, −∂H/∂y, 1) by its length.",
            fraction,
            fmt_num(tolerance),
            fmt_num(mean),
            fmt_num(len[(r, c)])
        ),
        images: loses_points(spec, fraction).then(|| CheckImages {
            expected: None,
            submitted: normal_map(n),
            difference: Some(error_picture(deviation.view())),
        }),
    })
}

/// Normals as the usual normal-map colours: `(n + 1) / 2` as RGB (x red, y green, z blue).
fn normal_map(n: ArrayView3<'_, f64>) -> Option<crate::report::Picture> {
    picture3(n.mapv(|v| (v + 1.0) / 2.0).view(), Look::Rgb)
}

/// The unit vectors of `n` (zero vectors stay zero).
fn normalised(n: ArrayView3<'_, f64>) -> Array3<f64> {
    let mut out = n.to_owned();
    for mut v in out.lanes_mut(Axis(2)) {
        let len = v.dot(&v).sqrt();
        if len > 0.0 {
            v.mapv_inplace(|x| x / len);
        }
    }
    out
}

fn normals_from_height(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let (n, h) = (files.submitted(&spec.file)?, files.submitted(HEIGHT)?);
    let n = rgb(&n, &spec.file)?;
    let h = image(&h).map_err(|e| format!("{HEIGHT}: {e}"))?;
    if n.dim().0 != h.nrows() || n.dim().1 != h.ncols() {
        return Err(format!(
            "{} is {:?} but {HEIGHT} is {:?}: they must be of one image size",
            spec.file,
            n.shape(),
            h.shape()
        ));
    }
    let expected = normals(h);
    let unit = normalised(n);
    let angles = |sign: [f64; 3]| {
        ndarray::Zip::from(unit.lanes(Axis(2)))
            .and(expected.lanes(Axis(2)))
            .map_collect(|a, b| {
                let dot: f64 = (0..3).map(|k| sign[k] * a[k] * b[k]).sum();
                dot.clamp(-1.0, 1.0).acos().to_degrees()
            })
    };
    let angle = angles([1.0; 3]);
    let mean = angle.mean().unwrap_or(0.0);
    let (r, c) = worst_of(&angle);
    // A flipped axis: the normals agree once that component is negated.
    let flipped = [(0, "x"), (1, "y")].into_iter().find_map(|(k, axis)| {
        let mut sign = [1.0; 3];
        sign[k] = -1.0;
        let m = angles(sign).mean().unwrap_or(0.0);
        (mean > 0.5 && m < 0.25 * mean).then(|| {
            format!(
                " With the {axis} component of your normals negated the mean angle is {}°: your {axis} axis is flipped ({}).",
                fmt_num(m),
                if axis == "y" { "y grows downwards" } else { "x grows to the right" }
            )
        })
    });
    Ok(Measurement {
        value: mean,
        summary: format!(
            "Mean angle {}° between your normals and the normals of your own {HEIGHT} ({range}); worst at (x {c}, y {r}): {}°.{} \
             The normal of a pixel sums the normals of its four adjacent quads, which is normalize(−Gx/8, −Gy/8, 1) with the Sobel Gx, Gy of H \
             (replicated border), x right, y down, z towards the viewer.",
            fmt_num(mean),
            fmt_num(angle[(r, c)]),
            flipped.unwrap_or_default()
        ),
        images: loses_points(spec, mean).then(|| CheckImages {
            expected: normal_map(expected.view()),
            submitted: normal_map(unit.view()),
            difference: Some(error_picture(angle.view())),
        }),
    })
}

fn height_error(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let name = spec.fixture_or(&spec.file);
    let (s, e) = (files.submitted(&spec.file)?, files.expected(name)?);
    let (s, e) = (image(&s)?, image(&e)?);
    let diff = metrics::compare_arrays(s, e, None).map_err(|e| e.to_string())?;
    let scale = e
        .mapv(f64::abs)
        .mean()
        .unwrap_or(0.0)
        .max(f64::MIN_POSITIVE);
    let value = diff.mean_abs / scale;
    let (r, c) = diff.worst_index.unwrap_or((0, 0));
    Ok(Measurement {
        value,
        summary: format!(
            "Mean |H − canonical H| is {} of the canonical mean height ({range}); largest difference {} at (x {c}, y {r}). \
             Paint the strokes in their order, each compositing H = a·h + (1 − a)·H with the opacity a and height h sampled bilinearly from the brush maps, \
             u along the stroke reading the maps' columns (0 at the stroke's start) and v across it their rows.",
            fmt_num(value),
            fmt_num(diff.max_abs)
        ),
        images: loses_points(spec, value).then(|| array_images(e, s)),
    })
}

/// The canonical painting (re-rendered from the fixture's strokes, exactly its painting.png)
/// and the canonical parameters.
fn canonical(files: &mut dyn Files) -> Result<(Array3<f64>, OilParams), String> {
    // The file is dropped as soon as it is parsed: only the list is needed.
    let list = {
        let strokes = files.expected("strokes.json")?;
        let Loaded::Strokes(strokes) = &*strokes else {
            return Err(
                "fixture problem, tell your instructor: strokes.json is not a stroke list (\"format\": \"npar-strokes\" with an array \"strokes\")".into(),
            );
        };
        strokes_of(strokes)
            .map_err(|e| format!("fixture problem, tell your instructor: strokes.json: {e}"))?
    };
    let params = files.expected("params.json")?;
    let Loaded::Json(params) = &*params else {
        return Err("fixture problem, tell your instructor: params.json is not JSON".into());
    };
    let params = OilParams::deserialize(&params["parameters"])
        .map_err(|e| format!("fixture problem, tell your instructor: params.json: {e}"))?;
    let painting = render(&list).map_err(|e| format!("fixture problem: {e}"))?;
    Ok((painting, params))
}

fn relief_shading(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let (relief, n) = (files.submitted(&spec.file)?, files.submitted(NORMALS)?);
    let relief = rgb(&relief, &spec.file)?;
    let n = rgb(&n, NORMALS)?;
    let (painting, params) = canonical(files)?;
    if n.dim() != painting.dim() || relief.dim() != painting.dim() {
        return Err(format!(
            "{} {:?} and {NORMALS} {:?} must both be {:?}",
            spec.file,
            relief.shape(),
            n.shape(),
            painting.shape()
        ));
    }
    let shaded = shade(painting.view(), normalised(n).view(), &params)?;
    let diff = (&relief - &shaded)
        .mapv(f64::abs)
        .mean_axis(Axis(2))
        .unwrap_or_default()
        * 255.0;
    let mean = diff.mean().unwrap_or(0.0);
    let (r, c) = worst_of(&diff);
    let l = params.light;
    Ok(Measurement {
        value: mean,
        summary: format!(
            "Your relief differs by {} levels of 255 on average from the painting shaded with your own normals.npy ({range}); worst at (x {c}, y {r}): {} levels. \
             The canonical light points towards ({}, {}, {}) (x right, y down, z towards the viewer, normalised); I = ka·C + kd·max(0, N·L)·C + ks·max(0, R·V)^n \
             with ka {}, kd {}, ks {}, n {}. A large value everywhere: light direction flipped or a term missing.",
            fmt_num(mean),
            fmt_num(diff[(r, c)]),
            fmt_num(l[0]),
            fmt_num(l[1]),
            fmt_num(l[2]),
            fmt_num(params.ambient),
            fmt_num(params.diffuse),
            fmt_num(params.specular),
            fmt_num(params.shininess)
        ),
        images: loses_points(spec, mean).then(|| CheckImages {
            expected: picture3(shaded.view(), Look::Rgb),
            submitted: picture3(relief, Look::Rgb),
            difference: Some(error_picture(diff.view())),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn lengths_and_normalising() {
        // (3, 4, 0) has length 5 and becomes (0.6, 0.8, 0); a zero vector stays zero.
        let n = array![[[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]];
        assert_eq!(lengths(n.view()), array![[5.0, 0.0]]);
        let u = normalised(n.view());
        assert_eq!(u, array![[[0.6, 0.8, 0.0], [0.0, 0.0, 0.0]]]);
        assert_eq!(worst_of(&array![[1.0, 3.0], [3.0, 2.0]]), (0, 1));
    }
}
