//! Assignment 2 end to end: the reference's own output scores 100 %, and each typical bug (a
//! mutant of the canonical submission, made here with the reference's own writer
//! `halftone::write_set` from a deliberately wrong subdivision or tour) loses the points of the
//! check meant to catch it.

use std::path::Path;

use ndarray::{Array1, Array2};
use npar_ref::formats::{npy, png};
use npar_ref::halftone::{self, render, subdivide, Cut, HalftoneParams, PrefixSums, Region};
use npar_tests::grading::{check, grade_json, lost, message, reference_submission};
use npar_tests::{copy_tree, project_root};
use serde_json::Value;

const INPUTS: [&str; 2] = ["camera", "chelsea"];

fn canonical_submission() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&project_root().join("fixtures/a2-halftone"), dir.path());
    dir
}

fn gray(stem: &str) -> Array2<f64> {
    png::read_gray(&project_root().join(format!("fixtures/inputs/{stem}.png"))).unwrap()
}

/// How a mutant subdivision splits a region.
#[derive(Clone, Copy)]
enum Rule {
    /// Equal ink, but across the shorter side.
    ShorterSide,
    /// The longer side at its geometric midpoint (equal areas, not equal ink).
    Midpoint,
}

/// A wrong subdivision of `density` into 2^depth regions, depth first like the reference.
fn mutant_regions(density: &Array2<f64>, depth: u32, rule: Rule) -> Vec<Region> {
    let table = PrefixSums::new(density.view());
    let (h, w) = density.dim();
    let mut out = Vec::new();
    divide(&table, Region::whole(w, h), depth, rule, &mut out);
    out
}

fn divide(t: &PrefixSums, r: Region, depth: u32, rule: Rule, out: &mut Vec<Region>) {
    if depth == 0 {
        out.push(r);
        return;
    }
    let wide = r.x1 - r.x0 >= r.y1 - r.y0;
    let vertical = match rule {
        Rule::ShorterSide => !wide,
        Rule::Midpoint => wide,
    };
    // Mass of the first half when the cut is at `p`.
    let first = |p: f64| {
        if vertical {
            t.mass(r.x0, r.y0, p, r.y1)
        } else {
            t.mass(r.x0, r.y0, r.x1, p)
        }
    };
    let (lo, hi) = if vertical { (r.x0, r.x1) } else { (r.y0, r.y1) };
    let cut = match rule {
        Rule::Midpoint => 0.5 * (lo + hi),
        Rule::ShorterSide => {
            let half = 0.5 * t.region_mass(&r);
            let (mut a, mut b) = (lo, hi);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if first(m) < half {
                    a = m;
                } else {
                    b = m;
                }
            }
            0.5 * (a + b)
        }
    };
    let (mut p, mut q) = (r, r);
    let last_cut = Some(if vertical {
        Cut::Vertical
    } else {
        Cut::Horizontal
    });
    (p.last_cut, q.last_cut) = (last_cut, last_cut);
    if vertical {
        p.x1 = cut;
        q.x0 = cut;
    } else {
        p.y1 = cut;
        q.y0 = cut;
    }
    divide(t, p, depth - 1, rule, out);
    divide(t, q, depth - 1, rule, out);
}

/// Replaces the camera folder of `sub` by the full set written for `regions`.
fn write_camera(sub: &Path, regions: &[Region]) {
    let (h, w) = gray("camera").dim();
    halftone::write_set(
        &sub.join("camera"),
        regions,
        (w, h),
        &HalftoneParams::default(),
        None,
    )
    .unwrap();
}

fn camera_tour(sub: &Path) -> Vec<i64> {
    let t = npy::read(&sub.join("camera/tour.npy")).unwrap();
    t.data.iter().map(|&v| v as i64).collect()
}

fn write_tour(sub: &Path, tour: Vec<i64>) {
    npy::write_i64(&sub.join("camera/tour.npy"), &Array1::from(tour)).unwrap();
}

/// The camera checks that lost points, as (check id, status).
fn camera_lost(report: &Value) -> Vec<(String, String)> {
    lost(report)
        .into_iter()
        .filter(|(id, _)| id.starts_with("camera/"))
        .map(|(id, s)| (id["camera/".len()..].to_string(), s))
        .collect()
}

fn score(report: &Value, id: &str) -> f64 {
    check(report, id)["score"].as_f64().unwrap()
}

