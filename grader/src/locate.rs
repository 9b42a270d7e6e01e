//! Finding the submission inside what a student gave: the folder that holds one subfolder per
//! fixture photo (`camera/`, `coffee/`, ...), even when it sits a few levels down (a zip with
//! an extra top folder, `hw1/a1/camera/...`), and one clear message when there is none: no
//! such folder, what was found instead, or that the files are another assignment's.
//!
//! The same for a program ([`locate_program`]): the folder of an upload that holds the file a
//! run command names (`{submission}/main.py`) or the Python module of `--python`, so that a
//! Finder zip (`hw/lines.py` beside `__MACOSX/`) is graded like a flat upload, and a misnamed
//! file (`Lines.py`) is named in the one message.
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

/// What a student is told when [`locate`] finds nothing in `given`, naming neither `given`'s
/// path on the server nor the fixture photos (private photos keep their names): what the
/// upload's top holds, and whose files they look like.
pub fn nothing_to_grade(root: &ProjectRoot, assignment: Assignment, given: &Path) -> String {
    let mut message = format!(
        "no submission to grade: the upload holds no photo folders with {}'s files, at its top or up to {MAX_DEPTH} levels below; its top holds {}",
        assignment.id(),
        list(entries(given).into_iter().filter(|n| n != "__MACOSX/" && !n.starts_with('.')))
    );
    message.push_str(&looks_like(root, assignment, given));
    message
}

/// The shallowest folder at or below `given` with a subfolder named after one of `stems`.
fn photo_folder(given: &Path, stems: &[String]) -> Option<PathBuf> {
    shallowest(given, |dir| stems.iter().any(|s| dir.join(s).is_dir()))
}

/// The shallowest folder at or below `given` (breadth first, ties in name order, hidden folders
/// and `__MACOSX` skipped, within [`MAX_DEPTH`] and [`MAX_FOLDERS`]) for which `wanted` holds.
fn shallowest(given: &Path, wanted: impl Fn(&Path) -> bool) -> Option<PathBuf> {
    let mut queue = VecDeque::from([(given.to_path_buf(), 0)]);
    let mut seen = 0;
    while let Some((dir, depth)) = queue.pop_front() {
        seen += 1;
        if seen > MAX_FOLDERS {
            return None;
        }
        if wanted(&dir) {
            return Some(dir);
        }
        if depth < MAX_DEPTH {
            queue.extend(subfolders(&dir).into_iter().map(|c| (c, depth + 1)));
        }
    }
    None
}

/// The folders in `dir` a search enters (not hidden, not `__MACOSX`), sorted.
fn subfolders(dir: &Path) -> Vec<PathBuf> {
    let mut children: Vec<PathBuf> = std::fs::read_dir(dir)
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
    children
}

/// Where a program was found in an upload ([`locate_program`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FoundProgram {
    /// The folder that stands for `{submission}`.
    pub dir: PathBuf,
    /// What was found, for the report: `hw/lines.py`, or `the upload` when no file was asked.
    pub shown: String,
}

/// The folder of the upload `upload` that a run stands in (`{submission}`): the shallowest
/// folder holding the regular file `file` (a path relative to it, e.g. `main.py` of
/// `{submission}/main.py` or the module of `--python`), hidden folders and `__MACOSX` skipped;
/// with no `file`, the upload after entering a single top folder (up to [`MAX_DEPTH`] times,
/// `__MACOSX` and hidden entries not counted). Messages name paths inside the upload only.
///
/// Errors: the upload holds nothing; `file` is nowhere in it (listing what the top holds, and
/// naming files of the same name in another case or with the same extension).
pub fn locate_program(upload: &Path, file: Option<&str>) -> Result<FoundProgram, String> {
    let relative = |dir: &Path| -> String {
        dir.strip_prefix(upload)
            .ok()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(String::new, |p| format!("{}/", p.display()))
    };
    let top = visible_entries(upload);
    if top.is_empty() {
        return Err(
            "the upload is empty (hidden files and __MACOSX/ do not count): upload your files"
                .into(),
        );
    }
    let Some(file) = file else {
        let mut dir = upload.to_path_buf();
        for _ in 0..MAX_DEPTH {
            match visible_entries(&dir).as_slice() {
                [only] if only.is_dir() => dir = only.clone(),
                _ => break,
            }
        }
        let shown = match relative(&dir) {
            r if r.is_empty() => "the upload's top folder".to_string(),
            r => format!("{r} of the upload"),
        };
        return Ok(FoundProgram { dir, shown });
    };
    let is_file = |p: &Path| std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file());
    if let Some(dir) = shallowest(upload, |dir| is_file(&dir.join(file))) {
        let shown = format!("{}{file}", relative(&dir));
        return Ok(FoundProgram { dir, shown });
    }
    let mut message = format!(
        "no {file} in the upload or up to {MAX_DEPTH} folders below (__MACOSX/ and hidden folders skipped); its top holds {}",
        list(entries(upload).into_iter().filter(|n| n != "__MACOSX/" && !n.starts_with('.')))
    );
    let name = Path::new(file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let extension = Path::new(file).extension().map(|e| e.to_os_string());
    let mut near = Vec::new();
    near_files(upload, upload, 0, &name, extension.as_deref(), &mut near);
    if !near.is_empty() {
        near.sort();
        near.truncate(6);
        message.push_str(&format!(
            "; found {} instead: the file must be named exactly {name}",
            near.join(", ")
        ));
    }
    Err(message)
}

