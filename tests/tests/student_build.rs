//! The student build of `npar-grade` (`--no-default-features`: README, "What students get"):
//! cargo's feature resolution really leaves the `instructor` feature out of it (and of the
//! wheel's), it says which build it is and has no `calibrate`, and no subcommand of it writes a
//! canonical file for a photo outside its fixtures: every subcommand, every report format,
//! `--python`, `batch` and `gradescope-bundle` run on a new photo, and no file they leave
//! equals (or is named like) one of the reference's canonical files for that photo. The
//! student kit refuses a wheel holding `npar-ref`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use npar_tests::{bin, project_root, run_ok, snapshot_tree, student_grader};

/// `cargo tree` of `args`: every package of the build with its enabled features, one line
/// each (`npar-ref v0.1.0 (...) [instructor]`).
fn features(args: &[&str]) -> String {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "tree",
            "--locked",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
        ])
        .args(["-f", "{p} [{f}]"])
        .args(args)
        .current_dir(project_root())
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The features line of package `name` in a `cargo tree` listing.
fn features_of<'a>(tree: &'a str, name: &str) -> Vec<&'a str> {
    let mut lines: Vec<&str> = tree
        .lines()
        .filter(|l| l.starts_with(&format!("{name} v")))
        .map(|l| l.trim_end_matches(" (*)"))
        .collect();
    lines.dedup();
    lines
}

#[test]
fn the_student_builds_resolve_without_the_instructor_feature() {
    for args in [
        &["-p", "npar-grade", "--no-default-features"][..],
        &["-p", "npar-wheel", "--features", "wheel"][..],
    ] {
        let tree = features(args);
        for name in ["npar-grade", "npar-ref"] {
            let lines = features_of(&tree, name);
            assert_eq!(lines.len(), 1, "{args:?}: {lines:?}");
            assert!(lines[0].ends_with(" []"), "{args:?}: {}", lines[0]);
        }
        assert!(!tree.contains("instructor"), "{args:?}:\n{tree}");
    }
    // The instructor build (the default) has it, in both crates.
    let tree = features(&["-p", "npar-grade"]);
    assert!(features_of(&tree, "npar-grade")[0].ends_with(" [default,instructor]"));
    assert!(features_of(&tree, "npar-ref")[0].ends_with(" [instructor]"));
}

/// Runs the student build with `args` from `cwd`, temporary files under `tmp`, the rubrics of
/// the project through NPAR_HOME.
fn student(cwd: &Path, tmp: &Path, args: &[&str]) -> Output {
    Command::new(student_grader())
        .args(args)
        .current_dir(cwd)
        .env("NPAR_HOME", project_root())
        .env("TMPDIR", tmp)
        .env("NO_COLOR", "1")
        .output()
        .expect("student npar-grade runs")
}

#[test]
fn the_student_build_says_so_and_has_no_calibrate() {
    let version = env!("CARGO_PKG_VERSION");
    let tmp = tempfile::tempdir().unwrap();
    let said = student(tmp.path(), tmp.path(), &["--version"]);
    assert_eq!(
        String::from_utf8_lossy(&said.stdout),
        format!("npar-grade {version} (student build)\n")
    );
    let help =
        String::from_utf8_lossy(&student(tmp.path(), tmp.path(), &["--help"]).stdout).into_owned();
    for command in ["compare", "gradescope-bundle", "batch", "all", "a1", "a8"] {
        assert!(help.contains(&format!("  {command} ")), "{command}: {help}");
    }
    assert!(!help.contains("calibrate"), "{help}");
    let calibrate = student(tmp.path(), tmp.path(), &["calibrate", "a1"]);
    assert_eq!(calibrate.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&calibrate.stderr);
    assert!(
        stderr.contains("unrecognized subcommand 'calibrate'"),
        "{stderr}"
    );
    // The instructor build says so too, and has it.
    let instructor = run_ok("npar-grade", &["--version"]);
    assert_eq!(
        String::from_utf8_lossy(&instructor.stdout),
        format!("npar-grade {version} (instructor build)\n")
    );
    let help = String::from_utf8_lossy(&run_ok("npar-grade", &["--help"]).stdout).into_owned();
    assert!(help.contains("  calibrate "), "{help}");
}

