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
//! [`SIZE_BUDGET`] bytes; over it the pictures are halved while they keep 256 px, then the
//! pictures of the checks that lost the fewest points are left out (those tests fall back to
//! Markdown), and the top-level output says which. Checks on hidden photos carry no pictures at all
//! ([`super::Report::hide_inputs`]). Besides the documented
//! fields, the top level carries `max_score` (the sum of the tests' maximums) for people
//! reading the file.
//!
//! Points are scaled to the rubric's: a rubric's points are per photo, so a report on `n`
//! photos has `n` times the rubric's total; each test's score and maximum are divided by `n`
//! (the number of distinct inputs among the check ids), so the autograder's total is the
//! rubric's total (100 for every assignment) whatever the number of photos, and the
//! Gradescope assignment's points can be set to it. Scores are rounded to 4 decimals (no
//! `1e-7` in the file) by largest remainder ([`apportion`]): the tests' maximums add up to
//! exactly the rubric's points and their lost points to the points lost in all, so a perfect
//! run scores exactly the rubric's total and the top-level score is the sum of the tests'.

use serde::Serialize;

use super::html::{escape, figures};
use super::images::{fit_pictures, render_artifacts};
use super::{format_score, Format, Report, ReportError, Status, Visibility};

/// The most bytes a `results.json` of this writer holds while it carries pictures: 1 MiB,
/// the writer's own cap (Gradescope documents none), which keeps the results page quick to
/// load; the text alone may exceed it.
pub const SIZE_BUDGET: usize = 1024 * 1024;

/// The units of `results.json` in one point: scores are whole multiples of 1e-4 points (no
/// `1e-7` in the file).
const UNITS_PER_POINT: f64 = 1e4;

/// The points of `units` whole units, as the double nearest the decimal (a division of two
/// exact integers, so that JSON prints `3.3333`, never `3.3333000000000004`).
fn points(units: i64) -> f64 {
    units as f64 / UNITS_PER_POINT
}

/// Largest-remainder rounding of `values` (points) to whole units: each value is rounded
/// down, and the units this loses in the sum go one each to the values with the largest
/// remainders (ties to the earlier one), never beyond `caps`. So the rounded values add up to
/// the rounded sum of the exact ones: a rubric's 100 points on 3 photos are 100, not 100.0002
/// (each 10-point check's 3.3333 rounded alone loses or gains a unit). Negative values count
/// as 0.
fn apportion(values: &[f64], caps: Option<&[i64]>) -> Vec<i64> {
    let exact: Vec<f64> = values
        .iter()
        .map(|v| v.max(0.0) * UNITS_PER_POINT)
        .collect();
    // A float's noise below a whole unit (3 × 3.33…) is that unit.
    let mut units: Vec<i64> = exact
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let down = (x + 1e-6).floor() as i64;
            caps.map_or(down, |c| down.min(c[i]))
        })
        .collect();
    let target = exact.iter().sum::<f64>().round() as i64;
    let mut order: Vec<usize> = (0..exact.len()).collect();
    let remainder = |i: usize, units: &[i64]| exact[i] - units[i] as f64;
    order.sort_by(|&a, &b| {
        remainder(b, &units)
            .total_cmp(&remainder(a, &units))
            .then(a.cmp(&b))
    });
    let mut missing = target - units.iter().sum::<i64>();
    for i in order {
        if missing <= 0 {
            break;
        }
        if caps.is_none_or(|c| units[i] < c[i]) {
            units[i] += 1;
            missing -= 1;
        }
    }
    units
}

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
/// is for instructors only. At most [`SIZE_BUDGET`] bytes unless the text alone is larger
/// ([`fit_pictures`]: pictures halved while they keep 256 px, then those of the checks that
/// lost the fewest points left out, those tests falling back to Markdown).
pub(super) fn render(report: &Report) -> Result<Vec<u8>, ReportError> {
    fit_pictures(
        report,
        SIZE_BUDGET,
        "1 MiB",
        "`npar-grade --format html` shows them.",
        &render_with,
    )
}

