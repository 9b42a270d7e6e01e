//! The command lines of the README ("Command lines"): exact forms, exit statuses, and
//! one-line messages for bad arguments and files.

use ndarray::array;
use npar_ref::formats::npy;
use npar_tests::{project_root, run, run_ok, stdout};

#[test]
fn fixtures_regenerate_byte_identically() {
    let out = run("npar-ref", &["fixtures", "--check"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        stdout(&out),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout(&out).contains("byte-identical"));
}

#[test]
fn fixtures_check_names_every_file_that_differs() {
    // A private fixtures folder made from one photo, then tampered with.
    let inputs = tempfile::tempdir().unwrap();
    std::fs::copy(
        project_root().join("fixtures/inputs/coffee.png"),
        inputs.path().join("mug.png"),
    )
    .unwrap();
    let out_dir = tempfile::tempdir().unwrap();
    let (i, o) = (
        inputs.path().to_str().unwrap(),
        out_dir.path().to_str().unwrap(),
    );
    run_ok(
        "npar-ref",
        &["fixtures", "--inputs", i, "--out", o, "--assignment", "a1"],
    );
    assert!(out_dir.path().join("inputs/mug.png").is_file());
    let folder = out_dir.path().join("a1-filters/mug");
    std::fs::write(folder.join("gray.npy"), b"changed").unwrap();
    std::fs::remove_file(folder.join("edge_log.png")).unwrap();
    std::fs::write(folder.join("stale.txt"), b"x").unwrap();
    let check = run(
        "npar-ref",
        &[
            "fixtures",
            "--inputs",
            i,
            "--out",
            o,
            "--assignment",
            "filters",
            "--check",
        ],
    );
    assert_eq!(check.status.code(), Some(1));
    let text = stdout(&check);
    assert!(text.contains("differs: a1-filters/mug/gray.npy"), "{text}");
    assert!(
        text.contains("missing from the fixtures: a1-filters/mug/edge_log.png"),
        "{text}"
    );
    assert!(
        text.contains("not made by regeneration: a1-filters/mug/stale.txt"),
        "{text}"
    );
    assert!(text.contains("3 files differ"), "{text}");
    // The private fixtures grade a submission made from the same photo at 100 %.
    let graded = run(
        "npar-grade",
        &[
            "a1",
            folder.parent().unwrap().to_str().unwrap(),
            "--fixtures",
            o,
            "--format",
            "json",
        ],
    );
    assert_eq!(graded.status.code(), Some(0));
}

#[test]
fn conv2_and_imfilter_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a.npy"),
        dir.path().join("b.npy"),
        dir.path().join("c.npy"),
    );
    npy::write_f64(&a, &array![[1.0, 2.0, 3.0, 4.0]]).unwrap();
    npy::write_f64(&b, &array![[1.0, 10.0]]).unwrap();
    let p = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let out = run(
        "npar-ref",
        &[
            "filters",
            "conv2",
            &p(&a),
            &p(&b),
            "--shape",
            "same",
            "-o",
            &p(&c),
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        npy::read_f64_2d(&c).unwrap(),
        array![[12.0, 23.0, 34.0, 40.0]]
    );
    let out = run(
        "npar-ref",
        &[
            "filters",
            "imfilter",
            &p(&a),
            &p(&b),
            "--boundary",
            "7",
            "-o",
            &p(&c),
        ],
    );
    assert_eq!(out.status.code(), Some(0));
    // correlation, centre 0: out(j) = A(j) + 10 A(j+1), the constant 7 beyond the end.
    assert_eq!(
        npy::read_f64_2d(&c).unwrap(),
        array![[21.0, 32.0, 43.0, 74.0]]
    );
}

