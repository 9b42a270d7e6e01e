//! The `prairielearn` format: the `results.json` a PrairieLearn external grader writes to
//! `/grade/results/results.json` ("External grading", Grading results): `gradable`, `score` in
//! [0, 1], `message`, `output`, and `tests[]` with `name`, `description`, `points`,
//! `max_points`, `message`, `output` and `images` (`{label, url}` with `data:image/png;base64`
//! URLs), which `<pl-external-grader-results>` shows.
//!
//! One test per check; a check that did not pass shows its expected / submitted / difference
//! images inline. PrairieLearn refuses results over 1 MB, so the file is kept under
//! [`SIZE_BUDGET`]: when the images make it larger they are halved while they stay at least
//! [`super::images::MIN_PICTURE_SIDE`] px, then the pictures of the checks that lost the fewest points are
//! left out first; the top-level `message` says which. (Only checks that lost points carry
//! images.)

use base64::Engine;
use serde::Serialize;

use super::images::{fit_pictures, legend_text, render_artifacts};
use super::{format_score, ArtifactKind, Format, Report, ReportError};

#[derive(Serialize)]
struct Results {
    gradable: bool,
    score: f64,
    message: String,
    output: String,
    tests: Vec<Test>,
}

#[derive(Serialize)]
struct Test {
    name: String,
    description: String,
    points: f64,
    max_points: f64,
    message: String,
    output: String,
    images: Vec<Image>,
}

#[derive(Serialize)]
struct Image {
    label: String,
    url: String,
}

/// A PNG as a `data:` URL.
pub(super) fn data_url(png: &[u8]) -> String {
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(png)
    )
}

/// The most bytes a `results.json` of this writer holds: PrairieLearn's limit is 1 MB; the
/// rest is margin.
pub const SIZE_BUDGET: usize = 900 * 1024;

/// Renders `report` as PrairieLearn `results.json`, pretty, ending in a newline. `score` is
/// `score / max_score` (0 when nothing is available). At most [`SIZE_BUDGET`] bytes unless
/// the text alone is larger ([`fit_pictures`]: pictures halved while they keep
/// [`super::images::MIN_PICTURE_SIDE`] px, then those of the checks that lost the fewest points
/// left out); the top-level `message` says which.
pub(super) fn render(report: &Report) -> Result<Vec<u8>, ReportError> {
    fit_pictures(
        report,
        SIZE_BUDGET,
        "PrairieLearn's 1 MB limit",
        "`npar-grade --format html` shows them all.",
        &render_with,
    )
}

/// The file for `report` as it is, with `note` after the summary.
fn render_with(report: &Report, note: Option<String>) -> Result<Vec<u8>, ReportError> {
    let mut pngs = render_artifacts(report)?;
    let tests = report
        .checks
        .iter()
        .map(|check| {
            let images = ArtifactKind::ALL
                .into_iter()
                .filter_map(|kind| {
                    let name = kind.file_name(&check.id);
                    let at = pngs.iter().position(|(n, _)| *n == name)?;
                    let (_, png) = pngs.swap_remove(at);
                    Some(Image {
                        label: format!("{} ({})", kind.label(), check.id),
                        url: data_url(&png),
                    })
                })
                .collect();
            let images: Vec<Image> = images;
            let mut output = format!(
                "{}: {} / {} points. {}",
                check.status,
                format_score(check.score),
                format_score(check.max_score),
                check.measurement().unwrap_or_default()
            )
            .trim_end()
            .to_string();
            if !images.is_empty() {
                let legends: Vec<String> = ArtifactKind::ALL
                    .into_iter()
                    .filter_map(|kind| {
                        let text = legend_text(kind.image(check)?.look)?;
                        Some(format!("{}: {text}", kind.label()))
                    })
                    .collect();
                if !legends.is_empty() {
                    output.push_str(&format!(" Colours: {}.", legends.join("; ")));
                }
            }
            Test {
                name: check.id.clone(),
                description: check.name.clone(),
                points: check.score,
                max_points: check.max_score,
                message: check.message.clone(),
                output,
                images,
            }
        })
        .collect();
    let results = Results {
        gradable: true,
        score: match report.max_score {
            m if m > 0.0 => (report.score / m).clamp(0.0, 1.0),
            _ => 0.0,
        },
        message: format!("{}.{}", report.summary(), note.unwrap_or_default()),
        output: String::new(),
        tests,
    };
    let mut bytes = serde_json::to_vec_pretty(&results).map_err(|e| ReportError::Encoding {
        format: Format::Prairielearn,
        problem: e.to_string(),
    })?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// A `side` × `side` picture of noise for the writers' unit tests (noise does not compress,
/// like a real difference map); `state` carries the generator (a 64-bit LCG) between calls.
#[cfg(test)]
pub(super) fn noise_image(side: usize, state: &mut u64) -> super::GrayImage {
    let pixels = (0..side * side)
        .map(|_| {
            *state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*state >> 40) as f64 / (1u64 << 24) as f64
        })
        .collect();
    super::GrayImage {
        width: side,
        height: side,
        pixels,
    }
}

