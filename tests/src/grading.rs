//! Grading from the end-to-end tests: a reference submission made by `npar-ref`, a report from
//! `npar-grade --format json`, and the checks of a report by id and status.

use std::path::Path;

use serde_json::Value;

use crate::{project_root, run};

/// A submission made by the reference: `npar-ref <assignment> --input fixtures/inputs/<stem>.png
/// --out SUB/<stem>` for each stem, plus `extra` arguments.
pub fn reference_submission(assignment: &str, stems: &[&str], extra: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temporary folder");
    for stem in stems {
        let input = project_root().join(format!("fixtures/inputs/{stem}.png"));
        let out = dir.path().join(stem);
        let mut args = vec![
            assignment,
            "--input",
            input.to_str().expect("utf-8 path"),
            "--out",
            out.to_str().expect("utf-8 path"),
        ];
        args.extend_from_slice(extra);
        let r = run("npar-ref", &args);
        assert_eq!(
            r.status.code(),
            Some(0),
            "npar-ref {assignment} failed: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    dir
}

/// `npar-grade <assignment> DIR --format json`, which must exit 0; the parsed report.
pub fn grade_json(assignment: &str, dir: &Path) -> Value {
    let out = run(
        "npar-grade",
        &[
            assignment,
            dir.to_str().expect("utf-8 path"),
            "--format",
            "json",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json report")
}

/// The report's checks.
pub fn checks(report: &Value) -> Vec<&Value> {
    report["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .collect()
}

/// The check with this id.
pub fn check<'a>(report: &'a Value, id: &str) -> &'a Value {
    checks(report)
        .into_iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no check {id}"))
}

/// The checks that did not pass, as (id, status).
pub fn lost(report: &Value) -> Vec<(String, String)> {
    checks(report)
        .into_iter()
        .filter(|c| c["status"] != "passed")
        .map(|c| {
            (
                c["id"].as_str().expect("id").to_string(),
                c["status"].as_str().expect("status").to_string(),
            )
        })
        .collect()
}

/// The message of the check with this id.
pub fn message(report: &Value, id: &str) -> String {
    check(report, id)["message"]
        .as_str()
        .expect("message")
        .to_string()
}

/// The message naming the cause of the check with this id: its own message, or, when it is
/// an error blocked by the same problem as an earlier check of its photo (one cause is one
/// error row), that check's message.
pub fn cause(report: &Value, id: &str) -> String {
    let own = message(report, id);
    // npar_grade::report::BLOCKED (the library is only a dev-dependency of this crate).
    let blocked = "Not graded: blocked by the same problem as";
    match own.strip_prefix(blocked) {
        Some(rest) => {
            let first = rest.trim_start().split(' ').next().unwrap_or_default();
            message(report, first)
        }
        None => own,
    }
}
