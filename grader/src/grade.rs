//! The grading engine: for every fixture input of an assignment, runs every rubric check on
//! the submitted file against the fixture, scores it, and collects a [`Report`].
//!
//! A bad submission never stops grading: each check that cannot read its file is an `error`
//! scoring 0 and the others still run. Only problems of the grader's own (a malformed rubric,
//! missing fixtures) are a [`GradeError`].

use std::any::Any;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::rc::{Rc, Weak};

use npar_ref::assignment::{Assignment, ProjectRoot};
use npar_ref::formats::{png, FileError};

use rayon::prelude::*;

use crate::checks::{self, Files, Measurement};
use crate::driver::{self, Record, Stop};
use crate::report::{CheckResult, Report, Status};
use crate::rubric::{credit, CheckSpec, FileKind, FileSpec, Rubric};
use crate::submission::{self, Folder, Loaded, MISSING};

/// The grader itself could not run (exit status 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct GradeError(pub String);

impl From<FileError> for GradeError {
    fn from(e: FileError) -> Self {
        GradeError(e.to_string())
    }
}

/// Where the rubric and fixtures come from.
#[derive(Debug, Clone)]
pub struct GradeContext {
    /// The project (for `assignments/<folder>/assignment.toml`).
    pub root: ProjectRoot,
    /// The fixtures folder (`fixtures/` by default, or an instructor's private one).
    pub fixtures: PathBuf,
}

/// Grades the submission folder `submission` (one subfolder per fixture input) for
/// `assignment`. Check ids are `<input>/<check id>`; `prefix` (e.g. `a1/`) is put before ids
/// and file names when several assignments are graded together.
pub fn grade(
    ctx: &GradeContext,
    assignment: Assignment,
    submission: &Path,
    prefix: &str,
) -> Result<Report, GradeError> {
    let rubric = Rubric::load(&ctx.root.manifest_path(assignment))?;
    grade_with(
        ctx,
        assignment,
        &rubric,
        submission,
        prefix,
        &BTreeMap::new(),
    )
}

/// [`grade`] with a rubric already read (`--run` reads it before the student's program runs)
/// and, by input stem, how the Python driver's run of that photo was stopped at its time
/// limit (`stops`, for the files it did not write).
pub fn grade_with(
    ctx: &GradeContext,
    assignment: Assignment,
    rubric: &Rubric,
    submission: &Path,
    prefix: &str,
    stops: &BTreeMap<String, Stop>,
) -> Result<Report, GradeError> {
    let fixture_dir = ctx.fixtures.join(assignment.folder());
    let inputs = fixture_inputs(&fixture_dir)?;
    let folder = Folder::submission(submission);
    // Inputs are independent: graded in parallel, collected in input order.
    let per_input: Vec<Vec<CheckResult>> = inputs
        .par_iter()
        .map(|stem| {
            let photo = ctx.fixtures.join("inputs").join(format!("{stem}.png"));
            let input =
                png::read_gray(&photo).map_err(|e| GradeError(format!("fixture input: {e}")))?;
            let (height, width) = input.dim();
            let expected_dir = Folder::new(&fixture_dir.join(stem))?;
            let record = folder.as_ref().ok().and_then(|f| {
                let rel = Path::new(stem).join(driver::RECORD);
                f.open_file(&rel, &rel).ok().and_then(|p| Record::read(&p))
            });
            let mut grader = InputGrader {
                rubric,
                stem,
                prefix,
                height,
                width,
                input: Rc::new(Loaded::Image(input)),
                photo,
                input_rgb: None,
                submission: folder.as_ref().ok(),
                submission_error: folder.as_ref().err(),
                expected_dir,
                submitted: HashMap::new(),
                expected: HashMap::new(),
                canonical: HashMap::new(),
                derived: HashMap::new(),
                canonical_derived: HashMap::new(),
                record,
                stop: stops.get(stem.as_str()),
            };
            Ok(rubric.checks.iter().map(|spec| grader.run(spec)).collect())
        })
        .collect::<Result<_, GradeError>>()?;
    let checks = per_input.into_iter().flatten().collect();
    let mut report = Report::new(assignment.id(), checks);
    report.group_errors();
    Ok(report)
}

/// The input stems the fixtures hold for one assignment: its subfolders, sorted.
pub fn fixture_inputs(fixture_dir: &Path) -> Result<Vec<String>, GradeError> {
    let entries = std::fs::read_dir(fixture_dir).map_err(|e| {
        GradeError(format!(
            "{}: cannot read the fixtures: {e}",
            fixture_dir.display()
        ))
    })?;
    let mut stems: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    if stems.is_empty() {
        return Err(GradeError(format!(
            "{}: no fixture inputs (run npar-ref fixtures)",
            fixture_dir.display()
        )));
    }
    Ok(stems)
}

