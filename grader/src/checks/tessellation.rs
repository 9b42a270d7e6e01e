//! Assignment 4 checks (Li & Mould, "Artistic tessellations by growing curves", NPAR 2011):
//! the student's labels are exactly the 4-connected components of the student's own non-curve
//! pixels, and every region of the student's mosaic is one colour, the input photo's average
//! over that region (computed here from the student's labels); the mosaic's SSIM against the
//! canonical one. Curves are compared with the generic `fmeasure`.
//!
//! Which files go together is set per check in the rubric: `options = { curves =
//! "curves_etf.png" }` for `region_labels`, `options = { labels = "labels_etf.npy" }` for the
//! mosaic checks.

use std::collections::BTreeMap;

use ndarray::{Array2, ArrayView2, ArrayView3, Axis};
use npar_ref::tessellation::label_regions;

use super::{describe_range, fmt_num, image, images, rgb, same_shape, Files, Measurement};
use crate::rubric::CheckSpec;
use crate::submission::Loaded;

super::metric_family! {
    /// Structural checks of a tessellation (higher is better, each a fraction in [0, 1]).
    pub enum Metric {
        /// Fraction of pixels whose label agrees with the 4-connected components of the
        /// non-curve pixels of the `curves` file: −1 on curves, one id per component, a
        /// different id for each.
        RegionLabels = "region_labels", higher;
        /// Fraction of region pixels (label ≥ 0) whose mosaic colour is within `tolerance`
        /// 8-bit levels (default 1) of their region's most frequent colour.
        MosaicUniform = "mosaic_uniform", higher;
        /// Fraction of region pixels whose mosaic colour is within `tolerance` 8-bit levels
        /// (default 1) of the input photo's mean colour over their region.
        MosaicAverage = "mosaic_average", higher;
    }
}

/// Measures a tessellation check on one input.
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let range = describe_range(spec);
    match metric {
        Metric::RegionLabels => {
            let curves_name = option_file(spec, "curves")?;
            let labels = files.submitted(&spec.file)?;
            let curves = files.submitted(&curves_name)?;
            let labels = region_ids(&labels, &spec.file)?;
            let curves = image(&curves)?.mapv(|v| v > 0.5);
            same_shape(labels.shape(), curves.shape())
                .map_err(|e| format!("{e} (of {curves_name})"))?;
            region_labels(labels.view(), curves.view(), &curves_name, &range)
        }
        Metric::MosaicUniform | Metric::MosaicAverage => {
            let labels_name = option_file(spec, "labels")?;
            let tolerance = spec.option_f64("tolerance", 1.0)?;
            let mosaic = files.submitted(&spec.file)?;
            let labels = files.submitted(&labels_name)?;
            let mosaic = rgb(&mosaic)?;
            let labels = region_ids(&labels, &labels_name)?;
            same_shape(&mosaic.shape()[..2], labels.shape())
                .map_err(|e| format!("{e} (of {labels_name})"))?;
            let regions = Regions::new(labels.view());
            if metric == Metric::MosaicUniform {
                mosaic_uniform(&regions, mosaic, tolerance, &labels_name, &range)
            } else {
                let input = files.input_rgb()?;
                let input = rgb(&input)?;
                same_shape(input.shape(), mosaic.shape())
                    .map_err(|e| format!("{e} (of the input photo)"))?;
                mosaic_average(&regions, mosaic, input, tolerance, &labels_name, &range)
            }
        }
    }
}

/// The file named by the string option `name` of the check.
fn option_file(spec: &CheckSpec, name: &str) -> Result<String, String> {
    match spec.options.get(name) {
        Some(toml::Value::String(s)) => Ok(s.clone()),
        _ => Err(format!(
            "rubric problem, tell your instructor: check '{}' needs options = {{ {name} = \"<file>\" }}",
            spec.id
        )),
    }
}

/// Region ids: int32, −1 on the curves.
fn region_ids(l: &Loaded, name: &str) -> Result<Array2<i64>, String> {
    let range = i64::from(i32::MIN)..=i64::from(i32::MAX);
    super::labels(l, name, range, "an int32 region id")
}

fn at(p: usize, w: usize) -> String {
    format!("row {}, column {}", p / w, p % w)
}