/// A small report for the writers' unit tests: a passed check, a partial image check with
/// 2 × 2 images, an error.
#[cfg(test)]
pub(super) fn sample() -> Report {
    use super::{CheckImages, CheckResult, GrayImage, Status, Threshold, Visibility};
    let image = |v: f64| GrayImage {
        width: 2,
        height: 2,
        pixels: vec![v, 1.0 - v, v, 1.0],
    };
    let check = |id: &str, status, score, max_score| CheckResult {
        id: id.to_string(),
        name: format!("Check {id}"),
        file: Some("camera/edges.png".to_string()),
        status,
        score,
        max_score,
        value: Some(0.5),
        threshold: Some(Threshold {
            zero_at: 0.0,
            full_at: 1.0,
        }),
        message: format!("message of {id} <b>"),
        visibility: Visibility::Visible,
        artifacts: Vec::new(),
        images: None,
    };
    let mut partial = check("camera/edges", Status::Partial, 4.5, 10.0);
    partial.images = Some(Box::new(CheckImages {
        expected: Some(image(0.0).into()),
        submitted: Some(image(0.5).into()),
        difference: Some(super::Picture::with_look(
            image(0.9),
            super::Look::Similarity,
        )),
    }));
    let mut error = check("camera/missing", Status::Error, 0.0, 10.0);
    error.value = None;
    error.message = "camera/missing.npy: missing".to_string();
    Report::new(
        "a1",
        vec![
            check("camera/gray", Status::Passed, 10.0, 10.0),
            partial,
            error,
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn score_is_a_fraction_and_images_are_data_urls() {
        let value: serde_json::Value = serde_json::from_slice(&render(&sample()).unwrap()).unwrap();
        assert_eq!(value["gradable"], true);
        assert_eq!(value["score"], 14.5 / 30.0);
        let tests = value["tests"].as_array().unwrap();
        assert_eq!(tests.len(), 3);
        assert_eq!(tests[1]["points"], 4.5);
        assert_eq!(tests[1]["max_points"], 10.0);
        let images = tests[1]["images"].as_array().unwrap();
        let labels: Vec<&str> = images
            .iter()
            .map(|i| i["label"].as_str().unwrap())
            .collect();
        assert_eq!(
            labels,
            [
                "expected (camera/edges)",
                "submitted (camera/edges)",
                "difference (camera/edges)"
            ]
        );
        for image in images {
            let url = image["url"].as_str().unwrap();
            let b64 = url.strip_prefix("data:image/png;base64,").unwrap();
            let png = base64::engine::general_purpose::STANDARD
                .decode(b64)
                .unwrap();
            let decoded = image::load_from_memory(&png).unwrap();
            assert_eq!((decoded.width(), decoded.height()), (2, 2));
        }
        assert!(tests[0]["images"].as_array().unwrap().is_empty());
        // The colours are explained beside the images.
        let output = tests[1]["output"].as_str().unwrap();
        assert!(
            output.contains("Colours: difference: dark blue where the images agree"),
            "{output}"
        );
        assert!(!tests[0]["output"].as_str().unwrap().contains("Colours"));
    }
}

#[cfg(test)]
mod size_tests {
    use super::*;
    use crate::report::CheckImages;

    /// A report of `checks` partial checks, each with three `side` × `side` noise images
    /// (noise does not compress, like a real difference map).
    fn noisy(checks: usize, side: usize) -> Report {
        let mut report = sample();
        let template = report.checks[1].clone();
        let mut state = 12345u64;
        let mut noise = || noise_image(side, &mut state);
        report.checks = (0..checks)
            .map(|i| {
                let mut c = template.clone();
                c.id = format!("photo/check{i}");
                c.images = Some(Box::new(CheckImages {
                    expected: Some(noise().into()),
                    submitted: Some(noise().into()),
                    difference: Some(noise().into()),
                }));
                c
            })
            .collect();
        report
    }

    /// The tests of a rendered result, and the long side of each test's pictures (0: none).
    fn picture_sides(bytes: &[u8]) -> (serde_json::Value, Vec<u32>) {
        let value: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        let sides = value["tests"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                t["images"].as_array().unwrap().iter().fold(0, |side, i| {
                    let url = i["url"].as_str().unwrap();
                    let b64 = url.strip_prefix("data:image/png;base64,").unwrap();
                    let png = base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .unwrap();
                    let picture = image::load_from_memory(&png).unwrap();
                    side.max(picture.width().max(picture.height()))
                })
            })
            .collect();
        (value, sides)
    }

    #[test]
    fn pictures_stay_at_least_256_px_and_the_least_lost_checks_lose_theirs_first() {
        // Small: pictures kept at full size, no note.
        let (small, sides) = picture_sides(&render(&noisy(1, 64)).unwrap());
        assert!(!small["message"].as_str().unwrap().contains("1 MB"));
        assert_eq!(sides, [64]);
        // 6 checks × 3 pictures of 512² noise: halved to 256 px, then the pictures of the
        // checks that lost the fewest points (check0 lost least) left out, never smaller.
        let mut report = noisy(6, 512);
        for (i, check) in report.checks.iter_mut().enumerate() {
            check.score = 9.0 - i as f64;
        }
        let bytes = render(&report).unwrap();
        assert!(bytes.len() <= SIZE_BUDGET, "{}", bytes.len());
        let (value, sides) = picture_sides(&bytes);
        let message = value["message"].as_str().unwrap();
        assert!(message.contains("Pictures are shown at 1/2"), "{message}");
        let kept = sides.iter().filter(|&&s| s > 0).count();
        assert!((1..6).contains(&kept), "{sides:?}");
        assert!(
            message.contains(&format!(
                "The pictures of the {} checks that lost the fewest points are left out",
                6 - kept
            )),
            "{message}"
        );
        // The kept ones are the checks that lost most, at 256 px.
        assert!(sides[..6 - kept].iter().all(|&s| s == 0), "{sides:?}");
        assert!(sides[6 - kept..].iter().all(|&s| s == 256), "{sides:?}");
        // Already 256 px: never shrunk; equal losses drop the later checks' pictures first.
        let (value, sides) = picture_sides(&render(&noisy(6, 256)).unwrap());
        assert!(!value["message"].as_str().unwrap().contains("shown at"));
        assert_eq!(sides[0], 256, "{sides:?}");
        assert_eq!(sides[5], 0, "{sides:?}");
        // Far too many: a few keep theirs, under the budget.
        let bytes = render(&noisy(400, 256)).unwrap();
        assert!(bytes.len() <= SIZE_BUDGET, "{}", bytes.len());
        let (_, sides) = picture_sides(&bytes);
        let kept = sides.iter().filter(|&&s| s > 0).count();
        assert!((1..10).contains(&kept), "{kept}");
        assert!(sides.iter().all(|&s| s == 0 || s == 256));
    }
}
