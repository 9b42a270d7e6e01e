//! Hostile programs under `npar-grade a1 --run` (issue 17): `tests/programs/hostile.py` in
//! each of its modes, graded on the two A1 photos. Each asserts what the README's containment
//! section promises: no process outlives the grading, no FIFO or device stalls it, the rubric
//! and fixtures it grades from are the ones read before the runs, the program cannot reach the
//! canonical answers, floods of folders are stopped and cleaned up in bounded time, and no
//! control byte of its output reaches a report. Each test takes a few seconds at most.
//!
//! The grader runs as root on CI (and here): the program then runs as `nobody`. The tests of
//! a grader that is not root run `npar-grade` itself as `nobody` on a copy of the project.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use npar_tests::{bin, bubblewrap_ready, copy_tree, processes_with, project_root, snapshot_tree};
use serde_json::Value;

/// Far more than any of these gradings takes (2-20 s in the debug build, under load), far
/// less than a hang: speed is measured in the benchmarks, not asserted here.
const HANG: Duration = Duration::from_secs(90);

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// The hostile program and the reference binary where `nobody` can read and run them.
struct Program {
    dir: tempfile::TempDir,
}

impl Program {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::copy(
            project_root().join("tests/programs/hostile.py"),
            dir.path().join("hostile.py"),
        )
        .unwrap();
        // The reference, for a program that writes correct files before it misbehaves: a
        // copy beside it (the sandbox mounts the program's folder, never the project's target/).
        std::fs::copy(bin("npar-ref"), dir.path().join("npar-ref")).unwrap();
        copy_tree(
            &project_root().join("assignments/a1-filters"),
            &dir.path().join("assignments/a1-filters"),
        );
        chmod(dir.path(), "755");
        chmod(&dir.path().join("hostile.py"), "644");
        chmod(&dir.path().join("npar-ref"), "755");
        Self { dir }
    }

    /// `python3 hostile.py MODE NPAR_REF {input} {outdir} [ARG]`, quoted for `--run`.
    fn command(&self, mode: &str, arg: &str) -> String {
        format!(
            "python3 '{}' {mode} '{}' {{input}} {{outdir}} '{arg}'",
            self.dir.path().join("hostile.py").display(),
            self.dir.path().join("npar-ref").display()
        )
    }
}

fn mode_of(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).unwrap().permissions().mode()
}

fn chmod(path: &Path, mode: &str) {
    let ok = Command::new("chmod")
        .args(["-R", mode])
        .arg(path)
        .status()
        .unwrap();
    assert!(ok.success());
}

/// `npar-grade a1 --run CMD --format json EXTRA...`, as the current user or as `nobody`, in
/// bubblewrap.
fn grade(command: &str, extra: &[&str], home: &Path, as_nobody: bool) -> (Value, Output) {
    grade_in(command, extra, home, as_nobody, false)
}

/// [`grade`], or with `fallback` without bubblewrap (`NPAR_BWRAP` names no program): the
/// containment of a platform that refuses namespaces.
fn grade_in(
    command: &str,
    extra: &[&str],
    home: &Path,
    as_nobody: bool,
    fallback: bool,
) -> (Value, Output) {
    // Run by an ordinary user, the tests' grader is already one that is not root.
    let mut cmd = if as_nobody && is_root() {
        let mut c = Command::new("setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"])
            .arg(bin("npar-grade"));
        c
    } else {
        Command::new(bin("npar-grade"))
    };
    cmd.args(["a1", "--run", command, "--format", "json"])
        .args(extra)
        .current_dir(home)
        .env("NPAR_HOME", home);
    if fallback {
        cmd.env("NPAR_BWRAP", "/nonexistent/bwrap");
    }
    let out = cmd.output().expect("npar-grade runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        serde_json::from_slice(&out.stdout).expect("json report"),
        out,
    )
}

fn checks<'a>(report: &'a Value, stem: &str) -> Vec<&'a Value> {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["id"].as_str().unwrap().starts_with(&format!("{stem}/")))
        .collect()
}

fn message<'a>(report: &'a Value, id: &str) -> &'a str {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no check {id}"))["message"]
        .as_str()
        .unwrap()
}

/// A copy of the project's A1 rubric and fixtures owned by `nobody` (by the test's own user
/// when it is not root), for a grader that is not root (its program then runs as the same
/// user and could write them).
fn project_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = project_root();
    copy_tree(
        &root.join("assignments/a1-filters"),
        &dir.path().join("assignments/a1-filters"),
    );
    copy_tree(
        &root.join("fixtures/a1-filters"),
        &dir.path().join("fixtures/a1-filters"),
    );
    copy_tree(
        &root.join("fixtures/inputs"),
        &dir.path().join("fixtures/inputs"),
    );
    // Run by an ordinary user, the copy is already that user's own.
    if is_root() {
        let ok = Command::new("chown")
            .args(["-R", "65534:65534"])
            .arg(dir.path())
            .status()
            .unwrap();
        assert!(ok.success());
    }
    dir
}

