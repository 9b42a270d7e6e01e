//! The fixture pipeline: regenerates every assignment's canonical outputs and handed-out
//! intermediates from the photos, driven by `assignments/*/assignment.toml`, and proves that
//! regeneration is byte-identical (`--check`).
//!
//! Layout (the README's Layout): `fixtures/inputs/<stem>.png` are the photos;
//! `fixtures/<assignment folder>/<stem>/` holds what `npar-ref <assignment> --input
//! fixtures/inputs/<stem>.png --out ...` writes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::assignment::{self, Assignment, Manifest, ProjectRoot};
use crate::formats::FileError;

/// What to regenerate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixtureOptions {
    /// Folder of input photos. `None`: the project's `fixtures/inputs/`, using the inputs each
    /// manifest lists. `Some(dir)`: every `*.png` in `dir` (private fixtures), for every
    /// assignment.
    pub inputs: Option<PathBuf>,
    /// Output folder (default: the project's `fixtures/`).
    pub out: PathBuf,
    /// Only this assignment (default: every implemented one).
    pub only: Option<Assignment>,
}

/// One assignment run on one photo.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixtureJob {
    /// The assignment.
    pub assignment: Assignment,
    /// The photo.
    pub input: PathBuf,
    /// `<out>/<assignment folder>/<stem>/`.
    pub out: PathBuf,
}

/// The jobs `generate` runs, in a fixed order. Fails when a manifest is missing or malformed
/// or an input photo is missing.
pub fn plan(root: &ProjectRoot, opts: &FixtureOptions) -> Result<Vec<FixtureJob>, FileError> {
    let assignments: Vec<Assignment> = match opts.only {
        Some(a) => vec![a],
        None => Assignment::ALL.to_vec(),
    };
    let private_inputs = opts.inputs.as_deref().map(list_pngs).transpose()?;
    let mut jobs = Vec::new();
    for a in assignments {
        let manifest = Manifest::load(root, a)?;
        let inputs = match &private_inputs {
            Some(files) => files.clone(),
            None => {
                let dir = root.fixtures_dir().join("inputs");
                manifest
                    .fixtures
                    .inputs
                    .iter()
                    .map(|stem| dir.join(format!("{stem}.png")))
                    .collect()
            }
        };
        for input in inputs {
            if !input.is_file() {
                return Err(FileError::new(&input, "input photo not found"));
            }
            let stem = stem_of(&input)?;
            jobs.push(FixtureJob {
                assignment: a,
                out: opts.out.join(a.folder()).join(stem),
                input,
            });
        }
    }
    Ok(jobs)
}

/// Runs every job of [`plan`] in parallel, calling `progress(job)` as each finishes.
/// Each job first empties its output folder so that stale files cannot survive.
pub fn generate(
    root: &ProjectRoot,
    opts: &FixtureOptions,
    progress: &(dyn Fn(&FixtureJob) + Sync),
) -> Result<Vec<FixtureJob>, FileError> {
    let jobs = plan(root, opts)?;
    copy_private_inputs(opts, &jobs)?;
    jobs.par_iter().try_for_each(|job| {
        if job.out.exists() {
            std::fs::remove_dir_all(&job.out)
                .map_err(|e| FileError::new(&job.out, format!("cannot clear old fixtures: {e}")))?;
        }
        let manifest = Manifest::load(root, job.assignment)?;
        assignment::run(job.assignment, &job.input, &job.out, &manifest.parameters)?;
        progress(job);
        Ok(())
    })?;
    Ok(jobs)
}

/// A file that differs between the committed fixtures and a fresh regeneration.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum Difference {
    /// The bytes differ.
    Changed(PathBuf),
    /// Regeneration makes this file but the fixtures lack it.
    Missing(PathBuf),
    /// The fixtures hold this file but regeneration does not make it.
    Extra(PathBuf),
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Difference::Changed(p) => write!(f, "differs: {}", p.display()),
            Difference::Missing(p) => write!(f, "missing from the fixtures: {}", p.display()),
            Difference::Extra(p) => write!(f, "not made by regeneration: {}", p.display()),
        }
    }
}