#[test]
fn reference_output_scores_full_marks() {
    let sub = reference_submission("halftone", &INPUTS, &[]);
    let report = grade_json("a2", sub.path());
    assert_eq!(lost(&report), Vec::<(String, String)>::new());
    assert_eq!(report["max_score"].as_f64(), Some(200.0));
    assert_eq!(report["score"], report["max_score"]);
}

#[test]
fn splitting_the_shorter_side_loses_the_canonical_match_only() {
    let sub = canonical_submission();
    let density = gray("camera").mapv(|v| 1.0 - v);
    write_camera(sub.path(), &mutant_regions(&density, 12, Rule::ShorterSide));
    let report = grade_json("a2", sub.path());
    // Equal ink, exact tiling, right count, drawings of its own regions: only the split
    // direction is wrong, and longer_side (from the rebuilt split tree) says so.
    assert_eq!(score(&report, "camera/density"), 12.0);
    assert_eq!(score(&report, "camera/tiling"), 12.0);
    assert_eq!(check(&report, "camera/longer_side")["status"], "failed");
    assert!(
        message(&report, "camera/longer_side").contains("cut across the shorter side"),
        "{}",
        message(&report, "camera/longer_side")
    );
    let lost = camera_lost(&report);
    assert!(
        lost.iter()
            .all(|(id, _)| id == "longer_side" || id == "loops_ssim" || id.ends_with("_tone")),
        "{lost:?}"
    );
}

#[test]
fn density_not_inverted_fails_the_density_check_with_the_cause() {
    let sub = canonical_submission();
    let brightness = gray("camera");
    write_camera(sub.path(), &subdivide(brightness.view(), 12).unwrap());
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/density")["status"], "failed");
    assert!(message(&report, "camera/density").contains("equal brightness, not equal ink"));
    for c in npar_tests::grading::checks(&report) {
        eprintln!("{} {} {}", c["id"], c["value"], c["score"]);
    }
    // More ink where the photo is light: every style's tone is anti-correlated.
    for style in ["dots", "edges", "tiles", "loops", "path"] {
        assert_eq!(
            score(&report, &format!("camera/{style}_tone")),
            0.0,
            "{style}"
        );
    }
    assert!(message(&report, "camera/dots_tone").contains("the density is 1 − intensity"));
}

#[test]
fn midpoint_splits_fail_the_density_check_with_the_cause() {
    let sub = canonical_submission();
    let density = gray("camera").mapv(|v| 1.0 - v);
    write_camera(sub.path(), &mutant_regions(&density, 12, Rule::Midpoint));
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/density")["status"], "failed");
    assert!(message(&report, "camera/density").contains("nearly equal areas"));
    assert_eq!(score(&report, "camera/tiling"), 12.0);
}

#[test]
fn depth_off_by_one_fails_the_count() {
    let sub = canonical_submission();
    let density = gray("camera").mapv(|v| 1.0 - v);
    write_camera(sub.path(), &subdivide(density.view(), 11).unwrap());
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/count")["status"], "failed");
    assert!(message(&report, "camera/count").contains("2048 regions is depth 11"));
    assert_eq!(score(&report, "camera/density"), 12.0);
}

#[test]
fn a_repeated_tour_index_fails_the_permutation_and_the_length_is_not_measured() {
    let sub = canonical_submission();
    let mut tour = camera_tour(sub.path());
    tour[1] = tour[0];
    write_tour(sub.path(), tour);
    let report = grade_json("a2", sub.path());
    assert_eq!(
        camera_lost(&report),
        vec![
            ("tour_permutation".to_string(), "failed".to_string()),
            ("tour_length".to_string(), "error".to_string())
        ]
    );
    assert!(message(&report, "camera/tour_permutation").contains("1 indices appear more than once"));
}

#[test]
fn a_random_tour_scores_no_length_points() {
    let sub = canonical_submission();
    let n = camera_tour(sub.path()).len() as i64;
    // k ↦ 2654435761·k mod 4096 is a bijection (odd multiplier) that scatters the visits.
    write_tour(
        sub.path(),
        (0..n).map(|k| (k * 2_654_435_761) % n).collect(),
    );
    let report = grade_json("a2", sub.path());
    assert_eq!(
        check(&report, "camera/tour_permutation")["status"],
        "passed"
    );
    assert_eq!(check(&report, "camera/tour_length")["status"], "failed");
    assert!(
        check(&report, "camera/tour_length")["value"]
            .as_f64()
            .unwrap()
            > 10.0
    );
}