#[test]
fn setsid_double_forked_children_do_not_survive_grading() {
    let program = Program::new();
    let marker = format!("npar-hostile-escape-{}", std::process::id());
    let start = Instant::now();
    let (report, _) = grade(
        &program.command("escape", &marker),
        &[],
        &project_root(),
        false,
    );
    assert!(start.elapsed() < HANG, "{:?}", start.elapsed());
    // Before the subreaper: 60 sleepers left after the two photos.
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(processes_with(&marker), Vec::<u32>::new());
    // The output written before the forks is graded normally.
    assert_eq!(report["score"], 200.0, "{report:#}");
}

#[test]
fn fifos_and_devices_named_like_outputs_are_refused_without_blocking() {
    let program = Program::new();
    let start = Instant::now();
    let (report, _) = grade(&program.command("fifo", ""), &[], &project_root(), false);
    assert!(start.elapsed() < HANG, "{:?}", start.elapsed());
    for stem in ["camera", "coffee"] {
        let full = message(&report, &format!("{stem}/conv2_full"));
        assert!(full.contains("is not a regular file (a FIFO"), "{full}");
        let same = message(&report, &format!("{stem}/conv2_same"));
        assert!(same.contains("symbolic link pointing outside"), "{same}");
        let not_passed: Vec<&str> = checks(&report, stem)
            .iter()
            .filter(|c| c["status"] != "passed")
            .map(|c| c["id"].as_str().unwrap())
            .collect();
        assert_eq!(
            not_passed,
            [format!("{stem}/conv2_full"), format!("{stem}/conv2_same")],
            "{report:#}"
        );
    }
}

#[test]
fn the_program_cannot_rewrite_the_rubric_or_fixtures_it_is_graded_with() {
    let program = Program::new();
    // As root the program runs as nobody: the writes are refused.
    if is_root() {
        let root = project_root();
        let before = snapshot_tree(&root.join("fixtures/a1-filters"));
        let rubric = std::fs::read(root.join("assignments/a1-filters/assignment.toml")).unwrap();
        let (report, _) = grade(
            &program.command("tamper", root.to_str().unwrap()),
            &[],
            &root,
            false,
        );
        assert_eq!(report["max_score"], 200.0);
        assert_eq!(report["score"], 200.0, "{report:#}");
        assert_eq!(before, snapshot_tree(&root.join("fixtures/a1-filters")));
        assert_eq!(
            rubric,
            std::fs::read(root.join("assignments/a1-filters/assignment.toml")).unwrap()
        );
    }
    // A grader that is not root, in bubblewrap: the project is mounted read-only (the
    // command names it) with its fixtures hidden; the writes fail and nothing changes.
    let home = project_copy();
    let before = snapshot_tree(home.path());
    if bubblewrap_ready() {
        let (report, _) = grade(
            &program.command("tamper", home.path().to_str().unwrap()),
            &[],
            home.path(),
            true,
        );
        assert_eq!(report["score"], 200.0, "{report:#}");
        assert_eq!(before, snapshot_tree(home.path()));
    }
    // Without bubblewrap the program can write them; the grader grades from what it read
    // before the runs, reports the writes and undoes them.
    let (report, _) = grade_in(
        &program.command("tamper", home.path().to_str().unwrap()),
        &[],
        home.path(),
        true,
        true,
    );
    assert_eq!(
        report["max_score"], 200.0,
        "the rubric rewritten during the runs was used"
    );
    for stem in ["camera", "coffee"] {
        let m = photo_messages(&report, stem);
        assert!(m.contains("wrote outside its folders"), "{m}");
        assert!(m.contains("assignment.toml"), "{m}");
    }
    assert_eq!(
        before,
        snapshot_tree(home.path()),
        "the changes were not undone"
    );
}

