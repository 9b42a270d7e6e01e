//! Rubrics: the `[[files]]` and `[[checks]]` tables of `assignments/<folder>/assignment.toml`.
//!
//! Instructors retune thresholds and weights here without touching code. A malformed rubric is
//! refused with a message naming the file and the line.

use std::path::Path;

use npar_ref::assignment::toml_error;
use npar_ref::formats::FileError;
use serde::Deserialize;
use toml::Spanned;

use crate::report::{Threshold, Visibility};

/// The grader's view of one `assignment.toml`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rubric {
    /// `a1` .. `a8`.
    pub id: String,
    /// The title shown in reports.
    pub title: String,
    /// Every file a student submits per input.
    pub files: Vec<FileSpec>,
    /// The checks, in report order.
    pub checks: Vec<CheckSpec>,
    /// Wall-clock seconds a student's program (`--run`, `--python`) may take per photo
    /// (`[run] time_limit`), when the rubric sets it.
    pub time_limit: Option<f64>,
}

/// What kind of file a student submits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FileKind {
    /// An image, read as gray in [0, 1] (any colour type and bit depth).
    Png,
    /// A NumPy array.
    Npy,
    /// A JSON document with a `format` / `version` header.
    Json,
    /// A PNG read as RGB in [0, 1], shape (H, W, 3) (gray images are repeated in all three
    /// channels, alpha is dropped).
    Rgb,
}

/// One dimension of a declared array shape: a number, or `H` / `W` (the input photo's height
/// and width) plus or minus a number, e.g. `"H+3"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// Exactly this many.
    Fixed(usize),
    /// The input's height plus an offset.
    Height(i64),
    /// The input's width plus an offset.
    Width(i64),
    /// Any size.
    Any,
}

impl Dim {
    /// The size this dimension must have for an input of `height × width`.
    pub fn resolve(self, height: usize, width: usize) -> Option<usize> {
        let offset = |base: usize, off: i64| usize::try_from(base as i64 + off).ok();
        match self {
            Dim::Fixed(n) => Some(n),
            Dim::Height(off) => offset(height, off),
            Dim::Width(off) => offset(width, off),
            Dim::Any => None,
        }
    }

    fn parse(s: &str) -> Result<Self, String> {
        let s = s.replace(' ', "");
        if s == "*" || s == "_" {
            return Ok(Dim::Any);
        }
        if let Ok(n) = s.parse::<usize>() {
            return Ok(Dim::Fixed(n));
        }
        let (base, rest) = s.split_at(1);
        let offset = match rest {
            "" => 0,
            r => r
                .strip_prefix('+')
                .unwrap_or(r)
                .parse::<i64>()
                .map_err(|_| format!("'{s}' is not a dimension (a number, *, H, W, H+n, W-n)"))?,
        };
        match base {
            "H" => Ok(Dim::Height(offset)),
            "W" => Ok(Dim::Width(offset)),
            _ => Err(format!(
                "'{s}' is not a dimension (a number, *, H, W, H+n, W-n)"
            )),
        }
    }
}

/// A declared submission file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSpec {
    /// File name inside the input's folder, e.g. `conv2_full.npy`.
    pub name: String,
    /// Its kind.
    pub kind: FileKind,
    /// `.npy` dtypes accepted (numpy names); empty = any numeric.
    pub dtypes: Vec<String>,
    /// `.npy` / PNG shape; `None` = not checked.
    pub shape: Option<Vec<Dim>>,
    /// JSON: the required `"format"` value.
    pub json_format: Option<String>,
    /// JSON: top-level keys that must be present.
    pub json_required: Vec<String>,
}

pub use crate::checks::Metric;

/// What a check compares the submitted file against.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Against {
    /// The fixture file of this name for the same input (default: the check's own file name).
    Fixture(String),
    /// The input photo (gray).
    Input,
}

