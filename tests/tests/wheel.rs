//! The Python wheel (`wheel/pyproject.toml`, maturin `bindings = "bin"`): built with maturin,
//! installed with pip into a fresh virtualenv, it puts `npar-grade` and `npar-ref` on PATH and
//! the installed grader grades a submission against the course's fixtures; its Python module
//! `npar_toolkit` grades the same folder from a script, as a notebook would.
//!
//! Needs `python3` with maturin (`python3 -m pip install maturin`; `.ci/run` installs it). The
//! build uses the `wheel-test` profile (its own target folder, unoptimised), so it costs one
//! unoptimised compile of the dependencies and never replaces the workspace's binaries: about
//! 2.5 minutes on a fresh clone (2 cores), a fifth of the whole suite. So it is opt-in:
//! `cargo test --workspace --test wheel -- --ignored`, which `.ci/run` runs after the suite.

use npar_tests::{project_root, stdout};
use std::path::Path;
use std::process::{Command, Output};

fn ok(what: &str, out: Output) -> String {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout(&out)
}

fn has_maturin() -> bool {
    Command::new("python3")
        .args(["-m", "maturin", "--version"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs `script` in `sh` with the virtualenv's `bin/` first on PATH, as `activate` does.
fn in_venv(venv: &Path, cwd: &Path, script: &str) -> Output {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut dirs = vec![venv.join("bin")];
    dirs.extend(std::env::split_paths(&path));
    Command::new("sh")
        .args(["-c", script])
        .env("PATH", std::env::join_paths(dirs).unwrap())
        .env("VIRTUAL_ENV", venv)
        .env("NPAR_HOME", project_root())
        .current_dir(cwd)
        .output()
        .expect("run sh")
}

#[test]
#[ignore = "builds the toolkit a second time (2.5 min cold): cargo test --workspace --test wheel -- --ignored (.ci/run runs it)"]
fn pip_installed_wheel_puts_both_binaries_on_path() {
    if !has_maturin() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have maturin (.ci/run installs it with pip)"
        );
        eprintln!("maturin not installed (python3 -m pip install maturin): wheel test not run");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dist = tmp.path().join("dist");
    let root = project_root();
    ok(
        "maturin build",
        Command::new("python3")
            .args([
                "-m",
                "maturin",
                "build",
                "--locked",
                "--profile",
                "wheel-test",
            ])
            .arg("--manifest-path")
            .arg(root.join("wheel/Cargo.toml"))
            .arg("--out")
            .arg(&dist)
            .current_dir(&root)
            .output()
            .expect("run maturin"),
    );
    let wheels: Vec<_> = std::fs::read_dir(&dist)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(wheels.len(), 1, "one wheel: {wheels:?}");
    let name = wheels[0]
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let version = env!("CARGO_PKG_VERSION");
    assert!(
        name.starts_with(&format!("npar_toolkit-{version}-py3-none-")),
        "{name}"
    );

    let venv = tmp.path().join("venv");
    ok(
        "python3 -m venv",
        Command::new("python3")
            .arg("-m")
            .arg("venv")
            .arg(&venv)
            .output()
            .expect("run python3"),
    );
    // --no-index: the wheel has no dependencies, so the install needs no network.
    ok(
        "pip install",
        Command::new(venv.join("bin/python"))
            .args(["-m", "pip", "install", "--quiet", "--no-index"])
            .arg(&wheels[0])
            .output()
            .expect("run pip"),
    );

    let work = tmp.path().join("student");
    std::fs::create_dir(&work).unwrap();
    let found = ok(
        "command -v",
        in_venv(&venv, &work, "command -v npar-grade; command -v npar-ref"),
    );
    let bin = venv.join("bin");
    assert_eq!(
        found.lines().map(Path::new).collect::<Vec<_>>(),
        [bin.join("npar-grade"), bin.join("npar-ref")],
        "both binaries resolve to the virtualenv's"
    );
    assert_eq!(
        ok(
            "npar-grade --version",
            in_venv(&venv, &work, "npar-grade --version")
        ),
        format!("npar-grade {version}\n")
    );
    assert_eq!(
        ok(
            "npar-ref --version",
            in_venv(&venv, &work, "npar-ref --version")
        ),
        format!("npar-ref {version}\n")
    );

    // Outside the project, the installed grader finds the rubrics and fixtures through
    // NPAR_HOME; Assignment 1's canonical outputs, graded as a submission, score full marks.
    let report = ok(
        "npar-grade a1",
        in_venv(
            &venv,
            &work,
            &format!(
                "npar-grade a1 '{}' --format json",
                root.join("fixtures/a1-filters").display()
            ),
        ),
    );
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(report["assignment"], "a1");
    assert!(report["max_score"].as_f64().unwrap() > 0.0);
    assert_eq!(report["score"], report["max_score"], "{report:#}");

    // The notebook self-check: the module grades the same folder to the same score, shows as
    // the HTML report in Jupyter, prints the text report, and a missing folder is an exception.
    let script = format!(
        r#"
import npar_toolkit as npar
r = npar.grade("a1", {folder:?})
assert r["assignment"] == "a1" and r["score"] == r["max_score"] > 0, r["score"]
assert r.percent == 100.0 and r.lost() == []
html = r._repr_html_()
assert html.lstrip().lower().startswith("<!doctype html>") and "a1" in html, html[:200]
npar.check("a1", {folder:?})
try:
    npar.grade("a1", "no-such-folder")
    raise SystemExit("a missing folder did not raise")
except npar.GraderError as e:
    assert "no such folder" in str(e), e
# A module with the handout's functions: the grader runs them through the driver first.
m = npar.grade("a1", python={module:?})
assert 0 < m["score"] < m["max_score"], m["score"]
assert any("a1.imgradient raised ValueError" in c["message"] for c in m["checks"]), m.lost()
try:
    npar.grade("a1", {folder:?}, python={module:?})
    raise SystemExit("a folder and a module did not raise")
except npar.GraderError:
    pass
print("score", r["score"])
"#,
        folder = root.join("fixtures/a1-filters").display().to_string(),
        module = root
            .join("tests/programs/drive/a1.py")
            .display()
            .to_string()
    );
    std::fs::write(work.join("selfcheck.py"), script).unwrap();
    let printed = ok(
        "python selfcheck.py",
        in_venv(&venv, &work, "python selfcheck.py"),
    );
    assert!(printed.contains("a1"), "{printed}");
    // The driver ships in the package: `python -m npar_toolkit.drive`; this fresh virtualenv has
    // no numpy, which the driver names (exit 2) instead of a traceback.
    let photo = root.join("fixtures/inputs/camera.png");
    let module = root.join("tests/programs/drive/a1.py");
    let drive = in_venv(
        &venv,
        &work,
        &format!(
            "python -m npar_toolkit.drive a1 '{}' '{}' out/camera",
            module.display(),
            photo.display()
        ),
    );
    let said = String::from_utf8_lossy(&drive.stderr);
    assert_eq!(drive.status.code(), Some(2), "{said}");
    assert!(said.contains("needs numpy and Pillow"), "{said}");
    assert!(
        printed.ends_with(&format!("score {}\n", report["score"])),
        "{printed}"
    );
}
