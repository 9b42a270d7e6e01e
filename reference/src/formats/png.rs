//! PNG images in and out, with MATLAB's gray conversion.
//!
//! Reading accepts every PNG colour type and bit depth (gray, gray+alpha, RGB, RGBA, palette;
//! 1, 2, 4, 8 and 16 bits) through the `image` crate, with [`image::Limits`] so that a header
//! claiming a huge image is refused before any pixel buffer is allocated. Gray values follow
//! MATLAB's `im2double(rgb2gray(imread(f)))`; writing produces 8-bit PNGs with deterministic
//! bytes.
//!
//! References: MATLAB `rgb2gray` (<https://www.mathworks.com/help/matlab/ref/rgb2gray.html>),
//! `im2double`, `imread`; PNG specification (W3C, 2nd ed.), §11.2.2 (IHDR).

use std::io::Cursor;
use std::path::Path;

use image::codecs::png::{CompressionType, FilterType, PngDecoder, PngEncoder};
use image::{DynamicImage, ExtendedColorType, ImageDecoder, ImageEncoder, ImageError};
use ndarray::{Array2, Array3};

use super::{read_bytes, write_atomic, FileError};

/// Weights of R, G and B in MATLAB's `rgb2gray`: the first row of the inverse of the NTSC
/// YIQ matrix, as MATLAB and Octave compute them.
pub const GRAY_WEIGHTS: [f64; 3] = [0.298936021293775, 0.587043074451121, 0.114020904255103];

/// Limits applied while reading a PNG; a file over any of them is refused before decoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PngLimits {
    /// Largest accepted width in pixels (default 16384).
    pub max_width: u32,
    /// Largest accepted height in pixels (default 16384).
    pub max_height: u32,
    /// Largest accepted file size and decoded pixel buffer, in bytes (default 1 GiB).
    pub max_alloc: u64,
}

impl Default for PngLimits {
    fn default() -> Self {
        Self {
            max_width: 16384,
            max_height: 16384,
            max_alloc: 1 << 30,
        }
    }
}

/// Decoded pixels, alpha already dropped, palette already expanded, bit depths below 8
/// already scaled to 8 bits by the PNG decoder.
enum Pixels {
    Gray8(Vec<u8>),
    Rgb8(Vec<u8>),
    Gray16(Vec<u16>),
    Rgb16(Vec<u16>),
}

/// A decoded PNG: `(height, width)` and its samples in row-major order.
struct Decoded {
    height: usize,
    width: usize,
    pixels: Pixels,
}

/// Reads a PNG as a gray image, as MATLAB's `im2double(rgb2gray(imread(f)))` gives it.
///
/// - 8-bit colour: `round(0.298936021293775·R + 0.587043074451121·G + 0.114020904255103·B) / 255`,
///   rounding half away from zero as MATLAB's conversion to `uint8` does.
/// - 16-bit colour: the same formula on the 16-bit values, divided by 65535.
/// - Gray: `v / 255` (or `v / 65535`); 1-, 2- and 4-bit gray are first scaled to 8 bits
///   (`v · 255 / (2^depth − 1)`, so a 1-bit white pixel is 1.0).
/// - Palette images are expanded to RGB (or gray+alpha / RGBA with a `tRNS` chunk).
/// - Alpha is ignored, as MATLAB's `imread` returns it separately and `rgb2gray` never sees
///   it: a transparent pixel gives the gray of its stored colour.
///
/// Uses [`PngLimits::default`]. Returns an `(H, W)` array with values in [0, 1].
///
/// References: MATLAB `rgb2gray` and `im2double` documentation.
pub fn read_gray(path: &Path) -> Result<Array2<f64>, FileError> {
    read_gray_with_limits(path, &PngLimits::default())
}

