//! The report writers over one hand-built report holding a check of every status, with and
//! without images: content of each format, colour control, Gradescope schema validity, JUnit
//! round trip, PNG artifacts, atomic writes and write errors.

use std::ffi::OsStr;
use std::path::Path;

use npar_grade::report::{
    artifact_names, color_from_vars, format_score, heat_color, parse_json, render, write_report,
    CheckImages, CheckResult, Format, GrayImage, Look, Picture, Report, ReportError, Status,
    Threshold, Visibility, WriteOptions, NEUTRAL,
};

const PLAIN: WriteOptions = WriteOptions {
    color: false,
    show_hidden: false,
};
const COLOR: WriteOptions = WriteOptions {
    color: true,
    show_hidden: false,
};
const INSTRUCTOR: WriteOptions = WriteOptions {
    color: false,
    show_hidden: true,
};

fn check(id: &str, status: Status, score: f64, max_score: f64, message: &str) -> CheckResult {
    CheckResult {
        id: id.to_owned(),
        name: format!("{id} check"),
        file: Some("lines.png".to_owned()),
        status,
        score,
        max_score,
        value: None,
        threshold: None,
        message: message.to_owned(),
        visibility: Visibility::Visible,
        artifacts: Vec::new(),
        images: None,
    }
}

/// A 5 × 3 image whose pixel i (row-major) is `f(i)`.
fn image(f: impl Fn(usize) -> f64) -> GrayImage {
    GrayImage {
        width: 5,
        height: 3,
        pixels: (0..15).map(f).collect(),
    }
}

/// Pixel i of the difference map: the four heat-ramp stops 1, 0.6, 0.3, 0, then 0.8, repeated.
const SIMILARITY: [f64; 5] = [1.0, 0.6, 0.3, 0.0, 0.8];

fn images() -> Box<CheckImages> {
    Box::new(CheckImages {
        expected: Some(image(|i| i as f64 / 14.0).into()),
        submitted: Some(image(|i| 1.0 - i as f64 / 14.0).into()),
        difference: Some(Picture::with_look(
            image(|i| SIMILARITY[i % 5]),
            Look::Similarity,
        )),
    })
}

/// Six checks: 30 + 20 + 25 + 12.5 + 0 + 0 = 87.5 of 30 + 20 + 25 + 15 + 5 + 5 = 100 points;
/// 3 passed, 1 partial, 1 failed (scored −0, which must print as 0), 1 error.
fn sample() -> Report {
    let mut lines = check(
        "astronaut/lines.ssim",
        Status::Passed,
        30.0,
        30.0,
        "SSIM 0.97 against the canonical lines",
    );
    lines.value = Some(0.97);
    lines.threshold = Some(Threshold {
        zero_at: 0.6,
        full_at: 0.95,
    });
    lines.images = Some(images());
    let mut edges = check(
        "astronaut/edges.fmeasure",
        Status::Partial,
        12.5,
        15.0,
        "F-measure 0.85: edges | thin_lines *missing*",
    );
    edges.value = Some(0.85);
    edges.threshold = Some(Threshold {
        zero_at: 0.5,
        full_at: 0.92,
    });
    edges.images = Some(images());
    let mut tone = check(
        "coffee/tone.mean",
        Status::Failed,
        -0.0,
        5.0,
        "mean tone 0.2 too dark",
    );
    tone.value = Some(0.2);
    tone.visibility = Visibility::Hidden;
    Report::new(
        "a3",
        vec![
            lines,
            check(
                "astronaut/params",
                Status::Passed,
                20.0,
                20.0,
                "params.json ok",
            ),
            check("coffee/lines.ssim", Status::Passed, 25.0, 25.0, "SSIM 0.99"),
            edges,
            tone,
            check(
                "coffee/edges.fmeasure",
                Status::Error,
                0.0,
                5.0,
                "edges.png: cannot read the file\nno such file or directory",
            ),
        ],
    )
}

fn text(bytes: &[u8]) -> &str {
    std::str::from_utf8(bytes).expect("writers produce UTF-8")
}