struct InputGrader<'a> {
    rubric: &'a Rubric,
    stem: &'a str,
    prefix: &'a str,
    height: usize,
    width: usize,
    input: Rc<Loaded>,
    photo: PathBuf,
    input_rgb: Option<Rc<Loaded>>,
    submission: Option<&'a Folder>,
    submission_error: Option<&'a FileError>,
    expected_dir: Folder,
    submitted: HashMap<String, Kept>,
    expected: HashMap<String, Kept>,
    /// The fixture's files read as if they were a submission (declared shapes checked), for
    /// the reference's own value of a check whose thresholds depend on it.
    canonical: HashMap<String, Kept>,
    /// What checks derived from the submitted files and kept ([`Files::derived`]).
    derived: HashMap<String, Rc<dyn Any>>,
    /// The same for the canonical files.
    canonical_derived: HashMap<String, Rc<dyn Any>>,
    /// What the Python driver recorded for this photo (`npar-grade --python`), if it ran.
    record: Option<Record>,
    /// How the driver's run of this photo was stopped at its time limit, if it was.
    stop: Option<&'a Stop>,
}

/// Files whose contents take more memory than this (a photo-sized array or image, a stroke
/// list's JSON document) are kept only while a check holds them.
const LARGE_FILE_BYTES: u64 = 1 << 20;

/// A file read for one input. A small file (at most [`LARGE_FILE_BYTES`] in memory) and every
/// file that could not be read are kept for the input's later checks; a large one is kept only
/// while a check holds it and read again when a later check asks, so that grading holds the
/// files of one check at a time, not every file of the input: its memory is bounded by the
/// photo, not by the number of files the rubric names. What checks derive from a file and
/// keep ([`Files::derived`], e.g. a parsed stroke list) is kept instead.
enum Kept {
    Held(Result<Rc<Loaded>, FileError>),
    WhileUsed {
        file: Weak<Loaded>,
        /// Whether the file was read as a gray PNG ([`Loaded::Image`]), for
        /// [`Files::submitted_colour`] once the file itself is gone.
        gray_png: bool,
    },
}

/// Roughly what `loaded` takes in memory; a JSON document about 16 times its size on disk
/// (`bytes`).
fn memory(loaded: &Loaded, bytes: u64) -> u64 {
    let values = match loaded {
        Loaded::Array { data, .. } => data.len(),
        Loaded::Image(img) => img.len(),
        Loaded::Rgb(img) => img.len(),
        Loaded::Json(_) => return bytes.saturating_mul(16),
        Loaded::Strokes(strokes) => return strokes.memory(),
    };
    (values as u64).saturating_mul(8)
}

/// The file `name` of `cache`, read by `load` (the loaded file and its size on disk) unless
/// it is kept.
fn cached(
    cache: &mut HashMap<String, Kept>,
    name: &str,
    load: impl FnOnce() -> Result<(Loaded, u64), FileError>,
) -> Result<Rc<Loaded>, FileError> {
    match cache.get(name) {
        Some(Kept::Held(kept)) => return kept.clone(),
        Some(Kept::WhileUsed { file, .. }) => {
            if let Some(kept) = file.upgrade() {
                return Ok(kept);
            }
        }
        None => {}
    }
    let loaded = load().map(|(l, bytes)| (Rc::new(l), bytes));
    let kept = match &loaded {
        Ok((l, bytes)) if memory(l, *bytes) > LARGE_FILE_BYTES => Kept::WhileUsed {
            file: Rc::downgrade(l),
            gray_png: matches!(**l, Loaded::Image(_)),
        },
        _ => Kept::Held(
            loaded
                .as_ref()
                .map(|(l, _)| l.clone())
                .map_err(Clone::clone),
        ),
    };
    cache.insert(name.to_string(), kept);
    loaded.map(|(l, _)| l)
}

/// A loaded file with its size on disk, for [`cached`].
fn sized(path: &Path, loaded: Result<Loaded, FileError>) -> Result<(Loaded, u64), FileError> {
    let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
    loaded.map(|l| (l, bytes))
}

/// The file of `cache` that was read without error, if it is still in memory.
fn live(cache: &HashMap<String, Kept>, name: &str) -> Option<Rc<Loaded>> {
    match cache.get(name)? {
        Kept::Held(kept) => kept.as_ref().ok().cloned(),
        Kept::WhileUsed { file, .. } => file.upgrade(),
    }
}

