//! The student kit (`npar-ref student-kit --out DIR --wheel WHEEL`): the repository students
//! clone or get as a template (a GitHub template repository, a Classroom50 starter). It holds
//! what a student needs and nothing that answers a new photo:
//!
//! | kit path | from the course repository |
//! |---|---|
//! | `README.md` | written here: the two commands (install the grader, self-check a module) |
//! | `assignments/<folder>/README.md` | the handout, its instructor-only passages removed ([`strip_instructor`]) |
//! | `assignments/<folder>/{starter.py, driver.py, assignment.toml}` | as they are |
//! | `fixtures/inputs/<stem>.png`, `LICENSES.md` | the photos the rubrics' `[fixtures] inputs` name |
//! | `fixtures/<folder>/<stem>/` | those photos' fixture folders: handed-out intermediates, `params.json` and the canonical files self-checks compare with |
//! | `.github/workflows/npar-grade.yml` | `integrations/github-actions/.github/workflows/npar-grade.yml` |
//! | `tools/grade.sh` | `integrations/github-actions/grade.sh` |
//! | `tools/<wheel>` | the student wheel, checked by [`check_wheel`] |
//!
//! Never in it: reference sources, the calibration cases and photos, private fixtures (they
//! live outside the repository), `npar-ref`, an instructor build of `npar-grade`. Files are
//! written in a fixed order with fixed modes (0644, `grade.sh` 0755), so the same course
//! repository and wheel give the same kit.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::assignment::{Assignment, Manifest, ProjectRoot};
use crate::formats::FileError;

/// Opens a passage of a handout that the kit leaves out (reference command lines, links to
/// the calibration table); [`CLOSE`] ends it. Both are HTML comments, invisible in the
/// rendered handout.
pub const OPEN: &str = "<!-- instructor -->";

/// Ends a passage opened by [`OPEN`].
pub const CLOSE: &str = "<!-- /instructor -->";

/// The workflow and its grading script, relative to the course repository.
const WORKFLOW: &str = "integrations/github-actions/.github/workflows/npar-grade.yml";
const GRADE_SH: &str = "integrations/github-actions/grade.sh";

/// What [`write_kit`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Kit {
    /// Every file, relative to the kit's folder, in the order written.
    pub files: Vec<PathBuf>,
    /// Their total size in bytes.
    pub bytes: u64,
}

/// `text` without its instructor-only passages: everything from [`OPEN`] to the next
/// [`CLOSE`]. A passage on lines of its own goes with its line break and the blank line after
/// it; an inline one leaves the text around it as it was.
///
/// Errors: an [`OPEN`] without its [`CLOSE`], a [`CLOSE`] without an [`OPEN`], or nested
/// passages.
pub fn strip_instructor(text: &str) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(OPEN) {
        let inner = &rest[start + OPEN.len()..];
        let Some(end) = inner.find(CLOSE) else {
            return Err(format!("{OPEN} without {CLOSE}"));
        };
        if inner[..end].contains(OPEN) {
            return Err(format!("{OPEN} inside another {OPEN} passage"));
        }
        let before = &rest[..start];
        if before.contains(CLOSE) {
            return Err(format!("{CLOSE} without {OPEN}"));
        }
        let mut after = &inner[end + CLOSE.len()..];
        let line_start = before.is_empty() || before.ends_with('\n');
        if line_start && after.starts_with('\n') {
            after = &after[1..];
            if (before.is_empty() || before.ends_with("\n\n")) && after.starts_with('\n') {
                after = &after[1..];
            }
        }
        out.push_str(before);
        rest = after;
    }
    if rest.contains(CLOSE) {
        return Err(format!("{CLOSE} without {OPEN}"));
    }
    out.push_str(rest);
    Ok(out)
}