/// One check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSpec {
    /// Id, unique in the rubric.
    pub id: String,
    /// Human-readable name.
    pub name: String,
    /// Metric.
    pub metric: Metric,
    /// The submitted file it reads.
    pub file: String,
    /// What it is compared with.
    pub against: Against,
    /// Score thresholds for the input being graded. When the rubric writes them relative to
    /// the reference ([`Bounds`]), the grading engine fills in this input's values before the
    /// check runs; until then they hold the rubric's values with the reference's taken as 0.
    pub threshold: Threshold,
    /// The thresholds as the rubric writes them: numbers, or expressions in the reference's
    /// own value on the input, and the neutral rule.
    pub bounds: Bounds,
    /// Points available.
    pub points: f64,
    /// Who sees it.
    pub visibility: Visibility,
    /// Shown when the check does not pass: what to look at.
    pub hint: Option<String>,
    /// `fmeasure`: distance tolerance in px (default 1).
    pub tolerance: f64,
    /// `lowpass_ssim`: blur σ in px (default 2).
    pub sigma: f64,
    /// `angle_error`: the fixture array that masks pixels, and the value below which they are
    /// ignored.
    pub mask: Option<(String, f64)>,
    /// Metric-specific settings (`options = { radius = 2 }`), read by the metric's module.
    pub options: toml::Table,
}

impl CheckSpec {
    /// The fixture file a metric that needs one reads: the check's `against` file, or
    /// `default` when the check is against the input photo.
    pub fn fixture_or<'a>(&'a self, default: &'a str) -> &'a str {
        match &self.against {
            Against::Fixture(name) => name,
            Against::Input => default,
        }
    }

    /// The number option `name`, or `default` when the rubric does not set it.
    pub fn option_f64(&self, name: &str, default: f64) -> Result<f64, String> {
        match self.options.get(name) {
            None => Ok(default),
            Some(toml::Value::Float(v)) => Ok(*v),
            Some(toml::Value::Integer(v)) => Ok(*v as f64),
            Some(other) => Err(format!(
                "rubric problem, tell your instructor: option '{name}' of check '{}' should be a number, found {other}",
                self.id
            )),
        }
    }
}

/// One threshold as a rubric writes it: `0.5`, or linear in the value the check measures on
/// the canonical files of the same input (`"reference - 0.05"`, `"0.9 * reference"`,
/// `"1.1 * reference + 0.2"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// A fixed value.
    Fixed(f64),
    /// `scale × reference + offset`.
    Relative {
        /// Factor on the reference's value.
        scale: f64,
        /// Added after scaling.
        offset: f64,
    },
}

impl Bound {
    /// The value for a reference value `reference`.
    pub fn resolve(self, reference: f64) -> f64 {
        match self {
            Bound::Fixed(v) => v,
            Bound::Relative { scale, offset } => scale * reference + offset,
        }
    }

    /// Parses `"reference"`, `"reference ± c"`, `"k * reference"`, `"k * reference ± c"` (`×`
    /// for `*` too), or a number.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || {
            format!("'{text}' is not a threshold: a number, or k * reference + c (e.g. \"reference - 0.05\", \"0.9 * reference\")")
        };
        let s: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        let s = s.replace('×', "*").replace('−', "-");
        let Some(at) = s.find("reference") else {
            return s.parse::<f64>().map(Bound::Fixed).map_err(|_| bad());
        };
        let (before, after) = (&s[..at], &s[at + "reference".len()..]);
        let scale = match before {
            "" => 1.0,
            b => b
                .strip_suffix('*')
                .and_then(|k| k.parse::<f64>().ok())
                .ok_or_else(bad)?,
        };
        let offset = match after {
            "" => 0.0,
            a if a.starts_with('+') || a.starts_with('-') => a.parse::<f64>().map_err(|_| bad())?,
            _ => return Err(bad()),
        };
        if !(scale.is_finite() && offset.is_finite()) || scale <= 0.0 {
            return Err(bad());
        }
        Ok(Bound::Relative { scale, offset })
    }
}

