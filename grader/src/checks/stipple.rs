//! Structural checks of Assignment 5 (weighted Voronoi stippling and Voronoi mosaics, Secord,
//! NPAR 2002): the student's sites must be centroidal for the density ρ = 1 − gray, close to
//! the canonical sites grown from the same initial points, dense where the photo is dark; their
//! `cells.npy` must be the nearest-site labelling of their sites, and their mosaic the input's
//! mean colour over each of those cells.
//!
//! The grader computes every cell and centroid itself from the student's own sites with the
//! reference's exact raster method ([`npar_ref::stipple`]: every pixel in the cell of its
//! nearest site, lowest index on ties).
//!
//! References: A. Secord, "Weighted Voronoi Stippling", NPAR 2002, Sec. 3, Eq. 4; Wang et al.,
//! "Image quality assessment: from error visibility to structural similarity", IEEE TIP 2004.

use ndarray::{Array2, ArrayView2, ArrayView3};
use npar_ref::stipple::{cell_colours, label_cells, weighted_centroids, Diagram, RowIntegrals};

use super::{describe_range, fmt_num, image, numeric, rgb, Files, Measurement};
use crate::rubric::CheckSpec;
use crate::submission::Loaded;

/// The sites file every metric of this family reads besides its own.
const SITES: &str = "sites.npy";
/// The label file the mosaic is checked against.
const CELLS: &str = "cells.npy";

super::metric_family! {
    /// Metrics of weighted Voronoi stippling and Voronoi mosaics.
    pub enum Metric {
        /// Mean distance in px from each submitted site to the ρ-weighted centroid of its
        /// Voronoi cell over the raster, ρ = 1 − gray of the input (lower is better).
        CentroidDistance = "centroid_distance", lower;
        /// Mean distance in px from each canonical site to the nearest submitted site (lower
        /// is better).
        SiteDistance = "site_distance", lower;
        /// Fraction of pixels whose label in `cells.npy` is the nearest of the submitted sites
        /// (higher is better).
        CellLabels = "cell_labels", higher;
        /// Mean over pixels of the largest channel difference, in 8-bit levels, between the
        /// mosaic and the input's mean colour over the pixel's cell in `cells.npy` (lower is
        /// better).
        MosaicColour = "mosaic_colour", lower;
    }
}

/// Measures one check of the family.
pub fn measure(
    metric: Metric,
    spec: &CheckSpec,
    files: &mut dyn Files,
) -> Result<Measurement, String> {
    let range = describe_range(spec);
    match metric {
        Metric::CentroidDistance => centroid_distance(spec, files, &range),
        Metric::SiteDistance => site_distance(spec, files, &range),
        Metric::CellLabels => cell_labels(spec, files, &range),
        Metric::MosaicColour => mosaic_colour(spec, files, &range),
    }
}