/// The top-level output's first sentence: the report's summary when every check that carries
/// points is visible; otherwise (`preflight`: the report has pre-flight tests) it does not state what students cannot see (Gradescope keeps
/// the total from them while a test is hidden): which tests are shown when, and the points of
/// the visible ones.
fn top_line(report: &Report, preflight: bool) -> String {
    let scored: Vec<&super::CheckResult> =
        report.checks.iter().filter(|c| c.max_score > 0.0).collect();
    let withheld: Vec<&&super::CheckResult> = scored
        .iter()
        .filter(|c| c.visibility != Visibility::Visible)
        .collect();
    if withheld.is_empty() {
        return report.summary();
    }
    let mut whens: Vec<&str> = withheld
        .iter()
        .map(|c| match c.visibility {
            Visibility::AfterPublished => "after the grades are published",
            Visibility::AfterDueDate => "after the due date",
            Visibility::Hidden | Visibility::Visible => "to instructors only",
        })
        .collect();
    whens.sort_unstable();
    whens.dedup();
    let mut line = format!(
        "{}: {} of the {} scored tests are shown {}, and the total with them",
        report.assignment,
        withheld.len(),
        scored.len(),
        whens.join(" or ")
    );
    let visible: Vec<&&super::CheckResult> = scored
        .iter()
        .filter(|c| c.visibility == Visibility::Visible)
        .collect();
    if !visible.is_empty() {
        line.push_str(&format!(
            "; the visible tests: {} / {} points",
            format_score(visible.iter().map(|c| c.score).sum()),
            format_score(visible.iter().map(|c| c.max_score).sum())
        ));
    }
    if preflight {
        line.push_str("; the pre-flight tests say whether your program ran");
    }
    line
}

