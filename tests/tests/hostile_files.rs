//! Hostile submitted files (issue 17): files whose header declares far more than the photo
//! (a 16384 × 16384 PNG, a `.npy` declaring 33.5 M values, a 200 MB JSON), each
//! graded by `npar-grade` under `ulimit -v` 2 GiB. Each must be refused from its header with
//! a message naming the file, the size found and the limit, while the other checks of the
//! submission still score (the canonical files), in bounded time. Before the header checks the
//! RGB case tried to allocate 6.4 GB (650 s and 7.1 GB resident without a limit, SIGABRT under
//! the 2 GiB limit, the whole grade lost).

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use npar_tests::{bin, copy_tree, project_root};
use serde_json::Value;

/// Far more than grading any of these submissions takes, far less than the unbounded work.
const HANG: Duration = Duration::from_secs(120);

/// Memory the grader may map (`ulimit -v`, KiB): 2 GiB.
const MEMORY_KIB: u64 = 2 << 20;

/// A valid 16384 × 16384 1-bit gray PNG (33.5 MB with stored deflate blocks), which a
/// decoder expands to 268 MB of 8-bit gray and the grader's readers to 2.1 GB (gray) or
/// 6.4 GB (RGB) of f64.
fn huge_png(path: &Path) {
    const SIDE: u32 = 16384;
    let row = 1 + SIDE as usize / 8;
    let raw_len = row * SIDE as usize;
    let mut zlib = vec![0x78, 0x01];
    let mut left = raw_len;
    while left > 0 {
        // Stored blocks of zeros: every row is filter byte 0 then black pixels.
        let n = left.min(65535);
        zlib.push(u8::from(left == n));
        zlib.extend((n as u16).to_le_bytes());
        zlib.extend((!(n as u16)).to_le_bytes());
        zlib.resize(zlib.len() + n, 0);
        left -= n;
    }
    // Adler-32 of zeros: a stays 1, b grows by 1 a byte.
    let b = (raw_len % 65521) as u32;
    zlib.extend(((b << 16) | 1).to_be_bytes());
    let mut ihdr = SIDE.to_be_bytes().to_vec();
    ihdr.extend(SIDE.to_be_bytes());
    ihdr.extend([1, 0, 0, 0, 0]);
    let mut file = std::fs::File::create(path).unwrap();
    file.write_all(b"\x89PNG\r\n\x1a\n").unwrap();
    for (kind, data) in [(&b"IHDR"[..], &ihdr[..]), (b"IDAT", &zlib), (b"IEND", &[])] {
        file.write_all(&(data.len() as u32).to_be_bytes()).unwrap();
        file.write_all(kind).unwrap();
        file.write_all(data).unwrap();
        file.write_all(&crc32(kind, data).to_be_bytes()).unwrap();
    }
}

/// CRC-32 (PNG spec, annex D) of a chunk's type and data.
fn crc32(kind: &[u8], data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in kind.iter().chain(data) {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                0xedb8_8320 ^ (crc >> 1)
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A sparse `.npy` file declaring `shape` of `descr`, its data all zeros (no disk used).
fn sparse_npy(path: &Path, descr: &str, shape: &str, data_bytes: u64) {
    let mut text =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}").into_bytes();
    while (10 + text.len() + 1) % 64 != 0 {
        text.push(b' ');
    }
    text.push(b'\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((text.len() as u16).to_le_bytes());
    bytes.extend(&text);
    std::fs::write(path, &bytes).unwrap();
    let file = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    file.set_len(bytes.len() as u64 + data_bytes).unwrap();
}

/// Grades `submission` for `assignment` under the memory limit; returns the report and the
/// time it took. The grader must exit 0 (graded). [`HANG`] only guards against the old
/// behaviour (650 s for the RGB case): grading the two photos' other checks takes 2-10 s in
/// the debug build, more on a loaded CI machine, and speed is measured in the benchmarks.
fn grade_limited(assignment: &str, submission: &Path) -> (Value, Duration) {
    let start = Instant::now();
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(bin("npar-grade"))
        .args([assignment, submission.to_str().unwrap(), "--format", "json"])
        .current_dir(project_root())
        .env("NPAR_HOME", project_root())
        .output()
        .unwrap();
    let took = start.elapsed();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < HANG, "{took:?}");
    (serde_json::from_slice(&out.stdout).unwrap(), took)
}

/// The canonical answers of `assignment` with `file` of `stem` replaced by `make`.
fn submission_with(
    folder: &str,
    stem: &str,
    file: &str,
    make: impl Fn(&Path),
) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&project_root().join("fixtures").join(folder), dir.path());
    make(&dir.path().join(stem).join(file));
    dir
}