#[test]
fn dots_at_the_corners_fail_the_centre_check_with_the_cause() {
    let sub = canonical_submission();
    let regions = npy::read_f64_2d(&sub.path().join("camera/regions.npy")).unwrap();
    let corners: Vec<(f64, f64)> = regions.rows().into_iter().map(|r| (r[0], r[1])).collect();
    let points =
        Array2::from_shape_fn((corners.len(), 2), |(i, j)| [corners[i].0, corners[i].1][j]);
    npy::write_f64(&sub.path().join("camera/points.npy"), &points).unwrap();
    let (h, w) = gray("camera").dim();
    let dots = render::render_dots(&corners, 1.0, w, h).unwrap();
    png::write_gray(&sub.path().join("camera/dots.png"), &dots).unwrap();
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/centres")["status"], "failed");
    assert!(message(&report, "camera/centres").contains("top-left corners"));
    // Consistent with their own points: the dots-at-points check passes.
    assert_eq!(check(&report, "camera/dots_at_points")["status"], "passed");
}

#[test]
fn dots_drawn_elsewhere_than_the_points_fail_the_dot_check() {
    let sub = canonical_submission();
    let (h, w) = gray("camera").dim();
    // Dots drawn at (y, x): the image no longer shows points.npy.
    let points = npy::read_f64_2d(&sub.path().join("camera/points.npy")).unwrap();
    let swapped: Vec<(f64, f64)> = points.rows().into_iter().map(|p| (p[1], p[0])).collect();
    let dots = render::render_dots(&swapped, 1.0, w, h).unwrap();
    png::write_gray(&sub.path().join("camera/dots.png"), &dots).unwrap();
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/dots_at_points")["status"], "failed");
    assert_eq!(check(&report, "camera/centres")["status"], "passed");
}

#[test]
fn a_thresholded_photo_is_not_dots() {
    // Issue 29: the photo thresholded at 0.5 submitted as dots.png kept full marks on
    // dots_at_points (blurred r >= 0.73) on 5 of 6 unseen photos. Measured as dots (Dice
    // overlap with disks of dot_radius) it is 0 - 0.51 on the calibration photos.
    let sub = canonical_submission();
    let thresholded = gray("camera").mapv(|v| if v < 0.5 { 0.0 } else { 1.0 });
    png::write_gray(&sub.path().join("camera/dots.png"), &thresholded).unwrap();
    let report = grade_json("a2", sub.path());
    let c = check(&report, "camera/dots_at_points");
    assert_eq!(c["status"], "failed");
    assert_eq!(c["score"].as_f64(), Some(0.0), "{c}");
    let m = message(&report, "camera/dots_at_points");
    assert!(m.contains("too much of it"), "{m}");
    assert!(m.contains("Dice"), "{m}");
}

#[test]
fn tiles_without_the_inset_lose_the_inset_check() {
    let sub = canonical_submission();
    let regions = npy::read_f64_2d(&sub.path().join("camera/regions.npy")).unwrap();
    let regions: Vec<Region> = regions
        .rows()
        .into_iter()
        .map(|r| Region {
            x0: r[0],
            y0: r[1],
            x1: r[2],
            y1: r[3],
            last_cut: None,
        })
        .collect();
    let (h, w) = gray("camera").dim();
    let full = render::render_lines(&render::tiles(&regions, 0.0), 0.5, w, h).unwrap();
    png::write_gray(&sub.path().join("camera/tiles.png"), &full).unwrap();
    let report = grade_json("a2", sub.path());
    assert_eq!(check(&report, "camera/tiles_inset")["status"], "failed");
    let m = message(&report, "camera/tiles_inset");
    assert!(
        m.contains("shorten each left and bottom edge by inset"),
        "{m}"
    );
    assert_eq!(check(&report, "chelsea/tiles_inset")["status"], "passed");
}

