//! `npar-grade a1 --run 'CMD {input} {outdir}'` with real child programs: small Python scripts
//! written by the tests (a correct one, and ones that hang, crash, flood their output, leave
//! children behind, write nothing, or write outside their folders). Each outcome is asserted
//! on the JSON report: the grader survives, and the affected checks are `error` with the exit
//! status and the tail of stderr. A grader running as root (CI) runs the programs as `nobody`,
//! so they are written where `nobody` reads them.
//!
//! The "correct" program stands in for a student's solution by calling the reference
//! (`npar-ref filters`), after checking that the handed-out `kernel.npy` lies beside its input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

use npar_tests::{bin, copy_tree, project_root};
use serde_json::Value;

/// A program that writes the reference's output for `{input}` into `{outdir}`.
const CORRECT: &str = r#"
import os, subprocess, sys
npar_ref, photo, outdir = sys.argv[1:4]
if not os.path.isfile(os.path.join(os.path.dirname(photo), "kernel.npy")):
    sys.exit("kernel.npy was not handed out beside " + photo)
if os.listdir(outdir):
    sys.exit("outdir is not empty")
env = dict(os.environ, NPAR_HOME=os.path.dirname(npar_ref))
subprocess.run([npar_ref, "filters", "--input", photo, "--out", outdir], check=True, env=env)
"#;

/// Writes a little, then fails: an exception on camera, a segmentation fault on coffee.
const CRASH: &str = r#"
import os, signal, sys
photo, outdir = sys.argv[1:3]
open(os.path.join(outdir, "gray.npy"), "wb").write(b"partial")
print("starting on", photo)
if "camera" in photo:
    raise RuntimeError("boom in my_conv2 at row 17")
os.kill(os.getpid(), signal.SIGSEGV)
"#;

const HANG: &str = "import time\ntime.sleep(600)\n";

/// Prints without end (camera) or writes one endless file (coffee).
const FLOOD: &str = r#"
import os, sys
photo, outdir = sys.argv[1:3]
chunk = "x" * 65536
if "camera" in photo:
    while True:
        sys.stdout.write(chunk)
with open(os.path.join(outdir, "gray.npy"), "w") as f:
    while True:
        f.write(chunk)
"#;

/// Runs the correct program, then leaves a grandchild behind (holding stdout open) that would
/// sleep for ten minutes, with argv[5] (a marker) on its command line.
const FORK: &str = r#"
import os, subprocess, sys
subprocess.run([sys.executable, sys.argv[1]] + sys.argv[2:5], check=True)
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)", sys.argv[5]])
"#;

/// Runs the correct program, then writes one file outside its folders: the path is argv[5].
const OUTSIDE: &str = r#"
import os, subprocess, sys
subprocess.run([sys.executable, sys.argv[1]] + sys.argv[2:5], check=True)
target = sys.argv[5].replace("OUTDIR", sys.argv[4])
with open(target, "wb") as f:
    f.write(b"not what the reference wrote")
"#;

struct Programs {
    dir: tempfile::TempDir,
    /// The reference copy the correct program runs ([`npar_tests::reference_copy`]).
    reference: (tempfile::TempDir, PathBuf),
}

impl Programs {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in [
            ("correct.py", CORRECT),
            ("crash.py", CRASH),
            ("hang.py", HANG),
            ("flood.py", FLOOD),
            ("fork.py", FORK),
            ("outside.py", OUTSIDE),
        ] {
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        // A grader running as root runs the program as `nobody`, who must read them.
        world(dir.path(), 0o755);
        Self {
            dir,
            reference: npar_tests::reference_copy(),
        }
    }

    /// The reference binary's copy.
    fn npar_ref(&self) -> String {
        self.reference.1.display().to_string()
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).to_str().unwrap().to_string()
    }

    /// `python3 correct.py NPAR_REF {input} {outdir}`, quoted for `--run`.
    fn correct(&self) -> String {
        format!(
            "python3 '{}' '{}' {{input}} {{outdir}}",
            self.path("correct.py"),
            self.npar_ref()
        )
    }
}

