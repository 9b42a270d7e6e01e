//! Conformance of `npar_ref::filters` with MATLAB, checked against captured outputs of
//! GNU Octave 7.3 + image 2.14 (`tests/data/filters/make_octave.m`) where Octave follows
//! MATLAB, and of NumPy/SciPy (`tests/data/filters/make_scipy.py`) where it does not.
//!
//! Inputs are two crops of fixture photos in MATLAB gray (`im2double(rgb2gray(imread(f)))`):
//! A = astronaut rows 101–118, columns 121–135 (18×15); B = chelsea rows 61–73, columns
//! 81–97 (13×17); kernels are fixed random 3×3, 5×5, 1×7, 4×3 and 2×2 matrices.
//! Each data set is `<stem>.json` (array names and shapes, in file order) plus `<stem>.bin`
//! (row-major little-endian `f64`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use ndarray::{s, Array2};
use npar_ref::filters::{
    conv2, fspecial, imfilter, imgradient, imgradientxy, Boundary, FilterMode, GradientMethod,
    ImfilterOptions, Kernel, OutputSize, Shape,
};

/// Largest allowed absolute difference wherever the reference follows MATLAB.
const TOLERANCE: f64 = 1e-12;

/// Largest allowed difference of gradient directions in degrees: values reach 180 and
/// atan2 magnifies last-bit differences of small gradients (measured: 1.6e-12).
const ANGLE_TOLERANCE: f64 = 1e-10;

struct Arrays(BTreeMap<String, Array2<f64>>);

impl Arrays {
    fn load(stem: &str) -> Arrays {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/filters");
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(format!("{stem}.json"))).unwrap())
                .unwrap();
        assert_eq!(meta["format"], "npar-test-arrays");
        let raw = std::fs::read(dir.join(format!("{stem}.bin"))).unwrap();
        let values: Vec<f64> = raw
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let mut at = 0;
        let mut arrays = BTreeMap::new();
        for entry in meta["arrays"].as_array().unwrap() {
            let rows = entry["rows"].as_u64().unwrap() as usize;
            let cols = entry["cols"].as_u64().unwrap() as usize;
            let data = values[at..at + rows * cols].to_vec();
            at += rows * cols;
            let name = entry["name"].as_str().unwrap().to_string();
            arrays.insert(name, Array2::from_shape_vec((rows, cols), data).unwrap());
        }
        assert_eq!(
            at,
            values.len(),
            "{stem}.bin holds exactly the listed arrays"
        );
        Arrays(arrays)
    }

    fn get(&self, name: &str) -> &Array2<f64> {
        self.0
            .get(name)
            .unwrap_or_else(|| panic!("no array {name}"))
    }

    /// `(name split at '/', array)` for every name starting with `prefix/`.
    fn cases<'a>(
        &'a self,
        prefix: &'a str,
    ) -> impl Iterator<Item = (Vec<&'a str>, &'a Array2<f64>)> + 'a {
        self.0
            .iter()
            .filter(move |(name, _)| name.starts_with(&format!("{prefix}/")))
            .map(|(name, a)| (name.split('/').skip(1).collect(), a))
    }
}