/// Checks that `wheel` is the student wheel of this version: a file `npar_toolkit-*.whl`
/// whose only program is `npar-grade` (no `npar-ref`), a student build of this version (its
/// `--version` says `npar-grade VERSION (student build)`, as `npar_grade::bundle` checks).
/// Returns the wheel's file name.
///
/// Errors: another file name, not a zip, `npar-ref` in it, no `npar-grade`, or a
/// `npar-grade` that says another version or build, naming what it said.
pub fn check_wheel(wheel: &Path) -> Result<String, FileError> {
    let fail = |problem: String| FileError::new(wheel, problem);
    let name = wheel
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if !(name.starts_with("npar_toolkit-") && name.ends_with(".whl")) {
        return Err(fail(
            "not the student wheel: expected a file npar_toolkit-VERSION-*.whl (maturin build --release -m wheel/Cargo.toml --target-dir target/student writes it to target/student/wheels/)".into(),
        ));
    }
    let file = std::fs::File::open(wheel).map_err(|e| fail(format!("cannot read: {e}")))?;
    let mut zip =
        zip::ZipArchive::new(file).map_err(|e| fail(format!("not a wheel (a zip): {e}")))?;
    let entries: Vec<String> = zip.file_names().map(str::to_owned).collect();
    let is_program = |entry: &str, program: &str| {
        entry.rsplit('/').next() == Some(program) && entry.contains(".data/scripts/")
    };
    if let Some(found) = entries.iter().find(|e| is_program(e, "npar-ref")) {
        return Err(fail(format!(
            "holds {found}: npar-ref writes canonical files for any photo and never goes to students; build the student wheel (maturin build --release -m wheel/Cargo.toml --target-dir target/student)"
        )));
    }
    let Some(grader) = entries.iter().find(|e| is_program(e, "npar-grade")) else {
        return Err(fail("holds no npar-grade program".into()));
    };
    let mut bytes = Vec::new();
    zip.by_name(grader)
        .and_then(|mut entry| entry.read_to_end(&mut bytes).map_err(Into::into))
        .map_err(|e| fail(format!("{grader}: cannot unpack: {e}")))?;
    let scratch = tempfile::tempdir().map_err(|e| fail(format!("no temporary folder: {e}")))?;
    let exe = scratch.path().join("npar-grade");
    write_file(&exe, &bytes, 0o755)?;
    let out = std::process::Command::new(&exe)
        .arg("--version")
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| fail(format!("{grader}: cannot run it: {e}")))?;
    let said = String::from_utf8_lossy(&out.stdout).trim_end().to_string();
    let expected = format!("npar-grade {} (student build)", env!("CARGO_PKG_VERSION"));
    if !out.status.success() || said != expected {
        return Err(fail(format!(
            "{grader} is not the student build of this version: its --version says {said:?}, expected {expected:?}"
        )));
    }
    Ok(name)
}

/// Writes `bytes` to `path` (creating its folder) with the Unix `mode`.
fn write_file(path: &Path, bytes: &[u8], mode: u32) -> Result<(), FileError> {
    use std::os::unix::fs::PermissionsExt;
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| FileError::new(parent, format!("cannot create folder: {e}")))?;
    }
    std::fs::write(path, bytes).map_err(|e| FileError::new(path, format!("cannot write: {e}")))?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(|e| FileError::new(path, format!("cannot set its mode: {e}")))
}

/// Reads a file of the course repository.
fn read(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))
}

/// The regular files of `dir`, sorted by name.
fn files_in(dir: &Path) -> Result<Vec<PathBuf>, FileError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| FileError::new(dir, format!("cannot read folder: {e}")))?
        .filter_map(Result::ok)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.path())
        .collect();
    files.sort();
    Ok(files)
}