/// [`read_gray`] with explicit [`PngLimits`].
pub fn read_gray_with_limits(path: &Path, limits: &PngLimits) -> Result<Array2<f64>, FileError> {
    let d = decode(path, limits)?;
    let values: Vec<f64> = match d.pixels {
        Pixels::Gray8(v) => v.iter().map(|&g| f64::from(g) / 255.0).collect(),
        Pixels::Gray16(v) => v.iter().map(|&g| f64::from(g) / 65535.0).collect(),
        Pixels::Rgb8(v) => v
            .chunks_exact(3)
            .map(|p| gray_level(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) / 255.0)
            .collect(),
        Pixels::Rgb16(v) => v
            .chunks_exact(3)
            .map(|p| gray_level(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) / 65535.0)
            .collect(),
    };
    Array2::from_shape_vec((d.height, d.width), values)
        .map_err(|e| FileError::new(path, format!("decoded pixels do not fill the image: {e}")))
}

/// Reads a PNG as an `(H, W, 3)` RGB array with values in [0, 1] (`v / 255`, or `v / 65535`
/// for 16-bit files). Gray images are replicated to three channels, palettes expanded, alpha
/// ignored (see [`read_gray`]). Uses [`PngLimits::default`].
///
/// References: MATLAB `im2double(imread(f))`.
pub fn read_rgb(path: &Path) -> Result<Array3<f64>, FileError> {
    read_rgb_with_limits(path, &PngLimits::default())
}

/// [`read_rgb`] with explicit [`PngLimits`].
pub fn read_rgb_with_limits(path: &Path, limits: &PngLimits) -> Result<Array3<f64>, FileError> {
    let d = decode(path, limits)?;
    let values: Vec<f64> = match d.pixels {
        Pixels::Gray8(v) => v.iter().flat_map(|&g| [f64::from(g) / 255.0; 3]).collect(),
        Pixels::Gray16(v) => v
            .iter()
            .flat_map(|&g| [f64::from(g) / 65535.0; 3])
            .collect(),
        Pixels::Rgb8(v) => v.iter().map(|&c| f64::from(c) / 255.0).collect(),
        Pixels::Rgb16(v) => v.iter().map(|&c| f64::from(c) / 65535.0).collect(),
    };
    Array3::from_shape_vec((d.height, d.width, 3), values)
        .map_err(|e| FileError::new(path, format!("decoded pixels do not fill the image: {e}")))
}

/// Converts an `(H, W, 3)` RGB image with values in [0, 1] that are multiples of 1/255 (what
/// [`read_rgb`] gives for an 8-bit file) to gray exactly as [`read_gray`] would:
/// `round(w · 255·rgb) / 255` with the [`GRAY_WEIGHTS`].
///
/// Channels beyond the third are ignored; an array with fewer than three channels is taken as
/// gray already and its first channel returned (zeros if it has none).
///
/// References: MATLAB `rgb2gray` documentation.
pub fn rgb_to_gray(rgb: &Array3<f64>) -> Array2<f64> {
    let (h, w, c) = rgb.dim();
    Array2::from_shape_fn((h, w), |(y, x)| match c {
        0 => 0.0,
        1 | 2 => rgb[[y, x, 0]],
        _ => {
            gray_level(
                255.0 * rgb[[y, x, 0]],
                255.0 * rgb[[y, x, 1]],
                255.0 * rgb[[y, x, 2]],
            ) / 255.0
        }
    })
}

/// MATLAB's `rgb2gray` on integer-valued samples: the weighted sum rounded half away from zero.
fn gray_level(r: f64, g: f64, b: f64) -> f64 {
    (GRAY_WEIGHTS[0] * r + GRAY_WEIGHTS[1] * g + GRAY_WEIGHTS[2] * b).round()
}

