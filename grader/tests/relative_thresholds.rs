//! Thresholds relative to the reference and neutral photos, end to end through the grading
//! engine: a two-photo project whose rubric scores tone (`block_correlation` of a file's ink
//! with the photo's density) with `full_at = "reference - 0.1"`, `zero_at = "0.5 * reference"`
//! and `neutral_unless_reference = 0.3`.

use std::path::Path;

use ndarray::Array2;
use npar_grade::grade::{grade, GradeContext};
use npar_grade::report::Status;
use npar_ref::assignment::{Assignment, ProjectRoot};
use npar_ref::formats::png;

const RUBRIC: &str = r#"
[assignment]
id = "a2"
name = "halftone"
title = "T"
[fixtures]
inputs = ["ramp", "flat"]
[[files]]
name = "ink.png"
kind = "png"
[[checks]]
id = "tone"
name = "Tone"
metric = "block_correlation"
file = "ink.png"
against = "input"
zero_at = "0.5 * reference"
full_at = "reference - 0.1"
neutral_unless_reference = 0.3
points = 10
options = { block = 2 }
"#;

fn write(path: &Path, img: &Array2<f64>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    png::write_gray(path, img).unwrap();
}

#[test]
fn thresholds_follow_the_reference_and_flat_photos_are_neutral() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    std::fs::create_dir_all(root.join("assignments/a2-halftone")).unwrap();
    std::fs::write(root.join("assignments/a2-halftone/assignment.toml"), RUBRIC).unwrap();
    // A ramp photo and a flat one; the canonical ink of the ramp is its density, whose
    // 2 × 2 blocks correlate perfectly with the photo's (reference value 1).
    let ramp = Array2::from_shape_fn((8, 8), |(_, c)| c as f64 / 7.0);
    let flat = Array2::from_elem((8, 8), 0.5);
    write(&root.join("fixtures/inputs/ramp.png"), &ramp);
    write(&root.join("fixtures/inputs/flat.png"), &flat);
    write(&root.join("fixtures/a2-halftone/ramp/ink.png"), &ramp);
    write(&root.join("fixtures/a2-halftone/flat/ink.png"), &flat);
    // The student's ramp ink is noisy: correlation between 0.5 and 0.9; their flat ink is a
    // readable file that cannot be measured either (constant).
    let noisy = Array2::from_shape_fn((8, 8), |(r, c)| {
        (c as f64 / 7.0
            + if (r / 2 + c / 2) % 2 == 0 {
                0.35
            } else {
                -0.35
            })
        .clamp(0.0, 1.0)
    });
    let sub = root.join("submission");
    write(&sub.join("ramp/ink.png"), &noisy);
    write(&sub.join("flat/ink.png"), &flat);
    let ctx = GradeContext {
        root: ProjectRoot::new(root),
        fixtures: root.join("fixtures"),
    };
    let report = grade(&ctx, Assignment::Halftone, &sub, "").unwrap();
    let flat_tone = report.checks.iter().find(|c| c.id == "flat/tone").unwrap();
    assert_eq!(flat_tone.status, Status::Passed, "{}", flat_tone.message);
    assert!(
        flat_tone.message.starts_with(
            "Neutral on this photo (full marks): the reference's own files cannot be measured"
        ),
        "{}",
        flat_tone.message
    );
    let ramp_tone = report.checks.iter().find(|c| c.id == "ramp/tone").unwrap();
    // Reference 1: thresholds zero at 0.5, full at 0.9, resolved in the report.
    let t = ramp_tone.threshold.unwrap();
    assert!(
        (t.zero_at - 0.5).abs() < 1e-9 && (t.full_at - 0.9).abs() < 1e-9,
        "{t:?}"
    );
    let v = ramp_tone.value.unwrap();
    assert!(v > 0.5 && v < 0.9, "{v}");
    assert_eq!(ramp_tone.status, Status::Partial);
    assert!((ramp_tone.score - 10.0 * (v - 0.5) / 0.4).abs() < 1e-5);
    // A missing file is an error even on a neutral photo.
    std::fs::remove_file(sub.join("flat/ink.png")).unwrap();
    let report = grade(&ctx, Assignment::Halftone, &sub, "").unwrap();
    let flat_tone = report.checks.iter().find(|c| c.id == "flat/tone").unwrap();
    assert_eq!(flat_tone.status, Status::Error, "{}", flat_tone.message);
}