/// Every file of the kit but `tools/<wheel>` as (kit path, bytes, mode), in the order
/// written: the student README, per assignment its handout, starter, driver and rubric, the
/// photos and their licences, every fixture folder, the workflow and `grade.sh`.
fn plan(root: &ProjectRoot, wheel_name: &str) -> Result<Vec<(String, Vec<u8>, u32)>, FileError> {
    let mut manifests = Vec::new();
    for a in Assignment::ALL {
        manifests.push((a, Manifest::load(root, a)?));
    }
    let mut files = vec![(
        "README.md".to_string(),
        student_readme(&manifests, wheel_name).into_bytes(),
        0o644,
    )];
    let mut stems: Vec<String> = Vec::new();
    for (a, manifest) in &manifests {
        let folder = a.folder();
        let dir = root.assignments_dir().join(&folder);
        let handout_path = dir.join("README.md");
        let handout = String::from_utf8(read(&handout_path)?)
            .map_err(|_| FileError::new(&handout_path, "not UTF-8 text"))?;
        let handout = strip_instructor(&handout).map_err(|e| FileError::new(&handout_path, e))?;
        files.push((
            format!("assignments/{folder}/README.md"),
            handout.into_bytes(),
            0o644,
        ));
        for name in ["starter.py", "driver.py", "assignment.toml"] {
            files.push((
                format!("assignments/{folder}/{name}"),
                read(&dir.join(name))?,
                0o644,
            ));
        }
        for stem in &manifest.fixtures.inputs {
            if !stems.contains(stem) {
                stems.push(stem.clone());
            }
        }
    }
    stems.sort();
    let fixtures = root.fixtures_dir();
    files.push((
        "fixtures/inputs/LICENSES.md".into(),
        read(&fixtures.join("inputs/LICENSES.md"))?,
        0o644,
    ));
    for stem in &stems {
        files.push((
            format!("fixtures/inputs/{stem}.png"),
            read(&fixtures.join("inputs").join(format!("{stem}.png")))?,
            0o644,
        ));
    }
    for (a, manifest) in &manifests {
        let folder = a.folder();
        for stem in &manifest.fixtures.inputs {
            let dir = fixtures.join(&folder).join(stem);
            let found = files_in(&dir)?;
            if found.is_empty() {
                return Err(FileError::new(
                    &dir,
                    "no fixture files (npar-ref fixtures makes them)",
                ));
            }
            for path in found {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                files.push((
                    format!("fixtures/{folder}/{stem}/{name}"),
                    read(&path)?,
                    0o644,
                ));
            }
        }
    }
    files.push((
        ".github/workflows/npar-grade.yml".into(),
        read(&root.path().join(WORKFLOW))?,
        0o644,
    ));
    files.push((
        "tools/grade.sh".into(),
        read(&root.path().join(GRADE_SH))?,
        0o755,
    ));
    files.push((
        ".gitignore".into(),
        b".venv/\nnpar-reports/\nout/\n__pycache__/\n".to_vec(),
        0o644,
    ));
    Ok(files)
}

/// Writes the student kit of the course repository `root` into `out`, which must not exist
/// or be empty, with the student wheel `wheel` in `tools/` ([`check_wheel`]).
///
/// Errors: `out` holds files; the wheel is not the student wheel; a file of the course
/// repository is missing (a rubric, a handout, a fixture folder of a photo its rubric names,
/// the workflow) or a handout's instructor-only markers are unbalanced; a file cannot be
/// written. Each names the file.
pub fn write_kit(root: &ProjectRoot, wheel: &Path, out: &Path) -> Result<Kit, FileError> {
    if out.exists() {
        let mut entries = std::fs::read_dir(out)
            .map_err(|e| FileError::new(out, format!("cannot read folder: {e}")))?;
        if entries.next().is_some() {
            return Err(FileError::new(
                out,
                "is not empty: the kit is written into a new or empty folder",
            ));
        }
    }
    let wheel_name = check_wheel(wheel)?;
    let mut files = plan(root, &wheel_name)?;
    files.push((format!("tools/{wheel_name}"), read(wheel)?, 0o644));
    let mut kit = Kit {
        files: Vec::with_capacity(files.len()),
        bytes: 0,
    };
    for (name, bytes, mode) in files {
        write_file(&out.join(&name), &bytes, mode)?;
        kit.bytes += bytes.len() as u64;
        kit.files.push(PathBuf::from(name));
    }
    Ok(kit)
}