#[test]
fn bad_files_are_errors_on_their_checks_and_the_others_still_run() {
    let sub = canonical_submission();
    let cam = sub.path().join("camera");
    std::fs::remove_file(cam.join("points.npy")).unwrap();
    npy::write_f64(&cam.join("regions.npy"), &Array2::zeros((4096, 3))).unwrap();
    std::fs::write(cam.join("loops.png"), b"not a png").unwrap();
    let report = grade_json("a2", sub.path());
    let errors: Vec<String> = camera_lost(&report)
        .into_iter()
        .filter(|(_, s)| s == "error")
        .map(|(id, _)| id)
        .collect();
    assert_eq!(
        errors,
        [
            "tiling",
            "count",
            "longer_side",
            "density",
            "centres",
            "dots_at_points",
            "tour_permutation",
            "tour_length",
            "loops_tone",
            "edges_drawn",
            "tiles_drawn",
            "loops_drawn",
            "path_drawn",
            "path_holes",
            "tiles_inset",
            "loops_ssim"
        ]
    );
    assert!(message(&report, "camera/tiling").contains("regions.npy"));
    assert!(message(&report, "camera/tiling").contains("expected shape (any, 4), found (4096, 3)"));
    assert!(message(&report, "camera/dots_at_points").contains("points.npy"));
    assert_eq!(check(&report, "camera/dots_tone")["status"], "passed");
    assert_eq!(check(&report, "chelsea/tiling")["status"], "passed");
}

/// The refusal of a file with `rows` rows, over A2's limit of 4 × 2^12 rows.
fn limit(file: &str, rows: usize) -> String {
    format!("{file} has {rows} rows, more than the limit of 16384")
}