/// A check's thresholds as the rubric writes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Where the check scores nothing.
    pub zero_at: Bound,
    /// Where it scores full marks.
    pub full_at: Bound,
    /// `neutral_unless_reference`: on a photo where the reference's own value is worse than
    /// this, the photo cannot tell right from wrong for this check, which is then neutral
    /// there (full points, with a message saying so).
    pub neutral_unless_reference: Option<f64>,
}

impl Bounds {
    /// Whether the grader needs the reference's own value on each input.
    pub fn needs_reference(&self) -> bool {
        self.neutral_unless_reference.is_some()
            || matches!(self.zero_at, Bound::Relative { .. })
            || matches!(self.full_at, Bound::Relative { .. })
    }

    /// This input's thresholds for the reference's value, or the reason the rubric cannot be
    /// applied (the two bounds cross for this value).
    pub fn resolve(&self, reference: f64, higher_is_better: bool) -> Result<Threshold, String> {
        let t = Threshold {
            zero_at: self.zero_at.resolve(reference),
            full_at: self.full_at.resolve(reference),
        };
        if !(t.zero_at.is_finite() && t.full_at.is_finite()) {
            return Err(format!(
                "the reference measures {reference}, which gives no finite thresholds"
            ));
        }
        if (t.full_at > t.zero_at) != higher_is_better || t.full_at == t.zero_at {
            return Err(format!(
                "with the reference's value {} the thresholds cross (zero_at {}, full_at {})",
                crate::checks::fmt_num(reference),
                crate::checks::fmt_num(t.zero_at),
                crate::checks::fmt_num(t.full_at)
            ));
        }
        Ok(t)
    }

    /// Whether a reference value this good leaves the check meaningful on the photo.
    pub fn discriminates(&self, reference: f64, higher_is_better: bool) -> bool {
        match self.neutral_unless_reference {
            None => true,
            Some(at) if higher_is_better => reference >= at,
            Some(at) => reference <= at,
        }
    }
}

/// A threshold in a rubric file: a number or an expression.
#[derive(Deserialize)]
#[serde(untagged)]
enum RawBound {
    Number(f64),
    Text(String),
}

impl RawBound {
    fn parse(&self) -> Result<Bound, String> {
        match self {
            RawBound::Number(v) => Ok(Bound::Fixed(*v)),
            RawBound::Text(s) => Bound::parse(s),
        }
    }
}

#[derive(Deserialize)]
struct RawManifest {
    assignment: RawHeader,
    #[serde(default)]
    files: Vec<Spanned<RawFile>>,
    #[serde(default)]
    checks: Vec<Spanned<RawCheck>>,
    run: Option<RawRun>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    time_limit: Option<f64>,
}

#[derive(Deserialize)]
struct RawHeader {
    id: String,
    title: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: String,
    kind: FileKind,
    #[serde(default)]
    dtype: Vec<String>,
    shape: Option<Vec<String>>,
    format: Option<String>,
    #[serde(default)]
    required: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCheck {
    id: String,
    name: String,
    metric: Metric,
    file: String,
    against: Option<String>,
    zero_at: RawBound,
    full_at: RawBound,
    neutral_unless_reference: Option<f64>,
    points: f64,
    #[serde(default)]
    visibility: Visibility,
    hint: Option<String>,
    tolerance: Option<f64>,
    sigma: Option<f64>,
    mask: Option<String>,
    mask_below: Option<f64>,
    #[serde(default)]
    options: toml::Table,
}

const NPY_DTYPES: [&str; 6] = ["bool", "uint8", "int32", "int64", "float32", "float64"];

impl Rubric {
    /// The checks' hints that name a file of the fixtures (`fixtures/...`): canonical files a
    /// student graded on private photos does not have ([`crate::report::Report::drop_hints`]).
    pub fn hints_naming_fixtures(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter_map(|c| c.hint.clone())
            .filter(|h| h.contains("fixtures/"))
            .collect()
    }