/// The kit's README: the two commands first, then what is where, how to self-check, and
/// what the grade comes from.
fn student_readme(manifests: &[(Assignment, Manifest)], wheel: &str) -> String {
    let mut table = String::from("| assignment | handout | fixture photos |\n|---|---|---|\n");
    for (a, m) in manifests {
        table.push_str(&format!(
            "| `{}` {} | [`assignments/{folder}/README.md`](assignments/{folder}/README.md) | {} |\n",
            a.id(),
            m.assignment.title,
            m.fixtures
                .inputs
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", "),
            folder = a.folder(),
        ));
    }
    STUDENT_README
        .replace("{wheel}", wheel)
        .replace("{assignments}", table.trim_end())
}

/// The kit's README, with `{wheel}` (the wheel's file name) and `{assignments}` (one row per
/// assignment) filled in by [`student_readme`].
const STUDENT_README: &str = r#"# NPAR course: student kit

What you need for the course's assignments and to check your work before you submit: the
handouts, a starter module per assignment, the rubrics the grader applies, the public fixture
photos with the files a correct solution writes for them, and the grader itself (`npar-grade`,
in the Python wheel in `tools/`). Linux x86-64 (the wheel's platform), Python 3.8 or newer.

## Two commands
From this folder:
```sh
python3 -m venv --system-site-packages .venv && . .venv/bin/activate && pip install tools/{wheel}
npar-grade a1 --python assignments/a1-filters/starter.py
```
The first installs the grader and the Python module `npar_toolkit` into a virtualenv, with
numpy and Pillow (the wheel's dependencies; `--system-site-packages` reuses your system's copies
when it has them). The second runs the handout's functions from the starter module on every
fixture photo and grades the files they write: every function is a stub, so every check says
"not implemented" and the score is 0. Copy the starter (`cp assignments/a1-filters/starter.py
a1.py`), write the functions the handout asks for ("What you write") and run the same command
on your module: `npar-grade a1 --python a1.py`. In a new shell, `. .venv/bin/activate` first.

## The assignments
{assignments}

## What is here
| path | what |
|---|---|
| `assignments/<assignment>/README.md` | the handout: the paper's method, the functions you write, the files and how they are graded |
| `assignments/<assignment>/starter.py` | every function of the handout as a stub raising `NotImplementedError` |
| `assignments/<assignment>/driver.py` | how the grader calls your functions and which file each one's result goes to |
| `assignments/<assignment>/assignment.toml` | the rubric: files, checks, thresholds, points, time limit |
| `fixtures/inputs/` | the public photos (`LICENSES.md`: public domain / CC0) |
| `fixtures/<assignment>/<photo>/` | what you are handed for that photo (`params.json`, intermediates such as `kernel.npy`) and the canonical files your files are compared with |
| `tools/` | the grader's wheel and `grade.sh` (the workflow's grading step) |
| `.github/workflows/npar-grade.yml` | grades your repository on GitHub on every push |

## Self-check
- `npar-grade a1 --python a1.py` runs your module through the assignment's driver on every
  fixture photo under the assignment's time limit and grades the files; a missing or failing
  function is named in the checks of the files it computes, the others are still graded.
- `python -m npar_toolkit.drive a1 a1.py fixtures/inputs/camera.png out/camera` writes the
  files of one photo (with `npar_driver.json`, what each function did), to look at them.
- `npar-grade a1 out/` grades a folder of files written any way you like (one subfolder per
  fixture photo: `out/camera/conv2_full.npy`, ...).
- `--format html --out report.html` writes one page with the pictures (expected, yours, the
  difference) of every check that lost points; `--fail-under 90` exits 1 below 90 %.