/// The `(N, 2)` points of a loaded array.
fn points(l: &Loaded, name: &str) -> Result<Vec<[f64; 2]>, String> {
    let a = numeric(l)?;
    if a.ndim() != 2 || a.shape()[1] != 2 {
        return Err(format!(
            "{name}: expected an (N, 2) array of (x, y), found shape {:?}",
            a.shape()
        ));
    }
    if a.shape()[0] == 0 {
        return Err(format!("{name}: holds no points"));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

fn diagram(sites: &[[f64; 2]]) -> Result<Diagram, String> {
    Diagram::new(sites).map_err(|e| format!("{SITES}: {e}"))
}

fn centroid_distance(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let sites = points(&*files.submitted(&spec.file)?, &spec.file)?;
    let gray = files.input()?;
    let density = image(&gray)?.mapv(|v| 1.0 - v);
    let cells = weighted_centroids(&diagram(&sites)?, &RowIntegrals::new(density.view()));
    let (mut sum, mut counted, mut worst) = (0.0, 0usize, None::<(usize, [f64; 2], f64)>);
    for (i, (s, c)) in sites.iter().zip(&cells).enumerate() {
        if let Some(p) = c.point {
            let d = (p[0] - s[0]).hypot(p[1] - s[1]);
            sum += d;
            counted += 1;
            if worst.is_none_or(|(_, _, w)| d > w) {
                worst = Some((i, p, d));
            }
        }
    }
    let Some((i, p, d)) = worst else {
        return Err(format!(
            "{}: none of the {} sites has a Voronoi cell with ink inside the {}×{} image (are they in pixels, (x, y) = (column, row)?)",
            spec.file,
            sites.len(),
            density.ncols(),
            density.nrows()
        ));
    };
    let mean = sum / counted as f64;
    let empty = sites.len() - counted;
    let empty_note = if empty > 0 {
        format!(" {empty} sites own no ink (outside the image, duplicates, or on white) and are left out.")
    } else {
        String::new()
    };
    Ok(Measurement::new(
        mean,
        format!(
            "Mean distance {} px from each of your {counted} sites to the density-weighted centroid of its Voronoi cell (ρ = 1 − gray, every pixel in the cell of its nearest site) ({range}). \
             Farthest: site {i} at ({}, {}), centroid ({}, {}), {} px away.{empty_note} \
             Large everywhere: too few Lloyd iterations, unweighted or polygon centroids, density not inverted, or x/y swapped.",
            fmt_num(mean),
            fmt_num(sites[i][0]),
            fmt_num(sites[i][1]),
            fmt_num(p[0]),
            fmt_num(p[1]),
            fmt_num(d)
        ),
    ))
}

fn site_distance(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let sites = points(&*files.submitted(&spec.file)?, &spec.file)?;
    let name = spec.fixture_or(SITES);
    let canonical = points(&*files.expected(name)?, name)?;
    let d = diagram(&sites)?;
    let (mut sum, mut hint, mut worst) = (0.0, 0, (0usize, 0usize, -1.0f64));
    for (k, &c) in canonical.iter().enumerate() {
        hint = d.nearest(c, hint);
        let s = sites[hint];
        let dist = (s[0] - c[0]).hypot(s[1] - c[1]);
        sum += dist;
        if dist > worst.2 {
            worst = (k, hint, dist);
        }
    }
    let mean = sum / canonical.len() as f64;
    let (k, j, dist) = worst;
    let count_note = if sites.len() == canonical.len() {
        String::new()
    } else {
        format!(
            " You have {} sites, the canonical result {}: start from the handed-out initial_points.npy.",
            sites.len(),
            canonical.len()
        )
    };
    Ok(Measurement::new(
        mean,
        format!(
            "Mean distance {} px from each canonical site to your nearest site ({range}). \
             Farthest: canonical site {k} at ({}, {}), your nearest is site {j} at ({}, {}), {} px away.{count_note} \
             Both start from initial_points.npy, so a correct Lloyd iteration ends close to the canonical sites.",
            fmt_num(mean),
            fmt_num(canonical[k][0]),
            fmt_num(canonical[k][1]),
            fmt_num(sites[j][0]),
            fmt_num(sites[j][1]),
            fmt_num(dist)
        ),
    ))
}
/// `name`'s labels as site indices: whole numbers below `limit`.
fn labels(l: &Loaded, name: &str, limit: usize) -> Result<Array2<usize>, String> {
    let range = 0..=limit as i64 - 1;
    Ok(super::labels(l, name, range, "a site index")?.mapv(|v| v as usize))
}

fn cell_labels(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let cells = files.submitted(&spec.file)?;
    let sites = points(&*files.submitted(SITES)?, SITES)?;
    let submitted = labels(&cells, &spec.file, sites.len())?;
    let (h, w) = submitted.dim();
    let nearest = label_cells(&diagram(&sites)?, w, h);
    let mut wrong = 0usize;
    let mut first = None;
    for ((r, c), &l) in submitted.indexed_iter() {
        let n = nearest[(r, c)];
        if l != n {
            wrong += 1;
            first.get_or_insert((r, c, l, n));
        }
    }
    let fraction = 1.0 - wrong as f64 / (h * w).max(1) as f64;
    let detail = match first {
        None => "every pixel is labelled with its nearest site".to_string(),
        Some((r, c, l, n)) => format!(
            "{wrong} pixels differ; the first at row {r}, column {c} (centre ({}, {})) has your label {l} but its nearest site is {n} (ties go to the lower index). \
             Check that x is the column and y the row, and that labels are 0-based indices into sites.npy",
            fmt_num(c as f64 + 0.5),
            fmt_num(r as f64 + 0.5)
        ),
    };
    Ok(Measurement::new(
        fraction,
        format!(
            "{:.4} of the pixels of cells.npy carry the index of their nearest site in your sites.npy ({range}): {detail}.",
            fraction
        ),
    ))
}

fn mosaic_colour(
    spec: &CheckSpec,
    files: &mut dyn Files,
    range: &str,
) -> Result<Measurement, String> {
    let (mosaic, photo) = (files.submitted(&spec.file)?, files.input_rgb()?);
    let mosaic = rgb(&mosaic).map_err(|e| format!("{}: {e}", spec.file))?;
    let photo = rgb(&photo).map_err(|e| format!("the input photo: {e}"))?;
    let cells = files.submitted(CELLS)?;
    let (h, w, _) = photo.dim();
    let labels = labels(&cells, CELLS, 16 * h * w)?;
    if labels.dim() != (h, w) || mosaic.dim() != (h, w, 3) {
        return Err(format!(
            "{}: shape {:?} and {CELLS} shape {:?} must both be the photo's {h}×{w}",
            spec.file,
            mosaic.shape(),
            labels.shape()
        ));
    }
    let colours = cell_colours(labels.view(), photo);
    let (error, worst) = colour_error(labels.view(), mosaic, &colours);
    let (r, c, e) = worst;
    let want = colours[labels[(r, c)]].unwrap_or([0.0; 3]);
    let level = |v: f64| fmt_num((255.0 * v).round());
    Ok(Measurement::new(
        error,
        format!(
            "Mean colour error {} (8-bit levels, largest channel) of your mosaic against the photo's mean colour over each cell of your cells.npy ({range}). \
             Worst pixel: row {r}, column {c} in cell {}, off by {} levels: the cell's mean is ({}, {}, {}), yours ({}, {}, {}). \
             Each cell must be filled with one colour, the mean of the colour photo (not of the gray) over the cell's pixels.",
            fmt_num(error),
            labels[(r, c)],
            fmt_num(e),
            level(want[0]),
            level(want[1]),
            level(want[2]),
            level(mosaic[(r, c, 0)]),
            level(mosaic[(r, c, 1)]),
            level(mosaic[(r, c, 2)])
        ),
    ))
}

/// Mean over pixels of the largest channel difference from the cell's colour, in 8-bit levels,
/// and the worst pixel `(row, column, levels)`.
fn colour_error(
    labels: ArrayView2<'_, usize>,
    mosaic: ArrayView3<'_, f64>,
    colours: &[Option<[f64; 3]>],
) -> (f64, (usize, usize, f64)) {
    let (mut sum, mut worst) = (0.0, (0, 0, -1.0f64));
    for ((r, c), &l) in labels.indexed_iter() {
        // Every label has at least this pixel, so its colour exists.
        let want = colours[l].unwrap_or([0.0; 3]);
        let e = (0..3)
            .map(|k| (mosaic[(r, c, k)] - want[k]).abs())
            .fold(0.0, f64::max)
            * 255.0;
        sum += e;
        if e > worst.2 {
            worst = (r, c, e);
        }
    }
    (sum / labels.len().max(1) as f64, worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn colour_error_is_the_largest_channel_in_levels() {
        // Cell 0 is pixel (0, 0) with colour (0.2, 0.4, 0.6); the mosaic has (0.2, 0.4, 0.6 +
        // 2/255) there, so that pixel is off by 2 levels and the mean over 2 pixels is 1.
        let labels = array![[0usize, 1]];
        let colours = vec![Some([0.2, 0.4, 0.6]), Some([1.0, 1.0, 1.0])];
        let mut mosaic = ndarray::Array3::ones((1, 2, 3));
        mosaic[(0, 0, 0)] = 0.2;
        mosaic[(0, 0, 1)] = 0.4;
        mosaic[(0, 0, 2)] = 0.6 + 2.0 / 255.0;
        let (e, worst) = colour_error(labels.view(), mosaic.view(), &colours);
        assert!((e - 1.0).abs() < 1e-9, "{e}");
        assert_eq!((worst.0, worst.1), (0, 0));
    }

    #[test]
    fn labels_must_be_site_indices() {
        let ok = Loaded::Array {
            data: array![[0.0, 1.0], [1.0, 2.0]].into_dyn(),
            dtype: "int32".into(),
        };
        assert_eq!(
            labels(&ok, "cells.npy", 3).unwrap(),
            array![[0usize, 1], [1, 2]]
        );
        let e = labels(&ok, "cells.npy", 2).unwrap_err();
        assert!(e.contains("label 2 at row 1, column 1"), "{e}");
        let frac = Loaded::Array {
            data: array![[0.5]].into_dyn(),
            dtype: "float64".into(),
        };
        assert!(labels(&frac, "cells.npy", 3).is_err());
    }

    #[test]
    fn points_need_two_columns() {
        let bad = Loaded::Array {
            data: array![[1.0, 2.0, 3.0]].into_dyn(),
            dtype: "float64".into(),
        };
        assert!(points(&bad, "sites.npy").unwrap_err().contains("(N, 2)"));
    }
}
