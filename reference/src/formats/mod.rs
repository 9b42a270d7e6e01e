//! File formats shared by every assignment and the grader: PNG images, NumPy `.npy` arrays,
//! JSON documents with a `format`/`version` header, and SVG drawings.

use std::path::{Path, PathBuf};

/// A file could not be read or written. The message names the file and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct FileError {
    /// The file concerned.
    pub path: PathBuf,
    /// What is wrong with it, in words a student can act on.
    pub problem: String,
}

impl FileError {
    /// An error about `path`.
    pub fn new(path: impl AsRef<Path>, problem: impl Into<String>) -> Self {
        Self {
            path: path.as_ref().to_path_buf(),
            problem: problem.into(),
        }
    }
}

pub mod json;
pub mod npy;
pub mod png;
pub mod svg;

use std::fs;
use std::io::{self, Read, Write};

/// Largest file [`read_bytes`] is asked to read by the readers in this module: 1 GiB.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 1 << 30;

/// Writes `bytes` to `path` atomically: into a temporary file in the same directory, then
/// renamed over `path`, so a reader never sees a half-written file. Missing parent directories
/// are created.
///
/// Errors name `path` and the failing step (creating the directory, writing, renaming).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if path.is_dir() {
        return Err(FileError::new(
            path,
            "is a directory, cannot write a file there",
        ));
    }
    fs::create_dir_all(parent).map_err(|e| {
        FileError::new(
            path,
            format!("cannot create directory {}: {e}", parent.display()),
        )
    })?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".npar-").suffix(".tmp");
    #[cfg(unix)]
    {
        // NamedTempFile defaults to 0o600; outputs are ordinary files (0o666 masked by the umask).
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder
        .tempfile_in(parent)
        .map_err(|e| FileError::new(path, format!("cannot create a temporary file: {e}")))?;
    tmp.write_all(bytes)
        .and_then(|()| tmp.flush())
        .map_err(|e| FileError::new(path, format!("cannot write: {e}")))?;
    tmp.persist(path)
        .map_err(|e| FileError::new(path, format!("cannot rename into place: {}", e.error)))?;
    Ok(())
}

/// Opens `path` for reading once it is known to be a regular file: opened without blocking
/// (a FIFO or a device never stalls or floods the reader) and refused by what `fstat` says of
/// the open file, so a folder, a FIFO, a socket or a device node is never read.
pub fn open_regular(path: &Path) -> Result<(fs::File, fs::Metadata), FileError> {
    let mut options = fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| open_error(path, &e))?;
    let meta = file
        .metadata()
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    if meta.is_dir() {
        return Err(FileError::new(path, "is a directory, not a file"));
    }
    if !meta.is_file() {
        return Err(FileError::new(
            path,
            "is not a regular file (a FIFO, socket or device node)",
        ));
    }
    Ok((file, meta))
}

/// Reads the whole file at `path`, refusing before reading anything a missing path, a
/// directory or any other non-regular file ([`open_regular`]), or a file larger than
/// `max_bytes` (checked from the open file's metadata, and again while reading in case the
/// file grows).
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let (file, meta) = open_regular(path)?;
    if meta.len() > max_bytes {
        return Err(FileError::new(
            path,
            format!(
                "file is {} bytes, above the limit of {max_bytes} bytes",
                meta.len()
            ),
        ));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(FileError::new(
            path,
            format!("file grew above the limit of {max_bytes} bytes while being read"),
        ));
    }
    Ok(bytes)
}

/// The first `n` bytes of the regular file at `path` (fewer if the file is shorter).
pub fn read_prefix(path: &Path, n: u64) -> Result<Vec<u8>, FileError> {
    let (file, _) = open_regular(path)?;
    let mut bytes = Vec::new();
    file.take(n)
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    Ok(bytes)
}

/// The message for a file that cannot be opened.
fn open_error(path: &Path, e: &io::Error) -> FileError {
    match e.kind() {
        io::ErrorKind::NotFound => FileError::new(path, "file not found"),
        io::ErrorKind::PermissionDenied => FileError::new(path, "permission denied"),
        _ => FileError::new(path, format!("cannot open: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_creates_parents_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b/c.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        // Only the file itself is left in the directory: no temporary files.
        assert_eq!(fs::read_dir(dir.path().join("a/b")).unwrap().count(), 1);
    }

    #[test]
    fn write_atomic_refuses_a_directory() {
        let dir = tempfile::tempdir().unwrap();
        let err = write_atomic(dir.path(), b"x").unwrap_err();
        assert_eq!(err.path, dir.path());
        assert!(err.problem.contains("is a directory"), "{err}");
    }

    #[test]
    fn read_bytes_checks_existence_kind_and_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.bin");
        fs::write(&path, [1u8, 2, 3, 4]).unwrap();
        assert_eq!(read_bytes(&path, 4).unwrap(), vec![1, 2, 3, 4]);

        let err = read_bytes(&path, 3).unwrap_err();
        assert_eq!(err.problem, "file is 4 bytes, above the limit of 3 bytes");

        let missing = dir.path().join("missing.png");
        let err = read_bytes(&missing, 10).unwrap_err();
        assert_eq!(err.path, missing);
        assert_eq!(err.problem, "file not found");
        assert!(err.to_string().contains("missing.png: file not found"));

        let err = read_bytes(dir.path(), 10).unwrap_err();
        assert_eq!(err.problem, "is a directory, not a file");
    }

    #[test]
    fn read_bytes_refuses_a_fifo_and_a_device_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("out.npy");
        let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
        // SAFETY: mkfifo(3) on a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        // No writer ever opens it: a blocking open would hang here forever.
        let err = read_bytes(&fifo, 10).unwrap_err();
        assert_eq!(
            err.problem,
            "is not a regular file (a FIFO, socket or device node)"
        );
        let err = read_prefix(Path::new("/dev/zero"), 10).unwrap_err();
        assert_eq!(
            err.problem,
            "is not a regular file (a FIFO, socket or device node)"
        );
    }
}