/// 1 where `good`, 0 elsewhere, as an image.
fn agreement(good: &[bool], h: usize, w: usize) -> Array2<f64> {
    Array2::from_shape_fn((h, w), |(r, c)| f64::from(u8::from(good[r * w + c])))
}

fn region_labels(
    labels: ArrayView2<'_, i64>,
    curves: ArrayView2<'_, bool>,
    curves_name: &str,
    range: &str,
) -> Result<Measurement, String> {
    let (h, w) = labels.dim();
    let components = label_regions(curves);
    let comp: Vec<i32> = components.iter().copied().collect();
    let lab: Vec<i64> = labels.iter().copied().collect();
    let n = comp.len();
    let k = comp.iter().copied().max().map_or(0, |m| (m + 1).max(0)) as usize;
    // Each component's most frequent id (ties: the smallest), counted in id order.
    let mut counts: Vec<BTreeMap<i64, usize>> = vec![BTreeMap::new(); k];
    let mut size = vec![0usize; k];
    let mut first = vec![usize::MAX; k];
    for (p, (&c, &l)) in comp.iter().zip(&lab).enumerate() {
        if let Ok(c) = usize::try_from(c) {
            *counts[c].entry(l).or_default() += 1;
            size[c] += 1;
            first[c] = first[c].min(p);
        }
    }
    let dominant: Vec<i64> = counts
        .iter()
        .map(|m| {
            m.iter()
                .filter(|(&l, _)| l >= 0)
                .fold(None::<(i64, usize)>, |best, (&l, &n)| match best {
                    Some((_, b)) if b >= n => best,
                    _ => Some((l, n)),
                })
                .map_or(-1, |(l, _)| l)
        })
        .collect();
    // An id is kept by the component holding most of its pixels (ties: the first).
    let mut owner: BTreeMap<i64, usize> = BTreeMap::new();
    for (c, &l) in dominant.iter().enumerate() {
        if l < 0 {
            continue;
        }
        let held = |c: usize| counts[c].get(&l).copied().unwrap_or(0);
        match owner.get(&l) {
            Some(&o) if held(o) >= held(c) => {}
            _ => {
                owner.insert(l, c);
            }
        }
    }
    let keeps = |c: usize| dominant[c] >= 0 && owner.get(&dominant[c]) == Some(&c);
    let good: Vec<bool> = (0..n)
        .map(|p| match usize::try_from(comp[p]) {
            Err(_) => lab[p] == -1,
            Ok(c) => keeps(c) && lab[p] == dominant[c],
        })
        .collect();
    let correct = good.iter().filter(|&&g| g).count();
    let value = correct as f64 / n.max(1) as f64;
    let distinct: std::collections::BTreeSet<i64> =
        lab.iter().copied().filter(|&l| l >= 0).collect();
    let mut summary = format!(
        "{correct} of {n} pixels labelled as the 4-connected components of the non-curve pixels of {curves_name} ({} regions there, {} ids in your labels), fraction {} ({range})",
        k,
        distinct.len(),
        fmt_num(value)
    );
    let curve_wrong = (0..n).find(|&p| comp[p] < 0 && lab[p] != -1);
    let region_wrong = (0..n).find(|&p| comp[p] >= 0 && lab[p] < 0);
    let merged = (0..k).find(|&c| dominant[c] >= 0 && !keeps(c));
    let split = (0..k).find(|&c| counts[c].len() > 1);
    if let Some(p) = curve_wrong {
        summary.push_str(&format!(
            ". Pixel at {} is a curve pixel of {curves_name} but its label is {}, not −1",
            at(p, w),
            lab[p]
        ));
    } else if let Some(p) = region_wrong {
        summary.push_str(&format!(
            ". Pixel at {} is not on a curve in {curves_name} but its label is {}: only curve pixels are −1",
            at(p, w),
            lab[p]
        ));
    }
    if let Some(c) = merged {
        let o = owner[&dominant[c]];
        let diagonal = touches_diagonally(&comp, &lab, c, dominant[c], h, w);
        summary.push_str(&format!(
            ". The regions at {} ({} px) and {} ({} px) are separated by curves but share id {}{}",
            at(first[c], w),
            size[c],
            at(first[o], w),
            size[o],
            dominant[c],
            if diagonal {
                ": they meet only at pixel corners, so your fill is 8-connected; regions are 4-connected (up, down, left, right)"
            } else {
                ""
            }
        ));
    } else if let Some(c) = split {
        summary.push_str(&format!(
            ". The region at {} ({} px) carries {} different ids: one 4-connected region has one id",
            at(first[c], w),
            size[c],
            counts[c].len()
        ));
    }
    summary.push('.');
    let curves_img = curves.mapv(|b| f64::from(u8::from(b)));
    Ok(Measurement {
        value,
        summary,
        images: Some(images(
            curves_img.view(),
            curves_img.view(),
            agreement(&good, h, w).view(),
        )),
    })
}

