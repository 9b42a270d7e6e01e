//! Grading a whole class (`npar-grade batch ROSTER_DIR`): every student folder of a roster
//! graded in parallel (rayon), one report per student, and a `gradebook.csv` (RFC 4180) with
//! each student's score per assignment and in total.
//!
//! A roster is a folder with one subfolder per student, each laid out like a student repository
//! (`a1/` .. `a8/` or the assignment names at its root, see the README's "A whole class"). Students are taken in
//! byte order of their folder names and every number is formatted the same way each time, so
//! re-running a batch on the same roster writes the same bytes, whatever `--jobs` is.

use std::path::{Path, PathBuf};

use npar_ref::assignment::Assignment;
use rayon::prelude::*;

use crate::driver::PythonModule;
use crate::grade::{assignment_folders, grade_all, GradeContext, GradeError};
use crate::report::{format_score, write_report, Format, Report, WriteOptions};
use crate::rubric::Rubric;
use crate::run::{grade_program, time_limit, CommandTemplate, Limits};

/// The name of the gradebook written beside the reports.
pub const GRADEBOOK: &str = "gradebook.csv";

/// One student's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct StudentGrade {
    /// The student's folder name.
    pub student: String,
    /// The report over every assignment folder found, or `None` when there was none.
    pub report: Option<Report>,
}

impl StudentGrade {
    /// `(score, max_score)` of one assignment in this student's report, from the checks whose
    /// id starts with `<id>/`; `None` when the student has no folder for it.
    pub fn assignment_score(&self, assignment: Assignment) -> Option<(f64, f64)> {
        let prefix = format!("{}/", assignment.id());
        let checks: Vec<_> = self
            .report
            .as_ref()?
            .checks
            .iter()
            .filter(|c| c.id.starts_with(&prefix))
            .collect();
        if checks.is_empty() {
            return None;
        }
        let score = checks.iter().fold(0.0, |s, c| s + c.score);
        let max = checks.iter().fold(0.0, |s, c| s + c.max_score);
        Some((score, max))
    }
}

/// The student folders of `roster`: its subfolders whose names do not start with `.`, sorted
/// by name (byte order).
///
/// Errors: the roster cannot be read, or has no student folder.
pub fn students(roster: &Path) -> Result<Vec<(String, PathBuf)>, GradeError> {
    let entries = std::fs::read_dir(roster)
        .map_err(|e| GradeError(format!("{}: cannot read the roster: {e}", roster.display())))?;
    let mut found: Vec<(String, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
        .filter(|(name, _)| !name.starts_with('.'))
        .collect();
    found.sort();
    if found.is_empty() {
        return Err(GradeError(format!(
            "{}: no student folders (one folder per student, each holding a1/ .. a8/)",
            roster.display()
        )));
    }
    Ok(found)
}

/// Grades every student of `roster` ([`students`]) with [`grade_all`] on `jobs` threads
/// (`None`: one per core), calling `done(student)` as each finishes (for a progress bar).
/// Results are in student order.
///
/// Errors: the roster cannot be read, the thread pool cannot be made, or the grader itself
/// fails (rubric, fixtures), which would fail for every student alike.
pub fn grade_roster(
    ctx: &GradeContext,
    roster: &Path,
    jobs: Option<usize>,
    done: &(dyn Fn(&str) + Sync),
) -> Result<Vec<StudentGrade>, GradeError> {
    grade_roster_with(ctx, roster, jobs, &Work::Files, done)
}

/// What each student folder holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Work {
    /// Output files: `a1/` .. `a8/` (or the names) at the folder's root.
    Files,
    /// Python modules with the handouts' functions, at `pattern` inside the folder, where
    /// `{id}`, `{name}` and `{folder}` stand for the assignment's id (`a3`), name (`lines`) and
    /// folder (`a3-lines`); each is run through its assignment's driver on every fixture photo
    /// ([`crate::run::grade_program`], the rubric's time limit) and graded.
    Python {
        /// E.g. `{id}.py`.
        pattern: String,
        /// The limits of each run; their time is each rubric's (`[run] time_limit`).
        limits: Limits,
    },
}

impl Work {
    /// The module of `assignment` in the student folder `dir`, when there is one.
    fn module(&self, dir: &Path, assignment: Assignment) -> Option<PathBuf> {
        let Work::Python { pattern, .. } = self else {
            return None;
        };
        let rel = pattern
            .replace("{id}", assignment.id())
            .replace("{name}", assignment.name())
            .replace("{folder}", &assignment.folder());
        Some(dir.join(rel)).filter(|p| p.is_file())
    }
}

/// Grades one student's Python modules ([`Work::Python`]) into one report whose ids start with
/// the assignment (`a3/camera/etf_unit`); `None` when the folder holds none.
fn grade_modules(
    ctx: &GradeContext,
    dir: &Path,
    work: &Work,
) -> Result<Option<Report>, GradeError> {
    let Work::Python { limits, .. } = work else {
        return Ok(None);
    };
    let mut checks = Vec::new();
    for assignment in Assignment::ALL {
        let Some(module) = work.module(dir, assignment) else {
            continue;
        };
        let rubric = Rubric::load(&ctx.root.manifest_path(assignment))?;
        let limits = Limits {
            time: time_limit(None, &rubric).map_err(GradeError)?,
            ..*limits
        };
        let template = CommandTemplate::python(&PythonModule::new(&ctx.root, assignment, &module)?);
        let graded = grade_program(ctx, assignment, &template, &limits)?;
        let prefix = format!("{}/", assignment.id());
        checks.extend(graded.report.checks.into_iter().map(|mut c| {
            c.id = format!("{prefix}{}", c.id);
            c.file = c.file.map(|f| format!("{prefix}{f}"));
            c
        }));
    }
    Ok((!checks.is_empty()).then(|| Report::new("all", checks)))
}