fn max_abs_diff(got: &Array2<f64>, expected: &Array2<f64>) -> f64 {
    assert_eq!(got.dim(), expected.dim());
    got.iter()
        .zip(expected)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn assert_close(what: &str, got: &Array2<f64>, expected: &Array2<f64>, tolerance: f64) {
    assert_eq!(got.dim(), expected.dim(), "{what}: shape");
    let worst = max_abs_diff(got, expected);
    assert!(worst <= tolerance, "{what}: max abs error {worst:e}");
}

fn boundary(name: &str) -> Boundary {
    match name {
        "zero" => Boundary::Zero,
        "const0.3" => Boundary::Constant(0.3),
        "symmetric" => Boundary::Symmetric,
        "replicate" => Boundary::Replicate,
        "circular" => Boundary::Circular,
        other => panic!("unknown boundary {other}"),
    }
}

fn mode(name: &str) -> FilterMode {
    match name {
        "corr" => FilterMode::Corr,
        "conv" => FilterMode::Conv,
        other => panic!("unknown mode {other}"),
    }
}

fn method(name: &str) -> GradientMethod {
    match name {
        "sobel" => GradientMethod::Sobel,
        "prewitt" => GradientMethod::Prewitt,
        other => panic!("unknown method {other}"),
    }
}

#[test]
fn conv2_matches_octave_for_every_shape() {
    let data = Arrays::load("octave");
    let mut count = 0;
    for (parts, expected) in data.cases("conv2") {
        let [image, kernel, shape] = parts[..] else {
            panic!("{parts:?}")
        };
        let shape = match shape {
            "full" => Shape::Full,
            "same" => Shape::Same,
            "valid" => Shape::Valid,
            other => panic!("unknown shape {other}"),
        };
        let a = data.get(&format!("image/{image}"));
        let h = data.get(&format!("kernel/{kernel}"));
        let got = conv2(a.view(), h.view(), shape);
        assert_close(&format!("conv2 {parts:?}"), &got, expected, TOLERANCE);
        count += 1;
    }
    // A: 5 kernels, B: 2 kernels, 3 shapes each.
    assert_eq!(count, 21);
}

#[test]
fn imfilter_same_matches_octave_for_every_boundary_and_mode() {
    // Octave's imfilter 'same' follows MATLAB, even kernels (4×3, 2×2) included.
    let data = Arrays::load("octave");
    let mut count = 0;
    for (parts, expected) in data.cases("imfilter") {
        let [image, kernel, b, m] = parts[..] else {
            panic!("{parts:?}")
        };
        let a = data.get(&format!("image/{image}"));
        let h = data.get(&format!("kernel/{kernel}"));
        let opts = ImfilterOptions {
            boundary: boundary(b),
            size: OutputSize::Same,
            mode: mode(m),
        };
        let got = imfilter(a.view(), h.view(), &opts);
        assert_close(&format!("imfilter {parts:?}"), &got, expected, TOLERANCE);
        count += 1;
    }
    // (5 kernels on A + 2 on B) × 5 boundaries × 2 modes.
    assert_eq!(count, 70);
}

#[test]
fn imfilter_full_matches_scipy_for_every_boundary_and_mode() {
    // Octave's imfilter 'full' returns the padded size, not MATLAB's; SciPy's
    // numpy.pad + signal.correlate2d('valid') is the reference (see make_scipy.py).
    let octave = Arrays::load("octave");
    let scipy = Arrays::load("scipy");
    let mut count = 0;
    for (parts, expected) in scipy.cases("imfilter-full") {
        let [image, kernel, b, m] = parts[..] else {
            panic!("{parts:?}")
        };
        let a = octave.get(&format!("image/{image}"));
        let h = octave.get(&format!("kernel/{kernel}"));
        let opts = ImfilterOptions {
            boundary: boundary(b),
            size: OutputSize::Full,
            mode: mode(m),
        };
        let got = imfilter(a.view(), h.view(), &opts);
        assert_close(
            &format!("imfilter full {parts:?}"),
            &got,
            expected,
            TOLERANCE,
        );
        count += 1;
    }
    // (1 kernel on A + 2 on B) × 5 boundaries × 2 modes.
    assert_eq!(count, 30);
}

#[test]
fn fspecial_matches_octave() {
    let data = Arrays::load("octave");
    let cases = [
        ("average/3x3", Kernel::default_for("average").unwrap()),
        ("average/2x5", Kernel::Average { hsize: (2, 5) }),
        ("disk/1", Kernel::Disk { radius: 1.0 }),
        ("disk/2", Kernel::Disk { radius: 2.0 }),
        ("disk/3", Kernel::Disk { radius: 3.0 }),
        ("disk/5", Kernel::default_for("disk").unwrap()),
        ("gaussian/3x3/0.5", Kernel::default_for("gaussian").unwrap()),
        (
            "gaussian/5x7/1.2",
            Kernel::Gaussian {
                hsize: (5, 7),
                sigma: 1.2,
            },
        ),
        (
            "gaussian/4x4/1",
            Kernel::Gaussian {
                hsize: (4, 4),
                sigma: 1.0,
            },
        ),
        ("laplacian/0", Kernel::Laplacian { alpha: 0.0 }),
        ("laplacian/0.2", Kernel::default_for("laplacian").unwrap()),
        ("laplacian/0.7", Kernel::Laplacian { alpha: 0.7 }),
        ("laplacian/1", Kernel::Laplacian { alpha: 1.0 }),
        ("prewitt", Kernel::Prewitt),
        ("sobel", Kernel::Sobel),
        ("unsharp/0.2", Kernel::default_for("unsharp").unwrap()),
        ("unsharp/0.5", Kernel::Unsharp { alpha: 0.5 }),
    ];
    for (name, kernel) in cases {
        let got = fspecial(&kernel).unwrap();
        assert_close(name, &got, data.get(&format!("fspecial/{name}")), TOLERANCE);
    }
}

#[test]
fn fspecial_log_is_octaves_rescaled_to_matlab_and_made_zero_sum() {
    // Octave: g (r² − 2σ²) / (2π σ⁶ Σg). MATLAB: g (r² − 2σ²) / (σ⁴ Σg), minus its mean.
    // So MATLAB = Octave · 2πσ² − mean(Octave · 2πσ²).
    let data = Arrays::load("octave");
    for (name, hsize, sigma) in [("5x5/0.5", (5, 5), 0.5), ("7x5/1.3", (7, 5), 1.3)] {
        let scaled = data.get(&format!("fspecial/log-octave/{name}"))
            * (2.0 * std::f64::consts::PI * sigma * sigma);
        let expected = &scaled - scaled.mean().unwrap();
        let got = fspecial(&Kernel::Log { hsize, sigma }).unwrap();
        assert_close(name, &got, &expected, TOLERANCE);
        assert!(got.sum().abs() < 1e-12);
    }
}

#[test]
fn fspecial_disk_with_fractional_radius_matches_quadrature() {
    // Octave's disk is only right for integer radii; MATLAB's is the exact pixel area for
    // any radius, checked against adaptive quadrature (make_scipy.py; it also reproduces
    // Octave's integer-radius disks to 1e-14).
    let scipy = Arrays::load("scipy");
    let mut count = 0;
    for (parts, expected) in scipy.cases("fspecial") {
        let ["disk-quad", radius] = parts[..] else {
            panic!("{parts:?}")
        };
        let got = fspecial(&Kernel::Disk {
            radius: radius.parse().unwrap(),
        })
        .unwrap();
        assert_close(&format!("disk {radius}"), &got, expected, TOLERANCE);
        count += 1;
    }
    assert_eq!(count, 5);
}

/// Largest difference between two angle arrays in degrees, treating 180 and −180 as equal
/// (NumPy/Octave give −180 where `Gy` is +0 and `Gx < 0`; the reference gives 180).
fn max_angle_diff(got: &Array2<f64>, expected: &Array2<f64>) -> f64 {
    got.iter()
        .zip(expected)
        .map(|(a, b)| {
            let d = (a - b).rem_euclid(360.0);
            d.min(360.0 - d)
        })
        .fold(0.0, f64::max)
}

#[test]
fn imgradient_interior_matches_octave() {
    // Octave zero-pads where MATLAB replicates, so only pixels whose 3×3 window lies inside
    // the image are compared.
    let data = Arrays::load("octave");
    for image in ["A", "B"] {
        let a = data.get(&format!("image/{image}"));
        let inner = s![1..a.nrows() - 1, 1..a.ncols() - 1];
        for m in ["sobel", "prewitt"] {
            let get = |what: &str| {
                data.get(&format!("imgradient/{image}/{m}/{what}"))
                    .slice(inner)
                    .to_owned()
            };
            let (gx, gy) = imgradientxy(a.view(), method(m));
            let (mag, dir) = imgradient(a.view(), method(m));
            let what = format!("{image} {m}");
            assert_close(&what, &gx.slice(inner).to_owned(), &get("gx"), TOLERANCE);
            assert_close(&what, &gy.slice(inner).to_owned(), &get("gy"), TOLERANCE);
            assert_close(&what, &mag.slice(inner).to_owned(), &get("mag"), TOLERANCE);
            let worst = max_angle_diff(&dir.slice(inner).to_owned(), &get("dir"));
            assert!(worst <= ANGLE_TOLERANCE, "{what} direction: {worst:e}");
        }
    }
}

#[test]
fn imgradient_with_replicate_borders_matches_scipy() {
    // MATLAB's 'replicate' borders: scipy.ndimage.correlate(mode='nearest').
    let octave = Arrays::load("octave");
    let scipy = Arrays::load("scipy");
    for image in ["A", "B"] {
        let a = octave.get(&format!("image/{image}"));
        for m in ["sobel", "prewitt"] {
            let get = |what: &str| scipy.get(&format!("imgradient/{image}/{m}/{what}"));
            let (gx, gy) = imgradientxy(a.view(), method(m));
            let (mag, dir) = imgradient(a.view(), method(m));
            let what = format!("{image} {m}");
            assert_close(&what, &gx, get("gx"), TOLERANCE);
            assert_close(&what, &gy, get("gy"), TOLERANCE);
            assert_close(&what, &mag, get("mag"), TOLERANCE);
            let worst = max_angle_diff(&dir, get("dir"));
            assert!(worst <= ANGLE_TOLERANCE, "{what} direction: {worst:e}");
            assert!(dir.iter().all(|&d| d > -180.0 && d <= 180.0));
        }
    }
}

/// `npar-ref filters ...` with `args`, in a scratch folder: (exit code, stderr).
fn npar_ref(args: &[&str], dir: &std::path::Path) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_npar-ref"))
        .arg("filters")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("npar-ref runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_cli_takes_negative_numbers_and_matlab_option_case() {
    let dir = tempfile::tempdir().unwrap();
    let a = Array2::from_shape_fn((5, 6), |(r, c)| (r * 6 + c) as f64 / 30.0);
    let k = Array2::from_shape_fn((2, 3), |(r, c)| (r + 2 * c) as f64 - 2.0);
    npar_ref::formats::npy::write_f64(&dir.path().join("a.npy"), &a).unwrap();
    npar_ref::formats::npy::write_f64(&dir.path().join("k.npy"), &k).unwrap();
    // --boundary -1 is the constant -1 (MATLAB's imfilter(A, K, -1)).
    let (code, err) = npar_ref(
        &[
            "imfilter",
            "a.npy",
            "k.npy",
            "--boundary",
            "-1",
            "-o",
            "c.npy",
        ],
        dir.path(),
    );
    assert_eq!(code, Some(0), "{err}");
    let got = npar_ref::formats::npy::read_f64_2d(&dir.path().join("c.npy")).unwrap();
    let opts = ImfilterOptions {
        boundary: Boundary::Constant(-1.0),
        ..Default::default()
    };
    assert_eq!(got, imfilter(a.view(), k.view(), &opts));
    // Option strings ignore case, as MATLAB's do.
    for args in [
        &[
            "imfilter",
            "a.npy",
            "k.npy",
            "--boundary",
            "Symmetric",
            "--size",
            "Full",
            "--mode",
            "CONV",
            "-o",
            "d.npy",
        ][..],
        &["conv2", "a.npy", "k.npy", "--shape", "Same", "-o", "e.npy"][..],
        &[
            "fspecial", "motion", "--len", "5", "--theta", "-45", "-o", "m.npy",
        ][..],
    ] {
        let (code, err) = npar_ref(args, dir.path());
        assert_eq!(code, Some(0), "{args:?}: {err}");
    }
    let got = npar_ref::formats::npy::read_f64_2d(&dir.path().join("d.npy")).unwrap();
    let opts = ImfilterOptions {
        boundary: Boundary::Symmetric,
        size: OutputSize::Full,
        mode: FilterMode::Conv,
    };
    assert_eq!(got, imfilter(a.view(), k.view(), &opts));
    let got = npar_ref::formats::npy::read_f64_2d(&dir.path().join("m.npy")).unwrap();
    let motion = fspecial(&Kernel::Motion {
        len: 5.0,
        theta_deg: -45.0,
    })
    .unwrap();
    assert_eq!(got, motion);
}

#[test]
fn the_cli_names_thresholds_as_matlab_writes_them() {
    let dir = tempfile::tempdir().unwrap();
    let a = Array2::from_shape_fn((8, 8), |(r, c)| if c > r { 1.0 } else { 0.0 });
    npar_ref::formats::npy::write_f64(&dir.path().join("a.npy"), &a).unwrap();
    let (code, err) = npar_ref(
        &[
            "edge",
            "a.npy",
            "--method",
            "canny",
            "--threshold",
            "0.7,0.2",
            "-o",
            "e.npy",
        ],
        dir.path(),
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("threshold [0.7 0.2] is invalid for canny"),
        "{err}"
    );
    assert!(!err.contains("Pair"), "{err}");
}
