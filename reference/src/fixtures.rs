//! The fixture pipeline: regenerates every assignment's canonical outputs and handed-out
//! intermediates from the photos, driven by `assignments/*/assignment.toml`, and proves that
//! regeneration is byte-identical (`--check`).
//!
//! Layout (the README's Layout): `fixtures/inputs/<stem>.png` are the photos;
//! `fixtures/<assignment folder>/<stem>/` holds what `npar-ref <assignment> --input
//! fixtures/inputs/<stem>.png --out ...` writes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use image::imageops::FilterType;
use image::DynamicImage;
use ndarray::{Array3, Axis};
use rayon::prelude::*;
use serde::Serialize;

use crate::assignment::{self, Assignment, Manifest, ProjectRoot};
use crate::formats::{json, png, FileError};

/// The course's working size: the longer side, in pixels, of every photo the rubrics were
/// calibrated on (the committed `fixtures/inputs/*.png` and `calibration/photos/*.png` are at
/// most 256 px on their longer side). Size-dependent parameters (A5's 2,000 sites and 40 Lloyd
/// iterations, A2's depth 12, stroke lengths and radii in pixels, ...) and every threshold of the
/// rubrics hold at this size; a larger photo is resized to it before anything else
/// ([`prepare_photo`]).
pub const WORKING_SIZE: u32 = 256;

/// The `--working-size PX` of `npar-ref fixtures` and `npar-grade calibrate`: `Some(PX)`, or
/// `None` for `0` / `full` / `none` (keep every photo at full size).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkingSize(pub Option<u32>);

impl Default for WorkingSize {
    fn default() -> Self {
        Self(Some(WORKING_SIZE))
    }
}

impl std::str::FromStr for WorkingSize {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "0" | "full" | "none" => Ok(Self(None)),
            px => px.parse::<u32>().map(|v| Self(Some(v))).map_err(|_| {
                format!("'{px}' is not a size in pixels: expected e.g. 256, or 0 / full to keep the full size")
            }),
        }
    }
}

impl std::fmt::Display for WorkingSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(px) => write!(f, "{px}"),
            None => f.write_str("full"),
        }
    }
}

/// What a fixture's photo went through, recorded as the top-level `"photo"` object of each of
/// its `params.json` files when the photo is larger than [`WORKING_SIZE`] (resized or, with
/// `--working-size 0`, kept at full size). Sizes are `[width, height]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PhotoRecord {
    /// The photo as given.
    pub original_size: [u32; 2],
    /// The photo the fixtures were made from (`<out>/inputs/<stem>.png`).
    pub working_size: [u32; 2],
    /// Whether it was resized.
    pub resized: bool,
}

impl PhotoRecord {
    /// Whether `params.json` records it: only photos larger than the course's working size,
    /// so that the fixtures of every other photo keep their bytes.
    pub fn recorded(&self) -> bool {
        self.resized || self.original_size[0].max(self.original_size[1]) > WORKING_SIZE
    }
}

/// The size a `width × height` photo is made for fixtures: unchanged when its longer side is at
/// most `working` (or `working` is `None`, full size), otherwise the longer side becomes
/// `working` and the shorter one keeps the aspect ratio, rounded to the nearest pixel (at least
/// 1), as the committed photos were made (451 × 300 → 256 × 170, 640 × 427 → 256 × 171).
pub fn working_dimensions(width: u32, height: u32, working: Option<u32>) -> (u32, u32) {
    let Some(target) = working.filter(|&t| t > 0) else {
        return (width, height);
    };
    let long = width.max(height);
    if long <= target {
        return (width, height);
    }
    let short = |side: u32| {
        ((f64::from(side) * f64::from(target) / f64::from(long)).round() as u32).clamp(1, target)
    };
    if width >= height {
        (target, short(height))
    } else {
        (short(width), target)
    }
}