    /// Parses and validates the rubric part of an `assignment.toml`.
    pub fn parse(path: &Path, text: &str) -> Result<Self, FileError> {
        let raw: RawManifest = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
        let at = |span: std::ops::Range<usize>, problem: String| {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            FileError::new(path, format!("line {line}: {problem}"))
        };
        let mut files = Vec::new();
        for f in raw.files {
            let span = f.span();
            let f = f.into_inner();
            if let Some(bad) = f.dtype.iter().find(|d| !NPY_DTYPES.contains(&d.as_str())) {
                return Err(at(
                    span,
                    format!(
                        "file '{}': unknown dtype '{bad}' (one of {})",
                        f.name,
                        NPY_DTYPES.join(", ")
                    ),
                ));
            }
            let shape = f
                .shape
                .map(|dims| {
                    dims.iter()
                        .map(|d| Dim::parse(d))
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()
                .map_err(|e| at(span.clone(), format!("file '{}': {e}", f.name)))?;
            if files.iter().any(|g: &FileSpec| g.name == f.name) {
                return Err(at(span, format!("file '{}' is declared twice", f.name)));
            }
            files.push(FileSpec {
                name: f.name,
                kind: f.kind,
                dtypes: f.dtype,
                shape,
                json_format: f.format,
                json_required: f.required,
            });
        }
        let mut checks: Vec<CheckSpec> = Vec::new();
        for c in raw.checks {
            let span = c.span();
            let c = c.into_inner();
            let problem = |p: String| at(span.clone(), format!("check '{}': {p}", c.id));
            if checks.iter().any(|d| d.id == c.id) {
                return Err(problem("id is used twice".into()));
            }
            if !files.iter().any(|f| f.name == c.file) {
                return Err(problem(format!(
                    "file '{}' is not declared in [[files]]",
                    c.file
                )));
            }
            let bounds = Bounds {
                zero_at: c
                    .zero_at
                    .parse()
                    .map_err(|e| problem(format!("zero_at: {e}")))?,
                full_at: c
                    .full_at
                    .parse()
                    .map_err(|e| problem(format!("full_at: {e}")))?,
                neutral_unless_reference: c.neutral_unless_reference,
            };
            // Bounds whose difference does not depend on the reference (both fixed, or both
            // relative with one scale) are checked here; others for each input as it is graded.
            let (zero_at, full_at, checkable) = match (bounds.zero_at, bounds.full_at) {
                (Bound::Fixed(z), Bound::Fixed(f)) => (z, f, true),
                (
                    Bound::Relative {
                        scale: a,
                        offset: z,
                    },
                    Bound::Relative {
                        scale: b,
                        offset: f,
                    },
                ) => (z, f, a == b),
                (z, f) => (z.resolve(0.0), f.resolve(0.0), false),
            };
            if !(zero_at.is_finite() && full_at.is_finite()) || (checkable && zero_at == full_at) {
                return Err(problem(
                    "zero_at and full_at must be finite and differ".into(),
                ));
            }
            if checkable && c.metric.higher_is_better() != (full_at > zero_at) {
                let want = if c.metric.higher_is_better() {
                    "above"
                } else {
                    "below"
                };
                return Err(problem(format!(
                    "for this metric higher values are {}, so full_at must be {want} zero_at",
                    if c.metric.higher_is_better() {
                        "better"
                    } else {
                        "worse"
                    }
                )));
            }
            if !(c.points.is_finite() && c.points > 0.0) {
                return Err(problem("points must be positive".into()));
            }
            let against = match c.against.as_deref() {
                None | Some("fixture") => Against::Fixture(c.file.clone()),
                Some("input") => Against::Input,
                Some(other) => match other.strip_prefix("fixture:") {
                    Some(name) => Against::Fixture(name.to_string()),
                    None => {
                        return Err(problem(format!(
                            "against = '{other}': expected fixture, fixture:<file> or input"
                        )))
                    }
                },
            };
            let angle = Metric::Compare(crate::checks::compare::Metric::AngleError);
            let mask = match (c.metric, c.mask, c.mask_below) {
                (m, Some(mask), below) if m == angle => Some((mask, below.unwrap_or(0.0))),
                (m, None, _) if m == angle => None,
                (_, Some(_), _) | (_, _, Some(_)) => {
                    return Err(problem(
                        "mask / mask_below apply to angle_error only".into(),
                    ))
                }
                _ => None,
            };
            checks.push(CheckSpec {
                id: c.id,
                name: c.name,
                metric: c.metric,
                file: c.file,
                against,
                threshold: Threshold { zero_at, full_at },
                bounds,
                points: c.points,
                visibility: c.visibility,
                hint: c.hint,
                tolerance: c.tolerance.unwrap_or(1.0),
                sigma: c.sigma.unwrap_or(2.0),
                mask,
                options: c.options,
            });
        }
        if checks.is_empty() {
            return Err(FileError::new(path, "the rubric has no [[checks]]"));
        }
        let time_limit = raw.run.and_then(|r| r.time_limit);
        if let Some(t) = time_limit {
            if !(t.is_finite() && t > 0.0) {
                return Err(FileError::new(
                    path,
                    format!("[run] time_limit = {t}: expected a positive number of seconds"),
                ));
            }
        }
        Ok(Rubric {
            id: raw.assignment.id,
            title: raw.assignment.title,
            files,
            checks,
            time_limit,
        })
    }

    /// Reads and validates a rubric file.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FileError::new(path, format!("cannot read the rubric: {e}")))?;
        Self::parse(path, &text)
    }

    /// The declaration of a submitted file.
    pub fn file(&self, name: &str) -> Option<&FileSpec> {
        self.files.iter().find(|f| f.name == name)
    }
}

/// Linear partial credit: the fraction of a check's points for `value`, 0 at `zero_at`, 1 at
/// `full_at`, clamped to [0, 1]; NaN scores 0.
pub fn credit(value: f64, t: &Threshold) -> f64 {
    let f = (value - t.zero_at) / (t.full_at - t.zero_at);
    if f.is_nan() {
        0.0
    } else {
        f.clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_assignments_points_sum_to_100_per_photo() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for a in npar_ref::assignment::Assignment::ALL {
            let path = root
                .join("assignments")
                .join(a.folder())
                .join("assignment.toml");
            let rubric = super::Rubric::load(&path).unwrap();
            let total: f64 = rubric.checks.iter().map(|c| c.points).sum();
            assert!((total - 100.0).abs() < 1e-9, "{}: {total}", a.id());
        }
    }

    use super::*;

    const HEAD: &str = "[assignment]\nid = \"a1\"\nname = \"filters\"\ntitle = \"T\"\n[fixtures]\ninputs = [\"camera\"]\n";

    fn parse(rest: &str) -> Result<Rubric, FileError> {
        Rubric::parse(Path::new("assignment.toml"), &format!("{HEAD}{rest}"))
    }

    const FILE: &str =
        "[[files]]\nname = \"a.npy\"\nkind = \"npy\"\nshape = [\"H+3\", \"W - 1\", \"2\"]\n";

    #[test]
    fn parses_files_and_checks() {
        let r = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"relative_error\"\nfile = \"a.npy\"\nzero_at = 1e-3\nfull_at = 1e-6\npoints = 2\n")).unwrap();
        assert_eq!(
            r.files[0].shape,
            Some(vec![Dim::Height(3), Dim::Width(-1), Dim::Fixed(2)])
        );
        assert_eq!(r.checks[0].against, Against::Fixture("a.npy".into()));
        assert_eq!(r.checks[0].visibility, Visibility::Visible);
        assert_eq!(Dim::Width(-1).resolve(10, 20), Some(19));
    }