/// Gives `path` (and its files, made readable) the mode `mode`.
fn world(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    for entry in std::fs::read_dir(path).unwrap().flatten() {
        let perms = std::fs::Permissions::from_mode(0o644);
        std::fs::set_permissions(entry.path(), perms).unwrap();
    }
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

/// Whether the grader runs as root (its programs then run as `nobody`).
fn root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// `npar-grade a1 --run CMD --format json EXTRA...` from the project root, in bubblewrap.
fn grade_run(command: &str, extra: &[&str]) -> (Value, Output) {
    grade_run_in(command, extra, false)
}

/// [`grade_run`], or with `fallback` without bubblewrap (`NPAR_BWRAP` names no program).
fn grade_run_in(command: &str, extra: &[&str], fallback: bool) -> (Value, Output) {
    let mut cmd = Command::new(bin("npar-grade"));
    cmd.args(["a1", "--run", command, "--format", "json"])
        .args(extra)
        .current_dir(project_root())
        .env("NO_COLOR", "1")
        .env("NPAR_HOME", project_root());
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
    let report = serde_json::from_slice(&out.stdout).expect("json report");
    (report, out)
}

fn checks_of<'a>(report: &'a Value, stem: &str) -> Vec<&'a Value> {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["id"].as_str().unwrap().starts_with(&format!("{stem}/")))
        .collect()
}

/// Every check of `stem` is an error scoring 0: one cause is one error row, so the first
/// names it (its message contains each of `needles`) and the checks it blocks, and every
/// other check points to it.
fn all_errors(report: &Value, stem: &str, needles: &[&str]) {
    let checks = checks_of(report, stem);
    assert_eq!(checks.len(), 28, "{stem}");
    let first = checks[0]["id"].as_str().unwrap().to_string();
    for (i, c) in checks.iter().enumerate() {
        assert_eq!(c["status"], "error", "{c}");
        assert_eq!(c["score"], 0.0, "{c}");
        let message = c["message"].as_str().unwrap();
        if i == 0 {
            for needle in needles {
                assert!(
                    message.contains(needle),
                    "{stem}: {needle:?} not in {message:?}"
                );
            }
            assert!(
                message.contains("This also blocks 27 more checks of this photo"),
                "{message}"
            );
        } else {
            assert_eq!(
                message,
                format!("Not graded: blocked by the same problem as {first} (see its message)."),
            );
        }
    }
}

fn python() -> bool {
    Command::new("python3").arg("--version").output().is_ok()
}

#[test]
fn correct_program_scores_full_marks() {
    assert!(python(), "python3 is needed (the machine image has it)");
    let programs = Programs::new();
    let (report, _) = grade_run(&programs.correct(), &[]);
    assert_eq!(report["max_score"], 200.0);
    assert_eq!(report["score"], 200.0, "{report:#}");
}

#[test]
fn crashing_program_gets_errors_with_status_and_stderr() {
    let programs = Programs::new();
    let command = format!("python3 {} {{input}} {{outdir}}", programs.path("crash.py"));
    let (report, _) = grade_run(&command, &[]);
    assert_eq!(report["score"], 0.0);
    all_errors(
        &report,
        "camera",
        &[
            "Not graded: The program exited with status 1",
            "RuntimeError: boom in my_conv2 at row 17",
        ],
    );
    all_errors(&report, "coffee", &["ended by signal 11 (SIGSEGV"]);
}

#[test]
fn hanging_program_is_killed_at_the_time_limit() {
    let programs = Programs::new();
    let command = format!("python3 {} {{input}} {{outdir}}", programs.path("hang.py"));
    let start = Instant::now();
    let (report, _) = grade_run(&command, &["--time-limit", "1"]);
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    for stem in ["camera", "coffee"] {
        all_errors(&report, stem, &["killed after 3 s of wall-clock time"]);
    }
}

