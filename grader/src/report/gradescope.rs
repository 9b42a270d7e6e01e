//! The `gradescope` format: the `results.json` a Gradescope autograder leaves in
//! `/autograder/results/`, as documented in "Autograder Specifications", Output format
//! (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>).
//!
//! One Gradescope test per check. Gradescope knows only the statuses `passed` and `failed`,
//! so `partial` and `error` are sent as `failed`, with the real status in the test's output.
//! Outputs are Markdown (`output_format: "md"`); names are plain text. A check that lost
//! points and carries pictures gets `output_format: "html"` instead (the Specifications'
//! "Output String Formatting" lists `html` beside `text`, `simple_format`, `md` and `ansi`):
//! its message in a `<pre>`, and its pictures with their legend as PNG `data:` URLs
//! (`html.rs`'s [`super::html::figures`], inline styles only). The Specifications name no
//! size limit for `results.json`, so the writer keeps its own: the whole file at most
//! [`SIZE_BUDGET`] bytes; over it the pictures are shown at 1/2, 1/4, then 1/8 of their
//! size, and if that is still too much they are left out (those tests fall back to Markdown),
//! and the top-level output says which. Checks on hidden photos carry no pictures at all
//! ([`super::Report::hide_inputs`]). Besides the documented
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

use super::html::{escape, figures};
use super::images::render_artifacts;
use super::{format_score, Format, Report, ReportError, Status, Visibility};

/// The most bytes a `results.json` of this writer holds while it carries pictures: 1 MiB,
/// the writer's own cap (Gradescope documents none), which keeps the results page quick to
/// load; the text alone may exceed it.
pub const SIZE_BUDGET: usize = 1024 * 1024;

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
/// is for instructors only. At most [`SIZE_BUDGET`] bytes unless the text alone is larger.
pub(super) fn render(report: &Report) -> Result<Vec<u8>, ReportError> {
    for factor in [1, 2, 4, 8] {
        let note = (factor > 1).then(|| {
            format!(
                " Pictures are shown at 1/{factor} of their size to keep this result under {} MiB; `npar-grade --format html` shows them in full.",
                SIZE_BUDGET >> 20
            )
        });
        let mut model = report.clone();
        for check in &mut model.checks {
            if let Some(images) = &mut check.images {
                for picture in [
                    &mut images.expected,
                    &mut images.submitted,
                    &mut images.difference,
                ]
                .into_iter()
                .flatten()
                {
                    *picture = picture.downscaled(factor);
                }
            }
        }
        let bytes = render_with(&model, note)?;
        if bytes.len() <= SIZE_BUDGET || !report.checks.iter().any(|c| c.images.is_some()) {
            return Ok(bytes);
        }
    }
    let mut model = report.clone();
    for check in &mut model.checks {
        check.images = None;
    }
    render_with(
        &model,
        Some(format!(
            " Pictures are left out to keep this result under {} MiB; `npar-grade --format html` shows them.",
            SIZE_BUDGET >> 20
        )),
    )
}