/// Converts an intensity in [0, 1] to an 8-bit sample: `round(clamp(v, 0, 1) · 255)`, NaN → 0.
pub fn to_u8(v: f64) -> u8 {
    if v.is_nan() {
        0
    } else {
        // In [0, 255] after the clamp, so the cast is exact.
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

/// Writes an `(H, W)` intensity image as an 8-bit gray PNG, each value through [`to_u8`].
/// The bytes depend only on the pixel values; the file is written atomically.
pub fn write_gray(path: &Path, img: &Array2<f64>) -> Result<(), FileError> {
    let (h, w) = img.dim();
    let data: Vec<u8> = img.iter().map(|&v| to_u8(v)).collect();
    encode(path, w, h, ExtendedColorType::L8, &data)
}

/// Writes an `(H, W, 3)` RGB image with values in [0, 1] as an 8-bit RGB PNG, each value
/// through [`to_u8`]. Refuses any other number of channels.
pub fn write_rgb(path: &Path, img: &Array3<f64>) -> Result<(), FileError> {
    let (h, w, c) = img.dim();
    if c != 3 {
        return Err(FileError::new(
            path,
            format!("expected an (H, W, 3) RGB array, found shape ({h}, {w}, {c})"),
        ));
    }
    let data: Vec<u8> = img.iter().map(|&v| to_u8(v)).collect();
    encode(path, w, h, ExtendedColorType::Rgb8, &data)
}

/// Writes `width × height` RGB pixels (`data` row-major, 3 bytes a pixel) as an 8-bit RGB PNG.
pub fn write_rgb8(path: &Path, width: u32, height: u32, data: &[u8]) -> Result<(), FileError> {
    let expected = u64::from(width) * u64::from(height) * 3;
    if data.len() as u64 != expected {
        return Err(FileError::new(
            path,
            format!(
                "{width}×{height} RGB pixels need {expected} bytes, {} given",
                data.len()
            ),
        ));
    }
    encode(
        path,
        width as usize,
        height as usize,
        ExtendedColorType::Rgb8,
        data,
    )
}

/// Encodes 8-bit samples with fixed settings (default compression, adaptive filter), so the
/// same pixels always give the same bytes, and writes them atomically.
fn encode(
    path: &Path,
    width: usize,
    height: usize,
    color: ExtendedColorType,
    data: &[u8],
) -> Result<(), FileError> {
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(FileError::new(
            path,
            format!("{width}×{height} is too large for a PNG"),
        ));
    };
    if w == 0 || h == 0 {
        return Err(FileError::new(
            path,
            format!("cannot write an empty {width}×{height} image as PNG"),
        ));
    }
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Default, FilterType::Adaptive)
        .write_image(data, w, h, color)
        .map_err(|e| FileError::new(path, format!("cannot encode PNG: {e}")))?;
    write_atomic(path, &bytes)
}

/// The 8-byte PNG signature.
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Reads and decodes `path` within `limits`.
fn decode(path: &Path, limits: &PngLimits) -> Result<Decoded, FileError> {
    let bytes = read_bytes(path, limits.max_alloc)?;
    check_header(path, &bytes, limits)?;

    let mut image_limits = image::Limits::default();
    image_limits.max_image_width = Some(limits.max_width);
    image_limits.max_image_height = Some(limits.max_height);
    image_limits.max_alloc = Some(limits.max_alloc);
    let decoder = PngDecoder::with_limits(Cursor::new(&bytes), image_limits)
        .map_err(|e| decode_error(path, e))?;
    let needed = decoder.total_bytes();
    if needed > limits.max_alloc {
        return Err(FileError::new(
            path,
            format!(
                "decoding this PNG needs {needed} bytes, above the limit of {} bytes",
                limits.max_alloc
            ),
        ));
    }
    let img = DynamicImage::from_decoder(decoder).map_err(|e| decode_error(path, e))?;

    let (width, height) = (img.width() as usize, img.height() as usize);
    let every = |raw: &[u8], step: usize| raw.iter().step_by(step).copied().collect::<Vec<_>>();
    let every16 = |raw: &[u16], step: usize| raw.iter().step_by(step).copied().collect::<Vec<_>>();
    let rgb_of_rgba8 = |raw: &[u8]| {
        raw.chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect()
    };
    let rgb_of_rgba16 = |raw: &[u16]| {
        raw.chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect()
    };
    let pixels = match &img {
        DynamicImage::ImageLuma8(b) => Pixels::Gray8(b.as_raw().clone()),
        DynamicImage::ImageLumaA8(b) => Pixels::Gray8(every(b.as_raw(), 2)),
        DynamicImage::ImageRgb8(b) => Pixels::Rgb8(b.as_raw().clone()),
        DynamicImage::ImageRgba8(b) => Pixels::Rgb8(rgb_of_rgba8(b.as_raw())),
        DynamicImage::ImageLuma16(b) => Pixels::Gray16(b.as_raw().clone()),
        DynamicImage::ImageLumaA16(b) => Pixels::Gray16(every16(b.as_raw(), 2)),
        DynamicImage::ImageRgb16(b) => Pixels::Rgb16(b.as_raw().clone()),
        DynamicImage::ImageRgba16(b) => Pixels::Rgb16(rgb_of_rgba16(b.as_raw())),
        other => {
            return Err(FileError::new(
                path,
                format!("unsupported PNG colour type {:?}", other.color()),
            ))
        }
    };
    Ok(Decoded {
        height,
        width,
        pixels,
    })
}