/// [`grade_roster`] for student folders holding `work`.
pub fn grade_roster_with(
    ctx: &GradeContext,
    roster: &Path,
    jobs: Option<usize>,
    work: &Work,
    done: &(dyn Fn(&str) + Sync),
) -> Result<Vec<StudentGrade>, GradeError> {
    let students = students(roster)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| GradeError(format!("cannot start {jobs:?} grading threads: {e}")))?;
    pool.install(|| {
        students
            .par_iter()
            .map(|(student, dir)| {
                let report = match work {
                    Work::Python { .. } => grade_modules(ctx, dir, work)?,
                    Work::Files if assignment_folders(dir).is_empty() => None,
                    Work::Files => Some(grade_all(ctx, dir)?),
                };
                done(student);
                Ok(StudentGrade {
                    student: student.clone(),
                    report,
                })
            })
            .collect()
    })
}

/// The `student` of the gradebook's first row, which holds the points possible.
pub const POINTS_POSSIBLE: &str = "(points possible)";

/// The gradebook as CSV: a header `student,<a1>,...,total,max_total,percent,note` with one
/// column per assignment that any student has a folder for (course order), a row
/// [`POINTS_POSSIBLE`] with each assignment's maximum (the largest any student's report has),
/// then one row per student: points per assignment, the total, the course maximum (the sum of those
/// assignments' maximum scores, the same for every student), the total in percent of it,
/// and a note. Missing work is 0 points, written `0` like any score, so every row adds up:
/// total = the sum of its columns; the note names it (`no folder for a2, a3`, or `no
/// assignment folders`). Numbers as [`format_score`] writes them.
pub fn gradebook_csv(grades: &[StudentGrade]) -> Result<Vec<u8>, GradeError> {
    let columns: Vec<(Assignment, f64)> = Assignment::ALL
        .into_iter()
        .filter_map(|a| {
            let max = grades
                .iter()
                .filter_map(|g| g.assignment_score(a))
                .map(|(_, max)| max)
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))?;
            Some((a, max))
        })
        .collect();
    let max_total = columns.iter().fold(0.0, |s, (_, max)| s + max);
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["student".to_string()];
    header.extend(columns.iter().map(|(a, _)| a.id().to_string()));
    header.extend(["total", "max_total", "percent", "note"].map(String::from));
    let csv_error = |e: csv::Error| GradeError(format!("{GRADEBOOK}: {e}"));
    writer.write_record(&header).map_err(csv_error)?;
    // The points possible, first (as spreadsheet gradebooks put them): each assignment's
    // maximum, and the total's.
    let mut possible = vec![POINTS_POSSIBLE.to_string()];
    possible.extend(columns.iter().map(|(_, max)| format_score(*max)));
    possible.extend([
        format_score(max_total),
        format_score(max_total),
        format_score(if max_total > 0.0 { 100.0 } else { 0.0 }),
        "the maximum of each column".to_string(),
    ]);
    writer.write_record(&possible).map_err(csv_error)?;
    for grade in grades {
        let mut row = vec![grade.student.clone()];
        let mut total = 0.0;
        let mut missing = Vec::new();
        for (a, _) in &columns {
            match grade.assignment_score(*a) {
                Some((score, _)) => {
                    total += score;
                    row.push(format_score(score));
                }
                None => {
                    missing.push(a.id());
                    row.push(format_score(0.0));
                }
            }
        }
        let percent = if max_total > 0.0 {
            100.0 * total / max_total
        } else {
            0.0
        };
        row.push(format_score(total));
        row.push(format_score(max_total));
        row.push(format_score(percent));
        row.push(match grade.report {
            None => "no assignment folders".to_string(),
            Some(_) if !missing.is_empty() => format!("no folder for {}", missing.join(", ")),
            Some(_) => String::new(),
        });
        writer.write_record(&row).map_err(csv_error)?;
    }
    writer
        .into_inner()
        .map_err(|e| GradeError(format!("{GRADEBOOK}: {e}")))
}

/// Writes each student's report in `format` to `out/<student>/<file name>` (the format's
/// [`Format::default_file_name`], artifacts beside it) and the gradebook to
/// `out/gradebook.csv`, every file atomically. Creates `out` and the student folders.
pub fn write_batch(grades: &[StudentGrade], format: Format, out: &Path) -> Result<(), GradeError> {
    let create = |dir: &Path| {
        std::fs::create_dir_all(dir)
            .map_err(|e| GradeError(format!("{}: cannot create: {e}", dir.display())))
    };
    create(out)?;
    for grade in grades {
        let Some(report) = &grade.report else {
            continue;
        };
        let dir = out.join(&grade.student);
        create(&dir)?;
        write_report(
            report,
            format,
            &WriteOptions {
                color: false,
                show_hidden: true,
            },
            &dir.join(format.default_file_name()),
        )
        .map_err(|e| GradeError(e.to_string()))?;
    }
    npar_ref::formats::write_atomic(&out.join(GRADEBOOK), &gradebook_csv(grades)?)?;
    Ok(())
}
