//! The Classroom50 autograder (`integrations/classroom50/autograder.py`), run as Classroom50's
//! autograde runner runs it: `python3 autograder.py` with no arguments, from the student's
//! checkout, with the runner's environment (CLASSROOM, ASSIGNMENT, SUBMISSION_TAG, the URLs,
//! GITHUB_OUTPUT) and the built `npar-grade` first on PATH. Checked against Classroom50's
//! documented `result.json` contract ("classroom50/result/v1": whole-number score / max-score
//! that are the sums of the tests', each test with a name, a boolean `passed` and score ≤
//! max-score) and against npar-grade's own JSON report of the same folder:
//! the canonical outputs get full marks, a removed file loses exactly its check's points under
//! the check's name, a missing folder is `status=error` with the grader's message (no score),
//! and a folder written by `--bundle` grades without NPAR_HOME.
//!
//! Needs `python3` (3.8 or newer; the script uses the standard library only).

use npar_tests::{bin, copy_tree, project_root};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const CLASSROOM: &str = "npar-fall-2026";
const TAG: &str = "submit/2026-12-17T08-00-00Z-abc1234";

fn script() -> PathBuf {
    project_root().join("integrations/classroom50/autograder.py")
}

/// PATH with the folder of the built binaries first.
fn path_with_bin() -> std::ffi::OsString {
    let dir = bin("npar-grade").parent().unwrap().to_path_buf();
    let mut dirs = vec![dir];
    dirs.extend(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    ));
    std::env::join_paths(dirs).unwrap()
}

/// Runs `python3 <autograder> args` in `checkout` as Classroom50's runner does (slug `slug`);
/// NPAR_HOME is the project unless `npar_home` is false. Returns the output and what the
/// script appended to GITHUB_OUTPUT.
fn run_autograder(
    autograder: &Path,
    checkout: &Path,
    slug: &str,
    npar_home: bool,
) -> (Output, String) {
    let outputs = checkout.parent().unwrap().join("github_output");
    std::fs::write(&outputs, "").unwrap();
    let mut cmd = Command::new("python3");
    cmd.arg(autograder)
        .current_dir(checkout)
        .env("PATH", path_with_bin())
        .env("CLASSROOM", CLASSROOM)
        .env("ASSIGNMENT", slug)
        .env("SUBMISSION_TAG", TAG)
        .env("OWNER", "alice")
        .env("USERNAME", "alice")
        .env("ASSIGNMENT_TYPE", "individual")
        .env("COMMIT_URL", "https://github.com/org/repo/commit/abc1234")
        .env(
            "RELEASE_URL",
            "https://github.com/org/repo/releases/tag/submit%2F1",
        )
        .env("REVIEW_URL", "https://github.com/org/repo/compare/a...b")
        .env("GITHUB_OUTPUT", &outputs)
        .env_remove("GITHUB_STEP_SUMMARY");
    if npar_home {
        cmd.env("NPAR_HOME", project_root());
    } else {
        cmd.env_remove("NPAR_HOME");
    }
    let out = cmd.output().expect("python3 runs");
    let written = std::fs::read_to_string(&outputs).unwrap();
    (out, written)
}

