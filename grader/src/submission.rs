//! Reading a student's files safely: a missing, empty, oversized, truncated, NaN-filled,
//! wrong-shape or wrong-dtype file, a directory, FIFO or device where a file should be, or a
//! path with any component that is a symbolic link leading outside the submission folder is
//! refused with a message naming the file and the problem. Nothing here writes anything.
//!
//! Every file's size is checked against the photo before it is decoded, so that the memory a
//! file costs is bounded by the photo, never by the file: a PNG's header dimensions must be
//! the declared shape (or within [`MAX_PIXELS_PER_PHOTO_PIXEL`] times the photo's pixels), a
//! `.npy` header must declare the declared shape and at most [`MAX_ELEMENTS_PER_PHOTO_PIXEL`]
//! elements per photo pixel, and a JSON file at most [`MAX_JSON_BYTES_PER_PHOTO_PIXEL`] bytes
//! per photo pixel; each refused from the header alone, before its data is read.

use std::ops::Range;
use std::path::{Path, PathBuf};

use ndarray::{Array2, Array3, ArrayD, IxDyn};
use npar_ref::formats::{npy, png, read_bytes, FileError};

use crate::rubric::{Dim, FileKind, FileSpec};

/// How the problem of a file that does not exist begins.
pub const MISSING: &str = "missing:";

/// Largest submitted file the grader reads.
pub const MAX_FILE_BYTES: u64 = 256 * 1024 * 1024;

/// Most pixels a submitted PNG without a declared size may have, per pixel of the photo: the
/// largest legitimate one (A8's pixel art ×8) is far below the photo's size.
pub const MAX_PIXELS_PER_PHOTO_PIXEL: u64 = 4;
/// Most pixels a submitted PNG may have on any photo, however small (2048 × 2048).
pub const MIN_PIXEL_BUDGET: u64 = 4 << 20;
/// Most elements a submitted `.npy` may declare, per pixel of the photo: the largest
/// legitimate arrays are (H, W, 3) normals and (N, 4) regions with N below the pixel count.
pub const MAX_ELEMENTS_PER_PHOTO_PIXEL: u64 = 4;
/// Most elements a `.npy` may declare on any photo, however small.
pub const MIN_ELEMENT_BUDGET: u64 = 1 << 20;
/// Most bytes of a submitted JSON file, per pixel of the photo: A6's canonical strokes take
/// 13 bytes per pixel, Python's `json.dump` 28 (47 with `indent=2`, 65 with `indent=4`).
pub const MAX_JSON_BYTES_PER_PHOTO_PIXEL: u64 = 96;
/// Most bytes of a JSON file on any photo, however small.
pub const MIN_JSON_BUDGET: u64 = 16 << 20;

/// What a file may cost on a photo of `height × width`: `per_pixel` per photo pixel, at least
/// `floor`.
fn budget(height: usize, width: usize, per_pixel: u64, floor: u64) -> u64 {
    (height as u64)
        .saturating_mul(width as u64)
        .saturating_mul(per_pixel)
        .max(floor)
}

/// A file's contents, as its kind reads.
#[derive(Debug, Clone, PartialEq)]
pub enum Loaded {
    /// A `.npy` array as f64, C order, with its numpy dtype name.
    Array {
        /// Values.
        data: ArrayD<f64>,
        /// numpy dtype name, e.g. `float64`.
        dtype: String,
    },
    /// A PNG as gray in [0, 1].
    Image(Array2<f64>),
    /// A PNG as RGB in [0, 1], shape (H, W, 3).
    Rgb(Array3<f64>),
    /// A JSON document.
    Json(serde_json::Value),
    /// A stroke file (`"format": "npar-strokes"`), held as its header and each stroke's text.
    Strokes(StrokeDocument),
}

/// A stroke file (`"format": "npar-strokes"`: A6's `strokes.json`, A7's handed-out one) as
/// its header and the text of each stroke, parsed when a check reads it. A stroke list parsed
/// into one JSON document takes about 30 times the file's size (some 1.7 KB a stroke, half a
/// million strokes on a 2048² photo); this takes the file's size and 16 bytes a stroke.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeDocument {
    /// The top-level members other than `"strokes"`.
    pub header: Header,
    /// The file.
    text: String,
    /// Where each stroke's text is in `text`, in paint order.
    strokes: Vec<Range<usize>>,
}