/// Every check reading `stem/file` is an error containing `needle`; some other check scores.
fn refused(report: &Value, stem: &str, file: &str, needle: &str) {
    let shown = format!("{stem}/{file}");
    let checks = report["checks"].as_array().unwrap();
    let hit: Vec<&Value> = checks
        .iter()
        .filter(|c| c["message"].as_str().unwrap().contains(&shown))
        .collect();
    assert!(!hit.is_empty(), "no check names {shown}: {report:#}");
    for c in hit {
        assert_eq!(c["status"], "error", "{c}");
        assert!(c["message"].as_str().unwrap().contains(needle), "{c}");
    }
    assert!(report["score"].as_f64().unwrap() > 0.0, "{report:#}");
}

#[test]
fn a_huge_png_as_an_rgb_file_without_a_declared_size_is_refused_from_its_header() {
    let sub = submission_with("a8-pixelart", "astronaut", "pixelart.png", huge_png);
    let (report, _) = grade_limited("a8", sub.path());
    refused(
        &report,
        "astronaut",
        "pixelart.png",
        "its header declares 16384×16384 pixels, above the grader's limit of 4194304",
    );
}

#[test]
fn a_huge_png_as_a_declared_rgb_or_gray_file_is_refused_from_its_header() {
    let sub = submission_with("a7-oil", "chelsea", "relief.png", huge_png);
    let (report, _) = grade_limited("a7", sub.path());
    refused(
        &report,
        "chelsea",
        "relief.png",
        "expected shape (170, 256, 3), found (16384, 16384, 3)",
    );
    let sub = submission_with("a4-tessellation", "chelsea", "curves_etf.png", huge_png);
    let (report, _) = grade_limited("a4", sub.path());
    refused(
        &report,
        "chelsea",
        "curves_etf.png",
        "expected shape (170, 256), found (16384, 16384)",
    );
}

#[test]
fn a_npy_declaring_too_many_values_is_refused_before_its_data_is_read() {
    // 128 MiB of float32 regions (N, 4), a sparse file: 33.5 M values, 268 MB as f64.
    let sub = submission_with("a2-halftone", "camera", "regions.npy", |p| {
        sparse_npy(p, "<f4", "(8388608, 4)", 128 << 20)
    });
    let (report, _) = grade_limited("a2", sub.path());
    refused(
        &report,
        "camera",
        "regions.npy",
        "its header declares shape (8388608, 4) (33554432 values), above the grader's limit of 1048576 values",
    );
    // A declared (H, W) array of 128 MiB whose header gives another shape.
    let sub = submission_with("a7-oil", "chelsea", "height.npy", |p| {
        sparse_npy(p, "<f8", "(4096, 4096)", 128 << 20)
    });
    let (report, _) = grade_limited("a7", sub.path());
    refused(
        &report,
        "chelsea",
        "height.npy",
        "expected shape (170, 256), found (4096, 4096)",
    );
}

#[test]
fn a_json_file_far_above_the_photo_is_refused_by_its_size() {
    let sub = submission_with("a6-impressionist", "chelsea", "strokes.json", |p| {
        let file = std::fs::File::create(p).unwrap();
        file.set_len(200 << 20).unwrap();
    });
    let (report, _) = grade_limited("a6", sub.path());
    refused(
        &report,
        "chelsea",
        "strokes.json",
        "file is 209715200 bytes, above the limit of 16777216 bytes",
    );
}