/// The `(width, height)` a PNG's header declares, read from its first 24 bytes only (PNG spec
/// §5.2, §11.2.2): what a caller compares with the size it expects before anything is decoded.
///
/// Errors: a non-regular file, a file that is not a PNG, a header cut off.
pub fn read_dimensions(path: &Path) -> Result<(u32, u32), FileError> {
    header_dimensions(path, &super::read_prefix(path, 24)?)
}

/// Checks the signature and the IHDR dimensions by hand (PNG spec §5.2, §11.2.2), so that the
/// two most common problems, a file that is not a PNG and a header claiming an image above the
/// limits, get a message naming what was found.
fn check_header(path: &Path, bytes: &[u8], limits: &PngLimits) -> Result<(), FileError> {
    let (width, height) = header_dimensions(path, bytes)?;
    if width > limits.max_width || height > limits.max_height {
        return Err(FileError::new(
            path,
            format!(
                "PNG claims {width}×{height} pixels, above the limit of {}×{}",
                limits.max_width, limits.max_height
            ),
        ));
    }
    Ok(())
}

/// `(width, height)` from the IHDR chunk at the start of `bytes`.
fn header_dimensions(path: &Path, bytes: &[u8]) -> Result<(u32, u32), FileError> {
    if bytes.len() < SIGNATURE.len() || bytes[..8] != SIGNATURE {
        if SIGNATURE.starts_with(bytes) {
            return Err(FileError::new(
                path,
                format!("truncated PNG: the file has only {} bytes", bytes.len()),
            ));
        }
        return Err(FileError::new(
            path,
            format!("not a PNG file ({}); save the image as PNG", sniff(bytes)),
        ));
    }
    // Signature, then the IHDR chunk: length (4), type "IHDR" (4), width (4), height (4).
    let Some(ihdr) = bytes.get(8..24) else {
        return Err(FileError::new(
            path,
            format!(
                "truncated PNG: the file ends inside its header ({} bytes)",
                bytes.len()
            ),
        ));
    };
    if &ihdr[4..8] != b"IHDR" {
        return Err(FileError::new(
            path,
            "corrupt PNG: the first chunk is not IHDR",
        ));
    }
    let width = u32::from_be_bytes([ihdr[8], ihdr[9], ihdr[10], ihdr[11]]);
    let height = u32::from_be_bytes([ihdr[12], ihdr[13], ihdr[14], ihdr[15]]);
    Ok((width, height))
}

/// Names the kind of a non-PNG file from its first bytes, for the error message.
fn sniff(bytes: &[u8]) -> &'static str {
    const KINDS: [(&[u8], &str); 7] = [
        (b"\xff\xd8\xff", "it looks like a JPEG"),
        (b"GIF8", "it looks like a GIF"),
        (b"BM", "it looks like a BMP"),
        (b"II*\0", "it looks like a TIFF"),
        (b"MM\0*", "it looks like a TIFF"),
        (b"\x93NUMPY", "it looks like a NumPy .npy array"),
        (b"RIFF", "it looks like a WebP or other RIFF file"),
    ];
    if bytes.is_empty() {
        return "the file is empty";
    }
    KINDS
        .iter()
        .find(|(magic, _)| bytes.starts_with(magic))
        .map_or("the first bytes are not the PNG signature", |(_, kind)| {
            kind
        })
}