/// The reference's canonical files for `photo` that depend on the photo: every file
/// `npar-ref all` writes for it but `params.json`, the rubric's handed-out files and the files
/// equal to the committed fixture file of the same name for another photo (the `fspecial`
/// kernels). Keyed by file name, each with its bytes.
fn canonical_files(photo: &Path, out: &Path) -> BTreeMap<String, Vec<Vec<u8>>> {
    run_ok(
        "npar-ref",
        &[
            "all",
            "--input",
            photo.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let fixtures = project_root().join("fixtures");
    let mut files: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for folder in std::fs::read_dir(out).unwrap() {
        let folder = folder.unwrap().path();
        let name = folder.file_name().unwrap().to_string_lossy().into_owned();
        let manifest: toml::Table = toml::from_str(
            &std::fs::read_to_string(
                project_root()
                    .join("assignments")
                    .join(&name)
                    .join("assignment.toml"),
            )
            .unwrap(),
        )
        .unwrap();
        let handout: Vec<String> = manifest["fixtures"]
            .get("handout")
            .and_then(|h| h.as_array())
            .map(|h| {
                h.iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default();
        let committed: Vec<PathBuf> = std::fs::read_dir(fixtures.join(&name))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        for stem in std::fs::read_dir(&folder).unwrap() {
            for file in std::fs::read_dir(stem.unwrap().path()).unwrap() {
                let file = file.unwrap().path();
                let file_name = file.file_name().unwrap().to_string_lossy().into_owned();
                let bytes = std::fs::read(&file).unwrap();
                let constant = committed
                    .iter()
                    .any(|c| std::fs::read(c.join(&file_name)).ok().as_ref() == Some(&bytes));
                if file_name == "params.json" || handout.contains(&file_name) || constant {
                    continue;
                }
                files.entry(file_name).or_default().push(bytes);
            }
        }
    }
    files
}

/// Extracts a zip with Python's `zipfile`.
fn unzip(zip: &Path, into: &Path) {
    let status = Command::new("python3")
        .args(["-m", "zipfile", "-e"])
        .arg(zip)
        .arg(into)
        .status()
        .expect("python3 runs");
    assert!(status.success());
}

#[test]
fn no_subcommand_of_the_student_build_writes_a_canonical_file_for_a_new_photo() {
    let root = project_root();
    let scratch = tempfile::tempdir().unwrap();
    let work = scratch.path().join("work");
    let tmp = scratch.path().join("tmp");
    for dir in [&work, &tmp] {
        std::fs::create_dir_all(dir).unwrap();
    }
    // A photo the fixtures never use: the 37 × 23 calibration photo, renamed.
    let photos = work.join("photos");
    std::fs::create_dir_all(&photos).unwrap();
    let photo = photos.join("newphoto.png");
    std::fs::copy(root.join("calibration/photos/tiny.png"), &photo).unwrap();
    let reference = tempfile::tempdir().unwrap();
    let canonical = canonical_files(&photo, reference.path());
    assert!(canonical.len() > 40, "{:?}", canonical.keys());

    // Fixtures of the new photo as a student could make them: the photo and each assignment's
    // parameters (and A1's kernel, the same for every photo), no canonical file. The
    // submissions: another photo's canonical files, so that every check runs.
    let fix = work.join("fix");
    std::fs::create_dir_all(fix.join("inputs")).unwrap();
    std::fs::copy(&photo, fix.join("inputs/newphoto.png")).unwrap();
    let sub = work.join("sub");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let mut commands: Vec<Vec<String>> = Vec::new();
    let mut push = |args: &[&str]| commands.push(args.iter().map(|a| a.to_string()).collect());
    for a in ["a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"] {
        let folder = std::fs::read_dir(root.join("assignments"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .find(|n| n.starts_with(&format!("{a}-")))
            .unwrap();
        let params = reference.path().join(&folder).join("newphoto/params.json");
        std::fs::create_dir_all(fix.join(&folder).join("newphoto")).unwrap();
        std::fs::copy(params, fix.join(&folder).join("newphoto/params.json")).unwrap();
        let other = std::fs::read_dir(root.join("fixtures").join(&folder))
            .unwrap()
            .map(|e| e.unwrap().path())
            .min()
            .unwrap();
        let submission = sub.join(&folder);
        npar_tests::copy_tree(&other, &submission.join("newphoto"));
        let (submission, fixes) = (s(&submission), s(&fix));
        for format in [
            "text",
            "json",
            "gradescope",
            "junit",
            "markdown",
            "classroom",
            "prairielearn",
            "html",
        ] {
            let out = s(&work.join(format!("reports/{a}/{format}/report")));
            push(&[
                a,
                &submission,
                "--fixtures",
                &fixes,
                "--format",
                format,
                "--show-hidden",
                "--out",
                &out,
            ]);
        }
        let starter = s(&root.join("assignments").join(&folder).join("starter.py"));
        let out = s(&work.join(format!("reports/{a}/python.html")));
        push(&[
            a,
            "--python",
            &starter,
            "--fixtures",
            &fixes,
            "--format",
            "html",
            "--out",
            &out,
        ]);
        let out = s(&work.join(format!("reports/{a}/run.json")));
        push(&[
            a,
            "--run",
            "true {input} {outdir}",
            "--fixtures",
            &fixes,
            "--format",
            "json",
            "--out",
            &out,
        ]);
    }
    std::fs::copy(
        root.join("fixtures/a1-filters/camera/kernel.npy"),
        fix.join("a1-filters/newphoto/kernel.npy"),
    )
    .unwrap();
    let roster = work.join("roster/alice");
    npar_tests::copy_tree(
        &sub.join("a1-filters/newphoto"),
        &roster.join("a1/newphoto"),
    );
    std::fs::copy(
        root.join("assignments/a1-filters/starter.py"),
        roster.join("a1.py"),
    )
    .unwrap();
    let w = |p: &str| s(&work.join(p));
    let (fixes, photo) = (s(&fix), s(&photo));
    push(&[
        "all",
        &w("roster/alice"),
        "--fixtures",
        &fixes,
        "--format",
        "html",
        "--out",
        &w("reports/all.html"),
    ]);
    push(&["compare", &photo, &photo, "--metric", "ssim"]);
    push(&["compare", &photo, &photo, "--metric", "fmeasure"]);
    push(&[
        "batch",
        &w("roster"),
        "--fixtures",
        &fixes,
        "--out",
        &w("grades"),
    ]);
    push(&[
        "batch",
        &w("roster"),
        "--fixtures",
        &fixes,
        "--python",
        "--out",
        &w("grades-py"),
    ]);
    push(&[
        "gradescope-bundle",
        "a1",
        "-o",
        &w("bundles/run.zip"),
        "--fixtures",
        &fixes,
        "--run",
        "python3 {submission}/main.py {input} {outdir}",
    ]);
    push(&[
        "gradescope-bundle",
        "a6",
        "-o",
        &w("bundles/python.zip"),
        "--fixtures",
        &fixes,
        "--python",
        "utils.py",
    ]);
    push(&["gradescope-bundle", "a1", "-o", &w("bundles/files.zip")]);
    push(&[
        "calibrate",
        "all",
        "--inputs",
        &w("photos"),
        "--out",
        &w("calibration"),
        "--keep",
        &w("kept"),
    ]);
    push(&["help", "calibrate"]);
    let before = snapshot_tree(scratch.path());
    let mut statuses = Vec::new();
    for args in &commands {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = student(&work, &tmp, &args);
        statuses.push((args[0].to_string(), out.status.code()));
    }
    // Every command graded, compared or bundled (0, whatever the score) but the instructor's
    // calibrate, which is unknown (2), `help calibrate`, which names no such command (2), and
    // the runs of assignments whose handed-out intermediates (A4's flow and seeds, A5's
    // initial points, A7's painting: canonical files of the photo) a student cannot have (2).
    let refused = |args: &[String]| {
        ["calibrate", "help"].contains(&args[0].as_str())
            || (["a4", "a5", "a7"].contains(&args[0].as_str())
                && ["--run", "--python"].contains(&args[1].as_str()))
    };
    let failed: Vec<_> = commands
        .iter()
        .zip(&statuses)
        .filter(|(args, (_, code))| *code != Some(if refused(args) { 2 } else { 0 }))
        .collect();
    assert!(failed.is_empty(), "{failed:?}");
    assert!(!work.join("calibration").exists() && !work.join("kept").exists());
    for zip in ["run", "python", "files"] {
        unzip(
            &work.join(format!("bundles/{zip}.zip")),
            &work.join(format!("bundles/{zip}")),
        );
    }

    // Nothing left anywhere is a canonical file of the new photo, by name or by content.
    let left = snapshot_tree(scratch.path());
    let written = left.keys().filter(|p| !before.contains_key(*p)).count();
    assert!(written > 100, "{written}");
    for (path, bytes) in &left {
        if before.get(path) == Some(bytes) {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy();
        let inside_bundle_fixtures = path.to_string_lossy().contains("project/fixtures/");
        if !inside_bundle_fixtures {
            assert!(
                !canonical.contains_key(name.as_ref()),
                "{} is named like a canonical file",
                path.display()
            );
        }
        for (canonical_name, contents) in &canonical {
            assert!(
                !contents.iter().any(|c| c == bytes),
                "{} holds the canonical {canonical_name} of the new photo",
                path.display()
            );
        }
    }
    // The public bundle holds the project's fixtures (camera, coffee), not the new photo's.
    assert!(work
        .join("bundles/files/project/fixtures/a1-filters/camera/conv2_full.npy")
        .is_file());
}

#[test]
fn the_kit_refuses_a_wheel_that_holds_npar_ref() {
    use std::io::Write;
    let tmp = tempfile::tempdir().unwrap();
    let wheel = tmp
        .path()
        .join("npar_toolkit-0.1.0-py3-none-manylinux_2_35_x86_64.whl");
    let mut zip = zip_writer(&wheel);
    for name in [
        "npar_toolkit-0.1.0.data/scripts/npar-grade",
        "npar_toolkit-0.1.0.data/scripts/npar-ref",
    ] {
        zip.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(&std::fs::read(bin("npar-grade")).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
    let kit = tmp.path().join("kit");
    let out = npar_tests::run(
        "npar-ref",
        &[
            "student-kit",
            "--out",
            kit.to_str().unwrap(),
            "--wheel",
            wheel.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("npar-ref writes canonical files for any photo and never goes to students"),
        "{stderr}"
    );
    assert!(!kit.exists());

    // Without npar-ref but with the instructor build as its npar-grade: refused too.
    let wheel = tmp.path().join("npar_toolkit-0.1.0-py3-none-any.whl");
    let mut zip = zip_writer(&wheel);
    zip.start_file(
        "npar_toolkit-0.1.0.data/scripts/npar-grade",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(&std::fs::read(bin("npar-grade")).unwrap())
        .unwrap();
    zip.finish().unwrap();
    let out = npar_tests::run(
        "npar-ref",
        &[
            "student-kit",
            "--out",
            kit.to_str().unwrap(),
            "--wheel",
            wheel.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("is not the student build of this version: its --version says \"npar-grade 0.1.0 (instructor build)\""),
        "{stderr}"
    );
    assert!(!kit.exists());
}

/// A zip file being written at `path`.
fn zip_writer(path: &Path) -> zip::ZipWriter<std::fs::File> {
    zip::ZipWriter::new(std::fs::File::create(path).unwrap())
}
