//! The `gradescope` format: the `results.json` a Gradescope autograder leaves in
//! `/autograder/results/`, as documented in "Autograder Specifications", Output format
//! (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>).
//!
//! One Gradescope test per check. Gradescope knows only the statuses `passed` and `failed`,
//! so `partial` and `error` are sent as `failed`, with the real status in the test's output.
//! Outputs are Markdown (`output_format: "md"`); names are plain text. Besides the documented
//! fields, the top level carries `max_score` (the sum of the tests' maximums) for people
//! reading the file.
//!
//! Points are scaled to the rubric's: a rubric's points are per photo, so a report on `n`
//! photos has `n` times the rubric's total; each test's score and maximum are divided by `n`
//! (the number of distinct inputs among the check ids), so the autograder's total is the
//! rubric's total (100 for every assignment) whatever the number of photos, and the
//! Gradescope assignment's points can be set to it. Scores are rounded to 4 decimals (no
//! `1e-7` in the file) and the top-level score is the sum of the rounded test scores.

use serde::Serialize;

use super::{format_score, Format, Report, ReportError, Status, Visibility};

/// The top level of `results.json`.
#[derive(Serialize)]
struct Results {
    score: f64,
    max_score: f64,
    output: String,
    output_format: &'static str,
    test_output_format: &'static str,
    test_name_format: &'static str,
    visibility: Visibility,
    stdout_visibility: Visibility,
    tests: Vec<Test>,
}

/// One entry of `tests`.
#[derive(Serialize)]
struct Test {
    name: String,
    name_format: &'static str,
    score: f64,
    max_score: f64,
    status: &'static str,
    output: String,
    output_format: &'static str,
    visibility: Visibility,
    tags: Vec<&'static str>,
}

/// How many photos the report's checks are on: distinct check-id prefixes before the last
/// `/` (`camera` for `camera/gray`); 1 for a report on several assignments (`all`), whose
/// rubrics differ.
fn input_count(report: &Report) -> usize {
    if report.assignment == "all" {
        return 1;
    }
    let mut keys: Vec<&str> = report
        .checks
        .iter()
        .map(|c| c.id.rsplit_once('/').map_or("", |(k, _)| k))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

/// Renders `report` as Gradescope `results.json`, pretty, ending in a newline. The whole
/// result is visible at once (per-test visibility comes from the rubric); the grader's stdout
/// is for instructors only.
pub(super) fn render(report: &Report) -> Result<Vec<u8>, ReportError> {
    let scale = 1.0 / input_count(report).max(1) as f64;
    let points = |p: f64| ((p * scale * 1e4).round() / 1e4) + 0.0;
    let mut scaled = report.clone();
    for check in &mut scaled.checks {
        check.score = points(check.score);
        check.max_score = points(check.max_score);
    }
    let report = &Report::new(scaled.assignment, scaled.checks);
    let tests: Vec<Test> = report
        .checks
        .iter()
        .map(|check| {
            // Check names already end with their photo ("… (camera)"): the id replaces it
            // rather than repeating it ("… (camera) (camera/conv2_full)").
            let photo = check.id.rsplit_once('/').map_or("", |(p, _)| p);
            let name = if check.name.is_empty() || check.name == check.id {
                check.id.clone()
            } else {
                let base = check
                    .name
                    .strip_suffix(&format!(" ({photo})"))
                    .unwrap_or(&check.name);
                format!("{base} ({})", check.id)
            };
            let mut output = format!(
                "**{}**: {} / {} points.",
                check.status,
                format_score(check.score),
                format_score(check.max_score)
            );
            if let Some(measurement) = check.measurement() {
                output.push_str("\n\n");
                output.push_str(&measurement);
            }
            if !check.message.is_empty() {
                output.push_str("\n\n");
                output.push_str(&check.message);
            }
            Test {
                name,
                name_format: "text",
                score: check.score,
                max_score: check.max_score,
                status: match check.status {
                    Status::Passed => "passed",
                    Status::Partial | Status::Failed | Status::Error => "failed",
                },
                output,
                output_format: "md",
                visibility: check.visibility,
                tags: vec![check.status.as_str()],
            }
        })
        .collect();
    let total = |f: fn(&Test) -> f64| (tests.iter().map(f).sum::<f64>() * 1e4).round() / 1e4 + 0.0;
    let results = Results {
        score: total(|t| t.score),
        max_score: total(|t| t.max_score),
        output: format!("{}.", report.summary()),
        output_format: "md",
        test_output_format: "md",
        test_name_format: "text",
        visibility: Visibility::Visible,
        stdout_visibility: Visibility::Hidden,
        tests,
    };
    let mut bytes = serde_json::to_vec_pretty(&results).map_err(|e| ReportError::Encoding {
        format: Format::Gradescope,
        problem: e.to_string(),
    })?;
    bytes.push(b'\n');
    Ok(bytes)
}