#[test]
fn report_new_sums_scores() {
    let report = sample();
    assert_eq!((report.score, report.max_score), (87.5, 100.0));
    assert_eq!((report.format.as_str(), report.version), ("npar-report", 1));
    let counts = report.counts();
    assert_eq!(
        (counts.passed, counts.partial, counts.failed, counts.error),
        (3, 1, 1, 1)
    );
    assert_eq!(report.percentage(), Some(87.5));
    let empty = Report::new("a1", Vec::new());
    assert!(empty.score == 0.0 && empty.score.is_sign_positive());
    assert_eq!(empty.percentage(), None);
    assert_eq!(empty.summary(), "a1: 0 / 0, 0 of 0 checks passed");
}

#[test]
fn scores_format_with_at_most_two_decimals_and_no_negative_zero() {
    assert_eq!(format_score(87.5), "87.5");
    assert_eq!(format_score(100.0), "100");
    assert_eq!(format_score(1.0 / 3.0), "0.33");
    assert_eq!(format_score(27.499_999), "27.5");
    assert_eq!(format_score(-0.0), "0");
    assert_eq!(format_score(-0.001), "0");
    assert_eq!(format_score(12.25), "12.25");
}

#[test]
fn format_names_round_trip() {
    for format in Format::ALL {
        assert_eq!(format.to_string().parse::<Format>(), Ok(format));
    }
    assert_eq!("JSON".parse::<Format>(), Ok(Format::Json));
    let error = "xml".parse::<Format>().unwrap_err().to_string();
    assert!(
        error.contains("`xml`") && error.contains("gradescope"),
        "{error}"
    );
    assert_eq!(Format::default(), Format::Text);
}

#[test]
fn text_has_summary_aligned_lines_and_messages_below_non_passed_checks() {
    let rendered = render(&sample(), Format::Text, &PLAIN).unwrap();
    assert!(rendered.artifacts.is_empty());
    let out = text(&rendered.main);
    assert!(!out.contains('\x1b'), "no colour asked for:\n{out}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "a3: 87.5 / 100 (87.5%), 3 of 6 checks passed, 1 partial, 1 failed, 1 error"
    );
    // Ids padded to the longest, `astronaut/edges.fmeasure` (24 characters).
    assert_eq!(lines[1], "  PASS     astronaut/lines.ssim      30 / 30");
    assert_eq!(lines[4], "  PARTIAL  astronaut/edges.fmeasure  12.5 / 15");
    assert_eq!(
        lines[5],
        "      F-measure 0.85: edges | thin_lines *missing*"
    );
    assert_eq!(lines[6], "  FAIL     coffee/tone.mean          0 / 5");
    assert_eq!(lines[8], "  ERROR    coffee/edges.fmeasure     0 / 5");
    assert_eq!(lines[9], "      edges.png: cannot read the file");
    assert_eq!(lines[10], "      no such file or directory");
    assert_eq!(lines.len(), 11);
    assert!(!out.contains("SSIM 0.97"), "passed checks show no message");
    assert!(out.ends_with('\n'));
}

#[test]
fn text_colour_only_adds_escape_codes() {
    let report = sample();
    let colored = render(&report, Format::Text, &COLOR).unwrap().main;
    let colored = text(&colored);
    assert!(colored.contains("\x1b[32mPASS\x1b[0m"));
    assert!(colored.contains("\x1b[33mPARTIAL\x1b[0m"));
    assert!(colored.contains("\x1b[31mFAIL\x1b[0m"));
    assert!(colored.contains("\x1b[31mERROR\x1b[0m"));
    let mut stripped = colored.to_owned();
    for code in ["\x1b[32m", "\x1b[33m", "\x1b[31m", "\x1b[1m", "\x1b[0m"] {
        stripped = stripped.replace(code, "");
    }
    assert_eq!(
        stripped.as_bytes(),
        render(&report, Format::Text, &PLAIN).unwrap().main
    );
}