/// Puts the photo `src` at `dst` at the working size (the one rule of `npar-ref fixtures` and
/// `npar-grade calibrate`): a photo whose longer side is at most `working` is copied byte for
/// byte (nothing is done when `dst` is `src`); a larger one is resized by
/// [`resize_rgb`] and written as an 8-bit PNG (gray when the photo is gray, otherwise RGB;
/// alpha dropped, as every reader of the course drops it). Refuses to resize a photo onto
/// itself, which would lose the original.
pub fn prepare_photo(
    src: &Path,
    dst: &Path,
    working: Option<u32>,
) -> Result<PhotoRecord, FileError> {
    let (width, height) = png::read_dimensions(src)?;
    let (w, h) = working_dimensions(width, height, working);
    let record = PhotoRecord {
        original_size: [width, height],
        working_size: [w, h],
        resized: (w, h) != (width, height),
    };
    if same_file(src, dst) {
        if !record.resized {
            return Ok(record);
        }
        return Err(FileError::new(
            src,
            format!(
                "the photo is {width}×{height}, larger than the working size ({} px on the \
                 longer side), and resizing it to {w}×{h} would overwrite it: make the \
                 fixtures into an --out whose inputs/ folder is not the photos' folder, or keep \
                 the full size with --working-size 0",
                working.unwrap_or(WORKING_SIZE)
            ),
        ));
    }
    if let Some(parent) = dst.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| FileError::new(parent, format!("cannot create folder: {e}")))?;
    }
    if !record.resized {
        std::fs::copy(src, dst).map_err(|e| FileError::new(src, format!("cannot copy: {e}")))?;
        return Ok(record);
    }
    let rgb = png::read_rgb(src)?;
    let small = resize_rgb(&rgb, w, h);
    let gray = rgb
        .outer_iter()
        .all(|row| row.outer_iter().all(|px| px[0] == px[1] && px[1] == px[2]));
    if gray {
        png::write_gray(dst, &small.index_axis(Axis(2), 0).to_owned())?;
    } else {
        png::write_rgb(dst, &small)?;
    }
    Ok(record)
}

/// Resizes an `(H, W, 3)` image with values in [0, 1] to `width × height` with the Lanczos
/// filter (a = 3), widened by the scale factor when shrinking so that every source pixel
/// contributes (no aliasing): the filter the committed fixture photos were made with (Pillow's
/// LANCZOS, `fixtures/inputs/LICENSES.md`), which keeps edges and fine lines sharper than area
/// averaging, and whose weights sum to 1, so flat areas and the mean tone are kept. Overshoot at
/// edges is clamped to [0, 1].
pub fn resize_rgb(rgb: &Array3<f64>, width: u32, height: u32) -> Array3<f64> {
    let (h, w, _) = rgb.dim();
    let data: Vec<f32> = rgb.iter().map(|&v| v as f32).collect();
    // `DynamicImage::resize_exact` rather than the generic `imageops::resize`: it is compiled
    // with the image crate, optimised even in a debug build of this one.
    let buffer = image::Rgb32FImage::from_raw(w as u32, h as u32, data)
        .expect("an (H, W, 3) array has W·H·3 samples");
    let resized = DynamicImage::ImageRgb32F(buffer)
        .resize_exact(width, height, FilterType::Lanczos3)
        .into_rgb32f();
    Array3::from_shape_vec(
        (height as usize, width as usize, 3),
        resized
            .into_raw()
            .into_iter()
            .map(|v| f64::from(v).clamp(0.0, 1.0))
            .collect(),
    )
    .expect("the resized buffer has width·height·3 samples")
}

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
    /// The longer side photos are resized to when larger ([`WORKING_SIZE`] by default);
    /// `None` keeps every photo at full size.
    pub working_size: Option<u32>,
}

/// One assignment run on one photo.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixtureJob {
    /// The assignment.
    pub assignment: Assignment,
    /// The photo as given (`fixtures/inputs/<stem>.png`, or a private photo); the job runs on
    /// its working-size copy, `<out>/inputs/<stem>.png` for private fixtures ([`generate`]).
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

/// What [`generate`] made.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The jobs, as [`plan`] listed them.
    pub jobs: Vec<FixtureJob>,
    /// Per photo as given (a job's `input`): the working-size photo its jobs ran on and what it
    /// went through.
    pub photos: BTreeMap<PathBuf, (PathBuf, PhotoRecord)>,
}