#[test]
fn bad_arguments_and_files_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("c.npy");
    let missing = run(
        "npar-ref",
        &[
            "filters",
            "conv2",
            "/nope/a.npy",
            "/nope/b.npy",
            "-o",
            c.to_str().unwrap(),
        ],
    );
    assert_eq!(missing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&missing.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("/nope/a.npy"), "{err}");
    let bad_boundary = run(
        "npar-ref",
        &[
            "filters",
            "imfilter",
            "a.npy",
            "b.npy",
            "--boundary",
            "mirror",
            "-o",
            "c.npy",
        ],
    );
    assert_eq!(bad_boundary.status.code(), Some(2));
    let unknown = run("npar-grade", &["a9", "x"]);
    assert_eq!(unknown.status.code(), Some(2));
    let no_fixtures = run("npar-grade", &["a1", ".", "--fixtures", "/nope"]);
    assert_eq!(no_fixtures.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&no_fixtures.stderr).contains("/nope/a1-filters"));
}

#[test]
fn compare_prints_one_metric() {
    let cam = project_root().join("fixtures/inputs/camera.png");
    let c = cam.to_str().unwrap();
    let same = run("npar-grade", &["compare", c, c]);
    assert_eq!(stdout(&same).trim(), "1.000000");
    let edge = project_root().join("fixtures/a1-filters/camera/edge_canny.png");
    let f = run(
        "npar-grade",
        &[
            "compare",
            edge.to_str().unwrap(),
            edge.to_str().unwrap(),
            "--metric",
            "fmeasure",
        ],
    );
    assert_eq!(stdout(&f).trim(), "1.000000");
    let mismatch = run(
        "npar-grade",
        &[
            "compare",
            c,
            project_root()
                .join("fixtures/inputs/coffee.png")
                .to_str()
                .unwrap(),
        ],
    );
    assert_eq!(mismatch.status.code(), Some(2));
}

#[test]
fn names_ids_and_folders_select_the_same_assignment() {
    let sub = project_root().join("fixtures/a1-filters");
    let s = sub.to_str().unwrap();
    let scores: Vec<String> = ["a1", "filters", "a1-filters"]
        .iter()
        .map(|name| {
            let out = run("npar-grade", &[name, s, "--format", "json"]);
            assert_eq!(out.status.code(), Some(0), "{name}");
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            v["score"].to_string()
        })
        .collect();
    assert_eq!(scores, vec!["200.0"; 3]);
}

