//! The Gradescope autograder bundle (`npar-grade gradescope-bundle A -o autograder.zip`): a
//! zip with `setup.sh` and `run_autograder` at its root, as Gradescope's "Autograder
//! Specifications" ask (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>), plus
//! the grader binary (`bin/npar-grade`) and the part of the project it reads
//! (`project/assignments/<folder>/assignment.toml` of every assignment, to name another
//! assignment's files, `project/fixtures/<folder>/`, the fixture photos in
//! `project/fixtures/inputs/`).
//!
//! Two modes ([`BundleMode`]):
//! - **files**: `run_autograder` grades the uploaded files in `/autograder/submission`, the
//!   folder holding the photo folders found even a few levels down ([`crate::locate`]);
//! - **program** (`--run CMD`): `run_autograder` runs the uploaded program once per bundled
//!   photo under the limits (`npar-grade A --run CMD --submission /autograder/submission`,
//!   with `{submission}` = the upload's folder holding the command's file, found below a zip's
//!   top folders with `__MACOSX/` skipped) and grades what it wrote; with `--python MODULE.py` the uploaded module's functions are run
//!   through the assignment's driver (`npar-grade A --python`, `setup.sh` installs numpy and
//!   Pillow). With private fixtures the photos are named "hidden photo 1, 2, ..."
//!   in every message (`--hide-inputs`) and their checks get the chosen visibility.
//!
//! Either way it writes `/autograder/results/results.json`, scores scaled to the rubric's
//! points; `$AUTOGRADER_ROOT` replaces `/autograder` (for tests).
//!
//! The bundled binary is always a **student build** of npar-grade (`cargo build --release -p
//! npar-grade --no-default-features`), which has no command that writes canonical files for a
//! photo: a program that calls the bundle's grader gets nothing it could not upload anyway.
//! [`check_student_build`] runs the binary's `--version` and refuses any other. The student
//! build bundles itself; the instructor build is given one (`--grader PATH`). Build it on Linux
//! x86-64 with a C library no newer than the Gradescope image's (Ubuntu 22.04: glibc 2.35),
//! e.g. in that image.

use std::io::Write;
use std::path::{Path, PathBuf};

use npar_ref::assignment::Assignment;
use zip::write::SimpleFileOptions;

use crate::grade::{fixture_inputs, GradeContext, GradeError};
use crate::report::Visibility;

/// What the bundle's `run_autograder` grades.
#[derive(Debug, Clone, PartialEq)]
pub enum BundleMode {
    /// The files the student uploaded (outputs for the bundled, public photos).
    Files,
    /// The program the student uploaded, run on the bundled photos.
    Program {
        /// What to run.
        program: Program,
        /// Wall-clock seconds per photo.
        time_limit: f64,
        /// `Some` when the photos are private: they are named "hidden photo N", and their
        /// checks get this visibility (`None`: the rubric's).
        hidden: Option<Option<Visibility>>,
    },
}

/// The uploaded program of [`BundleMode::Program`].
#[derive(Debug, Clone, PartialEq)]
pub enum Program {
    /// A command line, with `{input}`, `{outdir}` and `{submission}` placeholders.
    Command(String),
    /// The file name of the uploaded Python module holding the handout's functions, run
    /// through the assignment's driver (`npar-grade A --python`).
    Python(String),
}