#[test]
fn text_neutralises_control_characters_from_messages() {
    let report = Report::new(
        "a1",
        vec![check("x", Status::Failed, 0.0, 1.0, "bad\x1b[2Jname.png")],
    );
    let out = render(&report, Format::Text, &PLAIN).unwrap().main;
    assert!(!out.contains(&0x1b));
    assert!(text(&out).contains("bad\u{FFFD}[2Jname.png"));
}

#[test]
fn colour_follows_no_color_and_clicolor_force() {
    let s = |v: &'static str| Some(OsStr::new(v));
    assert!(color_from_vars(true, None, None));
    assert!(!color_from_vars(false, None, None));
    assert!(!color_from_vars(true, s("1"), None));
    assert!(
        color_from_vars(true, s(""), None),
        "empty NO_COLOR is ignored"
    );
    assert!(!color_from_vars(true, s("yes"), s("1")), "NO_COLOR wins");
    assert!(color_from_vars(false, None, s("1")));
    assert!(!color_from_vars(false, None, s("0")));
    assert!(!color_from_vars(false, None, s("")));
}

#[test]
fn json_is_the_spec_model_and_parses_back() {
    let report = sample();
    let rendered = render(&report, Format::Json, &INSTRUCTOR).unwrap();
    let out = text(&rendered.main);
    assert!(out.ends_with("}\n"));
    assert!(out.contains("\"format\": \"npar-report\""));
    assert!(
        !out.contains("-0.0"),
        "negative zero is written as 0:\n{out}"
    );
    let parsed = parse_json(&rendered.main).unwrap();
    let mut expected = report.clone();
    expected.fill_artifacts();
    for check in &mut expected.checks {
        check.images = None;
        check.score += 0.0;
    }
    assert_eq!(parsed, expected);
    assert_eq!(
        parsed.checks[0].artifacts,
        [
            "astronaut_lines.ssim.expected.png",
            "astronaut_lines.ssim.submitted.png",
            "astronaut_lines.ssim.diff.png"
        ]
    );
    assert!(parsed.checks[1].artifacts.is_empty());
    // The artifacts the model lists are exactly the files rendered beside it.
    let listed: Vec<&str> = parsed
        .checks
        .iter()
        .flat_map(|c| c.artifacts.iter().map(String::as_str))
        .collect();
    let written: Vec<&str> = rendered.artifacts.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(listed, written);
    // Field names and value spellings of the README's report model.
    let value: serde_json::Value = serde_json::from_slice(&rendered.main).unwrap();
    assert_eq!(value["checks"][3]["status"], "partial");
    assert_eq!(value["checks"][4]["visibility"], "hidden");
    assert_eq!(value["checks"][0]["threshold"]["full_at"], 0.95);
    assert!(value["checks"][1].get("value").is_none());
    assert!(value["checks"][0].get("images").is_none());
}

#[test]
fn parse_json_rejects_other_documents() {
    let good = render(&sample(), Format::Json, &PLAIN).unwrap().main;
    let good = text(&good);
    let wrong_format = good.replacen("npar-report", "npar-params", 1);
    let error = parse_json(wrong_format.as_bytes()).unwrap_err().to_string();
    assert!(error.contains("npar-params"), "{error}");
    let wrong_version = good.replacen("\"version\": 1", "\"version\": 2", 1);
    assert!(parse_json(wrong_version.as_bytes()).is_err());
    assert!(parse_json(b"{\"format\": \"npar-report\"").is_err());
}

fn gradescope_validator() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gradescope.schema.json");
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    jsonschema::draft202012::new(&schema).unwrap()
}