/// The top-level members of a JSON object.
pub type Header = serde_json::Map<String, serde_json::Value>;

impl StrokeDocument {
    /// `text` as a stroke document: a JSON object whose `"format"` is `"npar-strokes"` and
    /// whose `"strokes"` is an array. Anything else is given back, to be read as any JSON
    /// document (whose checks then name what is wrong).
    pub fn parse(text: String) -> Result<Self, String> {
        let found = Self::split(&text);
        match found {
            Some((header, strokes)) => Ok(Self {
                header,
                text,
                strokes,
            }),
            None => Err(text),
        }
    }

    /// The header and the strokes' places in `text`, `None` unless it is a stroke document.
    fn split(text: &str) -> Option<(Header, Vec<Range<usize>>)> {
        use serde_json::value::RawValue;
        let top: std::collections::BTreeMap<String, &RawValue> = serde_json::from_str(text).ok()?;
        let format: String = serde_json::from_str(top.get("format")?.get()).ok()?;
        if format != npar_ref::impressionist::STROKES_FORMAT {
            return None;
        }
        let items: Vec<&RawValue> = serde_json::from_str(top.get("strokes")?.get()).ok()?;
        // Each item borrows from `text`: its place is its offset from the text's start.
        let base = text.as_ptr() as usize;
        let strokes = items
            .iter()
            .map(|raw| {
                let start = raw.get().as_ptr() as usize - base;
                start..start + raw.get().len()
            })
            .collect();
        let mut header = serde_json::Map::new();
        for (key, raw) in top.into_iter().filter(|(k, _)| k != "strokes") {
            header.insert(key, serde_json::from_str(raw.get()).ok()?);
        }
        Some((header, strokes))
    }

    /// How many strokes the file holds.
    pub fn len(&self) -> usize {
        self.strokes.len()
    }

    /// Whether the file holds no stroke.
    pub fn is_empty(&self) -> bool {
        self.strokes.is_empty()
    }

    /// Each stroke's JSON text, in paint order.
    pub fn strokes(&self) -> impl Iterator<Item = &str> {
        self.strokes.iter().map(|r| &self.text[r.clone()])
    }

    /// The document with an empty stroke array: everything of it but the strokes.
    pub fn without_strokes(&self) -> serde_json::Value {
        let mut top = self.header.clone();
        top.insert("strokes".into(), serde_json::Value::Array(Vec::new()));
        serde_json::Value::Object(top)
    }

    /// Roughly what the document takes in memory.
    pub fn memory(&self) -> u64 {
        (self.text.len() + self.strokes.len() * std::mem::size_of::<Range<usize>>()) as u64
    }
}

impl Loaded {
    /// The array's or image's shape.
    pub fn shape(&self) -> Vec<usize> {
        match self {
            Loaded::Array { data, .. } => data.shape().to_vec(),
            Loaded::Image(img) => img.shape().to_vec(),
            Loaded::Rgb(img) => img.shape().to_vec(),
            Loaded::Json(_) | Loaded::Strokes(_) => Vec::new(),
        }
    }
}

/// A folder of files, read only through [`Folder::open_file`], which refuses anything that
/// leads outside it.
#[derive(Debug, Clone)]
pub struct Folder {
    root: PathBuf,
}

impl Folder {
    /// Opens `dir`, which must be an existing folder.
    pub fn new(dir: &Path) -> Result<Self, FileError> {
        let root = dir
            .canonicalize()
            .map_err(|e| FileError::new(dir, format!("cannot open folder: {e}")))?;
        if !root.is_dir() {
            return Err(FileError::new(dir, "is not a folder"));
        }
        Ok(Self { root })
    }

    /// The folder's canonical path.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// Opens a submission folder named on the command line: like [`Folder::new`], but if
    /// `dir` itself is a symbolic link it must lead into the folder that holds it (a committed
    /// `a1 -> ../../course/fixtures/a1-filters` is refused: it would grade the canonical
    /// answers).
    pub fn submission(dir: &Path) -> Result<Self, FileError> {
        let is_link = std::fs::symlink_metadata(dir)
            .map(|m| m.file_type().is_symlink())
            .unwrap_or(false);
        let folder = Self::new(dir)?;
        if is_link {
            let parent = match dir.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let parent = parent
                .canonicalize()
                .map_err(|e| FileError::new(dir, format!("cannot open folder: {e}")))?;
            if !folder.root.starts_with(&parent) {
                return Err(FileError::new(
                    dir,
                    format!(
                        "is a symbolic link to {}, outside the folder that holds it; submit the files themselves",
                        folder.root.display()
                    ),
                ));
            }
        }
        Ok(folder)
    }