/// Whether a pixel of component `a` has a diagonal neighbour in another component whose
/// pixel carries the same id `id` (an 8-connected fill joins regions that way).
fn touches_diagonally(comp: &[i32], lab: &[i64], a: usize, id: i64, h: usize, w: usize) -> bool {
    let a = a as i32;
    (0..h * w).filter(|&p| comp[p] == a).any(|p| {
        let (r, c) = (p / w, p % w);
        [(-1i64, -1i64), (-1, 1), (1, -1), (1, 1)]
            .iter()
            .any(|&(dr, dc)| {
                let (nr, nc) = (r as i64 + dr, c as i64 + dc);
                if !((0..h as i64).contains(&nr) && (0..w as i64).contains(&nc)) {
                    return false;
                }
                let q = (nr * w as i64 + nc) as usize;
                comp[q] >= 0 && comp[q] != a && lab[q] == id
            })
    })
}

/// The student's regions: pixel indices grouped by id (ids ≥ 0), in id order.
struct Regions {
    width: usize,
    height: usize,
    ids: Vec<i64>,
    pixels: Vec<Vec<usize>>,
}

impl Regions {
    fn new(labels: ArrayView2<'_, i64>) -> Self {
        let (height, width) = labels.dim();
        let mut by_id: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
        for (p, &l) in labels.iter().enumerate() {
            if l >= 0 {
                by_id.entry(l).or_default().push(p);
            }
        }
        let (ids, pixels) = by_id.into_iter().unzip();
        Self {
            width,
            height,
            ids,
            pixels,
        }
    }

    fn count(&self) -> usize {
        self.pixels.iter().map(Vec::len).sum()
    }
}

/// The colour of pixel `p` of `img` `(H, W, 3)` in 8-bit levels.
fn levels(img: &ArrayView3<'_, f64>, p: usize, w: usize) -> [f64; 3] {
    let (r, c) = (p / w, p % w);
    [0, 1, 2].map(|ch| img[[r, c, ch]] * 255.0)
}