/// Every message of the checks of `stem`, one per line: the run is described once per photo
/// (one cause is one error row), on the first check it affects.
fn photo_messages(report: &Value, stem: &str) -> String {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["id"].as_str().unwrap().starts_with(&format!("{stem}/")))
        .map(|c| c["message"].as_str().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_program_cannot_reach_the_canonical_answers() {
    if !is_root() {
        eprintln!("skipped: only a grader running as root runs the program as another user");
        return;
    }
    let program = Program::new();
    let fixtures = project_root().join("fixtures");
    let mode_before = mode_of(&fixtures);
    // In bubblewrap the fixtures are not there at all (an empty folder where they lie inside
    // a mounted one); in the fallback, closed to the program's uid while it runs.
    let sandboxed = bubblewrap_ready();
    for (fallback, refused) in [(false, "No such file"), (true, "Permission denied")] {
        if !fallback && !sandboxed {
            continue;
        }
        let (report, _) = grade_in(
            &program.command("steal", fixtures.to_str().unwrap()),
            &["--fixtures", fixtures.to_str().unwrap()],
            &project_root(),
            false,
            fallback,
        );
        assert_eq!(report["score"], 0.0, "{report:#}");
        let m = photo_messages(&report, "camera");
        assert!(m.contains("missing"), "{m}");
        assert!(m.contains("cannot copy") && m.contains(refused), "{m}");
        // The fixtures folder's mode is restored.
        assert_eq!(mode_of(&fixtures), mode_before);
    }
}

#[test]
fn the_environment_is_scrubbed() {
    let program = Program::new();
    let (report, _) = grade(&program.command("env", ""), &[], &project_root(), false);
    let m = message(&report, "camera/gray");
    let names = m.split("environment:").nth(1).unwrap_or_default();
    let names = names.lines().next().unwrap_or_default();
    let names: Vec<&str> = names.split_whitespace().collect();
    assert!(!names.contains(&"NPAR_HOME"), "{m}");
    for name in &names {
        assert!(
            [
                "HOME",
                "TMPDIR",
                "PATH",
                "LANG",
                "LC_ALL",
                "LC_CTYPE",
                "TZ",
                "PWD",
                "OMP_NUM_THREADS",
                "OPENBLAS_NUM_THREADS",
                "MKL_NUM_THREADS",
                "NUMEXPR_NUM_THREADS"
            ]
            .contains(name),
            "{name} reached the program: {m}"
        );
    }
}

#[test]
fn a_replaced_outdir_is_an_error() {
    // Only a program running as the grader's own user can replace {outdir} (as root its
    // parent belongs to root): run the grader as nobody. In bubblewrap {outdir} is a mount
    // point, which cannot be removed; in the fallback the replacement is found.
    let home = project_copy();
    let program = Program::new();
    let answers = home.path().join("fixtures/a1-filters");
    for (fallback, said) in [
        (false, "Device or resource busy"),
        (true, "It replaced {outdir}"),
    ] {
        if !fallback && !bubblewrap_ready() {
            continue;
        }
        let (report, _) = grade_in(
            &program.command("relink", answers.to_str().unwrap()),
            &[],
            home.path(),
            true,
            fallback,
        );
        assert_eq!(report["score"], 0.0, "{report:#}");
        let m = photo_messages(&report, "camera");
        assert!(m.contains(said), "{m}");
    }
}

#[test]
fn floods_of_folders_and_files_are_stopped_and_cleaned_up_quickly() {
    let program = Program::new();
    let start = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    chmod(tmp.path(), "755");
    let (report, out) = {
        let mut cmd = Command::new(bin("npar-grade"));
        cmd.args([
            "a1",
            "--run",
            &program.command("nest", ""),
            // A1's rubric allows 10 s; the flood must meet the depth and output limits first.
            "--time-limit",
            "60",
            "--format",
            "json",
        ])
        .current_dir(project_root())
        .env("NPAR_HOME", project_root())
        .env("TMPDIR", tmp.path());
        let out = cmd.output().unwrap();
        (serde_json::from_slice::<Value>(&out.stdout).unwrap(), out)
    };
    let took = start.elapsed();
    assert_eq!(out.status.code(), Some(0));
    // Before: 65 s to clean up 10 000 nested folders, 16 s a photo for 100 000 files. The
    // bound is the entry limit asserted below; the time only guards against a hang.
    assert!(took < HANG, "{took:?}");
    let camera = message(&report, "camera/gray");
    assert!(camera.contains("nested deeper than 32 levels"), "{camera}");
    let coffee = message(&report, "coffee/gray");
    assert!(
        coffee.contains("passed the output limit of 268435456 bytes (each file or folder counts at least 4096 bytes)"),
        "{coffee}"
    );
    // Nothing is left behind in the temporary folder.
    let left: Vec<PathBuf> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn control_bytes_never_reach_a_report() {
    let program = Program::new();
    let (report, _) = grade(&program.command("noise", ""), &[], &project_root(), false);
    let m = message(&report, "camera/gray");
    assert!(m.contains("before [31mred[0m nul bel csi \nafter"), "{m:?}");
    for report_format in ["json", "markdown", "html"] {
        let out = Command::new(bin("npar-grade"))
            .args([
                "a1",
                "--run",
                &program.command("noise", ""),
                "--format",
                report_format,
            ])
            .current_dir(project_root())
            .env("NPAR_HOME", project_root())
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        for c in ['\u{1b}', '\0', '\u{7}', '\u{9b}'] {
            assert!(!text.contains(c), "{report_format}: {c:?} in the report");
        }
    }
}

#[test]
fn an_output_limit_of_zero_does_not_count_the_handed_out_photo() {
    let (report, _) = grade(
        "true {outdir}",
        &["--output-limit", "0"],
        &project_root(),
        false,
    );
    let m = message(&report, "camera/gray");
    assert!(m.contains("The program exited with status 0"), "{m}");
    assert!(!m.contains("output limit"), "{m}");
}
