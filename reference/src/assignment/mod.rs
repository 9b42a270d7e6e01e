//! The eight assignments: their ids and names, where their files live, and the part of each
//! `assignments/<folder>/assignment.toml` that the reference reads (fixture inputs and
//! parameters). The grader reads the rubric part of the same file.

pub mod filters;

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::Deserialize;

use crate::formats::FileError;

/// One of the course's eight assignments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Assignment {
    /// A1: convolution and edge detection.
    Filters,
    /// A2: halftoning by recursive density subdivision.
    Halftone,
    /// A3: coherent line drawing.
    Lines,
    /// A4: tessellation by particles tracing curves.
    Tessellation,
    /// A5: Voronoi mosaics and stippling.
    Mosaic,
    /// A6: impressionist strokes.
    Impressionist,
    /// A7: oil-paint relief.
    Oil,
    /// A8: pixel art.
    Pixelart,
}

impl Assignment {
    /// All eight, in course order.
    pub const ALL: [Assignment; 8] = [
        Assignment::Filters,
        Assignment::Halftone,
        Assignment::Lines,
        Assignment::Tessellation,
        Assignment::Mosaic,
        Assignment::Impressionist,
        Assignment::Oil,
        Assignment::Pixelart,
    ];

    /// The short id, `a1` .. `a8`.
    pub fn id(self) -> &'static str {
        ["a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"][self.index()]
    }

    /// The name, e.g. `filters`.
    pub fn name(self) -> &'static str {
        [
            "filters",
            "halftone",
            "lines",
            "tessellation",
            "mosaic",
            "impressionist",
            "oil",
            "pixelart",
        ][self.index()]
    }

    /// The folder name under `assignments/` and `fixtures/`, e.g. `a1-filters`.
    pub fn folder(self) -> String {
        format!("{}-{}", self.id(), self.name())
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Assignment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

impl FromStr for Assignment {
    type Err = String;

    /// Accepts the id (`a3`), the name (`lines`) or the folder name (`a3-lines`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim().to_ascii_lowercase();
        Self::ALL
            .into_iter()
            .find(|a| s == a.id() || s == a.name() || s == a.folder())
            .ok_or_else(|| {
                format!("unknown assignment '{s}': expected a1..a8 or one of filters, halftone, lines, tessellation, mosaic, impressionist, oil, pixelart")
            })
    }
}

/// Runs `assignment`'s reference on the photo `input`, writing its canonical outputs,
/// intermediates and `params.json` into `out`. `parameters` are the manifest's (or the command
/// line's) values; absent ones take the reference's defaults.
pub fn run(
    assignment: Assignment,
    input: &Path,
    out: &Path,
    parameters: &toml::Table,
) -> Result<(), FileError> {
    // The manifest's parameters as the assignment's parameter struct.
    fn parse<T: serde::de::DeserializeOwned>(
        assignment: Assignment,
        input: &Path,
        parameters: &toml::Table,
    ) -> Result<T, FileError> {
        toml::Value::Table(parameters.clone())
            .try_into()
            .map_err(|e: toml::de::Error| {
                FileError::new(
                    input,
                    format!("invalid {} parameters: {}", assignment.name(), e.message()),
                )
            })
    }
    let p = parameters;
    match assignment {
        Assignment::Filters => filters::run(input, out, &parse(assignment, input, p)?),
        Assignment::Halftone => crate::halftone::run(input, out, &parse(assignment, input, p)?),
        Assignment::Lines => crate::line_drawing::run(input, out, &parse(assignment, input, p)?),
        Assignment::Tessellation => {
            crate::tessellation::run(input, out, &parse(assignment, input, p)?)
        }
        Assignment::Mosaic => crate::stipple::run(input, out, &parse(assignment, input, p)?),
        Assignment::Pixelart => crate::pixelart::run(input, out, &parse(assignment, input, p)?),
        Assignment::Impressionist => {
            crate::impressionist::run(input, out, &parse(assignment, input, p)?)
        }
        Assignment::Oil => crate::oil::run(input, out, &parse(assignment, input, p)?),
    }
}

/// The reference's view of `assignment.toml`: the `[assignment]`, `[fixtures]` and
/// `[parameters]` tables. Other tables (`files`, `checks`) belong to the grader.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Manifest {
    /// Identity of the assignment.
    pub assignment: ManifestHeader,
    /// Which photos the fixtures are made from.
    pub fixtures: FixtureInputs,
    /// Parameter values the fixtures are made with (defaults of the reference when absent).
    #[serde(default)]
    pub parameters: toml::Table,
}