fn max_diff(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn show(c: [f64; 3]) -> String {
    format!("({}, {}, {})", fmt_num(c[0]), fmt_num(c[1]), fmt_num(c[2]))
}

/// The worst region: (index, pixels off, largest difference, expected, found).
type Worst = Option<(usize, usize, f64, [f64; 3], [f64; 3])>;

/// Counts the pixels of each region within `tolerance` of the colour `target(region)`;
/// returns the good-pixel map, the count and the region with most pixels off.
fn score_regions(
    regions: &Regions,
    mosaic: &ArrayView3<'_, f64>,
    tolerance: f64,
    target: impl Fn(usize) -> [f64; 3],
) -> (Vec<bool>, usize, Worst) {
    let w = regions.width;
    let mut good = vec![true; regions.width * regions.height];
    let mut correct = 0;
    let mut worst: Worst = None;
    for (i, px) in regions.pixels.iter().enumerate() {
        let t = target(i);
        let mut off = 0;
        let mut largest = (0.0, t);
        for &p in px {
            let found = levels(mosaic, p, w);
            let d = max_diff(found, t);
            if d > tolerance {
                off += 1;
                good[p] = false;
                if d > largest.0 {
                    largest = (d, found);
                }
            }
        }
        correct += px.len() - off;
        if off > worst.map_or(0, |w| w.1) {
            worst = Some((i, off, largest.0, t, largest.1));
        }
    }
    (good, correct, worst)
}

fn region_message(
    regions: &Regions,
    worst: Worst,
    what: &str,
    labels_name: &str,
    cause: &str,
) -> String {
    match worst {
        None => String::new(),
        Some((i, off, d, expected, found)) => format!(
            ". Worst: region {} of {labels_name} (first pixel at {}, {} px), {off} pixels off by up to {} levels: expected {what} {}, found {}{cause}",
            regions.ids[i],
            at(regions.pixels[i][0], regions.width),
            regions.pixels[i].len(),
            fmt_num(d),
            show(expected),
            show(found)
        ),
    }
}

fn mosaic_uniform(
    regions: &Regions,
    mosaic: ArrayView3<'_, f64>,
    tolerance: f64,
    labels_name: &str,
    range: &str,
) -> Result<Measurement, String> {
    let w = regions.width;
    // Each region's most frequent 8-bit colour (ties: the smallest).
    let modes: Vec<[f64; 3]> = regions
        .pixels
        .iter()
        .map(|px| {
            let mut seen: BTreeMap<[i64; 3], usize> = BTreeMap::new();
            for &p in px {
                let c = levels(&mosaic, p, w).map(|v| v.round() as i64);
                *seen.entry(c).or_default() += 1;
            }
            let best = seen.iter().fold(
                (&[0i64; 3], 0usize),
                |b, (c, &n)| {
                    if n > b.1 {
                        (c, n)
                    } else {
                        b
                    }
                },
            );
            best.0.map(|v| v as f64)
        })
        .collect();
    let (good, correct, worst) = score_regions(regions, &mosaic, tolerance, |i| modes[i]);
    let n = regions.count();
    let value = correct as f64 / n.max(1) as f64;
    let summary = format!(
        "{correct} of {n} region pixels have their region's colour (within {} levels; regions from {labels_name}), fraction {} ({range}){}.",
        fmt_num(tolerance),
        fmt_num(value),
        region_message(regions, worst, "the region's colour", labels_name, ": fill each region of your labels with one colour")
    );
    Ok(measurement(value, summary, &mosaic, &good))
}

fn mosaic_average(
    regions: &Regions,
    mosaic: ArrayView3<'_, f64>,
    input: ArrayView3<'_, f64>,
    tolerance: f64,
    labels_name: &str,
    range: &str,
) -> Result<Measurement, String> {
    let w = regions.width;
    let means: Vec<[f64; 3]> = regions
        .pixels
        .iter()
        .map(|px| {
            let mut sum = [0.0; 3];
            for &p in px {
                let c = levels(&input, p, w);
                (0..3).for_each(|i| sum[i] += c[i]);
            }
            sum.map(|s| s / px.len() as f64)
        })
        .collect();
    let (good, correct, worst) = score_regions(regions, &mosaic, tolerance, |i| means[i]);
    let n = regions.count();
    let value = correct as f64 / n.max(1) as f64;
    let cause = worst.map_or("", |(_, _, _, e, f)| {
        let gray_found = (f[0] - f[1]).abs() < 0.5 && (f[1] - f[2]).abs() < 0.5;
        let colour_expected = max_diff(e, [e[1], e[2], e[0]]) > 2.0 * tolerance;
        if gray_found && colour_expected {
            ": the colour is gray where the photo is coloured; average the RGB photo, not the gray image"
        } else {
            ": use the mean of the input photo's RGB values over the region's pixels"
        }
    });
    let summary = format!(
        "{correct} of {n} region pixels are within {} levels of the input photo's mean colour over their region (regions from {labels_name}), fraction {} ({range}){}.",
        fmt_num(tolerance),
        fmt_num(value),
        region_message(regions, worst, "the mean", labels_name, cause)
    );
    Ok(measurement(value, summary, &mosaic, &good))
}

fn measurement(
    value: f64,
    summary: String,
    mosaic: &ArrayView3<'_, f64>,
    good: &[bool],
) -> Measurement {
    let (h, w, _) = mosaic.dim();
    let gray = mosaic
        .mean_axis(Axis(2))
        .unwrap_or_else(|| Array2::zeros((h, w)));
    Measurement {
        value,
        summary,
        images: Some(images(
            gray.view(),
            gray.view(),
            agreement(good, h, w).view(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array3};

    #[test]
    fn labels_must_be_the_4_connected_components() {
        // An anti-diagonal curve: two 4-connected regions, {(0,0),(0,1),(1,0)} and
        // {(1,2),(2,1),(2,2)}.
        let curves = array![
            [false, false, true],
            [false, true, false],
            [true, false, false],
        ];
        let right = array![[5, 5, -1], [5, -1, 9], [-1, 9, 9]];
        let m = region_labels(right.view(), curves.view(), "c.png", "r").unwrap();
        assert_eq!(m.value, 1.0, "{}", m.summary);
        // 8-connected fill: one id across the corner; the smaller region (3 px, second) is
        // wrong: 6 of 9 right.
        let eight = array![[5, 5, -1], [5, -1, 5], [-1, 5, 5]];
        let m = region_labels(eight.view(), curves.view(), "c.png", "r").unwrap();
        assert!((m.value - 6.0 / 9.0).abs() < 1e-12);
        assert!(
            m.summary.contains("your fill is 8-connected"),
            "{}",
            m.summary
        );
        // A curve pixel labelled as a region.
        let bad = array![[5, 5, 5], [5, -1, 9], [-1, 9, 9]];
        let m = region_labels(bad.view(), curves.view(), "c.png", "r").unwrap();
        assert!((m.value - 8.0 / 9.0).abs() < 1e-12);
        assert!(
            m.summary.contains("row 0, column 2 is a curve pixel"),
            "{}",
            m.summary
        );
    }

    #[test]
    fn a_split_region_is_named() {
        let curves = Array2::from_elem((2, 3), false);
        let labels = array![[0, 0, 0], [0, 1, 1]];
        let m = region_labels(labels.view(), curves.view(), "c.png", "r").unwrap();
        assert!((m.value - 4.0 / 6.0).abs() < 1e-12);
        assert!(
            m.summary.contains("carries 2 different ids"),
            "{}",
            m.summary
        );
    }

    #[test]
    fn the_mosaic_must_hold_the_region_means() {
        let labels = array![[0i64, 0, -1], [1, 1, 1]];
        let regions = Regions::new(labels.view());
        // Input: region 0 red 51 and 153 (mean 102), region 1 blue 255.
        let input = Array3::from_shape_fn((2, 3, 3), |(r, c, ch)| match (r, ch) {
            (0, 0) => [51.0, 153.0, 0.0][c] / 255.0,
            (1, 2) => 1.0,
            _ => 0.0,
        });
        let mut mosaic = Array3::from_shape_fn((2, 3, 3), |(r, c, ch)| match (r, c, ch) {
            (0, 2, _) => 0.0,
            (0, _, 0) => 102.0 / 255.0,
            (1, _, 2) => 1.0,
            _ => 0.0,
        });
        let m = mosaic_average(&regions, mosaic.view(), input.view(), 1.0, "l.npy", "r").unwrap();
        assert_eq!(m.value, 1.0, "{}", m.summary);
        // The gray of the blue region (29/255 in every channel) instead of its colour.
        for c in 0..3 {
            for ch in 0..3 {
                mosaic[[1, c, ch]] = 29.0 / 255.0;
            }
        }
        let m = mosaic_average(&regions, mosaic.view(), input.view(), 1.0, "l.npy", "r").unwrap();
        assert!((m.value - 2.0 / 5.0).abs() < 1e-12);
        assert!(m.summary.contains("average the RGB photo"), "{}", m.summary);
        let u = mosaic_uniform(&regions, mosaic.view(), 1.0, "l.npy", "r").unwrap();
        assert_eq!(u.value, 1.0);
        // One pixel of region 1 differs: it is not uniform any more.
        mosaic[[1, 0, 0]] = 0.5;
        let u = mosaic_uniform(&regions, mosaic.view(), 1.0, "l.npy", "r").unwrap();
        assert!((u.value - 4.0 / 5.0).abs() < 1e-12);
        assert!(
            u.summary
                .contains("region 1 of l.npy (first pixel at row 1, column 0, 3 px), 1 pixels off"),
            "{}",
            u.summary
        );
    }

    #[test]
    fn non_integer_labels_are_refused() {
        let l = Loaded::Array {
            data: array![[0.0, 0.5]].into_dyn(),
            dtype: "float32".into(),
        };
        let e = region_ids(&l, "regions.npy").unwrap_err();
        assert!(
            e.starts_with("regions.npy: the label 0.5 at row 0, column 1 is not an int32"),
            "{e}"
        );
    }
}