    #[test]
    fn malformed_rubrics_name_the_line() {
        // Line 7 is the [[files]] table, line 11 the [[checks]] table.
        let undeclared = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"ssim\"\nfile = \"b.png\"\nzero_at = 0.5\nfull_at = 0.9\npoints = 1\n"));
        let e = undeclared.unwrap_err();
        assert_eq!(
            e.problem,
            "line 11: check 'a': file 'b.png' is not declared in [[files]]"
        );
        let unknown_metric = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"psnr\"\nfile = \"a.npy\"\nzero_at = 0\nfull_at = 1\npoints = 1\n"));
        assert!(unknown_metric
            .unwrap_err()
            .problem
            .starts_with("line 14, column 10: unknown metric 'psnr' (one of relative_error,"));
        let backwards = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"ssim\"\nfile = \"a.npy\"\nzero_at = 0.9\nfull_at = 0.5\npoints = 1\n"));
        assert!(backwards
            .unwrap_err()
            .problem
            .contains("full_at must be above zero_at"));
        let bad_dim =
            parse("[[files]]\nname = \"a.npy\"\nkind = \"npy\"\nshape = [\"Q\"]\n[[checks]]\n");
        assert!(bad_dim.unwrap_err().problem.starts_with("line"));
    }

    #[test]
    fn thresholds_relative_to_the_reference() {
        assert_eq!(Bound::parse("0.5"), Ok(Bound::Fixed(0.5)));
        assert_eq!(
            Bound::parse("reference - 0.05"),
            Ok(Bound::Relative {
                scale: 1.0,
                offset: -0.05
            })
        );
        assert_eq!(
            Bound::parse("0.9 × reference"),
            Ok(Bound::Relative {
                scale: 0.9,
                offset: 0.0
            })
        );
        let b = Bound::parse("1.1*reference+0.2").unwrap();
        assert!((b.resolve(2.0) - 2.4).abs() < 1e-12);
        for bad in [
            "reference -",
            "x * reference",
            "reference * 2",
            "-1 * reference",
            "r",
        ] {
            assert!(Bound::parse(bad).is_err(), "{bad}");
        }
        let r = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"ssim\"\nfile = \"a.npy\"\nzero_at = \"0.5 * reference\"\nfull_at = \"reference - 0.05\"\nneutral_unless_reference = 0.2\npoints = 1\n")).unwrap();
        let bounds = r.checks[0].bounds;
        assert!(bounds.needs_reference());
        // Reference 0.8: zero at 0.4, full at 0.75.
        let t = bounds.resolve(0.8, true).unwrap();
        assert!((t.zero_at - 0.4).abs() < 1e-12 && (t.full_at - 0.75).abs() < 1e-12);
        // Reference 0.08: the bounds cross (0.04 vs 0.03), and the photo is neutral anyway.
        assert!(bounds.resolve(0.08, true).unwrap_err().contains("cross"));
        assert!(!bounds.discriminates(0.1, true) && bounds.discriminates(0.2, true));
        // One scale on both sides: the direction is checked when the rubric is read.
        let backwards = parse(&format!("{FILE}[[checks]]\nid = \"a\"\nname = \"A\"\nmetric = \"ssim\"\nfile = \"a.npy\"\nzero_at = \"reference\"\nfull_at = \"reference - 0.1\"\npoints = 1\n"));
        assert!(backwards
            .unwrap_err()
            .problem
            .contains("full_at must be above zero_at"));
    }

    #[test]
    fn credit_is_linear_and_clamped() {
        let lower = Threshold {
            zero_at: 1e-3,
            full_at: 1e-6,
        };
        assert_eq!(credit(1e-7, &lower), 1.0);
        assert_eq!(credit(1.0, &lower), 0.0);
        assert!((credit(0.5005e-3, &lower) - 0.5).abs() < 1e-9);
        let higher = Threshold {
            zero_at: 0.5,
            full_at: 0.9,
        };
        assert!((credit(0.8, &higher) - 0.75).abs() < 1e-12);
        assert_eq!(credit(f64::NAN, &higher), 0.0);
    }
}