#[test]
fn readme_main_job_reference_then_grader_scores_full_marks() {
    let out = tempfile::tempdir().unwrap();
    let o = out.path().to_str().unwrap();
    let made = run("npar-ref", &["all", "--out", o]);
    assert_eq!(
        made.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    assert!(out
        .path()
        .join("a1-filters/camera/conv2_full.npy")
        .is_file());
    let graded = run("npar-grade", &["all", o, "--format", "json"]);
    assert_eq!(
        graded.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&graded.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&graded.stdout).unwrap();
    assert_eq!(v["assignment"], "all");
    assert_eq!(v["score"], v["max_score"]);
    assert!(v["checks"][0]["id"]
        .as_str()
        .unwrap()
        .starts_with("a1/camera/"));
}

#[test]
fn edge_prints_the_threshold_and_fspecial_takes_matlab_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let bw = dir.path().join("bw.npy");
    let cam = project_root().join("fixtures/inputs/camera.png");
    let out = run(
        "npar-ref",
        &[
            "filters",
            "edge",
            cam.to_str().unwrap(),
            "--method",
            "canny",
            "-o",
            bw.to_str().unwrap(),
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The same thresholds the canonical set recorded for camera.
    let recorded: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            project_root().join("fixtures/a1-filters/camera/edge_thresholds.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let canny = &recorded["thresholds"]["canny"];
    assert_eq!(
        stdout(&out).trim(),
        format!("threshold {} {}", canny[0], canny[1])
    );
    let map = npy::read(&bw).unwrap();
    assert_eq!(map.shape, vec![256, 256]);
    assert_eq!(map.dtype.to_string(), "bool");

    let k = dir.path().join("k.npy");
    let out = run(
        "npar-ref",
        &[
            "filters",
            "fspecial",
            "average",
            "--hsize",
            "2,3",
            "-o",
            k.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(
        npy::read_f64_2d(&k).unwrap(),
        ndarray::Array2::from_elem((2, 3), 1.0 / 6.0)
    );
    let wrong = run(
        "npar-ref",
        &[
            "filters",
            "fspecial",
            "sobel",
            "--sigma",
            "2",
            "-o",
            k.to_str().unwrap(),
        ],
    );
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&wrong.stderr).contains("--sigma does not apply to fspecial sobel")
    );
}

#[test]
fn halftone_writes_its_files_and_takes_a_concorde_tour() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("ours");
    let cam = project_root().join("fixtures/inputs/coffee.png");
    let made = run(
        "npar-ref",
        &[
            "halftone",
            "--input",
            cam.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--depth",
            "8",
        ],
    );
    assert_eq!(
        made.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    for f in [
        "dots.png",
        "edges.png",
        "edges.svg",
        "tiles.png",
        "loops.png",
        "path.png",
        "path.svg",
        "regions.npy",
        "points.npy",
        "tour.npy",
        "points.tsp",
        "params.json",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let regions = npy::read(&dir.join("regions.npy")).unwrap();
    assert_eq!(regions.shape, vec![256, 4]);
    let tour = npy::read(&dir.join("tour.npy")).unwrap();
    assert_eq!(tour.dtype.to_string(), "int64");
    // Concorde's .sol: the count, then 0-based indices. Feed our tour back reversed.
    let reversed: Vec<String> = tour
        .data
        .iter()
        .rev()
        .map(|v| (*v as i64).to_string())
        .collect();
    let sol = out.path().join("points.sol");
    std::fs::write(&sol, format!("256\n{}\n", reversed.join(" "))).unwrap();
    let theirs = out.path().join("theirs");
    let r = run(
        "npar-ref",
        &[
            "halftone",
            "--input",
            cam.to_str().unwrap(),
            "--out",
            theirs.to_str().unwrap(),
            "--depth",
            "8",
            "--tour",
            sol.to_str().unwrap(),
        ],
    );
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let back = npy::read(&theirs.join("tour.npy")).unwrap();
    assert_eq!(
        back.data,
        tour.data.iter().rev().copied().collect::<Vec<f64>>()
    );
    // A tour with a repeated index is refused with a one-line message, exit 2.
    std::fs::write(
        &sol,
        format!(
            "256\n0 0 {}\n",
            (2..256)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        ),
    )
    .unwrap();
    let bad = run(
        "npar-ref",
        &[
            "halftone",
            "--input",
            cam.to_str().unwrap(),
            "--out",
            theirs.to_str().unwrap(),
            "--depth",
            "8",
            "--tour",
            sol.to_str().unwrap(),
        ],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("index 0 appears twice"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}

/// The subcommands `name --help` lists under "Commands:" (`help` left out), each with the
/// one-line description shown beside it (aliases dropped).
fn commands(name: &str) -> Vec<(String, String)> {
    let help = stdout(&run_ok(name, &["--help"]));
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| {
            let (command, about) = l.trim().split_once(' ')?;
            let about = about.trim();
            let about = about.split(" [alias").next().unwrap_or(about);
            (command != "help").then(|| (command.to_string(), about.to_string()))
        })
        .collect()
}

/// Every subcommand of both binaries: `-h` starts with the description its parent lists,
/// `--help` starts with a description of its own (no two alike, none an options struct's doc
/// comment), and no option states its default twice (in its text and as `[default: ...]`).
#[test]
fn every_subcommands_help_starts_with_its_own_description() {
    for binary in ["npar-grade", "npar-ref"] {
        let listed = commands(binary);
        assert!(listed.len() >= 9, "{binary}: {listed:?}");
        let mut firsts = Vec::new();
        for (command, about) in &listed {
            let short = stdout(&run_ok(binary, &[command, "-h"]));
            assert_eq!(
                short.lines().next(),
                Some(about.as_str()),
                "{binary} {command}"
            );
            let long = stdout(&run_ok(binary, &[command, "--help"]));
            let first = long.lines().next().unwrap_or_default().to_string();
            for struct_doc in ["Options of", "What to grade", "`npar-grade", "`npar-ref"] {
                assert!(
                    !first.starts_with(struct_doc),
                    "{binary} {command}: {first}"
                );
            }
            assert!(!firsts.contains(&first), "{binary} {command}: {first}");
            firsts.push(first);
            // One option's block: from its `-x, --name` line to the next.
            let mut blocks: Vec<String> = Vec::new();
            for line in long.lines() {
                if line.trim_start().starts_with('-') || blocks.is_empty() {
                    blocks.push(String::new());
                }
                if let Some(block) = blocks.last_mut() {
                    block.push_str(line);
                    block.push('\n');
                }
            }
            for block in blocks {
                assert!(
                    !(block.contains("[default: ") && block.contains("(default")),
                    "{binary} {command}: the default twice: {block}"
                );
            }
        }
    }
    // An assignment's folder is a submission, not a repository; `all`'s is the repository.
    let a3 = stdout(&run_ok("npar-grade", &["a3", "--help"]));
    assert!(!a3.contains("repository"), "{a3}");
    let all = stdout(&run_ok("npar-grade", &["all", "--help"]));
    assert!(all.contains("The student repository: a1/ .. a8/"), "{all}");
    // The bundle's visibility option has the grading commands' name.
    let bundle = stdout(&run_ok("npar-grade", &["gradescope-bundle", "--help"]));
    assert!(
        bundle.contains("--hidden-visibility <VISIBILITY>"),
        "{bundle}"
    );
    assert!(!bundle.contains("--private-visibility"), "{bundle}");
}

/// `npar-ref` takes the ids (a3) and folder names (a3-lines) the README says work everywhere.
#[test]
fn npar_ref_takes_assignment_ids_and_folder_names() {
    let lines = stdout(&run_ok("npar-ref", &["lines", "--help"]));
    for alias in ["a3", "a3-lines"] {
        assert_eq!(
            stdout(&run_ok("npar-ref", &[alias, "--help"])),
            lines,
            "{alias}"
        );
    }
    let help = stdout(&run_ok("npar-ref", &["--help"]));
    for (id, name) in [("a1", "filters"), ("a5", "mosaic"), ("a8", "pixelart")] {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("{name}: {help}"));
        assert!(line.ends_with(&format!("[alias: {id}]")), "{line}");
    }
}

/// `calibrate --cases` with an id no case has is refused (exit 2, naming it), not "0
/// violations".
#[test]
fn calibrate_refuses_unknown_cases() {
    let tmp = tempfile::tempdir().unwrap();
    let written = tmp.path().join("calibration");
    let out = run(
        "npar-grade",
        &[
            "calibrate",
            "a1",
            "--cases",
            "nonexistent",
            "--out",
            written.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--cases nonexistent: no calibration case of a1 has this id"),
        "{stderr}"
    );
    assert!(!written.exists());
}

/// PrairieLearn shows the not-gradable message to the student: it names what the upload holds,
/// but neither the server's path nor the fixture photos.
#[test]
fn prairielearn_not_gradable_names_no_server_path_or_photo() {
    let tmp = tempfile::tempdir().unwrap();
    let upload = tmp.path().join("student");
    std::fs::create_dir_all(upload.join("hw")).unwrap();
    std::fs::write(upload.join("hw/notes.txt"), "x").unwrap();
    let results = tmp.path().join("results.json");
    let out = run(
        "npar-grade",
        &[
            "a1",
            upload.to_str().unwrap(),
            "--format",
            "prairielearn",
            "--out",
            results.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let value: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&results).unwrap()).unwrap();
    assert_eq!(value["gradable"], false);
    let message = value["message"].as_str().unwrap();
    assert_eq!(
        message,
        "Not graded: no submission to grade: the upload holds no photo folders with a1's files, at its top or up to 4 levels below; its top holds hw/"
    );
    // The instructor's stderr keeps the full story.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no folder camera/, coffee/"), "{stderr}");
}