/// The checks of `photo` that are errors for the one cause whose message contains `needle`.
fn refused_for(report: &Value, photo: &str, needle: &str) -> Vec<String> {
    let prefix = format!("{photo}/");
    let errors: Vec<(String, String)> = npar_tests::grading::checks(report)
        .into_iter()
        .filter(|c| c["id"].as_str().unwrap().starts_with(&prefix) && c["status"] == "error")
        .map(|c| {
            (
                c["id"].as_str().unwrap().to_string(),
                c["message"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // One cause is one error row: the first check names it, the others point to that one.
    let Some((first, _)) = errors.iter().find(|(_, m)| m.contains(needle)) else {
        return Vec::new();
    };
    let blocked = format!("blocked by the same problem as {first} ");
    errors
        .iter()
        .filter(|(id, m)| id == first || m.contains(&blocked))
        .map(|(id, _)| id[prefix.len()..].to_string())
        .collect()
}

#[test]
fn hostile_200k_points_with_a_valid_tour_are_refused_before_any_work() {
    // Issue 17: the grader used to solve a TSP through all of them (20-25 s; 2 M points > 60
    // s). Now every check that reads points.npy or tour.npy is an error naming the size and
    // the limit, and the other checks still run.
    let sub = canonical_submission();
    let n = 200_000;
    let points = Array2::from_shape_fn((n, 2), |(i, j)| ((i * 7919 + j * 104_729) % 256) as f64);
    npy::write_f64(&sub.path().join("camera/points.npy"), &points).unwrap();
    write_tour(sub.path(), (0..n as i64).collect());
    let report = grade_json("a2", sub.path());
    assert_eq!(
        refused_for(&report, "camera", &limit("points.npy", n)),
        [
            "centres",
            "dots_at_points",
            "tour_length",
            "path_drawn",
            "path_holes"
        ]
    );
    assert_eq!(
        refused_for(&report, "camera", &limit("tour.npy", n)),
        ["tour_permutation"]
    );
    assert_eq!(check(&report, "camera/density")["status"], "passed");
    assert_eq!(check(&report, "chelsea/tour_length")["status"], "passed");
}

#[test]
fn hostile_regions_files_are_refused_by_size_not_aborted() {
    // Issue 17: a million inverted regions took > 60 s (a quadratic scan), and 1-4 M regions
    // covering the image took 2.2 GB, then aborted. Here 2^22 regions tiling the image (a
    // 2048 × 2048 grid, float32, 64 MiB) and, on chelsea, 200,000 inverted ones (under the reader's budget, over A2's own limit).
    let sub = canonical_submission();
    let k = 2048usize;
    let cell = 256.0 / k as f64;
    let grid = Array2::from_shape_fn((k * k, 4), |(i, j)| {
        let (r, c) = ((i / k) as f64, (i % k) as f64);
        [c * cell, r * cell, (c + 1.0) * cell, (r + 1.0) * cell][j] as f32
    });
    npy::write_f32(&sub.path().join("camera/regions.npy"), &grid).unwrap();
    let inverted = Array2::from_shape_fn((200_000, 4), |(_, j)| [2.0, 0.0, 1.0, 1.0][j]);
    npy::write_f64(&sub.path().join("chelsea/regions.npy"), &inverted).unwrap();
    let report = grade_json("a2", sub.path());
    let region_checks = [
        "tiling",
        "count",
        "longer_side",
        "density",
        "centres",
        "edges_drawn",
        "tiles_drawn",
        "loops_drawn",
        "tiles_inset",
    ];
    assert_eq!(
        // 2^24 values: refused from the .npy header by the reader's budget, before the
        // assignment's own 4 × 2^depth rows limit.
        refused_for(
            &report,
            "camera",
            "regions.npy: its header declares shape (4194304, 4) (16777216 values), above the grader's limit"
        ),
        region_checks
    );
    assert_eq!(
        refused_for(&report, "chelsea", &limit("regions.npy", 200_000)),
        region_checks
    );
    assert_eq!(check(&report, "camera/tour_length")["status"], "passed");
}

#[test]
fn a_one_based_tour_costs_the_permutation_only_and_is_named() {
    let sub = canonical_submission();
    write_tour(
        sub.path(),
        camera_tour(sub.path()).iter().map(|i| i + 1).collect(),
    );
    let report = grade_json("a2", sub.path());
    assert_eq!(
        camera_lost(&report),
        vec![("tour_permutation".to_string(), "failed".to_string())]
    );
    let m = message(&report, "camera/tour_permutation");
    assert!(m.contains("not a permutation of 0..4095"), "{m}");
    assert!(m.contains("1-based indices?"), "{m}");
    assert!(message(&report, "camera/tour_length").contains("indices minus 1"));
}

/// `npar-grade a2 SUB --format json --out OUT/report.json`: the report, and the pictures of
/// the check `id` (read back as RGB) by their artifact names.
fn pictures_of(sub: &Path, out: &Path, id: &str) -> (Value, Vec<ndarray::Array3<f64>>) {
    let json = out.join("report.json");
    let r = npar_tests::run(
        "npar-grade",
        &[
            "a2",
            sub.to_str().unwrap(),
            "--format",
            "json",
            "--out",
            json.to_str().unwrap(),
        ],
    );
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let report: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let pictures = check(&report, id)["artifacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| png::read_rgb(&out.join(a.as_str().unwrap())).unwrap())
        .collect();
    (report, pictures)
}

/// The structural checks show where: the tiling the pixels covered other than once (an
/// uncovered strip where regions are missing), the density each region's ink over the mean.
#[test]
fn structural_checks_show_the_uncovered_strip_and_the_ink_per_region() {
    // The last 64 of the 4,096 regions left out: a part of the photo in no region.
    let sub = canonical_submission();
    let path = sub.path().join("camera/regions.npy");
    let regions = npy::read_f64_2d(&path).unwrap();
    let kept = regions
        .slice(ndarray::s![..regions.nrows() - 64, ..])
        .to_owned();
    npy::write_f64(&path, &kept).unwrap();
    let out = tempfile::tempdir().unwrap();
    let (report, pictures) = pictures_of(sub.path(), out.path(), "camera/tiling");
    assert_ne!(check(&report, "camera/tiling")["status"], "passed");
    assert_eq!(pictures.len(), 1, "the difference only");
    let (h, w) = gray("camera").dim();
    let coverage = &pictures[0];
    assert_eq!((coverage.dim().0, coverage.dim().1), (h, w));
    // Black (covered once) almost everywhere, bright where the left-out regions were.
    let bright = coverage
        .outer_iter()
        .flat_map(|row| row.outer_iter().map(|p| p.sum()).collect::<Vec<_>>())
        .filter(|&s| s > 1.5)
        .count();
    assert!(bright > 0 && bright < h * w / 8, "{bright} of {}", h * w);
    // Midpoint splits: equal areas, not equal ink, in a per-region map.
    let sub = canonical_submission();
    let density = gray("camera").mapv(|v| 1.0 - v);
    write_camera(sub.path(), &mutant_regions(&density, 12, Rule::Midpoint));
    let out = tempfile::tempdir().unwrap();
    let (report, pictures) = pictures_of(sub.path(), out.path(), "camera/density");
    assert_eq!(check(&report, "camera/density")["status"], "failed");
    assert_eq!(pictures.len(), 1, "the map of yours only");
    assert_eq!((pictures[0].dim().0, pictures[0].dim().1), (h, w));
}