/// The `[assignment]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ManifestHeader {
    /// `a1` .. `a8`.
    pub id: String,
    /// `filters`, `halftone`, ...
    pub name: String,
    /// The title shown in reports.
    pub title: String,
}

/// The `[fixtures]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixtureInputs {
    /// Stems of the photos in `fixtures/inputs/` (`camera` for `camera.png`).
    pub inputs: Vec<String>,
    /// Files of each fixture folder that students are handed with the input photo (the
    /// precomputed intermediates that make the assignment stand alone, e.g. `kernel.npy`);
    /// `npar-grade --run` puts them beside the input.
    #[serde(default)]
    pub handout: Vec<String>,
}

impl Manifest {
    /// Parses a manifest; errors name the file and the line.
    pub fn parse(path: &Path, text: &str) -> Result<Self, FileError> {
        toml::from_str(text).map_err(|e| toml_error(path, text, &e))
    }

    /// Reads `assignments/<folder>/assignment.toml` under `root`.
    pub fn load(root: &ProjectRoot, assignment: Assignment) -> Result<Self, FileError> {
        let path = root.manifest_path(assignment);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            FileError::new(&path, format!("cannot read the assignment manifest: {e}"))
        })?;
        let manifest = Self::parse(&path, &text)?;
        if manifest.assignment.id != assignment.id() {
            return Err(FileError::new(
                &path,
                format!(
                    "[assignment] id is '{}', expected '{}'",
                    manifest.assignment.id,
                    assignment.id()
                ),
            ));
        }
        Ok(manifest)
    }
}

/// A TOML error as "line L, column C: message", naming the file.
pub fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> FileError {
    let message = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let (line, column) = line_column(text, span.start);
            FileError::new(path, format!("line {line}, column {column}: {message}"))
        }
        None => FileError::new(path, message),
    }
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The project folder: the one holding `assignments/` and `fixtures/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProjectRoot(PathBuf);

impl ProjectRoot {
    /// Uses `dir` as the project root.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self(dir.into())
    }

    /// Finds the project root: `$NPAR_HOME` when set, else the nearest folder at or above the
    /// current directory holding `assignments/` (the course repository, or a student kit).
    /// Never a path recorded when the binary was built: a binary built in the course
    /// repository does not find it from elsewhere.
    pub fn discover() -> Result<Self, String> {
        if let Some(home) = std::env::var_os("NPAR_HOME") {
            let root = Self::new(PathBuf::from(home));
            return if root.assignments_dir().is_dir() {
                Ok(root)
            } else {
                Err(format!(
                    "NPAR_HOME={} has no assignments/ folder",
                    root.0.display()
                ))
            };
        }
        let cwd = std::env::current_dir()
            .map_err(|e| format!("cannot read the current directory: {e}"))?;
        cwd.ancestors()
            .map(Self::new)
            .find(|root| root.assignments_dir().is_dir())
            .ok_or_else(|| {
                "cannot find the course's assignments/ folder: run from inside your copy of the kit (or the course repository) or set NPAR_HOME".to_string()
            })
    }

    /// The root folder.
    pub fn path(&self) -> &Path {
        &self.0
    }

    /// `assignments/`.
    pub fn assignments_dir(&self) -> PathBuf {
        self.0.join("assignments")
    }

    /// `assignments/<folder>/assignment.toml`.
    pub fn manifest_path(&self, assignment: Assignment) -> PathBuf {
        self.assignments_dir()
            .join(assignment.folder())
            .join("assignment.toml")
    }

    /// `fixtures/`.
    pub fn fixtures_dir(&self) -> PathBuf {
        self.0.join("fixtures")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_names_and_folders_are_all_accepted() {
        for a in Assignment::ALL {
            assert_eq!(a.id().parse::<Assignment>(), Ok(a));
            assert_eq!(a.name().parse::<Assignment>(), Ok(a));
            assert_eq!(a.folder().parse::<Assignment>(), Ok(a));
        }
        assert_eq!("A3".parse::<Assignment>(), Ok(Assignment::Lines));
        assert_eq!(Assignment::Pixelart.folder(), "a8-pixelart");
        assert!("a9"
            .parse::<Assignment>()
            .unwrap_err()
            .contains("unknown assignment 'a9'"));
    }

    #[test]
    fn malformed_manifest_names_file_and_line() {
        let text =
            "[assignment]\nid = \"a1\"\nname = \"filters\"\ntitle = 3\n[fixtures]\ninputs = []\n";
        let err = Manifest::parse(Path::new("x/assignment.toml"), text).unwrap_err();
        assert_eq!(err.path, Path::new("x/assignment.toml"));
        assert!(
            err.problem.starts_with("line 4, column 9:"),
            "{}",
            err.problem
        );
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
