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

/// A program that writes the reference's output for `{input}` into `{outdir}`; `npar-ref` is
/// told the project by `NPAR_HOME` (the grader gives the program none), whose value
/// [`Programs::new`] writes in place of `PROJECT`.
const CORRECT: &str = r#"
import os, subprocess, sys
PROJECT = "PROJECT"
npar_ref, photo, outdir = sys.argv[1:4]
if not os.path.isfile(os.path.join(os.path.dirname(photo), "kernel.npy")):
    sys.exit("kernel.npy was not handed out beside " + photo)
if os.listdir(outdir):
    sys.exit("outdir is not empty")
subprocess.run([npar_ref, "filters", "--input", photo, "--out", outdir], check=True,
               env=dict(os.environ, NPAR_HOME=PROJECT))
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
/// sleep for ten minutes; its pid goes to the file named by argv[5] (the program's environment
/// holds nothing of the grader's).
const FORK: &str = r#"
import os, subprocess, sys
subprocess.run([sys.executable, sys.argv[1]] + sys.argv[2:5], check=True)
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
with open(sys.argv[5], "a") as f:
    f.write(f"{child.pid}\n")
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
            let project = project_root().to_str().unwrap().to_string();
            let text = text.replace("\"PROJECT\"", &format!("{project:?}"));
            std::fs::write(dir.path().join(name), text).unwrap();
        }
        // A grader running as root runs the program as `nobody`, who must read them.
        world(dir.path(), 0o755);
        Self { dir }
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).to_str().unwrap().to_string()
    }

    /// `python3 correct.py NPAR_REF {input} {outdir}`, quoted for `--run`.
    fn correct(&self) -> String {
        format!(
            "python3 '{}' '{}' {{input}} {{outdir}}",
            self.path("correct.py"),
            bin("npar-ref").display()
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

/// `npar-grade a1 --run CMD --format json EXTRA...` from the project root.
fn grade_run(command: &str, extra: &[&str]) -> (Value, Output) {
    let mut cmd = Command::new(bin("npar-grade"));
    cmd.args(["a1", "--run", command, "--format", "json"])
        .args(extra)
        .current_dir(project_root())
        .env("NO_COLOR", "1")
        .env("NPAR_HOME", project_root());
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
        all_errors(&report, stem, &["killed at the time limit of 1 s"]);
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

/// Whether `pid` is gone or a zombie (killed, not yet reaped by init).
fn dead(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with(['Z', 'X'])),
    }
}

#[test]
fn children_left_behind_are_killed_and_the_output_graded() {
    let programs = Programs::new();
    let pids = tempfile::tempdir().unwrap();
    world(pids.path(), 0o777);
    let pid_file = pids.path().join("pids");
    let command = format!(
        "python3 {} {} {} {{input}} {{outdir}} {}",
        programs.path("fork.py"),
        programs.path("correct.py"),
        bin("npar-ref").display(),
        pid_file.display()
    );
    let start = Instant::now();
    let (report, _) = grade_run(&command, &[]);
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    assert_eq!(report["score"], 200.0, "{report:#}");
    let pids: Vec<u32> = std::fs::read_to_string(&pid_file)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(pids.len(), 2);
    // The kill is immediate, but give the kernel a moment to finish it.
    std::thread::sleep(std::time::Duration::from_millis(200));
    for pid in pids {
        assert!(dead(pid), "grandchild {pid} still running");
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
        bin("npar-ref").display()
    );
    let (report, _) = grade_run(&command, &[]);
    if root() {
        // As nobody the program cannot write beside its folders: the write fails.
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
        bin("npar-ref").display(),
        target.display()
    );
    let before = std::fs::read(&target).unwrap();
    let (report, _) = grade_run(&command, &["--fixtures", fixtures.path().to_str().unwrap()]);
    // As nobody the program cannot write into the fixtures; as the grader's own user it can,
    // and the grader reports the write and undoes it.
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
