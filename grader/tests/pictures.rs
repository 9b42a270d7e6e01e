//! Pictures of the checks that lose points, end to end through the grading engine on the
//! committed A3 fixtures: a submission whose tangent field is transposed, whose FDoG response
//! has its sign flipped and whose drawing is inverted loses points on those checks, and each
//! of them carries the pictures of its kind (orientation wheels, colour-mapped arrays, an ink
//! difference), while the checks at full marks carry none; the HTML page and Gradescope's
//! `results.json` show them, with the legend beside them.

use std::path::{Path, PathBuf};

use npar_grade::grade::{grade, GradeContext};
use npar_grade::report::{render, render_html, Format, Look, Report, Status, WriteOptions};
use npar_ref::assignment::{Assignment, ProjectRoot};
use npar_ref::formats::{npy, png};

fn project() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// The canonical A3 files with, on every photo, the ETF's x and y swapped, the FDoG response
/// negated and the drawing inverted; graded.
fn broken_a3() -> Report {
    let root = project();
    let sub = tempfile::tempdir().unwrap();
    copy_dir(&root.join("fixtures/a3-lines"), sub.path());
    for stem in ["astronaut", "camera"] {
        let dir = sub.path().join(stem);
        let etf = npy::read_f64_3d(&dir.join("etf.npy")).unwrap();
        let mut swapped = etf.clone();
        swapped
            .slice_mut(ndarray::s![.., .., 0])
            .assign(&etf.slice(ndarray::s![.., .., 1]));
        swapped
            .slice_mut(ndarray::s![.., .., 1])
            .assign(&etf.slice(ndarray::s![.., .., 0]));
        npy::write_f32(&dir.join("etf.npy"), &swapped.mapv(|v| v as f32)).unwrap();
        let fdog = npy::read_f64_2d(&dir.join("fdog.npy")).unwrap();
        npy::write_f32(&dir.join("fdog.npy"), &fdog.mapv(|v| -v as f32)).unwrap();
        let lines = png::read_gray(&dir.join("lines.png")).unwrap();
        png::write_gray(&dir.join("lines.png"), &lines.mapv(|v| 1.0 - v)).unwrap();
    }
    let ctx = GradeContext {
        root: ProjectRoot::new(&root),
        fixtures: root.join("fixtures"),
    };
    grade(&ctx, Assignment::Lines, sub.path(), "").unwrap()
}

fn looks(report: &Report, id: &str) -> [Option<Look>; 3] {
    let check = report.checks.iter().find(|c| c.id == id).unwrap();
    assert_ne!(check.status, Status::Passed, "{id}: {}", check.message);
    let images = check
        .images
        .as_deref()
        .unwrap_or_else(|| panic!("{id} has no pictures"));
    [&images.expected, &images.submitted, &images.difference].map(|p| p.as_ref().map(|p| p.look))
}

#[test]
fn checks_that_lose_points_carry_pictures_of_their_kind_and_full_marks_none() {
    let report = broken_a3();
    for stem in ["astronaut", "camera"] {
        let [e, s, d] = looks(&report, &format!("{stem}/etf_orientation"));
        assert_eq!((e, s), (Some(Look::Orientation), Some(Look::Orientation)));
        assert_eq!(d, Some(Look::Error { hi: 90.0 }));
        let [e, s, d] = looks(&report, &format!("{stem}/fdog_correlation"));
        assert!(
            matches!(e, Some(Look::Scalar { lo, hi }) if lo < 0.0 && hi > 0.0),
            "{e:?}"
        );
        assert_eq!(e, s, "one scale for both");
        assert!(matches!(d, Some(Look::Error { hi }) if hi > 0.0), "{d:?}");
        let [e, s, d] = looks(&report, &format!("{stem}/lines_fmeasure"));
        assert_eq!(
            (e, s, d),
            (Some(Look::Gray), Some(Look::Gray), Some(Look::Ink))
        );
    }
    // The ETF's length is still 1 everywhere: that check passes, and has no pictures.
    let unit = report
        .checks
        .iter()
        .find(|c| c.id == "camera/etf_unit")
        .unwrap();
    assert_eq!(unit.status, Status::Passed, "{}", unit.message);
    for check in report.checks.iter().filter(|c| c.status == Status::Passed) {
        assert!(
            check.images.is_none(),
            "{} passed but has pictures",
            check.id
        );
    }
}

#[test]
fn the_html_page_and_gradescope_show_the_pictures_with_their_legend() {
    let report = broken_a3();
    let opts = WriteOptions::default();
    let page = String::from_utf8(render_html(&report, &[], &opts).unwrap()).unwrap();
    // Each section with pictures holds its legend inside the same row of figures.
    for section in page.split("<section").skip(1) {
        let section = section.split("</section>").next().unwrap();
        if section.contains("<div class=\"images\"") {
            let row = section.split("<div class=\"images\"").nth(1).unwrap();
            assert!(row.contains("<figure class=\"legend\""), "{section}");
        }
    }
    assert!(page.contains("alt=\"orientation wheel\""));
    assert!(page.contains("missing: expected ink you do not have"));
    assert!(page.contains("alt=\"colour bar of the expected and submitted\""));
    let results = render(&report, Format::Gradescope, &opts).unwrap().main;
    assert!(results.len() <= 1024 * 1024, "{}", results.len());
    let value: serde_json::Value = serde_json::from_slice(&results).unwrap();
    let tests = value["tests"].as_array().unwrap();
    let html: Vec<&serde_json::Value> = tests
        .iter()
        .filter(|t| t["output_format"] == "html")
        .collect();
    assert!(!html.is_empty());
    for t in &html {
        assert_eq!(t["status"], "failed");
        assert!(t["output"]
            .as_str()
            .unwrap()
            .contains("<img src=\"data:image/png;base64,"));
    }
    for t in tests.iter().filter(|t| t["status"] == "passed") {
        assert_eq!(t["output_format"], "md", "{}", t["name"]);
    }
    eprintln!(
        "broken a3 on 2 photos: HTML page {} bytes, Gradescope results.json {} bytes",
        page.len(),
        results.len()
    );
}