- From Python or a notebook: `import npar_toolkit as npar`, then `npar.check("a1",
  python="a1.py")` prints the report and `npar.grade("a1", python="a1.py")` returns it (in
  Jupyter it shows as the HTML report).
- `npar-grade compare mine.png expected.png --metric ssim` compares two images;
  `npar-grade --help` lists every command.

`npar-grade` finds this kit (its `assignments/` and `fixtures/`) from the current folder
upward; from elsewhere, `export NPAR_HOME=/path/to/this/kit`.

## Where your grade comes from
The photos here are public, and so are their canonical files: 100 % here means your functions
reproduce them on these photos. Your course grades your code on photos you have not seen
(Gradescope, PrairieLearn or another grader that runs it), with the same rubrics: code that
is right here is right there, and copied files are worth nothing there.

## On GitHub
A repository made from this kit grades itself on every push: set the repository (or
organisation) variable `NPAR_ASSIGNMENTS` to the assignment folders to grade (`a1`, or
`a1 a2`), each holding one subfolder per fixture photo with your files. The job's summary shows
the points, every check that lost points is annotated, and the reports (HTML with pictures)
are the run's `npar-reports` artifact.
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instructor_passages_are_removed_inline_and_as_blocks() {
        let text = format!(
            "Intro{OPEN} (run `npar-ref`){CLOSE}: rest.\n\n{OPEN}\n## Reference\n`npar-ref`\n{CLOSE}\n\n## Next\nend\n"
        );
        assert_eq!(
            strip_instructor(&text).unwrap(),
            "Intro: rest.\n\n## Next\nend\n"
        );
        let last = format!("text\n\n{OPEN}\n## Reference\nx\n{CLOSE}\n");
        assert_eq!(strip_instructor(&last).unwrap(), "text\n\n");
        assert_eq!(strip_instructor("plain\n").unwrap(), "plain\n");
    }

    #[test]
    fn unbalanced_instructor_markers_are_refused() {
        for bad in [
            format!("a {OPEN} b"),
            format!("a {CLOSE} b"),
            format!("{OPEN} {OPEN} {CLOSE} {CLOSE}"),
            format!("{OPEN} x {CLOSE} {CLOSE}"),
        ] {
            assert!(strip_instructor(&bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn every_handout_strips_to_text_without_reference_tools() {
        let root = ProjectRoot::new(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
        for a in Assignment::ALL {
            let path = root.assignments_dir().join(a.folder()).join("README.md");
            let text = std::fs::read_to_string(&path).unwrap();
            let kit = strip_instructor(&text).unwrap();
            for word in [
                "npar-ref",
                "calibrate",
                "../",
                "reference/src",
                "tests/tests",
            ] {
                assert!(!kit.contains(word), "{}: {word}", path.display());
            }
            assert!(kit.contains("## What you write"), "{}", path.display());
        }
    }

    #[test]
    fn a_wheel_with_npar_ref_or_another_name_is_refused() {
        use std::io::Write;
        let tmp = tempfile::tempdir().unwrap();
        let wrong = tmp.path().join("other-0.1.0.whl");
        std::fs::write(&wrong, b"").unwrap();
        let e = check_wheel(&wrong).unwrap_err();
        assert!(e.problem.contains("npar_toolkit-VERSION-*.whl"), "{e}");

        let wheel = tmp.path().join("npar_toolkit-0.1.0-py3-none-any.whl");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&wheel).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        for name in [
            "npar_toolkit-0.1.0.data/scripts/npar-grade",
            "npar_toolkit-0.1.0.data/scripts/npar-ref",
        ] {
            zip.start_file(name, options).unwrap();
            zip.write_all(b"#!/bin/sh\n").unwrap();
        }
        zip.finish().unwrap();
        let e = check_wheel(&wheel).unwrap_err();
        assert!(
            e.problem
                .contains("holds npar_toolkit-0.1.0.data/scripts/npar-ref: npar-ref writes"),
            "{e}"
        );
    }
}