    /// The path of `rel` inside the folder, once it is known to be a regular file inside it
    /// (every component of `rel` may be a symbolic link only if where it leads stays inside),
    /// non-empty and not oversized.
    pub fn open_file(&self, rel: &Path, shown: &Path) -> Result<PathBuf, FileError> {
        let path = self.root.join(rel);
        std::fs::symlink_metadata(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => {
                FileError::new(shown, format!("{MISSING} the handout asks for this file"))
            }
            _ => FileError::new(shown, format!("cannot read: {e}")),
        })?;
        let target = path
            .canonicalize()
            .map_err(|_| FileError::new(shown, "is a symbolic link to nothing"))?;
        if !target.starts_with(&self.root) {
            // The file itself, or a folder on its way, is the link.
            let itself = std::fs::symlink_metadata(&path)
                .map(|m| m.file_type().is_symlink())
                .unwrap_or(false);
            return Err(FileError::new(
                shown,
                if itself {
                    "is a symbolic link pointing outside the submission folder; submit the file itself"
                } else {
                    "is reached through a symbolic link pointing outside the submission folder; submit the file itself"
                },
            ));
        }
        let meta = std::fs::metadata(&target)
            .map_err(|e| FileError::new(shown, format!("cannot read: {e}")))?;
        if meta.is_dir() {
            return Err(FileError::new(shown, "is a folder, not a file"));
        }
        if !meta.is_file() {
            return Err(FileError::new(
                shown,
                "is not a regular file (a FIFO, socket or device node)",
            ));
        }
        if meta.len() == 0 {
            return Err(FileError::new(shown, "is empty (0 bytes)"));
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(FileError::new(
                shown,
                format!(
                    "is {} bytes, above the grader's limit of {MAX_FILE_BYTES}",
                    meta.len()
                ),
            ));
        }
        Ok(target)
    }
}