/// The npar-grade JSON report of `folder` (exit status 0).
fn npar_report(folder: &Path) -> Value {
    let out = Command::new(bin("npar-grade"))
        .args(["a1", folder.to_str().unwrap(), "--format", "json"])
        .env("NPAR_HOME", project_root())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    serde_json::from_slice(&out.stdout).unwrap()
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn whole(v: &Value, what: &str) -> u64 {
    v.as_u64()
        .unwrap_or_else(|| panic!("{what} is not a non-negative integer: {v}"))
}

/// Classroom50's documented rules for an autograder's result.json (the runner stamps owner,
/// assignment_type and datetime itself); returns (score, max-score).
fn assert_result_v1(result: &Value, slug: &str) -> (u64, u64) {
    assert_eq!(result["schema"], "classroom50/result/v1");
    assert_eq!(result["classroom"], CLASSROOM);
    assert_eq!(result["assignment"], slug);
    assert_eq!(result["submission"], TAG);
    for field in ["commit", "release", "review", "datetime"] {
        assert!(
            result[field].as_str().is_some_and(|s| !s.is_empty()),
            "{field}: {result}"
        );
    }
    let score = whole(&result["score"], "score");
    let max = whole(&result["max-score"], "max-score");
    assert!(score <= max, "{score} > {max}");
    let tests = result["tests"].as_array().expect("tests is a list");
    let (mut sum, mut sum_max) = (0, 0);
    for t in tests {
        assert!(
            t["test-name"].as_str().is_some_and(|s| !s.is_empty()),
            "{t}"
        );
        assert!(t["passed"].is_boolean(), "{t}");
        let (s, m) = (whole(&t["score"], "score"), whole(&t["max-score"], "max"));
        assert!(s <= m, "{t}");
        sum += s;
        sum_max += m;
    }
    assert_eq!((score, max), (sum, sum_max), "totals are the tests' sums");
    (score, max)
}

/// A Classroom50 runtime folder holding the autograder under the assignment's slug, and an
/// empty student checkout beside it.
fn layout(slug: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let bundle = tmp.path().join("classroom50-runtime").join(slug);
    std::fs::create_dir_all(&bundle).unwrap();
    std::fs::copy(script(), bundle.join("autograder.py")).unwrap();
    let checkout = tmp.path().join("student");
    std::fs::create_dir(&checkout).unwrap();
    (tmp, bundle.join("autograder.py"), checkout)
}

#[test]
fn canonical_outputs_get_full_marks() {
    let (_tmp, autograder, checkout) = layout("a1");
    copy_tree(
        &project_root().join("fixtures/a1-filters"),
        &checkout.join("a1"),
    );
    let report = npar_report(&checkout.join("a1"));
    let (out, outputs) = run_autograder(&autograder, &checkout, "a1", true);
    assert_eq!(out.status.code(), Some(0), "{out:?}");

    let result = read_json(&checkout.join("result.json"));
    let (score, max) = assert_result_v1(&result, "a1");
    assert_eq!(report["score"], report["max_score"]);
    assert_eq!(max as f64, report["max_score"].as_f64().unwrap());
    assert_eq!(score, max);
    let checks = report["checks"].as_array().unwrap();
    let tests = result["tests"].as_array().unwrap();
    assert_eq!(tests.len(), checks.len(), "one test per check");
    for (t, c) in tests.iter().zip(checks) {
        assert_eq!(
            t["test-name"],
            format!(
                "{}: {}",
                c["id"].as_str().unwrap(),
                c["name"].as_str().unwrap()
            )
        );
        assert_eq!(t["passed"], true, "{t}");
        assert_eq!(t["max-score"].as_f64(), c["max_score"].as_f64(), "{t}");
    }
    // All passed: the runner derives status=success itself.
    assert!(!outputs.contains("status="), "{outputs}");
    let body = std::fs::read_to_string(checkout.join("release-body.md")).unwrap();
    assert!(
        body.starts_with(&format!("### NPAR a1: {max} / {max} points")),
        "{body}"
    );
    assert!(!body.contains("Checks that lost points"), "{body}");
}

#[test]
fn a_removed_file_loses_its_checks_points_by_name() {
    let (_tmp, autograder, checkout) = layout("a1");
    copy_tree(
        &project_root().join("fixtures/a1-filters"),
        &checkout.join("a1"),
    );
    std::fs::remove_file(checkout.join("a1/camera/conv2_full.npy")).unwrap();
    let report = npar_report(&checkout.join("a1"));
    let check = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "camera/conv2_full")
        .unwrap()
        .clone();
    assert_eq!(check["status"], "error");
    let lost = check["max_score"].as_f64().unwrap();
    assert!(lost > 0.0);

    let (out, outputs) = run_autograder(&autograder, &checkout, "a1", true);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let result = read_json(&checkout.join("result.json"));
    let (score, max) = assert_result_v1(&result, "a1");
    assert_eq!(max as f64, report["max_score"].as_f64().unwrap());
    assert_eq!(score as f64, report["score"].as_f64().unwrap());
    assert_eq!(score as f64, max as f64 - lost);

    let failed: Vec<&Value> = result["tests"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["passed"] == false)
        .collect();
    assert_eq!(failed.len(), 1, "{failed:?}");
    let t = failed[0];
    assert_eq!(
        t["test-name"],
        format!("camera/conv2_full: {}", check["name"].as_str().unwrap())
    );
    assert_eq!(
        (t["score"].as_u64(), t["max-score"].as_f64()),
        (Some(0), Some(lost))
    );
    assert_eq!(t["status"], "error");
    assert_eq!(t["message"], check["message"]);
    assert!(
        t["message"]
            .as_str()
            .unwrap()
            .contains("camera/conv2_full.npy"),
        "{t}"
    );
    // The log has one annotation for it; the runner derives status=failure itself.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("::error title=camera/conv2_full%3A "),
        "{stdout}"
    );
    assert!(!outputs.contains("status="), "{outputs}");
    let body = std::fs::read_to_string(checkout.join("release-body.md")).unwrap();
    assert!(
        body.starts_with(&format!("### NPAR a1: {score} / {max} points")),
        "{body}"
    );
    let lost_table = body.split("<details>").next().unwrap();
    assert!(lost_table.contains("Checks that lost points"), "{body}");
    assert!(lost_table.contains("camera/conv2_full: "), "{body}");
    assert!(
        lost_table.contains(check["message"].as_str().unwrap()),
        "{body}"
    );
}