#[test]
fn gradescope_results_match_the_documented_schema() {
    let rendered = render(&sample(), Format::Gradescope, &PLAIN).unwrap();
    assert!(rendered.artifacts.is_empty());
    let results: serde_json::Value = serde_json::from_slice(&rendered.main).unwrap();
    let validator = gradescope_validator();
    let errors: Vec<String> = validator
        .iter_errors(&results)
        .map(|e| format!("{} at {}", e, e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");

    // Two photos (astronaut, coffee): points are scaled to one photo's, the rubric's.
    assert_eq!(results["score"], 43.75);
    assert_eq!(results["max_score"], 50.0);
    assert_eq!(results["output_format"], "md");
    assert_eq!(results["stdout_visibility"], "hidden");
    let tests = results["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 6);
    let statuses: Vec<&str> = tests
        .iter()
        .map(|t| t["status"].as_str().unwrap())
        .collect();
    assert_eq!(
        statuses,
        ["passed", "passed", "passed", "failed", "failed", "failed"]
    );
    assert_eq!(tests[3]["score"], 6.25);
    assert_eq!(tests[3]["max_score"], 7.5);
    assert_eq!(tests[4]["score"], 0.0);
    assert_eq!(tests[4]["visibility"], "hidden");
    assert_eq!(
        tests[0]["name"],
        "astronaut/lines.ssim check (astronaut/lines.ssim)"
    );
    // The partial check carries pictures: its output is HTML with them inline; the others,
    // the passed one with images included, stay Markdown.
    let partial = tests[3]["output"].as_str().unwrap();
    assert_eq!(tests[3]["output_format"], "html");
    assert!(
        partial.starts_with("<p><strong>partial</strong>: 6.25 / 7.5 points.</p>"),
        "{partial}"
    );
    assert!(partial.contains("Measured 0.85; full marks at 0.92, none at 0.5."));
    assert_eq!(
        partial.matches("<img src=\"data:image/png;base64,").count(),
        4
    );
    assert!(!partial.contains("<style") && !partial.contains("<script"));
    assert!(partial.contains("edges | thin_lines *missing*"));
    for (i, t) in tests.iter().enumerate() {
        if i != 3 {
            assert_eq!(t["output_format"], "md", "{i}");
        }
    }

    // The schema bites: Gradescope has no `partial` status.
    let mut bad = results.clone();
    bad["tests"][3]["status"] = "partial".into();
    assert!(!validator.is_valid(&bad));
}

#[test]
fn gradescope_names_each_photo_once_and_small_numbers_are_not_zero() {
    // A name as the grader writes it ("<check name> (<photo>)") and an A1 relative error.
    let mut conv = check("camera/conv2_full", Status::Passed, 5.0, 5.0, "");
    conv.name = "conv2(A, B, 'full') (camera)".to_owned();
    conv.value = Some(3.1e-16);
    conv.threshold = Some(Threshold {
        zero_at: 1e-3,
        full_at: 1e-6,
    });
    let report = Report::new("a1".to_owned(), vec![conv]);
    let rendered = render(&report, Format::Gradescope, &PLAIN).unwrap();
    let results: serde_json::Value = serde_json::from_slice(&rendered.main).unwrap();
    let test = &results["tests"][0];
    assert_eq!(test["name"], "conv2(A, B, 'full') (camera/conv2_full)");
    let output = test["output"].as_str().unwrap();
    assert!(
        output.contains("Measured 3.10e-16; full marks at 1.00e-6, none at 0.001."),
        "{output}"
    );
}

#[test]
fn junit_round_trips_with_counts_and_attachments() {
    let rendered = render(&sample(), Format::Junit, &PLAIN).unwrap();
    assert_eq!(rendered.artifacts.len(), 6);
    let xml = text(&rendered.main);
    let junit = quick_junit::Report::deserialize_from_str(xml).unwrap();
    assert_eq!((junit.tests, junit.failures, junit.errors), (6, 2, 1));
    assert_eq!(junit.test_suites.len(), 1);
    let suite = &junit.test_suites[0];
    assert_eq!(suite.name.as_str(), "a3");
    assert_eq!((suite.tests, suite.failures, suite.errors), (6, 2, 1));
    let names: Vec<&str> = suite.test_cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "astronaut/lines.ssim",
            "astronaut/params",
            "coffee/lines.ssim",
            "astronaut/edges.fmeasure",
            "coffee/tone.mean",
            "coffee/edges.fmeasure"
        ]
    );
    assert!(suite
        .test_cases
        .iter()
        .all(|c| c.classname.as_ref().map(|s| s.as_str()) == Some("a3")));
    let error = &suite.test_cases[5];
    match &error.status {
        quick_junit::TestCaseStatus::NonSuccess {
            kind, message, ty, ..
        } => {
            assert_eq!(*kind, quick_junit::NonSuccessKind::Error);
            assert_eq!(
                message.as_ref().unwrap().as_str(),
                "edges.png: cannot read the file no such file or directory"
            );
            assert_eq!(ty.as_ref().unwrap().as_str(), "error");
        }
        other => panic!("expected an error, got {other:?}"),
    }
    let out = suite.test_cases[0].system_out.as_ref().unwrap().as_str();
    assert_eq!(
        out,
        "[[ATTACHMENT|astronaut_lines.ssim.expected.png]]\n\
         [[ATTACHMENT|astronaut_lines.ssim.submitted.png]]\n\
         [[ATTACHMENT|astronaut_lines.ssim.diff.png]]"
    );
    assert!(suite.test_cases[1].system_out.is_none());
}

#[test]
fn markdown_embeds_three_pngs_per_image_check() {
    let rendered = render(&sample(), Format::Markdown, &INSTRUCTOR).unwrap();
    let md = text(&rendered.main);
    assert!(md.contains("a3: 87.5 / 100 (87.5%), 3 of 6 checks passed"));
    assert!(md.contains(
        "| partial | `astronaut/edges.fmeasure` | 12.5 / 15 | 0.85 | \
         F-measure 0.85: edges \\| thin\\_lines \\*missing\\* |"
    ));
    assert!(md.contains("| failed | `coffee/tone.mean` | 0 / 5 | 0.2 | mean tone 0.2 too dark |"));
    assert!(md.contains("cannot read the file<br>no such file"));
    assert!(md.contains(
        "| expected | submitted | difference |\n|:-:|:-:|:-:|\n\
         | ![expected](astronaut_edges.fmeasure.expected.png) \
         | ![submitted](astronaut_edges.fmeasure.submitted.png) \
         | ![difference](astronaut_edges.fmeasure.diff.png) |"
    ));

    let names: Vec<&str> = rendered.artifacts.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "astronaut_lines.ssim.expected.png",
            "astronaut_lines.ssim.submitted.png",
            "astronaut_lines.ssim.diff.png",
            "astronaut_edges.fmeasure.expected.png",
            "astronaut_edges.fmeasure.submitted.png",
            "astronaut_edges.fmeasure.diff.png"
        ]
    );
    for (name, png) in &rendered.artifacts {
        let decoded = image::load_from_memory_with_format(png, image::ImageFormat::Png)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((decoded.width(), decoded.height()), (5, 3), "{name}");
    }
    // Expected: gray round(255 · i / 14); pixel 7 is 0.5 → 128, pixel 14 is 1 → 255.
    let expected = image::load_from_memory(&rendered.artifacts[0].1).unwrap();
    let expected = expected.as_luma8().expect("gray PNG");
    assert_eq!(expected.get_pixel(0, 0).0, [0]);
    assert_eq!(expected.get_pixel(2, 1).0, [128]);
    assert_eq!(expected.get_pixel(4, 2).0, [255]);
    // Submitted: 1 − i / 14; pixel 1 is 13/14 → round(236.79) = 237.
    let submitted = image::load_from_memory(&rendered.artifacts[1].1).unwrap();
    assert_eq!(submitted.as_luma8().unwrap().get_pixel(1, 0).0, [237]);
    // Difference: RGB heat map of the SIMILARITY row.
    let diff = image::load_from_memory(&rendered.artifacts[2].1).unwrap();
    let diff = diff.as_rgb8().expect("RGB PNG");
    let row: Vec<[u8; 3]> = (0..5).map(|x| diff.get_pixel(x, 1).0).collect();
    assert_eq!(
        row,
        [
            [0, 0, 64],
            [192, 0, 0],
            [255, 128, 0],
            [255, 255, 0],
            [96, 0, 32]
        ]
    );
    assert_eq!(row, SIMILARITY.map(heat_color));
}