/// Runs every job of [`plan`] in parallel, calling `progress(job)` as each finishes.
/// First each photo is put at the working size ([`prepare_photo`]): private photos into
/// `<out>/inputs/`, the project's own ones where they are (which must then be at most the
/// working size already). Each job then empties its output folder so that stale files cannot
/// survive, and runs on that photo ([`make_fixture`]).
pub fn generate(
    root: &ProjectRoot,
    opts: &FixtureOptions,
    progress: &(dyn Fn(&FixtureJob) + Sync),
) -> Result<Generated, FileError> {
    let jobs = plan(root, opts)?;
    let photos = prepare_inputs(opts, &jobs)?;
    jobs.par_iter().try_for_each(|job| {
        if job.out.exists() {
            std::fs::remove_dir_all(&job.out)
                .map_err(|e| FileError::new(&job.out, format!("cannot clear old fixtures: {e}")))?;
        }
        let manifest = Manifest::load(root, job.assignment)?;
        let (photo, record) = &photos[&job.input];
        make_fixture(
            job.assignment,
            photo,
            record,
            &job.out,
            &manifest.parameters,
        )?;
        progress(job);
        Ok(())
    })?;
    Ok(Generated { jobs, photos })
}

/// Runs `assignment`'s reference on the working-size photo `photo` into `out`
/// ([`assignment::run`]) and, when `record` says the original was larger than the working
/// size, adds it to `out/params.json` as the top-level `"photo"` object (after
/// `"parameters"`). Shared by `npar-ref fixtures` and `npar-grade calibrate`.
pub fn make_fixture(
    assignment: Assignment,
    photo: &Path,
    record: &PhotoRecord,
    out: &Path,
    parameters: &toml::Table,
) -> Result<(), FileError> {
    assignment::run(assignment, photo, out, parameters)?;
    if record.recorded() {
        json::append_field(&out.join("params.json"), "npar-params", "photo", record)?;
    }
    Ok(())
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
    let Generated { jobs, photos } = generate(root, &fresh_opts, progress)?;
    let mut differences = Vec::new();
    if opts.inputs.is_some() {
        // Private fixtures: the working-size photos are part of them.
        for input in photos.keys() {
            let name = input.file_name().unwrap_or_default();
            let rel = Path::new("inputs").join(name);
            let committed = opts.out.join(&rel);
            if !committed.is_file() {
                differences.push(Difference::Missing(rel));
                continue;
            }
            let read =
                |p: PathBuf| std::fs::read(&p).map_err(|e| FileError::new(&p, e.to_string()));
            if read(scratch.path().join(&rel))? != read(committed)? {
                differences.push(Difference::Changed(rel));
            }
        }
    }
    let mut folders = BTreeSet::new();
    for job in &jobs {
        let rel = job
            .out
            .strip_prefix(scratch.path())
            .unwrap_or(&job.out)
            .to_path_buf();
        folders.insert(rel);
    }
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

/// Puts every photo of `jobs` at the working size ([`prepare_photo`]) and returns, per photo as
/// given, the photo the jobs run on and its record. Private fixtures keep their photos beside
/// them (`<out>/inputs/`, at the working size), as the public ones do, so that the grader,
/// `npar-grade --run` and `--python` find every input under the fixtures folder they are given
/// and hand students exactly the photo that was graded. The project's own photos
/// (`fixtures/inputs/`) stay where they are.
fn prepare_inputs(
    opts: &FixtureOptions,
    jobs: &[FixtureJob],
) -> Result<BTreeMap<PathBuf, (PathBuf, PhotoRecord)>, FileError> {
    let inputs: BTreeSet<&PathBuf> = jobs.iter().map(|j| &j.input).collect();
    let target = opts.out.join("inputs");
    let mut prepared = BTreeMap::new();
    for input in inputs {
        let photo = match &opts.inputs {
            Some(_) => target.join(input.file_name().unwrap_or_default()),
            None => input.clone(),
        };
        let record = prepare_photo(input, &photo, opts.working_size)?;
        prepared.insert(input.clone(), (photo, record));
    }
    Ok(prepared)
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn working_dimensions_keep_the_aspect_ratio() {
        let ws = Some(WORKING_SIZE);
        // The committed photos' originals give the committed sizes (fixtures/inputs/LICENSES.md).
        assert_eq!(working_dimensions(451, 300, ws), (256, 170));
        assert_eq!(working_dimensions(600, 400, ws), (256, 171));
        assert_eq!(working_dimensions(640, 427, ws), (256, 171));
        assert_eq!(working_dimensions(512, 512, ws), (256, 256));
        assert_eq!(working_dimensions(900, 1200, ws), (192, 256));
        assert_eq!(working_dimensions(4000, 3, ws), (256, 1));
        // At most the working size, or full size asked for: unchanged.
        assert_eq!(working_dimensions(256, 171, ws), (256, 171));
        assert_eq!(working_dimensions(48, 256, ws), (48, 256));
        assert_eq!(working_dimensions(1200, 900, None), (1200, 900));
        assert_eq!(working_dimensions(1200, 900, Some(0)), (1200, 900));
    }

    /// A `w × h` RGB (or gray) photo with edges and a gradient.
    fn photo(w: usize, h: usize, gray: bool) -> Array3<f64> {
        Array3::from_shape_fn((h, w, 3), |(r, c, k)| {
            let base = if (r / 40 + c / 40) % 2 == 0 { 0.2 } else { 0.8 };
            let v = base + 0.15 * (c as f64 / w as f64);
            if gray {
                v
            } else {
                (v + 0.1 * k as f64).min(1.0)
            }
        })
    }

    #[test]
    fn small_photos_are_copied_and_large_ones_resized() {
        let dir = tempfile::tempdir().unwrap();
        let d = |n: &str| dir.path().join(n);
        png::write_rgb(&d("small.png"), &photo(256, 171, false)).unwrap();
        let record = prepare_photo(&d("small.png"), &d("out/small.png"), Some(256)).unwrap();
        assert!(!record.resized && !record.recorded());
        assert_eq!(
            std::fs::read(d("small.png")).unwrap(),
            std::fs::read(d("out/small.png")).unwrap()
        );
        // Onto itself: nothing to do.
        prepare_photo(&d("small.png"), &d("small.png"), Some(256)).unwrap();

        png::write_rgb(&d("big.png"), &photo(600, 400, false)).unwrap();
        let record = prepare_photo(&d("big.png"), &d("out/big.png"), Some(256)).unwrap();
        assert_eq!(
            record,
            PhotoRecord {
                original_size: [600, 400],
                working_size: [256, 171],
                resized: true
            }
        );
        assert!(record.recorded());
        let small = png::read_rgb(&d("out/big.png")).unwrap();
        assert_eq!(small.dim(), (171, 256, 3));
        // The mean tone is kept.
        let (before, after) = (
            photo(600, 400, false).mean().unwrap(),
            small.mean().unwrap(),
        );
        assert!((before - after).abs() < 0.01, "{before} {after}");
        // Full size asked for: copied, and still recorded (larger than the course's size).
        let kept = prepare_photo(&d("big.png"), &d("full/big.png"), None).unwrap();
        assert!(!kept.resized && kept.recorded());
        // Resizing a photo onto itself would lose it.
        let err = prepare_photo(&d("big.png"), &d("big.png"), Some(256)).unwrap_err();
        assert!(err.problem.contains("would overwrite"), "{}", err.problem);

        // A gray photo stays gray.
        png::write_gray(
            &d("gray.png"),
            &photo(300, 500, true).index_axis(Axis(2), 0).to_owned(),
        )
        .unwrap();
        prepare_photo(&d("gray.png"), &d("out/gray.png"), Some(256)).unwrap();
        let bytes = std::fs::read(d("out/gray.png")).unwrap();
        assert_eq!(bytes[25], 0, "PNG colour type 0 (gray)");
        assert_eq!(
            png::read_dimensions(&d("out/gray.png")).unwrap(),
            (154, 256)
        );
    }
}