/// The file for `report` as it is, with `note` after the summary.
fn render_with(report: &Report, note: Option<String>) -> Result<Vec<u8>, ReportError> {
    let mut pngs = render_artifacts(report)?;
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
            let pictures = match check.status {
                Status::Passed => String::new(),
                _ => figures(check, &mut pngs, None),
            };
            let (output, output_format) = if pictures.is_empty() {
                (output, "md")
            } else {
                let mut html = format!(
                    "<p><strong>{}</strong>: {} / {} points.</p>\n",
                    check.status,
                    format_score(check.score),
                    format_score(check.max_score)
                );
                if let Some(measurement) = check.measurement() {
                    html.push_str(&format!("<p>{}</p>\n", escape(&measurement)));
                }
                if !check.message.is_empty() {
                    html.push_str(&format!(
                        "<pre style=\"white-space:pre-wrap\">{}</pre>\n",
                        escape(&check.message)
                    ));
                }
                html.push_str(&pictures);
                (html, "html")
            };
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
                output_format,
                visibility: check.visibility,
                tags: vec![check.status.as_str()],
            }
        })
        .collect();
    let total = |f: fn(&Test) -> f64| (tests.iter().map(f).sum::<f64>() * 1e4).round() / 1e4 + 0.0;
    let results = Results {
        score: total(|t| t.score),
        max_score: total(|t| t.max_score),
        output: format!("{}.{}", report.summary(), note.unwrap_or_default()),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::prairielearn::sample;
    use crate::report::{CheckImages, GrayImage, Look, Picture};

    /// `checks` partial checks, each with three `side` × `side` noise pictures (noise does
    /// not compress, like a real difference map).
    fn noisy(checks: usize, side: usize) -> Report {
        let mut report = sample();
        let template = report.checks[1].clone();
        let mut state = 12345u64;
        let mut noise = |look| {
            let pixels = (0..side * side)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 40) as f64 / (1u64 << 24) as f64
                })
                .collect();
            Picture::with_look(
                GrayImage {
                    width: side,
                    height: side,
                    pixels,
                },
                look,
            )
        };
        report.checks = (0..checks)
            .map(|i| {
                let mut c = template.clone();
                c.id = format!("photo/check{i}");
                c.images = Some(Box::new(CheckImages {
                    expected: Some(noise(Look::Gray)),
                    submitted: Some(noise(Look::Gray)),
                    difference: Some(noise(Look::Error { hi: 1.0 })),
                }));
                c
            })
            .collect();
        report
    }

    fn results(report: &Report) -> (usize, serde_json::Value) {
        let bytes = render(report).unwrap();
        (bytes.len(), serde_json::from_slice(&bytes).unwrap())
    }

    #[test]
    fn a_check_that_lost_points_shows_its_pictures_in_html_and_a_passed_one_none() {
        let mut report = sample();
        // The passed check carries pictures too: they are not shown.
        report.checks[0].images = report.checks[1].images.clone();
        let (_, value) = results(&report);
        let tests = value["tests"].as_array().unwrap();
        assert_eq!(tests[0]["output_format"], "md");
        assert!(!tests[0]["output"].as_str().unwrap().contains("<img"));
        assert_eq!(tests[1]["output_format"], "html");
        let html = tests[1]["output"].as_str().unwrap();
        // expected, submitted, difference and the similarity map's colour bar.
        assert_eq!(html.matches("<img src=\"data:image/png;base64,").count(), 4);
        assert!(html.contains("message of camera/edges &lt;b&gt;"), "{html}");
        assert!(html.contains("<figure class=\"legend\""));
        // The error check has no pictures: Markdown.
        assert_eq!(tests[2]["output_format"], "md");
        assert!(!value["output"].as_str().unwrap().contains("Pictures"));
    }

    #[test]
    fn results_stay_under_the_cap_by_shrinking_then_dropping_pictures_and_say_so() {
        let (size, value) = results(&noisy(1, 64));
        assert!(size <= SIZE_BUDGET);
        assert!(!value["output"].as_str().unwrap().contains("Pictures"));
        // 6 checks × 3 pictures of 256² noise ≈ 1.5 MB of PNG: shown smaller, and said so.
        let (size, value) = results(&noisy(6, 256));
        assert!(size <= SIZE_BUDGET, "{size}");
        let output = value["output"].as_str().unwrap();
        assert!(output.contains("Pictures are shown at 1/2"), "{output}");
        assert_eq!(value["tests"][0]["output_format"], "html");
        // Far too many: left out (the tests fall back to Markdown), and said so.
        let (size, value) = results(&noisy(300, 256));
        assert!(size <= SIZE_BUDGET, "{size}");
        assert!(value["output"]
            .as_str()
            .unwrap()
            .contains("Pictures are left out"));
        let tests = value["tests"].as_array().unwrap();
        assert!(tests.iter().all(|t| t["output_format"] == "md"));
    }
}