#[test]
fn artifact_names_follow_the_images_a_check_carries() {
    let mut only_diff = check("in put/a:b", Status::Failed, 0.0, 1.0, "");
    assert!(artifact_names(&only_diff).is_empty());
    only_diff.images = Some(Box::new(CheckImages {
        difference: Some(image(|_| 1.0).into()),
        ..CheckImages::default()
    }));
    assert_eq!(artifact_names(&only_diff), ["in_put_a_b.diff.png"]);
    let report = Report::new("a1", vec![only_diff]);
    let rendered = render(&report, Format::Markdown, &PLAIN).unwrap();
    assert_eq!(rendered.artifacts.len(), 1);
    assert!(
        text(&rendered.main).contains("| (none) | (none) | ![difference](in_put_a_b.diff.png) |")
    );
    assert!(render(&report, Format::Text, &PLAIN)
        .unwrap()
        .artifacts
        .is_empty());
    assert!(render(&report, Format::Gradescope, &PLAIN)
        .unwrap()
        .artifacts
        .is_empty());
}

#[test]
fn rendering_is_deterministic() {
    for format in Format::ALL {
        assert_eq!(
            render(&sample(), format, &PLAIN).unwrap(),
            render(&sample(), format, &PLAIN).unwrap(),
            "{format}"
        );
    }
}