/// `setup.sh`: Gradescope runs it once when it builds the autograder image. In the two program
/// modes the student's program needs bubblewrap (the sandbox it runs in) and the system
/// interpreter `/usr/bin/python3` (the program runs as the unprivileged user `nobody`) with
/// numpy and Pillow: what is missing is installed from Debian/Ubuntu's packages (`bubblewrap`,
/// `python3-numpy`, `python3-pil`) in one `apt-get install`; pip is the fallback only when the
/// packages did not give the interpreter numpy and Pillow (`python3-pip` installed first if
/// pip is missing), with `--break-system-packages` exactly when the interpreter is externally
/// managed (PEP 668's `EXTERNALLY-MANAGED` marker, Ubuntu 24.04, Debian 12), so no step fails
/// under `set -e` on such an image. Already present, nothing is installed. The
/// bundle's folder is then made root's alone (`chmod -R go-rwx`): where Gradescope's container
/// refuses namespaces (the sandbox's fallback) the program's own uid cannot read it.
fn setup_sh(mode: &BundleMode) -> String {
    let packages = match mode {
        BundleMode::Program { .. } => {
            r#"export DEBIAN_FRONTEND=noninteractive
need=()
command -v bwrap >/dev/null || need+=(bubblewrap)
[ -x /usr/bin/python3 ] || need+=(python3)
/usr/bin/python3 -c 'import numpy' 2>/dev/null || need+=(python3-numpy)
/usr/bin/python3 -c 'import PIL' 2>/dev/null || need+=(python3-pil)
if [ "${#need[@]}" -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
if ! /usr/bin/python3 -c 'import numpy, PIL' 2>/dev/null; then
  # The distribution's packages did not give this interpreter numpy and Pillow: pip, with
  # --break-system-packages only where the interpreter is externally managed (PEP 668: an
  # EXTERNALLY-MANAGED file in its standard library's folder), where pip refuses without it.
  /usr/bin/python3 -m pip --version >/dev/null 2>&1 \
    || apt-get install -y -qq --no-install-recommends python3-pip
  flag=()
  if /usr/bin/python3 -c 'import os, sys, sysconfig; sys.exit(not os.path.isfile(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")))'; then
    flag=(--break-system-packages)
  fi
  /usr/bin/python3 -m pip install --quiet "${flag[@]}" numpy pillow
fi
/usr/bin/python3 -c 'import numpy, PIL'
bwrap --version
# The bundle is root's alone: where the container refuses bubblewrap's namespaces the student's
# program still runs as an unprivileged uid, which then cannot read or run the grader, the
# rubrics' fixtures or anything else in here.
chmod -R go-rwx .
"#
        }
        BundleMode::Files => "",
    };
    format!(
        "#!/usr/bin/env bash\n\
         # Gradescope image set-up for npar-grade: the binary (its student build) is in bin/.\n\
         set -euo pipefail\n\
         cd \"$(dirname \"$0\")\"\n\
         chmod +x bin/npar-grade run_autograder\n\
         {packages}\
         bin/npar-grade --version\n"
    )
}

/// `run_autograder` for one assignment in one mode.
fn run_autograder(assignment: Assignment, mode: &BundleMode) -> String {
    let grade = match mode {
        BundleMode::Files => {
            r#"NPAR_HOME="$source/project" "$source/bin/npar-grade" {id} "$submission" \
  --fixtures "$source/project/fixtures" --format gradescope --out "$results""#
                .to_string()
        }
        BundleMode::Program {
            program,
            time_limit,
            hidden,
        } => {
            let run = match program {
                Program::Command(_) => r#"--run "$(cat "$source/run_command")""#,
                Program::Python(_) => r#"--python "$(cat "$source/run_command")""#,
            };
            let mut extra = String::new();
            if let Some(visibility) = hidden {
                extra.push_str(" --hide-inputs");
                if let Some(v) = visibility {
                    let name = serde_json::to_value(v)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_owned))
                        .unwrap_or_default();
                    extra.push_str(&format!(" --hidden-visibility {name}"));
                }
            }
            format!(
                r#"# {{submission}} is the upload's folder holding the program (found below a zip's top folders,
# __MACOSX/ skipped); a missing program is said in results.json.
NPAR_HOME="$source/project" "$source/bin/npar-grade" {{id}} {run} --submission "$submission" \
  --time-limit {time_limit} --fixtures "$source/project/fixtures" --format gradescope --out "$results"{extra}"#
            )
        }
    };
    let grade = grade.replace("{id}", assignment.id());
    format!(
        r#"#!/usr/bin/env bash
# Gradescope autograder for npar-grade {id} ({name}): grades the submission against the bundled
# fixtures and writes results/results.json. AUTOGRADER_ROOT replaces /autograder (for tests).
set -uo pipefail
root="${{AUTOGRADER_ROOT:-/autograder}}"
source="$root/source"
submission="$root/submission"
results="$root/results/results.json"
mkdir -p "$root/results"
{grade}
status=$?
if [ ! -s "$results" ]; then
  printf '{{"score": 0, "output": "The autograder could not run (exit status %s); tell your instructor."}}\n' \
    "$status" > "$results"
fi
"#,
        id = assignment.id(),
        name = assignment.name(),
    )
}

/// Whether the rubric at `path` goes in the bundle: the graded assignment's always (reading
/// it fails loudly if it is missing), the others' when they exist.
fn a_or_present(path: &Path, assignment: Assignment, ctx: &GradeContext) -> bool {
    path == ctx.root.manifest_path(assignment) || path.is_file()
}