/// Regenerates into a temporary folder and compares, file by file, with `opts.out`.
/// Returns every difference (empty when regeneration is byte-identical).
pub fn check(
    root: &ProjectRoot,
    opts: &FixtureOptions,
    progress: &(dyn Fn(&FixtureJob) + Sync),
) -> Result<Vec<Difference>, FileError> {
    let scratch =
        tempfile::tempdir().map_err(|e| FileError::new(std::env::temp_dir(), e.to_string()))?;
    let fresh_opts = FixtureOptions {
        out: scratch.path().to_path_buf(),
        ..opts.clone()
    };
    let jobs = generate(root, &fresh_opts, progress)?;
    let mut folders = BTreeSet::new();
    for job in &jobs {
        let rel = job
            .out
            .strip_prefix(scratch.path())
            .unwrap_or(&job.out)
            .to_path_buf();
        folders.insert(rel);
    }
    let mut differences = Vec::new();
    for rel in folders {
        compare_dirs(
            &scratch.path().join(&rel),
            &opts.out.join(&rel),
            &rel,
            &mut differences,
        )?;
    }
    differences.sort();
    Ok(differences)
}

fn compare_dirs(
    fresh: &Path,
    committed: &Path,
    rel: &Path,
    out: &mut Vec<Difference>,
) -> Result<(), FileError> {
    let fresh_files = list_files(fresh)?;
    let committed_files = if committed.is_dir() {
        list_files(committed)?
    } else {
        BTreeSet::new()
    };
    for name in fresh_files.union(&committed_files) {
        let shown = rel.join(name);
        match (fresh_files.contains(name), committed_files.contains(name)) {
            (true, false) => out.push(Difference::Missing(shown)),
            (false, true) => out.push(Difference::Extra(shown)),
            _ => {
                let read =
                    |p: PathBuf| std::fs::read(&p).map_err(|e| FileError::new(&p, e.to_string()));
                if read(fresh.join(name))? != read(committed.join(name))? {
                    out.push(Difference::Changed(shown));
                }
            }
        }
    }
    Ok(())
}

fn list_files(dir: &Path) -> Result<BTreeSet<String>, FileError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| FileError::new(dir, format!("cannot list folder: {e}")))?;
    let mut names = BTreeSet::new();
    for entry in entries {
        let entry = entry.map_err(|e| FileError::new(dir, e.to_string()))?;
        names.insert(entry.file_name().to_string_lossy().into_owned());
    }
    Ok(names)
}

fn list_pngs(dir: &Path) -> Result<Vec<PathBuf>, FileError> {
    let mut pngs: Vec<PathBuf> = list_files(dir)?
        .into_iter()
        .filter(|n| n.to_ascii_lowercase().ends_with(".png"))
        .map(|n| dir.join(n))
        .collect();
    pngs.sort();
    if pngs.is_empty() {
        return Err(FileError::new(dir, "no .png photos in the inputs folder"));
    }
    Ok(pngs)
}

fn stem_of(path: &Path) -> Result<String, FileError> {
    path.file_stem()
        .and_then(|s| s.to_str())
        .map(str::to_string)
        .ok_or_else(|| FileError::new(path, "input file name is not valid UTF-8"))
}

/// Private fixtures keep their photos beside them (`<out>/inputs/`), as the public ones do, so
/// that the grader finds every input under the fixtures folder it is given.
fn copy_private_inputs(opts: &FixtureOptions, jobs: &[FixtureJob]) -> Result<(), FileError> {
    let Some(dir) = &opts.inputs else {
        return Ok(());
    };
    let target = opts.out.join("inputs");
    if same_dir(dir, &target) {
        return Ok(());
    }
    std::fs::create_dir_all(&target)
        .map_err(|e| FileError::new(&target, format!("cannot create folder: {e}")))?;
    let inputs: BTreeSet<&PathBuf> = jobs.iter().map(|j| &j.input).collect();
    for input in inputs {
        let name = input.file_name().unwrap_or_default();
        std::fs::copy(input, target.join(name))
            .map_err(|e| FileError::new(input, format!("cannot copy: {e}")))?;
    }
    Ok(())
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