/// Words for a decoding failure.
fn decode_error(path: &Path, e: ImageError) -> FileError {
    let text = e.to_string();
    let problem = match &e {
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "truncated PNG: the file ends before the image data does".to_string()
        }
        ImageError::Limits(_) => format!("PNG is above the decoding limits: {text}"),
        _ => format!("corrupt PNG: {text}"),
    };
    FileError::new(path, problem)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn gray_of_pure_red_and_blue() {
        // 0.298936021293775·255 = 76.2287 → 76; 0.114020904255103·255 = 29.0753 → 29.
        assert_eq!(gray_level(255.0, 0.0, 0.0), 76.0);
        assert_eq!(gray_level(0.0, 0.0, 255.0), 29.0);
        // 0.587043074451121·255 = 149.6960 → 150.
        assert_eq!(gray_level(0.0, 255.0, 0.0), 150.0);
        // The weights sum to 0.999999999999999, white stays 255 after rounding.
        assert_eq!(gray_level(255.0, 255.0, 255.0), 255.0);
    }

    #[test]
    fn gray_rounds_half_away_from_zero() {
        // (1, 1, 1) → 0.999999999999999 → 1; (0, 1, 0) → 0.587 → 1; (1, 0, 0) → 0.299 → 0.
        assert_eq!(gray_level(1.0, 1.0, 1.0), 1.0);
        assert_eq!(gray_level(0.0, 1.0, 0.0), 1.0);
        assert_eq!(gray_level(1.0, 0.0, 0.0), 0.0);
        // A sum of exactly 2.5 rounds up to 3, as MATLAB's uint8() does (not to even).
        assert_eq!((2.5f64).round(), 3.0);
    }

    #[test]
    fn rgb_to_gray_matches_the_formula() {
        let mut rgb = Array3::<f64>::zeros((1, 2, 3));
        rgb[[0, 0, 0]] = 1.0; // red
        rgb[[0, 1, 2]] = 1.0; // blue
        let g = rgb_to_gray(&rgb);
        assert_eq!(g, array![[76.0 / 255.0, 29.0 / 255.0]]);
    }

    #[test]
    fn rgb_to_gray_is_exact_on_every_8_bit_level() {
        // 255·(v/255) is v again for every v, so the formula sees the same integers as
        // read_gray does.
        for v in 0..=255u32 {
            let c = f64::from(v) / 255.0;
            assert_eq!(255.0 * c, f64::from(v), "v = {v}");
        }
    }

    #[test]
    fn to_u8_clamps_rounds_and_zeroes_nan() {
        assert_eq!(to_u8(f64::NAN), 0);
        assert_eq!(to_u8(-0.5), 0);
        assert_eq!(to_u8(1.5), 255);
        assert_eq!(to_u8(f64::INFINITY), 255);
        // 0.5·255 = 127.5 → 128 (half away from zero).
        assert_eq!(to_u8(0.5), 128);
        assert_eq!(to_u8(1.0 / 255.0), 1);
    }

    #[test]
    fn sniff_names_common_formats() {
        assert_eq!(sniff(b"\xff\xd8\xff\xe0rest"), "it looks like a JPEG");
        assert_eq!(sniff(b""), "the file is empty");
        assert_eq!(sniff(b"hello"), "the first bytes are not the PNG signature");
    }

    #[test]
    fn dimensions_come_from_the_header_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("g.png");
        write_gray(&path, &Array2::zeros((3, 5))).unwrap();
        assert_eq!(read_dimensions(&path).unwrap(), (5, 3));
        // A header claiming 16384 × 16384 with no pixel data after it: read, never decoded.
        let mut bytes = std::fs::read(&path).unwrap()[..24].to_vec();
        bytes[16..24].copy_from_slice(&[0, 0, 0x40, 0, 0, 0, 0x40, 0]);
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(read_dimensions(&path).unwrap(), (16384, 16384));
        std::fs::write(&path, b"\x93NUMPY").unwrap();
        assert!(read_dimensions(&path)
            .unwrap_err()
            .problem
            .contains("NumPy .npy array"));
    }

    #[test]
    fn gray_round_trip_through_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("g.png");
        // 0.2·255 = 51, 0.7·255 = 178.5 → 179, NaN → 0, 2.0 → 255.
        let img = array![[0.2, 0.7], [f64::NAN, 2.0]];
        write_gray(&path, &img).unwrap();
        let back = read_gray(&path).unwrap();
        assert_eq!(back, array![[51.0 / 255.0, 179.0 / 255.0], [0.0, 1.0]]);
    }
}