#[test]
fn flooding_program_is_killed_at_the_output_limit() {
    let programs = Programs::new();
    let command = format!("python3 {} {{input}} {{outdir}}", programs.path("flood.py"));
    let start = Instant::now();
    let (report, _) = grade_run(
        &command,
        &["--output-limit", "2000000", "--time-limit", "30"],
    );
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    // Printing: killed by the grader. One endless file: killed by the grader or stopped by
    // RLIMIT_FSIZE (Python ignores SIGXFSZ and raises "File too large"), whichever is first.
    all_errors(
        &report,
        "camera",
        &["passed the output limit of 2000000 bytes"],
    );
    all_errors(&report, "coffee", &["Not graded"]);
    let coffee = checks_of(&report, "coffee")[0]["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        coffee.contains("output limit") || coffee.contains("File too large"),
        "{coffee}"
    );
}

#[test]
fn children_left_behind_are_killed_and_the_output_graded() {
    let programs = Programs::new();
    for fallback in [false, true] {
        let marker = format!("left-behind-{}-{fallback}", std::process::id());
        let command = format!(
            "python3 {} {} {} {{input}} {{outdir}} {marker}",
            programs.path("fork.py"),
            programs.path("correct.py"),
            programs.npar_ref(),
        );
        let start = Instant::now();
        let (report, _) = grade_run_in(&command, &[], fallback);
        assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
        assert_eq!(report["score"], 200.0, "{report:#}");
        // The kill is immediate, but give the kernel a moment to finish it.
        std::thread::sleep(std::time::Duration::from_millis(200));
        let left = npar_tests::processes_with(&marker);
        assert!(
            left.is_empty(),
            "fallback {fallback}: grandchildren {left:?} still running"
        );
    }
}

#[test]
fn program_writing_nothing_gets_missing_file_errors_with_its_run() {
    let (report, _) = grade_run("python3 -c pass {outdir}", &[]);
    assert_eq!(report["score"], 0.0);
    for stem in ["camera", "coffee"] {
        // Each missing file is its own cause; the run is described once, on the first.
        let checks = checks_of(&report, stem);
        assert_eq!(checks.len(), 28, "{stem}");
        for (i, c) in checks.iter().enumerate() {
            assert_eq!(c["status"], "error", "{c}");
            let message = c["message"].as_str().unwrap();
            let described = message.contains(". The program exited with status 0 after");
            assert_eq!(described, i == 0, "{message}");
            assert!(
                message.contains("missing") || message.starts_with("Not graded: blocked by"),
                "{message}"
            );
        }
    }
}

#[test]
fn missing_program_is_reported_not_fatal() {
    let (report, _) = grade_run("/nonexistent/student-prog {input} {outdir}", &[]);
    all_errors(
        &report,
        "camera",
        &["could not be started", "/nonexistent/student-prog"],
    );
}

#[test]
fn writing_beside_its_folders_voids_the_run() {
    let programs = Programs::new();
    let command = format!(
        "python3 {} {} {} {{input}} {{outdir}} OUTDIR/../../escaped.txt",
        programs.path("outside.py"),
        programs.path("correct.py"),
        programs.npar_ref()
    );
    // In bubblewrap the folders beside {outdir} are the sandbox's own (in its private /tmp,
    // gone with it): the write harms nothing and the run is graded.
    if npar_tests::bubblewrap_ready() {
        let (report, _) = grade_run(&command, &[]);
        assert_eq!(report["score"], 200.0, "{report:#}");
    }
    let (report, _) = grade_run_in(&command, &[], true);
    if root() {
        // As a uid of its own the program cannot write beside its folders: the write fails.
        for stem in ["camera", "coffee"] {
            all_errors(
                &report,
                stem,
                &["exited with status 1", "Permission denied", "escaped.txt"],
            );
        }
        return;
    }
    // camera's run wrote <run folder>/escaped.txt; coffee's run rewrote the same file.
    all_errors(
        &report,
        "camera",
        &["wrote outside its folders", "escaped.txt"],
    );
    all_errors(
        &report,
        "coffee",
        &["wrote outside its folders", "escaped.txt"],
    );
}