/// The entries of `dir` that count as uploaded: not hidden, not `__MACOSX`.
fn visible_entries(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            !name.starts_with('.') && name != "__MACOSX"
        })
        .map(|e| e.path())
        .collect()
}

/// Paths (relative to `upload`) of regular files within [`MAX_DEPTH`] levels of `dir` named
/// `name` in another case, or with the extension `extension`; at most 50, hidden folders and
/// `__MACOSX` skipped.
fn near_files(
    upload: &Path,
    dir: &Path,
    depth: usize,
    name: &str,
    extension: Option<&std::ffi::OsStr>,
    out: &mut Vec<String>,
) {
    for path in visible_entries(dir) {
        if out.len() >= 50 {
            return;
        }
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.is_dir() && depth < MAX_DEPTH {
            near_files(upload, &path, depth + 1, name, extension, out);
        } else if meta.is_file() {
            let own = path.file_name().map(|n| n.to_string_lossy().into_owned());
            let same_name = own.is_some_and(|n| n.eq_ignore_ascii_case(name));
            let same_extension = extension.is_some() && path.extension() == extension;
            if same_name || same_extension {
                if let Ok(rel) = path.strip_prefix(upload) {
                    out.push(rel.display().to_string());
                }
            }
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn write(root: &Path, rel: &str) {
        let path = root.join(rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "x").unwrap();
    }

    #[test]
    fn a_program_is_found_below_a_finder_zips_top_and_macosx_is_ignored() {
        let tmp = tempfile::tempdir().unwrap();
        let upload = tmp.path();
        write(upload, "__MACOSX/hw/._lines.py");
        write(upload, "hw/lines.py");
        write(upload, ".DS_Store");
        let found = locate_program(upload, Some("lines.py")).unwrap();
        assert_eq!(found.dir, upload.join("hw"));
        assert_eq!(found.shown, "hw/lines.py");
        // No file named: the single top folder is entered, __MACOSX/ not counted.
        let found = locate_program(upload, None).unwrap();
        assert_eq!(found.dir, upload.join("hw"));
        assert_eq!(found.shown, "hw/ of the upload");
        // A flat upload: the top itself.
        let flat = tempfile::tempdir().unwrap();
        write(flat.path(), "lines.py");
        let found = locate_program(flat.path(), Some("lines.py")).unwrap();
        assert_eq!(
            (found.dir.as_path(), found.shown.as_str()),
            (flat.path(), "lines.py")
        );
    }

    #[test]
    fn a_misnamed_program_is_named_without_server_paths() {
        let tmp = tempfile::tempdir().unwrap();
        let upload = tmp.path();
        write(upload, "hw/Lines.py");
        write(upload, "hw/notes.txt");
        write(upload, "__MACOSX/hw/._Lines.py");
        let message = locate_program(upload, Some("lines.py")).unwrap_err();
        assert_eq!(
            message,
            "no lines.py in the upload or up to 4 folders below (__MACOSX/ and hidden folders skipped); its top holds hw/; found hw/Lines.py instead: the file must be named exactly lines.py"
        );
        assert!(!message.contains(&upload.display().to_string()));
        let empty = tempfile::tempdir().unwrap();
        write(empty.path(), "__MACOSX/._x");
        assert!(locate_program(empty.path(), Some("main.py"))
            .unwrap_err()
            .starts_with("the upload is empty"));
    }
}
