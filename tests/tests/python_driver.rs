//! `npar-grade A --python MODULE.py`: students' Python modules with the handout's functions,
//! run through each assignment's driver (`assignments/<a>/driver.py`, `npar_toolkit/drive.py`)
//! under the `--run` limits, alone and in `batch`.
//!
//! - Every assignment's starter (`assignments/<a>/starter.py`, all stubs) grades to 0 without
//!   crashing: every check an error naming a function that is not implemented (or not run
//!   because one upstream is not).
//! - A small numpy + Pillow module per assignment (`tests/programs/drive/<a>.py`, a few
//!   functions right, others missing, raising or returning the wrong thing) scores exactly the
//!   checks its `<a>.expect.json` lists, on every fixture photo, and every function that
//!   failed is named in the report.
//! - A function still running at the time limit is named, and the files written before it
//!   are graded.
//!
//! These need a Python with numpy and Pillow that the program's user can run (as root, the
//! grader runs it as `nobody`: `/usr/bin/python3` with Debian's python3-numpy and python3-pil;
//! `.ci/run` installs them). Without one they are skipped, except in CI (`$CI` set), where
//! they fail.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use npar_ref::assignment::Assignment;
use npar_tests::{bin, grading, project_root};
use serde_json::Value;

/// Every assignment's id and folder (`a1`, `a1-filters`).
fn assignments() -> impl Iterator<Item = (&'static str, String)> {
    Assignment::ALL.into_iter().map(|a| (a.id(), a.folder()))
}

/// `npar-grade ARGS... --format json` from the project root; the report and stderr.
fn grade(args: &[&str]) -> (Value, String) {
    let out = Command::new(bin("npar-grade"))
        .args(args)
        .args(["--format", "json"])
        .current_dir(project_root())
        .env("NO_COLOR", "1")
        .env_remove("NPAR_HOME")
        .output()
        .expect("npar-grade runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    (serde_json::from_slice(&out.stdout).expect("json"), stderr)
}

/// Whether the driver can run here; panics in CI when it cannot.
fn python_ready() -> bool {
    let starter = project_root().join("assignments/a4-tessellation/starter.py");
    let (report, _) = grade(&["a4", "--python", starter.to_str().unwrap()]);
    let text = report.to_string();
    let ready = !text.contains("needs numpy and Pillow") && !text.contains("could not be started");
    if !ready {
        assert!(
            std::env::var_os("CI").is_none(),
            "no Python with numpy and Pillow for the driver in CI: {text}"
        );
        eprintln!("skipped: no Python with numpy and Pillow the grader's program user can run");
    }
    ready
}

/// Every fixture photo of an assignment.
fn stems(folder: &str) -> Vec<String> {
    let mut stems: Vec<String> = std::fs::read_dir(project_root().join("fixtures").join(folder))
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    stems
}

#[test]
fn every_starter_grades_to_not_implemented_without_crashing() {
    if !python_ready() {
        return;
    }
    for (id, folder) in assignments() {
        let starter = project_root()
            .join("assignments")
            .join(&folder)
            .join("starter.py");
        let (report, _) = grade(&[id, "--python", starter.to_str().unwrap()]);
        assert_eq!(report["score"], 0.0, "{id}");
        for check in grading::checks(&report) {
            let cid = check["id"].as_str().unwrap();
            assert_eq!(check["status"], "error", "{id} {cid}");
            let cause = grading::cause(&report, cid);
            assert!(
                !cause.contains("Not graded: The program"),
                "{id} {cid}: the driver's run failed: {cause}"
            );
            assert!(
                cause.contains(&format!("{id}."))
                    && (cause.contains("is not implemented") || cause.contains("not run")),
                "{id} {cid}: {cause}"
            );
        }
    }
}

#[test]
fn test_modules_score_their_functions_and_name_the_failing_ones() {
    if !python_ready() {
        return;
    }
    for (id, folder) in assignments() {
        let dir = project_root().join("tests/programs/drive");
        let expect: Value =
            serde_json::from_slice(&std::fs::read(dir.join(format!("{id}.expect.json"))).unwrap())
                .unwrap();
        let module = dir.join(format!("{id}.py"));
        let (report, _) = grade(&[id, "--python", module.to_str().unwrap()]);
        let text = report.to_string();
        assert!(!text.contains("Not graded: The program"), "{id}: {text}");
        let passed: Vec<&str> = expect["passed"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert!(!passed.is_empty(), "{id}: the module earns something");
        let mut full = 0;
        for stem in stems(&folder) {
            for check in passed.iter().map(|c| format!("{stem}/{c}")) {
                assert_eq!(
                    grading::check(&report, &check)["status"],
                    "passed",
                    "{id} {check}: {}",
                    grading::message(&report, &check)
                );
                full += 1;
            }
        }
        let passing = grading::checks(&report)
            .iter()
            .filter(|c| c["status"] == "passed")
            .count();
        assert_eq!(passing, full, "{id}: exactly the expected checks pass");
        let functions: BTreeMap<String, Value> =
            serde_json::from_value(expect["functions"].clone()).unwrap();
        for (function, status) in functions {
            if status == "ok" {
                continue;
            }
            // By its file's blame ("defines no function f", "a1.f raised ...") or, for a
            // function that computes no file of its own, by the driver's note.
            let named = [
                format!("defines no function {function}"),
                format!("{id}.{function}"),
            ];
            assert!(
                named.iter().any(|n| text.contains(n)),
                "{id}: {function} ({status}) is not named in the report"
            );
        }
    }
}

/// A folder `nobody` (the program's user when the grader is root) can read, with `files`.
fn readable_dir(files: &[(&str, &str)]) -> tempfile::TempDir {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).unwrap();
        let mut d = path.parent();
        while let Some(p) = d.filter(|p| p.starts_with(dir.path())) {
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).unwrap();
            d = p.parent();
        }
    }
    dir
}

