//! Shared helpers of the end-to-end tests in `tests/tests/`: where the binaries and the
//! project are, running a binary, copying and hashing folders, and reading grade reports
//! ([`grading`]).

pub mod grading;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The project root (the workspace folder).
pub fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// A workspace binary (`npar-ref`, `npar-grade`) built beside this test executable.
/// `cargo test --workspace` builds them because their packages have integration tests.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/..");
    let path = dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        path.is_file(),
        "{} not built: run `cargo test --workspace`",
        path.display()
    );
    path
}

/// The student build of `npar-grade` (no `calibrate`: README, "What students get"), built once
/// per test process into `target/wheel-test` exactly as the student wheel's maturin build
/// makes it (`cargo build -p npar-wheel --features wheel --profile wheel-test`: the grader's
/// `main.rs` without the `instructor` feature, unoptimised), so that the opt-in wheel test
/// reuses its compiled dependencies and the workspace's own `npar-grade` is never replaced.
/// About 2 minutes the first time on 2 cores, then a second.
pub fn student_grader() -> PathBuf {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT
        .get_or_init(|| {
            let root = project_root();
            let target = root.join("target/wheel-test");
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let out = Command::new(cargo)
                .args(["build", "--locked", "--quiet", "-p", "npar-wheel"])
                .args(["--features", "wheel", "--profile", "wheel-test"])
                .arg("--target-dir")
                .arg(&target)
                .current_dir(&root)
                .output()
                .expect("cargo runs");
            assert!(
                out.status.success(),
                "building the student npar-grade failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let exe = target.join("wheel-test/npar-grade");
            assert!(exe.is_file(), "{} not built", exe.display());
            exe
        })
        .clone()
}

/// Runs a binary with `args` from the project root; returns its output.
pub fn run(name: &str, args: &[&str]) -> Output {
    Command::new(bin(name))
        .args(args)
        .current_dir(project_root())
        .env("NO_COLOR", "1")
        .env_remove("NPAR_HOME")
        .output()
        .expect("binary runs")
}

/// [`run`], which must exit 0 (the failure shows the command and its stderr).
pub fn run_ok(name: &str, args: &[&str]) -> Output {
    let out = run(name, args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{name} {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Copies a folder tree.
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create folder");
    for entry in std::fs::read_dir(from).expect("read folder") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).expect("copy file");
        }
    }
}

/// Every file under `dir` (relative path → bytes), symbolic links recorded by their target.
pub fn snapshot_tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("read folder")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for path in entries {
        let rel = path.strip_prefix(root).expect("inside root").to_path_buf();
        let meta = std::fs::symlink_metadata(&path).expect("metadata");
        if meta.file_type().is_symlink() {
            let target = std::fs::read_link(&path).expect("link");
            out.insert(rel, target.to_string_lossy().as_bytes().to_vec());
        } else if meta.is_dir() {
            out.insert(rel.clone(), b"<dir>".to_vec());
            walk(root, &path, out);
        } else {
            out.insert(rel, std::fs::read(&path).expect("read file"));
        }
    }
}

/// A copy of the reference binary with the project's `assignments/` beside it, in a new
/// temporary folder that every user can read: the tests' stand-in for a student's correct
/// program, which runs it with `NPAR_HOME` set to the copy's folder. A graded run sees only
/// what its command names (the sandbox never mounts the project's `target/`), so such a
/// program is handed the copy's path.
pub fn reference_copy() -> (tempfile::TempDir, PathBuf) {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("temporary folder");
    copy_tree(
        &project_root().join("assignments"),
        &dir.path().join("assignments"),
    );
    let binary = dir.path().join("npar-ref");
    std::fs::copy(bin("npar-ref"), &binary).expect("copy npar-ref");
    let status = Command::new("chmod")
        .args(["-R", "a+rX"])
        .arg(dir.path())
        .status()
        .expect("chmod runs");
    assert!(status.success());
    std::fs::set_permissions(&binary, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    (dir, binary)
}

/// Live processes (not zombies) whose command line holds `marker`.
pub fn processes_with(marker: &str) -> Vec<u32> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").expect("/proc").flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let cmdline = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let stat = std::fs::read_to_string(entry.path().join("stat")).unwrap_or_default();
        let zombie = stat
            .rsplit_once(')')
            .is_some_and(|(_, rest)| rest.trim_start().starts_with(['Z', 'X']));
        if !zombie && String::from_utf8_lossy(&cmdline).contains(marker) {
            found.push(pid);
        }
    }
    found
}

/// Whether bubblewrap can sandbox a run on this machine (what `npar-grade`'s sandbox needs).
/// Without it, tests of what only the sandbox guarantees are skipped with a message, except
/// under CI (`$CI` set), where `.ci/run` installs it and its absence fails them.
pub fn bubblewrap_ready() -> bool {
    let ready = Command::new("bwrap")
        .args([
            "--unshare-all",
            "--die-with-parent",
            "--ro-bind",
            "/",
            "/",
            "true",
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ready {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have a working bubblewrap (.ci/run installs it)"
        );
        eprintln!(
            "skipped: bubblewrap (bwrap) cannot make namespaces here; apt-get install bubblewrap"
        );
    }
    ready
}