/// The file for `report` as it is, with `note` after the summary.
fn render_with(report: &Report, note: Option<String>) -> Result<Vec<u8>, ReportError> {
    let mut pngs = render_artifacts(report)?;
    let scale = 1.0 / input_count(report).max(1) as f64;
    let maxima = apportion(
        &report
            .checks
            .iter()
            .map(|c| c.max_score * scale)
            .collect::<Vec<_>>(),
        None,
    );
    let lost = apportion(
        &report
            .checks
            .iter()
            .map(|c| (c.max_score - c.score) * scale)
            .collect::<Vec<_>>(),
        Some(&maxima),
    );
    let preflight = report.preflight.iter().map(|p| Test {
        name: p.name.clone(),
        name_format: "text",
        score: 0.0,
        max_score: 0.0,
        status: if p.passed { "passed" } else { "failed" },
        output: p.message.clone(),
        output_format: "text",
        visibility: Visibility::Visible,
        tags: vec!["preflight"],
    });
    let preflight: Vec<Test> = preflight.collect();
    let mut scaled = report.clone();
    for ((check, max), lost) in scaled.checks.iter_mut().zip(&maxima).zip(&lost) {
        check.score = points(max - lost);
        check.max_score = points(*max);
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
    let output = format!(
        "{}.{}",
        top_line(report, !preflight.is_empty()),
        note.unwrap_or_default()
    );
    let tests: Vec<Test> = preflight.into_iter().chain(tests).collect();
    let results = Results {
        score: points(maxima.iter().zip(&lost).map(|(m, l)| m - l).sum()),
        max_score: points(maxima.iter().sum()),
        output,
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
    use crate::report::{CheckImages, Look, Picture};

    /// `checks` partial checks, each with three `side` × `side` noise pictures (noise does
    /// not compress, like a real difference map).
    fn noisy(checks: usize, side: usize) -> Report {
        let mut report = sample();
        let template = report.checks[1].clone();
        let mut state = 12345u64;
        let mut noise = |look| {
            Picture::with_look(
                crate::report::prairielearn::noise_image(side, &mut state),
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
        // 2 checks × 3 pictures of 512² noise (about 2 MB): halved to 256 px, and said so.
        let (size, value) = results(&noisy(2, 512));
        assert!(size <= SIZE_BUDGET, "{size}");
        let output = value["output"].as_str().unwrap();
        assert!(output.contains("Pictures are shown at 1/2"), "{output}");
        assert_eq!(value["tests"][0]["output_format"], "html");
        // 256² noise is not shrunk: the later checks (equal losses) lose their pictures first,
        // and those tests fall back to Markdown.
        let (size, value) = results(&noisy(300, 256));
        assert!(size <= SIZE_BUDGET, "{size}");
        let output = value["output"].as_str().unwrap();
        assert!(
            output.contains(
                "that lost the fewest points are left out to keep this result under 1 MiB"
            ),
            "{output}"
        );
        let tests = value["tests"].as_array().unwrap();
        let html = tests
            .iter()
            .filter(|t| t["output_format"] == "html")
            .count();
        assert!((1..300).contains(&html), "{html}");
        assert_eq!(tests[0]["output_format"], "html");
        assert_eq!(tests[299]["output_format"], "md");
    }

    /// A report of `assignment`'s rubric on `photos` photos, each check scored `score(i)`
    /// (the fraction of its points, by its index over all photos).
    fn rubric_report(
        assignment: npar_ref::assignment::Assignment,
        photos: usize,
        score: impl Fn(usize) -> f64,
    ) -> Report {
        use crate::report::{CheckResult, Visibility};
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../assignments")
            .join(assignment.folder())
            .join("assignment.toml");
        let rubric = crate::rubric::Rubric::load(&path).unwrap();
        let mut checks = Vec::new();
        for p in 0..photos {
            for spec in &rubric.checks {
                let fraction = score(checks.len());
                checks.push(CheckResult {
                    id: format!("photo{p}/{}", spec.id),
                    name: spec.id.clone(),
                    file: None,
                    status: if fraction == 1.0 {
                        Status::Passed
                    } else {
                        Status::Partial
                    },
                    score: (spec.points * fraction * 1e6).round() / 1e6,
                    max_score: spec.points,
                    value: None,
                    threshold: None,
                    message: String::new(),
                    visibility: Visibility::Visible,
                    artifacts: Vec::new(),
                    images: None,
                });
            }
        }
        Report::new(assignment.id(), checks)
    }

    /// The tests' scores and maximums in whole units, and the top level's. Each is written
    /// with at most 4 decimals.
    fn units(value: &serde_json::Value) -> (i64, i64, i64, i64) {
        let unit = |v: &serde_json::Value| {
            let text = v.to_string();
            let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
            assert!(decimals <= 4, "{text} has more than 4 decimals");
            let x = v.as_f64().unwrap() * UNITS_PER_POINT;
            assert!((x - x.round()).abs() < 1e-6, "{x} is not a whole unit");
            x.round() as i64
        };
        let tests = value["tests"].as_array().unwrap();
        (
            tests.iter().map(|t| unit(&t["score"])).sum(),
            tests.iter().map(|t| unit(&t["max_score"])).sum(),
            unit(&value["score"]),
            unit(&value["max_score"]),
        )
    }

    #[test]
    fn a_perfect_run_scores_exactly_the_rubrics_points_on_1_to_8_photos() {
        for assignment in npar_ref::assignment::Assignment::ALL {
            for photos in 1..=8 {
                let (_, value) = results(&rubric_report(assignment, photos, |_| 1.0));
                let what = format!("{} on {photos} photos", assignment.id());
                assert_eq!(value["score"].as_f64(), Some(100.0), "{what}");
                assert_eq!(value["max_score"].as_f64(), Some(100.0), "{what}");
                assert_eq!(
                    units(&value),
                    (1_000_000, 1_000_000, 1_000_000, 1_000_000),
                    "{what}"
                );
                assert!(
                    value["output"].as_str().unwrap().contains("100 / 100"),
                    "{what}"
                );
                // Nothing lost, nothing shown lost: every test at its maximum.
                for t in value["tests"].as_array().unwrap() {
                    assert_eq!(t["score"], t["max_score"], "{what}");
                }
                let (_, value) = results(&rubric_report(assignment, photos, |_| 0.0));
                assert_eq!(value["score"].as_f64(), Some(0.0), "{what}");
                assert_eq!(units(&value), (0, 1_000_000, 0, 1_000_000), "{what}");
            }
        }
    }

    #[test]
    fn partial_scores_add_up_and_no_test_exceeds_its_maximum() {
        // Thirds of points on 3 and 7 photos: every test's score is rounded, the sum is the
        // exact sum rounded, and the top level is the tests' sum.
        for photos in [3, 7] {
            let report = rubric_report(npar_ref::assignment::Assignment::ALL[2], photos, |i| {
                [1.0, 2.0 / 3.0, 1.0 / 3.0, 0.999_99][i % 4]
            });
            let exact = report.score / photos as f64;
            let (_, value) = results(&report);
            let (score, max, top, top_max) = units(&value);
            assert_eq!((score, max), (top, top_max));
            assert_eq!(max, 1_000_000);
            // The exact sum rounded to the nearest unit (on 3 photos it is a tie, 749997.5).
            let exact = exact * UNITS_PER_POINT;
            assert!(
                (score as f64 - exact).abs() <= 0.5 + 1e-6,
                "{photos} photos: {score} for {exact}"
            );
            for t in value["tests"].as_array().unwrap() {
                assert!(t["score"].as_f64() <= t["max_score"].as_f64(), "{t}");
            }
        }
    }

    #[test]
    fn largest_remainder_gives_the_lost_units_to_the_largest_remainders_within_caps() {
        // Three thirds of a unit make one unit, which goes to the first (a tie).
        assert_eq!(
            apportion(&[1.0 / 3e4, 1.0 / 3e4, 1.0 / 3e4], None),
            vec![1, 0, 0]
        );
        // 1.4 + 2.7 + 1.0 units = 5.1: the lost unit goes to 2.7.
        assert_eq!(apportion(&[0.00014, 0.00027, 0.0001], None), vec![1, 3, 1]);
        // Caps: the unit goes to the next largest remainder that has room.
        assert_eq!(apportion(&[0.00019, 0.00011], Some(&[1, 2])), vec![1, 2]);
        assert_eq!(apportion(&[-1.0, 0.0], None), vec![0, 0]);
    }

    #[test]
    fn preflight_tests_come_first_and_hidden_checks_keep_the_total_out_of_the_top_line() {
        let mut report = rubric_report(npar_ref::assignment::Assignment::ALL[0], 1, |_| 1.0);
        for check in &mut report.checks {
            check.visibility = Visibility::AfterPublished;
        }
        report.preflight = vec![super::super::Preflight {
            name: "Pre-flight: the program started".into(),
            passed: false,
            message: "photo0: could not be started: no such file".into(),
        }];
        let (_, value) = results(&report);
        let first = &value["tests"][0];
        assert_eq!(first["name"], "Pre-flight: the program started");
        assert_eq!(
            (&first["status"], &first["visibility"], &first["max_score"]),
            (&"failed".into(), &"visible".into(), &0.0.into())
        );
        assert_eq!(value["max_score"].as_f64(), Some(100.0));
        let top = value["output"].as_str().unwrap();
        assert_eq!(
            top,
            "a1: 28 of the 28 scored tests are shown after the grades are published, and the total with them; the pre-flight tests say whether your program ran."
        );
        // Some visible: their points are told, nothing more.
        report.checks[0].visibility = Visibility::Visible;
        report.preflight.clear();
        let (_, value) = results(&report);
        let top = value["output"].as_str().unwrap();
        assert!(
            top.starts_with("a1: 27 of the 28 scored tests are shown after the grades are published, and the total with them; the visible tests: "),
            "{top}"
        );
        // All visible: the summary with the total.
        for check in &mut report.checks {
            check.visibility = Visibility::Visible;
        }
        let (_, value) = results(&report);
        assert!(value["output"].as_str().unwrap().contains("100 / 100"));
    }

    #[test]
    fn a_submission_that_cannot_be_graded_is_one_failed_visible_test() {
        let bytes =
            crate::report::render_failure(Format::Gradescope, "no lines.py in the upload").unwrap();
        let value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(value["score"], 0.0);
        assert_eq!(value["output"], "Not graded: no lines.py in the upload");
        let tests = value["tests"].as_array().unwrap();
        assert_eq!(tests.len(), 1);
        assert_eq!(tests[0]["status"], "failed");
        assert_eq!(tests[0]["visibility"], "visible");
        assert_eq!(tests[0]["output"], "no lines.py in the upload");
    }

    #[test]
    fn hints_naming_canonical_files_are_dropped_and_the_others_kept() {
        let a3 = npar_ref::assignment::Assignment::ALL[2];
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../assignments")
            .join(a3.folder())
            .join("assignment.toml");
        let rubric = crate::rubric::Rubric::load(&path).unwrap();
        let hints = rubric.hints_naming_fixtures();
        assert_eq!(
            hints,
            ["Compare your lines.png with the canonical one: `npar-grade compare lines.png fixtures/a3-lines/<input>/lines.png`."]
        );
        let mut report = rubric_report(a3, 1, |_| 0.5);
        for (check, spec) in report.checks.iter_mut().zip(&rubric.checks) {
            let hint = spec.hint.as_ref().map(|h| format!(" Hint: {h}"));
            check.message = format!("Measured 0.5.{}", hint.unwrap_or_default());
        }
        report.drop_hints(&hints);
        assert!(report
            .checks
            .iter()
            .all(|c| !c.message.contains("fixtures/")));
        let kept = report
            .checks
            .iter()
            .filter(|c| c.message.contains(" Hint: "))
            .count();
        assert_eq!(
            kept,
            rubric.checks.iter().filter(|c| c.hint.is_some()).count() - 1
        );
    }
}