#[test]
fn unrepresentable_reports_are_errors_not_panics() {
    let mut nan = sample();
    nan.checks[2].score = f64::NAN;
    match render(&nan, Format::Json, &PLAIN) {
        Err(ReportError::Check { id, problem }) => {
            assert_eq!(id, "coffee/lines.ssim");
            assert!(problem.contains("score is NaN"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
    let mut bad_size = sample();
    bad_size.checks[0].images.as_mut().unwrap().submitted = Some(
        GrayImage {
            width: 4,
            height: 4,
            pixels: vec![0.5; 15],
        }
        .into(),
    );
    let error = render(&bad_size, Format::Markdown, &PLAIN)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("submitted image: 15 values for a 4 × 4 image of 1 value per pixel"),
        "{error}"
    );
    let mut clash = sample();
    clash.checks[1].id = "astronaut_lines.ssim".to_owned();
    clash.checks[1].images = Some(images());
    let error = render(&clash, Format::Junit, &PLAIN)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("also used by check `astronaut/lines.ssim`"),
        "{error}"
    );
    // Text shows no images, so the clash does not matter there.
    assert!(render(&clash, Format::Text, &PLAIN).is_ok());
}

#[test]
fn write_report_writes_main_and_artifacts_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report.md");
    std::fs::write(&out, "old report").unwrap();
    let report = sample();
    write_report(&report, Format::Markdown, &PLAIN, &out).unwrap();
    let rendered = render(&report, Format::Markdown, &PLAIN).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), rendered.main);
    for (name, bytes) in &rendered.artifacts {
        assert_eq!(
            &std::fs::read(dir.path().join(name)).unwrap(),
            bytes,
            "{name}"
        );
    }
    let mut files: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut expected: Vec<String> = rendered.artifacts.iter().map(|(n, _)| n.clone()).collect();
    expected.push("report.md".to_owned());
    expected.sort();
    assert_eq!(files, expected, "no temporary files left behind");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&out).unwrap().permissions().mode();
        assert_eq!(mode & 0o600, 0o600);
        assert_ne!(
            mode & 0o044,
            0,
            "readable by others unless the umask forbids it"
        );
    }
}