/// Reads `path` as `spec` declares, for an input photo of `height × width`, and checks its
/// dtype, shape, header and that every number is finite. Before any data is read, the size the
/// file's header declares is checked against the declared shape and the photo's budgets (see
/// the module doc). Errors are shown with the name `shown` (the path relative to the
/// submission).
pub fn load(
    path: &Path,
    shown: &Path,
    spec: &FileSpec,
    height: usize,
    width: usize,
) -> Result<Loaded, FileError> {
    let rename = |e: FileError| FileError::new(shown, e.problem);
    let fail = |p: String| FileError::new(shown, p);
    let photo = format!("the photo's {width}×{height} pixels");
    let loaded = match spec.kind {
        FileKind::Png | FileKind::Rgb => {
            let (w, h) = png::read_dimensions(path).map_err(rename)?;
            let (w, h) = (w as usize, h as usize);
            let mut found = vec![h, w];
            if spec.kind == FileKind::Rgb {
                found.push(3);
            }
            if let Some(dims) = &spec.shape {
                check_shape(&found, dims, height, width).map_err(fail)?;
            }
            let pixels = (w as u64) * (h as u64);
            let most = budget(height, width, MAX_PIXELS_PER_PHOTO_PIXEL, MIN_PIXEL_BUDGET);
            if pixels > most {
                return Err(fail(format!(
                    "its header declares {w}×{h} pixels, above the grader's limit of {most} ({MAX_PIXELS_PER_PHOTO_PIXEL} × {photo}, at least {MIN_PIXEL_BUDGET}); write the image at the size the handout asks for"
                )));
            }
            // 8 bytes a pixel (16-bit RGBA, the largest sample layout a PNG decodes to) and
            // 16 MiB for ancillary chunks: the file and the decoder's buffer stay below it.
            let limits = png::PngLimits {
                max_width: w.max(1) as u32,
                max_height: h.max(1) as u32,
                max_alloc: pixels
                    .saturating_mul(8)
                    .saturating_add(16 << 20)
                    .min(MAX_FILE_BYTES),
            };
            if spec.kind == FileKind::Png {
                Loaded::Image(png::read_gray_with_limits(path, &limits).map_err(rename)?)
            } else {
                Loaded::Rgb(png::read_rgb_with_limits(path, &limits).map_err(rename)?)
            }
        }
        FileKind::Npy => {
            let header = npy::read_header(path).map_err(rename)?;
            let dtype = header.dtype.to_string();
            if !spec.dtypes.is_empty() && !spec.dtypes.contains(&dtype) {
                return Err(fail(format!(
                    "dtype is {dtype}, expected {}",
                    spec.dtypes.join(" or ")
                )));
            }
            if let Some(dims) = &spec.shape {
                check_shape(&header.shape, dims, height, width).map_err(fail)?;
            }
            let most = budget(
                height,
                width,
                MAX_ELEMENTS_PER_PHOTO_PIXEL,
                MIN_ELEMENT_BUDGET,
            );
            if header.elements as u64 > most {
                return Err(fail(format!(
                    "its header declares shape {} ({} values), above the grader's limit of {most} values ({MAX_ELEMENTS_PER_PHOTO_PIXEL} × {photo}, at least {MIN_ELEMENT_BUDGET})",
                    shape_text(&header.shape),
                    header.elements
                )));
            }
            let a = npy::read_with_limit(path, header.file_bytes).map_err(|e| {
                if e.problem.starts_with("file is") {
                    fail(format!(
                        "has data after its array: its header declares shape {} of {dtype} ({} bytes in all), the file has more",
                        shape_text(&header.shape),
                        header.file_bytes
                    ))
                } else {
                    rename(e)
                }
            })?;
            let non_finite = a.count_non_finite();
            if non_finite > 0 {
                return Err(fail(format!(
                    "{non_finite} of {} values are NaN or infinite",
                    a.data.len()
                )));
            }
            let data = ArrayD::from_shape_vec(IxDyn(&a.shape), a.data)
                .map_err(|e| fail(format!("inconsistent array: {e}")))?;
            Loaded::Array { data, dtype }
        }
        FileKind::Json => {
            let most = budget(
                height,
                width,
                MAX_JSON_BYTES_PER_PHOTO_PIXEL,
                MIN_JSON_BUDGET,
            )
            .min(MAX_FILE_BYTES);
            let bytes = read_bytes(path, most).map_err(|e| {
                if e.problem.starts_with("file is") {
                    fail(format!(
                        "{}; the grader reads at most {MAX_JSON_BYTES_PER_PHOTO_PIXEL} bytes of JSON per pixel of the photo (at least {MIN_JSON_BUDGET})",
                        e.problem
                    ))
                } else {
                    rename(e)
                }
            })?;
            let invalid = |e: serde_json::Error| {
                fail(format!(
                    "invalid JSON at line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ))
            };
            let document = match String::from_utf8(bytes) {
                Ok(text) => match StrokeDocument::parse(text) {
                    Ok(strokes) => Loaded::Strokes(strokes),
                    Err(text) => Loaded::Json(serde_json::from_str(&text).map_err(invalid)?),
                },
                Err(e) => Loaded::Json(serde_json::from_slice(e.as_bytes()).map_err(invalid)?),
            };
            check_json_header(&document, spec).map_err(fail)?;
            document
        }
    };
    if let Some(dims) = &spec.shape {
        check_shape(&loaded.shape(), dims, height, width).map_err(fail)?;
    }
    Ok(loaded)
}

/// Whether a file already read (`loaded`) is what `spec` declares for a photo of `height ×
/// width`: its dtype, shape and JSON header, the checks of [`load`] that do not need the file.
/// The grader uses it to share one decoded copy of a fixture file read twice, once as the
/// fixture and once as the canonical submission.
pub fn conforms(loaded: &Loaded, spec: &FileSpec, height: usize, width: usize) -> bool {
    let kind = matches!(
        (spec.kind, loaded),
        (FileKind::Png, Loaded::Image(_))
            | (FileKind::Rgb, Loaded::Rgb(_))
            | (FileKind::Npy, Loaded::Array { .. })
            | (FileKind::Json, Loaded::Json(_) | Loaded::Strokes(_))
    );
    let dtype = match loaded {
        Loaded::Array { dtype, .. } => spec.dtypes.is_empty() || spec.dtypes.contains(dtype),
        _ => true,
    };
    let shape = spec
        .shape
        .as_ref()
        .is_none_or(|dims| check_shape(&loaded.shape(), dims, height, width).is_ok());
    let header = match loaded {
        Loaded::Json(_) | Loaded::Strokes(_) => check_json_header(loaded, spec).is_ok(),
        _ => true,
    };
    kind && dtype && shape && header
}

/// A shape as NumPy prints it: `(3,)`, `(256, 256)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn check_json_header(document: &Loaded, spec: &FileSpec) -> Result<(), String> {
    let obj = match document {
        Loaded::Json(value) => value
            .as_object()
            .ok_or("the top level must be a JSON object")?,
        Loaded::Strokes(strokes) => &strokes.header,
        _ => return Err("not a JSON document".into()),
    };
    // A stroke document holds its strokes beside the header.
    let has = |key: &str| {
        obj.contains_key(key) || (key == "strokes" && matches!(document, Loaded::Strokes(_)))
    };
    if let Some(format) = &spec.json_format {
        match obj.get("format").and_then(|f| f.as_str()) {
            Some(f) if f == format => {}
            Some(f) => return Err(format!("\"format\" is \"{f}\", expected \"{format}\"")),
            None => return Err(format!("missing \"format\": \"{format}\" at the top level")),
        }
        if obj.get("version").and_then(|v| v.as_i64()) != Some(1) {
            return Err("\"version\" must be 1".into());
        }
    }
    if let Some(key) = spec.json_required.iter().find(|k| !has(k.as_str())) {
        return Err(format!("missing the required key \"{key}\""));
    }
    Ok(())
}

/// Compares a shape with a declaration; the message gives both.
pub fn check_shape(
    found: &[usize],
    dims: &[Dim],
    height: usize,
    width: usize,
) -> Result<(), String> {
    let expected: Vec<Option<usize>> = dims.iter().map(|d| d.resolve(height, width)).collect();
    let matches = found.len() == expected.len()
        && found
            .iter()
            .zip(&expected)
            .all(|(f, e)| e.is_none_or(|e| e == *f));
    if matches {
        return Ok(());
    }
    let show = |v: Vec<String>| format!("({})", v.join(", "));
    Err(format!(
        "expected shape {}, found {}",
        show(
            expected
                .iter()
                .map(|e| e.map_or("any".into(), |n| n.to_string()))
                .collect()
        ),
        show(found.iter().map(|n| n.to_string()).collect())
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str, kind: FileKind, shape: Option<Vec<Dim>>) -> FileSpec {
        FileSpec {
            name: name.into(),
            kind,
            dtypes: Vec::new(),
            shape,
            json_format: None,
            json_required: Vec::new(),
        }
    }

    #[test]
    fn a_symlinked_stem_folder_or_submission_leading_outside_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let answers = dir.path().join("answers/camera");
        std::fs::create_dir_all(&answers).unwrap();
        std::fs::write(answers.join("gray.npy"), b"x").unwrap();
        let sub = dir.path().join("repo/a1");
        std::fs::create_dir_all(&sub).unwrap();
        std::os::unix::fs::symlink("../../answers/camera", sub.join("camera")).unwrap();
        let folder = Folder::submission(&sub).unwrap();
        let err = folder
            .open_file(Path::new("camera/gray.npy"), Path::new("camera/gray.npy"))
            .unwrap_err();
        assert!(
            err.problem
                .starts_with("is reached through a symbolic link pointing outside"),
            "{err}"
        );
        // A file that is itself such a link is named as one.
        std::os::unix::fs::symlink("../../answers/camera/gray.npy", sub.join("gray.npy")).unwrap();
        let err = folder
            .open_file(Path::new("gray.npy"), Path::new("gray.npy"))
            .unwrap_err();
        assert!(
            err.problem
                .starts_with("is a symbolic link pointing outside"),
            "{err}"
        );
        // A link inside the submission is followed.
        std::fs::create_dir_all(sub.join("real")).unwrap();
        std::fs::write(sub.join("real/gray.npy"), b"x").unwrap();
        std::os::unix::fs::symlink("real", sub.join("coffee")).unwrap();
        assert!(folder
            .open_file(Path::new("coffee/gray.npy"), Path::new("coffee/gray.npy"))
            .is_ok());
        // The submission folder itself a committed link out of the repository.
        let linked = dir.path().join("repo/a2");
        std::os::unix::fs::symlink("../answers", &linked).unwrap();
        let err = Folder::submission(&linked).unwrap_err();
        assert!(
            err.problem.contains("outside the folder that holds it"),
            "{err}"
        );
        std::os::unix::fs::symlink("a1", dir.path().join("repo/a3")).unwrap();
        assert!(Folder::submission(&dir.path().join("repo/a3")).is_ok());
    }

    #[test]
    fn sizes_are_refused_from_the_header_before_decoding() {
        let dir = tempfile::tempdir().unwrap();
        // A PNG header claiming 16384 × 16384 with no pixel data: refused by its header.
        let png_path = dir.path().join("big.png");
        let mut bytes = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
        bytes.extend([0, 0, 0x40, 0, 0, 0, 0x40, 0, 1, 0, 0, 0, 0]);
        std::fs::write(&png_path, &bytes).unwrap();
        let shown = Path::new("big.png");
        let rgb = spec("big.png", FileKind::Rgb, None);
        let err = load(&png_path, shown, &rgb, 256, 256).unwrap_err();
        assert!(
            err.problem
                .contains("declares 16384×16384 pixels, above the grader's limit of 4194304"),
            "{err}"
        );
        let gray = spec(
            "big.png",
            FileKind::Png,
            Some(vec![Dim::Height(0), Dim::Width(0)]),
        );
        let err = load(&png_path, shown, &gray, 256, 256).unwrap_err();
        assert_eq!(
            err.problem,
            "expected shape (256, 256), found (16384, 16384)"
        );

        // A .npy declaring 10^5 × 10^5 values in a 128-byte file.
        let npy_path = dir.path().join("big.npy");
        let mut text =
            b"{'descr': '<f8', 'fortran_order': False, 'shape': (100000, 100000), }".to_vec();
        text.resize(117, b' ');
        text.push(b'\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend((text.len() as u16).to_le_bytes());
        bytes.extend(&text);
        std::fs::write(&npy_path, &bytes).unwrap();
        let any = spec("big.npy", FileKind::Npy, Some(vec![Dim::Any, Dim::Any]));
        let err = load(&npy_path, Path::new("big.npy"), &any, 256, 256).unwrap_err();
        assert!(
            err.problem
                .contains("(10000000000 values), above the grader's limit of 1048576 values"),
            "{err}"
        );
        let hw = spec(
            "big.npy",
            FileKind::Npy,
            Some(vec![Dim::Height(0), Dim::Width(0)]),
        );
        let err = load(&npy_path, Path::new("big.npy"), &hw, 256, 256).unwrap_err();
        assert_eq!(
            err.problem,
            "expected shape (256, 256), found (100000, 100000)"
        );

        // A right header followed by more data than it declares.
        let ok_path = dir.path().join("ok.npy");
        npy::write_f64(&ok_path, &ndarray::Array2::<f64>::zeros((2, 2))).unwrap();
        assert!(load(&ok_path, Path::new("ok.npy"), &any, 4, 4).is_ok());
        let mut long = std::fs::read(&ok_path).unwrap();
        long.extend([0u8; 4096]);
        std::fs::write(&ok_path, &long).unwrap();
        let err = load(&ok_path, Path::new("ok.npy"), &any, 4, 4).unwrap_err();
        assert!(err.problem.starts_with("has data after its array"), "{err}");

        // JSON above 96 bytes a photo pixel (and the 16 MiB floor).
        let json_path = dir.path().join("s.json");
        std::fs::write(&json_path, vec![b' '; (16 << 20) + 1]).unwrap();
        let json = spec("s.json", FileKind::Json, None);
        let err = load(&json_path, Path::new("s.json"), &json, 256, 256).unwrap_err();
        assert!(
            err.problem.contains("above the limit of 16777216 bytes"),
            "{err}"
        );
    }

    #[test]
    fn shape_messages_give_expected_and_found() {
        let dims = [Dim::Height(3), Dim::Width(2)];
        assert_eq!(check_shape(&[259, 258], &dims, 256, 256), Ok(()));
        assert_eq!(
            check_shape(&[256, 256], &dims, 256, 256),
            Err("expected shape (259, 258), found (256, 256)".into())
        );
        assert_eq!(
            check_shape(&[5], &[Dim::Any, Dim::Fixed(2)], 1, 1),
            Err("expected shape (any, 2), found (5)".into())
        );
    }
}