/// The canonical A6 files with every stroke turned by 90° about its centre and the painting's
/// red and blue swapped; graded.
fn broken_a6() -> Report {
    let root = project();
    let sub = tempfile::tempdir().unwrap();
    copy_dir(&root.join("fixtures/a6-impressionist"), sub.path());
    for stem in ["astronaut", "chelsea"] {
        let dir = sub.path().join(stem);
        let path = dir.join("strokes.json");
        let mut strokes: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        for s in strokes["strokes"].as_array_mut().unwrap() {
            let c = [
                s["centre"][0].as_f64().unwrap(),
                s["centre"][1].as_f64().unwrap(),
            ];
            for end in s["endpoints"].as_array_mut().unwrap() {
                let (x, y) = (end[0].as_f64().unwrap(), end[1].as_f64().unwrap());
                *end = serde_json::json!([c[0] - (y - c[1]), c[1] + (x - c[0])]);
            }
        }
        std::fs::write(&path, serde_json::to_vec(&strokes).unwrap()).unwrap();
        let painting = png::read_rgb(&dir.join("painting.png")).unwrap();
        let mut swapped = painting.clone();
        swapped
            .slice_mut(ndarray::s![.., .., 0])
            .assign(&painting.slice(ndarray::s![.., .., 2]));
        swapped
            .slice_mut(ndarray::s![.., .., 2])
            .assign(&painting.slice(ndarray::s![.., .., 0]));
        png::write_rgb(&dir.join("painting.png"), &swapped).unwrap();
    }
    let ctx = GradeContext {
        root: ProjectRoot::new(&root),
        fixtures: root.join("fixtures"),
    };
    grade(&ctx, Assignment::Impressionist, sub.path(), "").unwrap()
}

#[test]
fn stroke_checks_draw_the_offending_strokes_and_paintings_are_in_colour() {
    let report = broken_a6();
    for stem in ["astronaut", "chelsea"] {
        let [e, s, d] = looks(&report, &format!("{stem}/strokes.direction"));
        assert_eq!((e, s, d), (None, Some(Look::Strokes), None));
        let check = report
            .checks
            .iter()
            .find(|c| c.id == format!("{stem}/strokes.direction"))
            .unwrap();
        let overlay = check.images.as_deref().unwrap().submitted.as_ref().unwrap();
        // Vermillion (the turned strokes) and blue (the expected direction) are both drawn.
        let pixels: Vec<[f64; 3]> = overlay
            .values
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        assert!(pixels.iter().any(|p| p[0] > p[2] + 0.4), "no vermillion");
        assert!(pixels.iter().any(|p| p[2] > p[0] + 0.4), "no blue");
        let [e, s, _] = looks(&report, &format!("{stem}/painting.from_strokes"));
        assert_eq!((e, s), (Some(Look::Rgb), Some(Look::Rgb)), "{stem}");
    }
}

/// Screenshots the HTML page of the broken A3 submission in headless Chromium and checks that
/// the browser shows the new pictures: the ink difference's two colours and the orientation
/// wheels' saturated hues. Needs Chromium (`$NPAR_CHROMIUM`, default Debian's
/// `/usr/bin/chromium`, which `.ci/run` installs): on a machine without it the test says so
/// and passes, except under CI (`$CI` set), where a missing Chromium fails it.
#[test]
fn headless_chromium_shows_the_pictures() {
    let chromium =
        std::env::var("NPAR_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".to_string());
    if !std::path::Path::new(&chromium).exists() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have chromium (.ci/run installs it)"
        );
        eprintln!("{chromium} not installed: headless_chromium_shows_the_pictures not run");
        return;
    }
    let report = broken_a3();
    let page = render_html(&report, &[], &WriteOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("report.html");
    std::fs::write(&html, page).unwrap();
    let shot = dir.path().join("shot.png");
    let status = std::process::Command::new(&chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--force-color-profile=srgb",
            "--window-size=1300,6000",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", html.display()))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap_or_else(|e| panic!("cannot run {chromium}: {e}"));
    assert!(status.success(), "{chromium}: {status}");
    let shot = image::open(&shot).unwrap().to_rgb8();
    let near = |p: &image::Rgb<u8>, c: [u8; 3]| (0..3).all(|k| p.0[k].abs_diff(c[k]) <= 6);
    let count = |c: [u8; 3]| shot.pixels().filter(|p| near(p, c)).count();
    let (missing, extra) = (
        count(npar_grade::report::INK_MISSING),
        count(npar_grade::report::INK_EXTRA),
    );
    assert!(
        missing > 500 && extra > 500,
        "missing {missing}, extra {extra}"
    );
    let saturated = shot
        .pixels()
        .filter(|p| {
            let (hi, lo) = (p.0.iter().max().unwrap(), p.0.iter().min().unwrap());
            hi - lo > 150
        })
        .count();
    assert!(saturated > 20_000, "{saturated} saturated pixels");
}