#[test]
fn writing_where_no_file_can_go_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let report = sample();
    // A missing folder is created (`--out reports/a1.json` just works).
    let nested = dir.path().join("missing/report.json");
    write_report(&report, Format::Json, &PLAIN, &nested).unwrap();
    assert!(nested.is_file());
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    let under_file = file.join("results.json");
    match write_report(&report, Format::Gradescope, &PLAIN, &under_file) {
        Err(ReportError::File(e)) => assert_eq!(e.path, under_file),
        other => panic!("{other:?}"),
    }
    assert!(write_report(&report, Format::Text, &PLAIN, Path::new("/")).is_err());

    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let read_only = dir.path().join("read-only");
        std::fs::create_dir(&read_only).unwrap();
        std::fs::set_permissions(&read_only, std::fs::Permissions::from_mode(0o555)).unwrap();
        // Root may write anywhere; only check where the permission is enforced.
        let enforced = std::fs::write(read_only.join("probe"), "").is_err();
        let result = write_report(&report, Format::Text, &PLAIN, &read_only.join("report.txt"));
        if enforced {
            assert!(matches!(result, Err(ReportError::File(_))), "{result:?}");
        }
        std::fs::set_permissions(&read_only, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

/// A report whose hidden check carries a distinctive message, value and images.
fn with_hidden_images() -> Report {
    let mut report = sample();
    let hidden = &mut report.checks[4];
    hidden.message = "SECRET-DETAIL mean tone".into();
    hidden.value = Some(0.123456);
    hidden.threshold = Some(Threshold {
        zero_at: 0.777,
        full_at: 0.888,
    });
    hidden.images = Some(images());
    report
}

#[test]
fn hidden_checks_count_but_show_no_details_in_every_format_but_gradescope() {
    let report = with_hidden_images();
    for format in Format::ALL {
        let rendered = render(&report, format, &PLAIN).unwrap();
        let main = if format == Format::Classroom {
            use base64::Engine;
            base64::engine::general_purpose::STANDARD
                .decode(rendered.main.trim_ascii())
                .unwrap()
        } else {
            rendered.main.clone()
        };
        let main = String::from_utf8(main).unwrap();
        let secret = ["SECRET-DETAIL", "0.1235", "0.777", "0.888"];
        if format == Format::Gradescope {
            // Gradescope applies the visibility itself: details kept, visibility beside them.
            assert!(main.contains("SECRET-DETAIL"), "{format}");
            assert!(main.contains("\"visibility\": \"hidden\""), "{format}");
            continue;
        }
        for s in secret {
            assert!(
                !main.contains(s),
                "{format} shows {s} of a hidden check:\n{main}"
            );
        }
        assert!(
            main.contains("Details withheld"),
            "{format} says why nothing is shown"
        );
        assert!(
            main.contains("coffee/tone.mean"),
            "{format} keeps the check"
        );
        assert!(
            rendered
                .artifacts
                .iter()
                .all(|(name, _)| !name.starts_with("coffee_tone")),
            "{format} draws no image of a hidden check"
        );
        // Its points still count: the same total as with details shown.
        let shown = render(&report, format, &INSTRUCTOR).unwrap();
        if matches!(format, Format::Json) {
            let a = parse_json(&rendered.main).unwrap();
            let b = parse_json(&shown.main).unwrap();
            assert_eq!((a.score, a.max_score), (b.score, b.max_score));
            assert_eq!(b.checks[4].message, "SECRET-DETAIL mean tone");
        }
    }
    let html = npar_grade::report::render_html(&report, &[], &PLAIN).unwrap();
    let html = String::from_utf8(html).unwrap();
    assert!(!html.contains("SECRET-DETAIL") && html.contains("Details withheld"));
    assert!(
        html.contains("87.5 / 100"),
        "the total counts the hidden check"
    );
}

#[test]
fn hidden_photos_are_renamed_in_ids_names_files_and_messages() {
    let mut report = sample();
    assert!(report.checks.iter().any(|c| c.images.is_some()));
    report.checks[5].message = "coffee/edges.png: missing; coffees and camera_coffee stay".into();
    report.hide_inputs(
        &["astronaut".to_string(), "coffee".to_string()],
        Some(Visibility::AfterPublished),
    );
    let ids: Vec<&str> = report.checks.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "hidden photo 1/lines.ssim",
            "hidden photo 1/params",
            "hidden photo 2/lines.ssim",
            "hidden photo 1/edges.fmeasure",
            "hidden photo 2/tone.mean",
            "hidden photo 2/edges.fmeasure"
        ]
    );
    assert_eq!(
        report.checks[5].message,
        "hidden photo 2/edges.png: missing; coffees and camera_coffee stay"
    );
    assert_eq!(report.checks[0].name, "hidden photo 1/lines.ssim check");
    assert!(report
        .checks
        .iter()
        .all(|c| c.visibility == Visibility::AfterPublished));
    // Pictures of a hidden photo would show it: none are left.
    assert!(report
        .checks
        .iter()
        .all(|c| c.images.is_none() && c.artifacts.is_empty()));
}