/// Whether the file of `cache` was read without error as a gray PNG, kept or not.
fn read_as_gray_png(cache: &HashMap<String, Kept>, name: &str) -> bool {
    match cache.get(name) {
        Some(Kept::Held(Ok(l))) => matches!(**l, Loaded::Image(_)),
        Some(Kept::WhileUsed { gray_png, .. }) => *gray_png,
        _ => false,
    }
}

impl InputGrader<'_> {
    fn run(&mut self, spec: &CheckSpec) -> CheckResult {
        let shown = format!("{}{}/{}", self.prefix, self.stem, spec.file);
        let mut result = CheckResult {
            id: format!("{}{}/{}", self.prefix, self.stem, spec.id),
            name: format!("{} ({})", spec.name, self.stem),
            file: Some(shown),
            status: Status::Error,
            score: 0.0,
            max_score: spec.points,
            value: None,
            threshold: Some(spec.threshold),
            message: String::new(),
            visibility: spec.visibility,
            artifacts: Vec::new(),
            images: None,
        };
        // A file the driver wrote in place of a failed function's value: the files computed
        // from it are graded, its own checks are not.
        if let Some(blame) = self
            .record
            .as_ref()
            .and_then(|r| r.stand_in(&self.rubric.id, &spec.file))
        {
            result.message = format!(
                "{}: {}",
                blame.shown(&format!("{}{}/", self.prefix, self.stem)),
                blame.problem
            );
            return result;
        }
        let (spec, neutral) = match self.resolve(spec) {
            Ok(resolved) => resolved,
            Err(message) => {
                result.message = message;
                return result;
            }
        };
        result.threshold = Some(spec.threshold);
        match checks::measure(&spec, self) {
            // On a neutral photo a file that reads but cannot be measured costs nothing; one
            // that cannot be read is still an error.
            Err(message) if neutral.is_some() && self.submitted(&spec.file).is_ok() => {
                result.status = Status::Passed;
                result.score = spec.points;
                result.message = format!(
                    "{} Your file cannot be measured here either: {message}",
                    neutral.unwrap_or_default()
                );
            }
            Err(message) => result.message = message,
            Ok(Measurement {
                value,
                summary,
                images,
            }) => {
                let fraction = match neutral {
                    Some(_) => 1.0,
                    None => credit(value, &spec.threshold),
                };
                result.value = Some(value);
                result.score = round_points(spec.points * fraction);
                result.status = match fraction {
                    f if f >= 1.0 => Status::Passed,
                    f if f <= 0.0 => Status::Failed,
                    _ => Status::Partial,
                };
                result.message = match neutral {
                    Some(why) => format!("{why} {summary}"),
                    None => summary,
                };
                if result.status != Status::Passed {
                    if let Some(hint) = &spec.hint {
                        result.message.push_str(&format!(" Hint: {hint}"));
                    }
                    result.images =
                        images.map(|i| Box::new(i.fitted(crate::report::MAX_PICTURE_SIDE)));
                }
            }
        }
        // A check blocked by a file the driver did not write reads that file's cause alone,
        // the same words on every check of the cause (one report row).
        let blamed = result.status == Status::Error && driver::blamed(&result.message);
        let note = match &self.record {
            Some(r) if !blamed => r.note(&spec.file),
            _ => None,
        };
        if let Some(note) = note {
            let own = result.message.trim_end();
            let stop = if own.is_empty() || own.ends_with(['.', ')', '?', '!']) {
                ""
            } else {
                "."
            };
            // Quoted as the driver's words: the record is written in the student's process.
            result.message = format!("{own}{stop} The driver noted (npar_driver.json): \"{note}\"")
                .trim()
                .to_string();
        }
        result
    }

    /// The check with this input's thresholds, and the reason it is neutral on this input if
    /// it is. A rubric whose thresholds depend on the reference measures the check on the
    /// fixture's own files first.
    fn resolve(&mut self, spec: &CheckSpec) -> Result<(CheckSpec, Option<String>), String> {
        let mut spec = spec.clone();
        if !spec.bounds.needs_reference() {
            return Ok((spec, None));
        }
        let higher = spec.metric.higher_is_better();
        let reference = match checks::measure(&spec, &mut Canonical(self)) {
            Ok(m) => m.value,
            // A check that may be neutral and cannot even be measured on the canonical files
            // (a photo without edges for a check of strokes at edges) is neutral there.
            Err(e) if spec.bounds.neutral_unless_reference.is_some() => {
                let why = format!(
                    "{} the reference's own files cannot be measured for this check here ({}), so this photo cannot tell right from wrong.",
                    crate::report::NEUTRAL,
                    e.trim_end_matches('.')
                );
                return Ok((spec, Some(why)));
            }
            Err(e) => {
                return Err(format!(
                    "fixture problem, tell your instructor: the canonical files cannot be measured for this check: {e}"
                ))
            }
        };
        let neutral = (!spec.bounds.discriminates(reference, higher)).then(|| {
            format!(
                "{} the reference itself measures {} here, {} {}, so this photo cannot tell right from wrong for this check.",
                crate::report::NEUTRAL,
                checks::fmt_num(reference),
                if higher { "below" } else { "above" },
                checks::fmt_num(spec.bounds.neutral_unless_reference.unwrap_or(reference)),
            )
        });
        spec.threshold = match spec.bounds.resolve(reference, higher) {
            Ok(t) => t,
            // A neutral photo needs no thresholds of its own.
            Err(_) if neutral.is_some() => spec.threshold,
            Err(e) => {
                return Err(format!(
                    "rubric problem on this photo, tell your instructor: {e}"
                ))
            }
        };
        Ok((spec, neutral))
    }
}