/// Private fixtures in a folder of their own, with an input whose name a shell would run.
fn private_fixtures(stem: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = project_root().join("fixtures");
    copy_tree(
        &root.join("a1-filters/camera"),
        &dir.path().join("a1-filters").join(stem),
    );
    std::fs::create_dir_all(dir.path().join("inputs")).unwrap();
    std::fs::copy(
        root.join("inputs/camera.png"),
        dir.path().join("inputs").join(format!("{stem}.png")),
    )
    .unwrap();
    dir
}

#[test]
fn tampering_with_the_fixtures_voids_the_run() {
    let programs = Programs::new();
    let fixtures = private_fixtures("secret");
    let target: PathBuf = fixtures.path().join("a1-filters/secret/conv2_full.npy");
    let command = format!(
        "python3 {} {} {} {{input}} {{outdir}} '{}'",
        programs.path("outside.py"),
        programs.path("correct.py"),
        programs.npar_ref(),
        target.display()
    );
    let before = std::fs::read(&target).unwrap();
    let fixtures_arg = ["--fixtures", fixtures.path().to_str().unwrap()];
    // In bubblewrap the fixtures are not there at all.
    if npar_tests::bubblewrap_ready() {
        let (report, _) = grade_run(&command, &fixtures_arg);
        all_errors(
            &report,
            "secret",
            &["No such file or directory", "conv2_full.npy"],
        );
        assert_eq!(std::fs::read(&target).unwrap(), before);
    }
    // Without it, as a uid of its own the program cannot write into the fixtures; as the
    // grader's own user it can, and the grader reports the write and undoes it.
    let (report, _) = grade_run_in(&command, &fixtures_arg, true);
    let found = if root() {
        ["Permission denied", "conv2_full.npy"]
    } else {
        ["wrote outside its folders", "conv2_full.npy"]
    };
    all_errors(&report, "secret", &found);
    assert_eq!(std::fs::read(&target).unwrap(), before);
}

#[test]
fn file_names_never_reach_a_shell() {
    let programs = Programs::new();
    let stem = "cam era;touch INJECTED;$(touch INJECTED2)";
    let fixtures = private_fixtures(stem);
    let (report, _) = grade_run(
        &programs.correct(),
        &["--fixtures", fixtures.path().to_str().unwrap()],
    );
    assert_eq!(report["score"], 100.0, "{report:#}");
    assert!(checks_of(&report, stem).len() == 28);
    for name in ["INJECTED", "INJECTED2"] {
        assert!(!project_root().join(name).exists());
        assert!(!fixtures.path().join(name).exists());
    }
}

/// `--run 'sh prog.sh ...'` run from the upload: the program runs in a scratch folder, where
/// `prog.sh` is not, and the failed run's message says to write `{submission}/prog.sh`.
#[test]
fn a_relative_path_to_the_uploads_program_is_named_with_submission() {
    let upload = tempfile::tempdir().unwrap();
    std::fs::write(upload.path().join("prog.sh"), "exit 0\n").unwrap();
    world(upload.path(), 0o755);
    let (report, _) = grade_run(
        "sh prog.sh {input} {outdir}",
        &["--submission", upload.path().to_str().unwrap()],
    );
    all_errors(
        &report,
        "camera",
        &[
            "Not graded: The program exited with status",
            "The command names prog.sh by a relative path: it is in the submission folder, but the program runs in a scratch folder of its own (holding the photo), where prog.sh is not; write {submission}/prog.sh in the command.",
        ],
    );
    // With {submission}/prog.sh the same upload runs (and writes nothing): no such advice.
    let (report, _) = grade_run(
        "sh {submission}/prog.sh {input} {outdir}",
        &["--submission", upload.path().to_str().unwrap()],
    );
    assert!(
        !report.to_string().contains("by a relative path"),
        "{report}"
    );
}