const HANGS_IN_EDGE: &str = r#"
import numpy as np

def rgb2gray(rgb):
    return np.round(rgb.astype(float) @ [0.298936021293775, 0.587043074451121, 0.114020904255103]) / 255

def edge(a, method="sobel"):
    while True:
        pass
"#;

#[test]
fn a_function_running_at_the_time_limit_is_named_and_earlier_files_are_graded() {
    if !python_ready() {
        return;
    }
    let dir = readable_dir(&[("hangs.py", HANGS_IN_EDGE)]);
    let module = dir.path().join("hangs.py");
    let (report, _) = grade(&[
        "a1",
        "--python",
        module.to_str().unwrap(),
        "--time-limit",
        "4",
    ]);
    for stem in ["camera", "coffee"] {
        let gray = format!("{stem}/gray");
        assert_eq!(grading::check(&report, &gray)["status"], "passed", "{gray}");
        let edge = grading::cause(&report, &format!("{stem}/edge_sobel"));
        assert!(edge.contains("a1.edge did not return"), "{edge}");
        assert!(
            edge.contains("killed at the CPU-time limit of 4 s"),
            "{edge}"
        );
        let conv = grading::cause(&report, &format!("{stem}/conv2_full"));
        assert!(conv.contains("defines no function conv2"), "{conv}");
    }
}

#[test]
fn batch_grades_a_roster_of_modules_into_the_gradebook() {
    if !python_ready() {
        return;
    }
    let programs = project_root().join("tests/programs/drive");
    let a1 = std::fs::read_to_string(programs.join("a1.py")).unwrap();
    let a3 =
        std::fs::read_to_string(project_root().join("assignments/a3-lines/starter.py")).unwrap();
    let roster = readable_dir(&[("alice/a1.py", &a1), ("bob/a1.py", &a1), ("bob/a3.py", &a3)]);
    let out = tempfile::tempdir().unwrap();
    let status = Command::new(bin("npar-grade"))
        .args([
            "batch",
            roster.path().to_str().unwrap(),
            "--python",
            "--out",
        ])
        .arg(out.path())
        .current_dir(project_root())
        .env_remove("NPAR_HOME")
        .status()
        .unwrap();
    assert!(status.success());
    let (alone, _) = grade(&["a1", "--python", programs.join("a1.py").to_str().unwrap()]);
    let score = alone["score"].as_f64().unwrap();
    assert!(score > 0.0);
    let gradebook = std::fs::read_to_string(out.path().join("gradebook.csv")).unwrap();
    let rows: Vec<Vec<&str>> = gradebook.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][..3], ["student", "a1", "a3"], "{gradebook}");
    // The points possible first: each assignment's maximum on its two photos.
    assert_eq!(
        rows[1][..4],
        ["(points possible)", "200", "200", "400"],
        "{gradebook}"
    );
    let a1_of = |row: &[&str]| row[1].parse::<f64>().unwrap();
    assert_eq!(rows[2][0], "alice");
    assert_eq!(a1_of(&rows[2]), score, "{gradebook}");
    assert_eq!(rows[3][0], "bob");
    assert_eq!(a1_of(&rows[3]), score, "{gradebook}");
    assert_eq!(rows[3][2], "0", "bob's a3 starter scores 0: {gradebook}");
    assert!(
        rows[2].last().unwrap().contains("a3"),
        "alice has no a3 module: {gradebook}"
    );
}

/// The modules this test reads exist where the handouts say.
#[test]
fn every_assignment_has_a_driver_a_starter_and_a_what_you_write_section() {
    for (id, folder) in assignments() {
        let dir: PathBuf = project_root().join("assignments").join(&folder);
        for name in ["driver.py", "starter.py"] {
            assert!(dir.join(name).is_file(), "{id}: {name}");
        }
        let handout = std::fs::read_to_string(dir.join("README.md")).unwrap();
        assert!(handout.contains("## What you write"), "{id}");
        assert!(
            handout.contains(&format!("npar-grade {id} --python")),
            "{id}"
        );
    }
}
