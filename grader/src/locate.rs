//! Finding the submission inside what a student gave: the folder that holds one subfolder per
//! fixture photo (`camera/`, `coffee/`, ...), even when it sits a few levels down (a zip with
//! an extra top folder, `hw1/a1/camera/...`), and one clear message when there is none: no
//! such folder, what was found instead, or that the files are another assignment's.
//!
//! The search is bounded by the layout, never by the upload: at most [`MAX_DEPTH`] levels
//! and [`MAX_FOLDERS`] folders are looked at, hidden folders and `__MACOSX` skipped.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use npar_ref::assignment::{Assignment, ProjectRoot};

use crate::rubric::Rubric;

/// How many levels below the given folder are searched.
pub const MAX_DEPTH: usize = 4;

/// How many folders are looked at, at most.
pub const MAX_FOLDERS: usize = 2000;

/// Where the submission was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Found {
    /// The folder holding the per-photo subfolders.
    pub dir: PathBuf,
    /// Set when it is not the folder given: says which folder is graded, for stderr.
    pub note: Option<String>,
}

/// Finds the folder of `given` that holds the fixture photos' subfolders (`stems`) and at
/// least one file the rubric of `assignment` expects: `given` itself or the shallowest such
/// folder below it (ties in name order).
///
/// Errors (one message each, naming the folder): `given` does not exist or is a file; no
/// folder below it has a subfolder named after a fixture photo (the message lists what
/// `given` holds); the photo folders hold none of the expected files. Both of the last two
/// say "this looks like A6's files" when the files found are another assignment's.
pub fn locate(
    root: &ProjectRoot,
    assignment: Assignment,
    stems: &[String],
    given: &Path,
) -> Result<Found, String> {
    let id = assignment.id();
    let shown = given.display();
    if !given.exists() {
        return Err(format!(
            "{shown}: no such folder (the {id} submission is a folder with one subfolder per fixture photo: {})",
            list(stems.iter().map(|s| format!("{s}/")))
        ));
    }
    if !given.is_dir() {
        return Err(format!(
            "{shown}: is a file, not a folder (give the folder holding {})",
            list(stems.iter().map(|s| format!("{s}/")))
        ));
    }
    let expected = rubric_files(root, assignment);
    let Some(dir) = photo_folder(given, stems) else {
        let mut message = format!(
            "{shown}: no folder {} in it or up to {MAX_DEPTH} levels below; it holds {}",
            list(stems.iter().map(|s| format!("{s}/"))),
            list(entries(given)),
        );
        message.push_str(&looks_like(root, assignment, given));
        return Err(message);
    };
    let present: Vec<&String> = expected
        .iter()
        .filter(|name| stems.iter().any(|s| dir.join(s).join(name).is_file()))
        .collect();
    if present.is_empty() {
        let mut message = format!(
            "{}: none of the files {id} expects ({}) is in its photo folders",
            dir.display(),
            list(expected.iter().cloned())
        );
        let found: Vec<String> = stems
            .iter()
            .map(|s| dir.join(s))
            .find(|p| p.is_dir())
            .map(|p| entries(&p))
            .unwrap_or_default();
        message.push_str(&format!("; they hold {}", list(found)));
        message.push_str(&looks_like(root, assignment, &dir));
        return Err(message);
    }
    let note = (dir != given).then(|| {
        format!(
            "grading {} (the folder below {shown} that holds the photo folders)",
            dir.display()
        )
    });
    Ok(Found { dir, note })
}

/// The shallowest folder at or below `given` with a subfolder named after one of `stems`.
fn photo_folder(given: &Path, stems: &[String]) -> Option<PathBuf> {
    let mut queue = VecDeque::from([(given.to_path_buf(), 0)]);
    let mut seen = 0;
    while let Some((dir, depth)) = queue.pop_front() {
        seen += 1;
        if seen > MAX_FOLDERS {
            return None;
        }
        if stems.iter().any(|s| dir.join(s).is_dir()) {
            return Some(dir);
        }
        if depth == MAX_DEPTH {
            continue;
        }
        let mut children: Vec<PathBuf> = std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .filter_map(Result::ok)
            .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
            .filter(|e| {
                let name = e.file_name();
                let name = name.to_string_lossy();
                !name.starts_with('.') && name != "__MACOSX"
            })
            .map(|e| e.path())
            .collect();
        children.sort();
        queue.extend(children.into_iter().map(|c| (c, depth + 1)));
    }
    None
}

/// The names in `dir` (folders with a trailing `/`), sorted, at most 12 then `...`.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                format!("{name}/")
            } else {
                name
            }
        })
        .collect();
    names.sort();
    if names.len() > 12 {
        names.truncate(12);
        names.push("...".into());
    }
    names
}

/// `a, b, c`, or `nothing` for none.
fn list(items: impl IntoIterator<Item = String>) -> String {
    let items: Vec<String> = items.into_iter().collect();
    if items.is_empty() {
        "nothing".into()
    } else {
        items.join(", ")
    }
}

/// The file names the rubric of `assignment` declares (empty when it cannot be read).
fn rubric_files(root: &ProjectRoot, assignment: Assignment) -> Vec<String> {
    Rubric::load(&root.manifest_path(assignment))
        .map(|r| r.files.into_iter().map(|f| f.name).collect())
        .unwrap_or_default()
}

/// `; this looks like A6's files (strokes.json, ...): grade them with npar-grade a6` when
/// the files up to two levels below `dir` include files of another assignment's rubric and
/// none of `assignment`'s (the assignment with the most names found); empty otherwise.
fn looks_like(root: &ProjectRoot, assignment: Assignment, dir: &Path) -> String {
    let mut names = Vec::new();
    collect_names(dir, 2, &mut names);
    let own = rubric_files(root, assignment);
    if own.iter().any(|n| names.contains(n)) {
        return String::new();
    }
    let best = Assignment::ALL
        .into_iter()
        .filter(|a| *a != assignment)
        .map(|a| {
            let hits: Vec<String> = rubric_files(root, a)
                .into_iter()
                .filter(|n| names.contains(n))
                .collect();
            (a, hits)
        })
        .max_by_key(|(a, hits)| (hits.len(), std::cmp::Reverse(a.id())));
    match best {
        Some((other, hits)) if !hits.is_empty() => {
            let mut shown = hits.clone();
            shown.truncate(4);
            format!(
                "; this looks like {}'s files ({}{}): grade them with `npar-grade {} ...`",
                other.id().to_uppercase(),
                shown.join(", "),
                if hits.len() > 4 { ", ..." } else { "" },
                other.id()
            )
        }
        _ => String::new(),
    }
}

/// File names (not paths) of the regular files up to `depth` levels below `dir`, at most
/// 5000.
fn collect_names(dir: &Path, depth: usize, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
    {
        if out.len() >= 5000 {
            return;
        }
        match entry.file_type() {
            Ok(t) if t.is_file() => out.push(entry.file_name().to_string_lossy().into_owned()),
            Ok(t) if t.is_dir() && depth > 0 => collect_names(&entry.path(), depth - 1, out),
            _ => {}
        }
    }
}