#[test]
fn one_cause_gives_one_error_row_naming_the_checks_it_blocks() {
    let error = |id: &str, message: &str| check(id, Status::Error, 0.0, 5.0, message);
    let mut report = Report::new(
        "a6",
        vec![
            error(
                "camera/schema",
                "camera/strokes.json: unknown field `color`",
            ),
            error(
                "camera/direction",
                "camera/strokes.json: unknown field `color`",
            ),
            error(
                "camera/clipping",
                "camera/strokes.json: unknown field `color`",
            ),
            error(
                "coffee/schema",
                "coffee/strokes.json: unknown field `color`",
            ),
            error("camera/painting", "camera/painting.png: missing"),
        ],
    );
    report.group_errors();
    let again = report.clone();
    report.group_errors();
    assert_eq!(report, again, "grouping twice changes nothing more");
    let messages: Vec<&str> = report.checks.iter().map(|c| c.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "camera/strokes.json: unknown field `color` (This also blocks 2 more checks of this photo: direction, clipping.)",
            "Not graded: blocked by the same problem as camera/schema (see its message).",
            "Not graded: blocked by the same problem as camera/schema (see its message).",
            "coffee/strokes.json: unknown field `color`",
            "camera/painting.png: missing",
        ]
    );
    assert_eq!(report.max_score, 25.0);
}

#[test]
fn failure_files_for_the_platforms_say_why_nothing_was_graded() {
    use npar_grade::report::render_failure;
    let gs: serde_json::Value =
        serde_json::from_slice(&render_failure(Format::Gradescope, "DIR: no such folder").unwrap())
            .unwrap();
    assert_eq!(gs["score"], 0.0);
    assert_eq!(gs["output"], "Not graded: DIR: no such folder");
    let errors: Vec<String> = gradescope_validator()
        .iter_errors(&gs)
        .map(|e| e.to_string())
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    let pl: serde_json::Value = serde_json::from_slice(
        &render_failure(Format::Prairielearn, "DIR: no such folder").unwrap(),
    )
    .unwrap();
    assert_eq!(pl["gradable"], false);
    assert_eq!(pl["message"], "Not graded: DIR: no such folder");
    assert!(render_failure(Format::Text, "x").is_none());
}

#[test]
fn the_text_report_labels_neutral_checks_and_says_why() {
    let why = format!("{NEUTRAL} the reference itself measures 0.1 here, below 0.3, so this photo cannot tell right from wrong for this check.");
    let report = Report::new(
        "a5".to_owned(),
        vec![
            check("dark/stipple_tone", Status::Passed, 10.0, 10.0, &why),
            check("dark/sites", Status::Passed, 8.0, 8.0, "8 of 8 sites."),
        ],
    );
    let text = String::from_utf8(render(&report, Format::Text, &PLAIN).unwrap().main).unwrap();
    assert!(
        text.contains("  NEUTRAL  dark/stipple_tone  10 / 10\n      Neutral on this photo"),
        "{text}"
    );
    // An ordinary pass stays one line.
    assert!(
        text.contains("  PASS     dark/sites         8 / 8\n"),
        "{text}"
    );
    assert!(!text.contains("8 of 8 sites"), "{text}");
}