/// The fixture's canonical files seen as the submission: what the reference scores.
struct Canonical<'g, 'a>(&'g mut InputGrader<'a>);

impl Files for Canonical<'_, '_> {
    fn submitted(&mut self, name: &str) -> Result<Rc<Loaded>, String> {
        let g = &mut *self.0;
        let spec = g
            .rubric
            .file(name)
            .cloned()
            .unwrap_or_else(|| spec_for(name));
        let (dir, height, width) = (&g.expected_dir, g.height, g.width);
        // The same file read as the fixture: one decoded copy when it is what the
        // submission's declaration asks for.
        if let Some(file) = live(&g.expected, name) {
            if submission::conforms(&file, &spec, height, width) {
                return Ok(file);
            }
        }
        cached(&mut g.canonical, name, || {
            let shown = dir.path().join(name);
            let path = dir.open_file(Path::new(name), &shown)?;
            sized(&path, submission::load(&path, &shown, &spec, height, width))
        })
        .map_err(|e| e.to_string())
    }

    fn derived(&mut self, key: &str) -> Option<Rc<dyn Any>> {
        self.0.canonical_derived.get(key).cloned()
    }

    fn keep_derived(&mut self, key: &str, value: Rc<dyn Any>) {
        self.0.canonical_derived.insert(key.to_string(), value);
    }

    fn expected(&mut self, name: &str) -> Result<Rc<Loaded>, String> {
        self.0.expected(name)
    }

    fn input(&mut self) -> Result<Rc<Loaded>, String> {
        self.0.input()
    }

    fn input_rgb(&mut self) -> Result<Rc<Loaded>, String> {
        self.0.input_rgb()
    }
}