#[test]
fn a_missing_folder_is_an_error_with_the_graders_message() {
    let (_tmp, autograder, checkout) = layout("a1");
    std::fs::write(checkout.join("README.md"), "no outputs yet\n").unwrap();
    // What npar-grade itself says about it (exit status 2).
    let direct = Command::new(bin("npar-grade"))
        .args(["a1", "a1", "--format", "json"])
        .current_dir(&checkout)
        .env("NPAR_HOME", project_root())
        .output()
        .unwrap();
    assert_eq!(direct.status.code(), Some(2), "{direct:?}");
    let message = String::from_utf8_lossy(&direct.stderr).trim().to_string();
    assert!(message.contains("a1: no such folder"), "{message}");

    let (out, outputs) = run_autograder(&autograder, &checkout, "a1", true);
    // The script ran to the end (exit 0, as Classroom50 asks); the failure is status=error.
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let status: Vec<&str> = outputs
        .lines()
        .filter(|l| l.starts_with("status="))
        .collect();
    assert_eq!(status, ["status=error"], "{outputs}");
    let summary = outputs
        .lines()
        .find_map(|l| l.strip_prefix("summary="))
        .expect("a summary line");
    assert!(
        summary.starts_with("npar-grade a1 not graded: a1: no such folder"),
        "{summary}"
    );
    assert!(
        summary.chars().count() <= 140,
        "GitHub's status limit: {summary}"
    );

    let result = read_json(&checkout.join("result.json"));
    assert_eq!(assert_result_v1(&result, "a1"), (0, 0), "no score");
    let tests = result["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 1);
    assert_eq!(tests[0]["passed"], false);
    assert_eq!(tests[0]["status"], "error");
    assert_eq!(tests[0]["message"], message.as_str());

    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("::error title=npar-grade a1%3A not graded::"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains(&message));
    let body = std::fs::read_to_string(checkout.join("release-body.md")).unwrap();
    assert!(body.starts_with("### NPAR a1: not graded"), "{body}");
    assert!(body.contains(&message), "{body}");
}

#[test]
fn a_bundle_grades_without_npar_home_under_any_slug() {
    let tmp = tempfile::tempdir().unwrap();
    let bundle = tmp.path().join("classroom50-runtime/filters");
    let made = Command::new("python3")
        .arg(script())
        .args(["--bundle", "a1"])
        .arg(&bundle)
        .args(["--folder", "outputs"])
        .output()
        .unwrap();
    assert_eq!(made.status.code(), Some(0), "{made:?}");
    assert_eq!(
        std::fs::read_to_string(bundle.join("npar-assignment")).unwrap(),
        "a1 outputs\n"
    );
    assert!(bundle
        .join("npar-home/assignments/a1-filters/assignment.toml")
        .is_file());
    assert!(!bundle.join("npar-home/fixtures/a2-halftone").exists());

    let checkout = tmp.path().join("student");
    copy_tree(
        &project_root().join("fixtures/a1-filters"),
        &checkout.join("outputs"),
    );
    let (out, _) = run_autograder(&bundle.join("autograder.py"), &checkout, "filters", false);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let result = read_json(&checkout.join("result.json"));
    let (score, max) = assert_result_v1(&result, "filters");
    assert_eq!((score, max), (200, 200), "{result}");
}

#[test]
fn a_bundle_refuses_a_wheel_that_is_not_the_student_wheel() {
    use std::io::Write;
    let tmp = tempfile::tempdir().unwrap();
    // A wheel with npar-ref, and one whose npar-grade is the instructor build.
    for (name, programs, refusal) in [
        (
            "npar_toolkit-0.1.0-py3-none-any.whl",
            &["npar-grade", "npar-ref"][..],
            "holds npar_toolkit-0.1.0.data/scripts/npar-ref, which writes canonical files for any photo",
        ),
        (
            "npar_toolkit-0.1.0-py3-none-manylinux_2_35_x86_64.whl",
            &["npar-grade"][..],
            "its npar-grade is not the student build (--version says 'npar-grade 0.1.0 (instructor build)')",
        ),
    ] {
        let wheel = tmp.path().join(name);
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&wheel).unwrap());
        for program in programs {
            zip.start_file(
                format!("npar_toolkit-0.1.0.data/scripts/{program}"),
                zip::write::SimpleFileOptions::default(),
            )
            .unwrap();
            zip.write_all(&std::fs::read(bin("npar-grade")).unwrap())
                .unwrap();
        }
        zip.finish().unwrap();
        let bundle = tmp.path().join("classroom50-runtime/a1");
        let made = Command::new("python3")
            .arg(script())
            .args(["--bundle", "a1"])
            .arg(&bundle)
            .arg("--wheel")
            .arg(&wheel)
            .output()
            .unwrap();
        assert_eq!(made.status.code(), Some(2), "{made:?}");
        let stderr = String::from_utf8_lossy(&made.stderr);
        assert!(stderr.contains(refusal), "{stderr}");
        assert!(!bundle.exists(), "nothing is written");
    }
}