/// Every file of the bundle as (name in the zip, source path), in a fixed order.
fn project_files(
    ctx: &GradeContext,
    assignment: Assignment,
) -> Result<Vec<(String, PathBuf)>, GradeError> {
    let folder = assignment.folder();
    // Every rubric, so that a submission of another assignment's files is named as such.
    let mut files: Vec<(String, PathBuf)> = Assignment::ALL
        .into_iter()
        .map(|a| {
            (
                format!("project/assignments/{}/assignment.toml", a.folder()),
                ctx.root.manifest_path(a),
            )
        })
        .filter(|(_, path)| a_or_present(path, assignment, ctx))
        .collect();
    // The assignment's Python driver, for `--python` (and a student's module graded later).
    let driver = ctx
        .root
        .path()
        .join("assignments")
        .join(&folder)
        .join("driver.py");
    if driver.is_file() {
        files.push((format!("project/assignments/{folder}/driver.py"), driver));
    }
    let fixture_dir = ctx.fixtures.join(&folder);
    for stem in fixture_inputs(&fixture_dir)? {
        files.push((
            format!("project/fixtures/inputs/{stem}.png"),
            ctx.fixtures.join("inputs").join(format!("{stem}.png")),
        ));
        let dir = fixture_dir.join(&stem);
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| GradeError(format!("{}: {e}", dir.display())))?
            .filter_map(Result::ok)
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            files.push((
                format!("project/fixtures/{folder}/{stem}/{name}"),
                dir.join(&name),
            ));
        }
    }
    Ok(files)
}

/// What a student build's `--version` says after the version (`npar-grade 0.1.0 (student
/// build)`); the instructor build says `instructor build`.
pub const STUDENT_BUILD: &str = "student build";

/// Checks that `exe` is a student build of this version of npar-grade: its `--version` prints
/// `npar-grade VERSION (student build)`, so its rubric and report formats are this build's and
/// it has no `calibrate`.
///
/// Errors: `exe` cannot be run, or says another version or build, naming what it said.
pub fn check_student_build(exe: &Path) -> Result<(), GradeError> {
    let expected = format!("npar-grade {} ({STUDENT_BUILD})", env!("CARGO_PKG_VERSION"));
    let out = std::process::Command::new(exe)
        .arg("--version")
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| GradeError(format!("{}: cannot run it: {e}", exe.display())))?;
    let said = String::from_utf8_lossy(&out.stdout);
    let said = said.trim_end();
    if out.status.success() && said == expected {
        return Ok(());
    }
    let said = if said.is_empty() { "nothing" } else { said };
    Err(GradeError(format!(
        "{}: not a student build of npar-grade {}: its --version says {said:?}, expected {expected:?} (build one with `cargo build --release -p npar-grade --no-default-features --target-dir target/student`)",
        exe.display(),
        env!("CARGO_PKG_VERSION"),
    )))
}

/// Writes the Gradescope bundle for `assignment` to `out`: `setup.sh`, `run_autograder` for
/// `mode`, `bin/npar-grade` (a copy of `grader_exe`, which must be a student build:
/// [`check_student_build`]), the rubric and fixtures of `ctx` (the
/// public fixtures or an instructor's private ones) and, for a program, `run_command` (the
/// command line, read by `run_autograder`, so no shell ever parses it). Entries carry a fixed date (1980-01-01)
/// and Unix modes (0755 for the scripts and the binary), so the same inputs give the same zip.
///
/// Errors: `grader_exe` is not a student build, a file cannot be read or the zip cannot be
/// written, naming the file.
pub fn write_gradescope_bundle(
    ctx: &GradeContext,
    assignment: Assignment,
    mode: &BundleMode,
    grader_exe: &Path,
    out: &Path,
) -> Result<(), GradeError> {
    check_student_build(grader_exe)?;
    let read = |path: &Path| {
        std::fs::read(path).map_err(|e| GradeError(format!("{}: cannot read: {e}", path.display())))
    };
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        ("setup.sh".into(), setup_sh(mode).into_bytes(), 0o755),
        (
            "run_autograder".into(),
            run_autograder(assignment, mode).into_bytes(),
            0o755,
        ),
        ("bin/npar-grade".into(), read(grader_exe)?, 0o755),
    ];
    if let BundleMode::Program { program, .. } = mode {
        let (Program::Command(text) | Program::Python(text)) = program;
        entries.push(("run_command".into(), text.clone().into_bytes(), 0o644));
    }
    for (name, path) in project_files(ctx, assignment)? {
        entries.push((name, read(&path)?, 0o644));
    }
    let zip_error = |e: zip::result::ZipError| GradeError(format!("{}: {e}", out.display()));
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, bytes, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(1))
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(mode);
        zip.start_file(name, options).map_err(zip_error)?;
        zip.write_all(&bytes)
            .map_err(|e| GradeError(format!("{}: {e}", out.display())))?;
    }
    let bytes = zip.finish().map_err(zip_error)?.into_inner();
    npar_ref::formats::write_atomic(out, &bytes)?;
    Ok(())
}