impl Files for InputGrader<'_> {
    fn submitted(&mut self, name: &str) -> Result<Rc<Loaded>, String> {
        let shown = PathBuf::from(format!("{}{}/{name}", self.prefix, self.stem));
        let spec = self
            .rubric
            .file(name)
            .cloned()
            .unwrap_or_else(|| spec_for(name));
        let (folder, stem, height, width) = (self.submission, self.stem, self.height, self.width);
        let error = self.submission_error.cloned();
        let (record, assignment, stop) = (self.record.as_ref(), self.rubric.id.as_str(), self.stop);
        let folder_shown = format!("{}{}/", self.prefix, self.stem);
        cached(&mut self.submitted, name, || {
                let folder = folder.ok_or_else(|| {
                    error.unwrap_or_else(|| FileError::new(&shown, "no submission folder"))
                })?;
                if !folder.path().join(stem).is_dir() {
                    return Err(FileError::new(
                        &shown,
                        format!("missing: the submission has no folder {stem}/ (one folder per fixture input, named by the photo's stem)"),
                    ));
                }
                // A file the driver did not write: why, in the same words for every file of
                // the cause (one report row).
                let path = folder
                    .open_file(&Path::new(stem).join(name), &shown)
                    .map_err(|e| match record.and_then(|r| r.blame(assignment, name, stop)) {
                        Some(why) if e.problem.starts_with(MISSING) => {
                            FileError::new(why.shown(&folder_shown), why.problem)
                        }
                        _ => e,
                    })?;
                // A file the driver wrote that does not read as the handout asks: the function
                // whose value it is, beside the file.
                let by = record.and_then(|r| r.files.get(name)?.by.as_deref());
                sized(
                    &path,
                    submission::load(&path, &shown, &spec, height, width).map_err(|e| match by {
                        Some(by) => FileError::new(
                            format!("{} (written from {assignment}.{by}'s value)", e.path.display()),
                            e.problem,
                        ),
                        None => e,
                    }),
                )
            })
            .map_err(|e| e.to_string())
    }

    fn expected(&mut self, name: &str) -> Result<Rc<Loaded>, String> {
        // Read as the canonical submission, it passed the stricter declaration.
        if let Some(file) = live(&self.canonical, name) {
            return Ok(file);
        }
        let spec = self
            .rubric
            .file(name)
            .cloned()
            .unwrap_or_else(|| spec_for(name));
        let (dir, height, width) = (&self.expected_dir, self.height, self.width);
        let shown = dir.path().join(name);
        cached(&mut self.expected, name, || {
            let path = dir.open_file(Path::new(name), &shown)?;
            let loaded = submission::load(
                &path,
                &shown,
                &FileSpec {
                    shape: None,
                    dtypes: Vec::new(),
                    ..spec
                },
                height,
                width,
            );
            sized(&path, loaded)
        })
        .map_err(|e| format!("fixture problem, tell your instructor: {e}"))
    }

    fn derived(&mut self, key: &str) -> Option<Rc<dyn Any>> {
        self.derived.get(key).cloned()
    }

    fn keep_derived(&mut self, key: &str, value: Rc<dyn Any>) {
        self.derived.insert(key.to_string(), value);
    }

    fn input(&mut self) -> Result<Rc<Loaded>, String> {
        Ok(self.input.clone())
    }

    fn submitted_colour(&mut self, name: &str) -> Option<ndarray::Array3<f64>> {
        // Only a file that passed the gray read, and so its size limits.
        if !read_as_gray_png(&self.submitted, name) {
            return None;
        }
        let shown = PathBuf::from(format!("{}{}/{name}", self.prefix, self.stem));
        let path = self
            .submission?
            .open_file(&Path::new(self.stem).join(name), &shown)
            .ok()?;
        png::read_rgb(&path).ok()
    }

    fn expected_colour(&mut self, name: &str) -> Option<ndarray::Array3<f64>> {
        if !read_as_gray_png(&self.expected, name) {
            return None;
        }
        let shown = self.expected_dir.path().join(name);
        let path = self.expected_dir.open_file(Path::new(name), &shown).ok()?;
        png::read_rgb(&path).ok()
    }

    fn input_rgb(&mut self) -> Result<Rc<Loaded>, String> {
        if let Some(rgb) = &self.input_rgb {
            return Ok(rgb.clone());
        }
        let rgb = png::read_rgb(&self.photo)
            .map(|img| Rc::new(Loaded::Rgb(img)))
            .map_err(|e| format!("fixture problem, tell your instructor: {e}"))?;
        self.input_rgb = Some(rgb.clone());
        Ok(rgb)
    }
}

/// A declaration for a fixture-only file, from its extension.
fn spec_for(name: &str) -> FileSpec {
    let kind = match Path::new(name).extension().and_then(|e| e.to_str()) {
        Some("png") => FileKind::Png,
        Some("json") => FileKind::Json,
        _ => FileKind::Npy,
    };
    FileSpec {
        name: name.to_string(),
        kind,
        dtypes: Vec::new(),
        shape: None,
        json_format: None,
        json_required: Vec::new(),
    }
}

/// Points rounded to 1e-6 so that reports do not show float noise.
fn round_points(p: f64) -> f64 {
    (p * 1e6).round() / 1e6
}

/// Grades every assignment folder present in a student repository (`a1/` .. `a8/`, the names
/// or the assignment folder names) into one report whose ids and files start with the
/// assignment id (`a1/camera/conv2_full`).
pub fn grade_all(ctx: &GradeContext, repo: &Path) -> Result<Report, GradeError> {
    let mut checks = Vec::new();
    let folders = assignment_folders(repo);
    for (a, dir) in &folders {
        checks.extend(grade(ctx, *a, dir, &format!("{}/", a.id()))?.checks);
    }
    if folders.is_empty() {
        return Err(GradeError(format!(
            "{}: no assignment folders (a1/ .. a8/, or names such as filters/ or a1-filters/)",
            repo.display()
        )));
    }
    Ok(Report::new("all", checks))
}

/// The implemented assignments whose folder a student repository holds (`a1/`, `filters/` or
/// `a1-filters/`, the first present), in course order.
pub fn assignment_folders(repo: &Path) -> Vec<(Assignment, PathBuf)> {
    Assignment::ALL
        .into_iter()
        .filter_map(|a| {
            let candidates = [a.id().to_string(), a.name().to_string(), a.folder()];
            let dir = candidates
                .iter()
                .map(|n| repo.join(n))
                .find(|p| p.is_dir())?;
            Some((a, dir))
        })
        .collect()
}
