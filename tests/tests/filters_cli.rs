//! The MATLAB forms of `npar-ref filters` beyond `conv2(A, B)` (README "Command lines", the A1
//! handout's "Reference"): `conv2(u, v, A)`, `padarray`, `imgradient(Gx, Gy)`,
//! `imgradientxy`, and `edge`'s direction, `'nothinning'`, threshold and `Gv`/`Gh` outputs.
//! Every expected value is computed by hand from MATLAB's documentation of the function.

use std::path::{Path, PathBuf};
use std::process::Output;

use ndarray::{array, Array2};
use npar_ref::formats::npy;
use npar_tests::{run, stdout};

/// A temporary folder and the paths of files in it, as strings for the command line.
struct Files(tempfile::TempDir);

impl Files {
    fn new() -> Self {
        Files(tempfile::tempdir().unwrap())
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    fn arg(&self, name: &str) -> String {
        self.path(name).to_str().unwrap().to_string()
    }

    /// Writes `a` as `name` and returns its path as an argument.
    fn npy<D: ndarray::Dimension>(&self, name: &str, a: &ndarray::Array<f64, D>) -> String {
        npy::write_f64(&self.path(name), a).unwrap();
        self.arg(name)
    }

    fn read(&self, name: &str) -> Array2<f64> {
        npy::read_f64_2d(&self.path(name)).unwrap()
    }

    /// A bool `.npy` edge map as (row, column) of its `true` pixels.
    fn edges(&self, name: &str) -> Vec<(usize, usize)> {
        let map = npy::read(&self.path(name)).unwrap();
        assert_eq!(map.dtype.to_string(), "bool");
        let cols = map.shape[1];
        (0..map.data.len())
            .filter(|&i| map.data[i] != 0.0)
            .map(|i| (i / cols, i % cols))
            .collect()
    }
}

fn filters(args: &[&str]) -> Output {
    let mut all = vec!["filters"];
    all.extend_from_slice(args);
    run("npar-ref", &all)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
}

/// Exit status 2 and a message holding `needle`.
fn assert_refused(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stdout(o));
    assert!(stderr(o).contains(needle), "{}", stderr(o));
}

#[test]
fn conv2_separable_convolves_columns_by_u_then_rows_by_v() {
    // conv2(u, v, A) with u = [1 2] (a 1-D array), v = [1 -1] (1×2), A = [1 2; 3 4].
    // Columns by u: [1 3] * [1 2] = [1 5 6], [2 4] * [1 2] = [2 8 8]; each row of that by v:
    // [1 2] * [1 -1] = [1 1 -2], [5 8] → [5 3 -8], [6 8] → [6 2 -8].
    let f = Files::new();
    let u = f.npy("u.npy", &array![1.0, 2.0]);
    let v = f.npy("v.npy", &array![[1.0, -1.0]]);
    let a = f.npy("a.npy", &array![[1.0, 2.0], [3.0, 4.0]]);
    let c = f.arg("c.npy");
    assert_ok(&filters(&["conv2", &u, &v, &a, "-o", &c]));
    assert_eq!(
        f.read("c.npy"),
        array![[1.0, 1.0, -2.0], [5.0, 3.0, -8.0], [6.0, 2.0, -8.0]]
    );
    // 'same': rows and columns from 2 / 2 = 1 of the full result.
    assert_ok(&filters(&[
        "conv2", &u, &v, &a, "--shape", "same", "-o", &c,
    ]));
    assert_eq!(f.read("c.npy"), array![[3.0, -8.0], [2.0, -8.0]]);
    // u given as a 2×1 column gives the same.
    let u_col = f.npy("u_col.npy", &array![[1.0], [2.0]]);
    assert_ok(&filters(&["conv2", &u_col, &v, &a, "-o", &c]));
    assert_eq!(f.read("c.npy")[(1, 1)], 3.0);
    // A matrix where a vector belongs is refused, naming the file and its shape.
    let refused = filters(&["conv2", &a, &v, &a, "-o", &c]);
    assert_refused(&refused, "expected a vector");
    assert!(stderr(&refused).contains("(2, 2)"), "{}", stderr(&refused));
}

#[test]
fn padarray_pads_with_matlabs_rules_and_directions() {
    // MATLAB's padarray([1 2 3], [0 2], padval) for each padval.
    let f = Files::new();
    let row = f.npy("row.npy", &array![[1.0, 2.0, 3.0]]);
    let b = f.arg("b.npy");
    for (method, expected) in [
        ("zero", [0.0, 0.0, 1.0, 2.0, 3.0, 0.0, 0.0]),
        ("7", [7.0, 7.0, 1.0, 2.0, 3.0, 7.0, 7.0]),
        ("symmetric", [2.0, 1.0, 1.0, 2.0, 3.0, 3.0, 2.0]),
        ("replicate", [1.0, 1.0, 1.0, 2.0, 3.0, 3.0, 3.0]),
        ("Circular", [2.0, 3.0, 1.0, 2.0, 3.0, 1.0, 2.0]),
    ] {
        let out = filters(&[
            "padarray", &row, "--pad", "0", "2", "--method", method, "-o", &b,
        ]);
        assert_ok(&out);
        assert_eq!(f.read("b.npy").row(0).to_vec(), expected, "{method}");
    }
    // 'post' and 'pre' pad one side only; a negative constant.
    let a = f.npy("a.npy", &array![[1.0, 2.0], [3.0, 4.0]]);
    let post = [
        "padarray",
        &a,
        "--pad",
        "1",
        "1",
        "--method",
        "replicate",
        "--direction",
        "post",
        "-o",
        &b,
    ];
    assert_ok(&filters(&post));
    assert_eq!(
        f.read("b.npy"),
        array![[1.0, 2.0, 2.0], [3.0, 4.0, 4.0], [3.0, 4.0, 4.0]]
    );
    let pre = [
        "padarray",
        &a,
        "--pad",
        "1",
        "1",
        "--method",
        "-1",
        "--direction",
        "pre",
        "-o",
        &b,
    ];
    assert_ok(&filters(&pre));
    assert_eq!(
        f.read("b.npy"),
        array![[-1.0, -1.0, -1.0], [-1.0, 1.0, 2.0], [-1.0, 3.0, 4.0]]
    );
    assert_refused(
        &filters(&[
            "padarray", &a, "--pad", "1", "1", "--method", "mirror", "-o", &b,
        ]),
        "zero, symmetric, replicate, circular or a number",
    );
}

#[test]
fn imgradientxy_writes_gx_and_gy_for_every_method() {
    // A = [1 2 4; 2 4 8]. MATLAB's imgradientxy:
    // 'intermediate' Gx = I(x+1) − I(x), 0 in the last column: [1 2 0; 2 4 0];
    //                Gy = [1 2 4; 0 0 0].
    // 'central' Gx = (I(x+1) − I(x−1)) / 2 inside, one-sided at the ends: [1 1.5 2; 2 3 4];
    //           with two rows Gy is one-sided in both: [1 2 4; 1 2 4].
    // 'sobel' on the single row [1 2 4] ('replicate' repeats it above and below):
    //         Gx = (1 + 2 + 1) · (I(x+1) − I(x−1)) = [4 12 8], Gy = 0.
    let f = Files::new();
    let a = f.npy("a.npy", &array![[1.0, 2.0, 4.0], [2.0, 4.0, 8.0]]);
    let (gx, gy) = (f.arg("gx.npy"), f.arg("gy.npy"));
    let run_xy = |input: &str, method: &str| {
        let out = filters(&[
            "imgradientxy",
            input,
            "--method",
            method,
            "--gx",
            &gx,
            "--gy",
            &gy,
        ]);
        assert_ok(&out);
        (f.read("gx.npy"), f.read("gy.npy"))
    };
    assert_eq!(
        run_xy(&a, "intermediate"),
        (
            array![[1.0, 2.0, 0.0], [2.0, 4.0, 0.0]],
            array![[1.0, 2.0, 4.0], [0.0, 0.0, 0.0]]
        )
    );
    assert_eq!(
        run_xy(&a, "central"),
        (
            array![[1.0, 1.5, 2.0], [2.0, 3.0, 4.0]],
            array![[1.0, 2.0, 4.0], [1.0, 2.0, 4.0]]
        )
    );
    let row = f.npy("row.npy", &array![[1.0, 2.0, 4.0]]);
    assert_eq!(
        run_xy(&row, "sobel"),
        (array![[4.0, 12.0, 8.0]], array![[0.0, 0.0, 0.0]])
    );
    // imgradient takes the same methods: 'intermediate' on [1 2 4] has magnitude [1 2 0] and
    // direction atan2(0, Gx) = 0.
    let (mag, dir) = (f.arg("mag.npy"), f.arg("dir.npy"));
    let out = filters(&[
        "imgradient",
        &row,
        "--method",
        "intermediate",
        "-o",
        &mag,
        "--direction",
        &dir,
    ]);
    assert_ok(&out);
    assert_eq!(f.read("mag.npy"), array![[1.0, 2.0, 0.0]]);
    assert_eq!(f.read("dir.npy"), array![[0.0, 0.0, 0.0]]);
}

#[test]
fn imgradient_from_given_gx_and_gy() {
    // MATLAB's [Gmag, Gdir] = imgradient(Gx, Gy): hypot(Gx, Gy) and atan2(−Gy, Gx) in degrees.
    // Gx = [3 0 -1 0], Gy = [4 -2 0 0]: magnitudes [5 2 1 0]; directions atan2(−4, 3) =
    // −53.130102354156°, atan2(2, 0) = 90°, atan2(0, −1) = 180°, 0 for no gradient.
    let f = Files::new();
    let gx = f.npy("gx.npy", &array![[3.0, 0.0, -1.0, 0.0]]);
    let gy = f.npy("gy.npy", &array![[4.0, -2.0, 0.0, 0.0]]);
    let (mag, dir) = (f.arg("mag.npy"), f.arg("dir.npy"));
    let out = filters(&[
        "imgradient",
        "--gx",
        &gx,
        "--gy",
        &gy,
        "-o",
        &mag,
        "--direction",
        &dir,
    ]);
    assert_ok(&out);
    assert_eq!(f.read("mag.npy"), array![[5.0, 2.0, 1.0, 0.0]]);
    let d = f.read("dir.npy");
    assert!((d[(0, 0)] + 53.130_102_354_156).abs() < 1e-9, "{d}");
    assert_eq!(d.row(0).to_vec()[1..], [90.0, 180.0, 0.0]);
    // Gx and Gy of different shapes, an image together with --gx, or --gx alone are refused.
    let gy3 = f.npy("gy3.npy", &array![[4.0, -2.0, 0.0]]);
    assert_refused(
        &filters(&[
            "imgradient",
            "--gx",
            &gx,
            "--gy",
            &gy3,
            "-o",
            &mag,
            "--direction",
            &dir,
        ]),
        "--gx is 1×4 but --gy is 1×3",
    );
    assert_refused(
        &filters(&[
            "imgradient",
            &gx,
            "--gx",
            &gx,
            "--gy",
            &gy,
            "-o",
            &mag,
            "--direction",
            &dir,
        ]),
        "cannot be used with",
    );
    assert_refused(
        &filters(&["imgradient", "--gx", &gx, "-o", &mag, "--direction", &dir]),
        "--gy",
    );
}

/// 5×5, columns 0–1 dark (0), columns 2–4 bright (1): a vertical edge.
fn vertical_step() -> Array2<f64> {
    Array2::from_shape_fn((5, 5), |(_, c)| if c >= 2 { 1.0 } else { 0.0 })
}

fn column(c: usize) -> Vec<(usize, usize)> {
    (0..5).map(|r| (r, c)).collect()
}

#[test]
fn edge_thinning_direction_threshold_and_gradients() {
    // MATLAB's sobel edge: bx = imfilter(I, [1 0 -1; 2 0 -2; 1 0 -1] / 8, 'replicate') is
    // (I(c−1) − I(c+1)) · 4 / 8 = −0.5 at columns 1 and 2, by = 0, b = bx² + by² = 0.25 there.
    let f = Files::new();
    let a = f.npy("a.npy", &vertical_step());
    let bw = f.arg("bw.npy");
    let edge = |extra: &[&str]| {
        let mut args = vec!["edge", a.as_str(), "-o", bw.as_str()];
        args.extend_from_slice(extra);
        filters(&args)
    };
    // Threshold 0.1 (cutoff 0.01). Thinning keeps column 2 (b(1) <= b(2) > b(3) = 0; column 1
    // fails b(1) > b(2)); 'nothinning' keeps both columns.
    assert_ok(&edge(&["--threshold", "0.1"]));
    assert_eq!(f.edges("bw.npy"), column(2));
    assert_ok(&edge(&["--threshold", "0.1", "--nothinning"]));
    let mut both = column(1);
    both.extend(column(2));
    both.sort();
    assert_eq!(f.edges("bw.npy"), both);
    // 'horizontal' uses by only: nothing on a vertical edge. On the transposed step,
    // 'horizontal' finds row 2, and (1, 4): with kx = 0 MATLAB's horizontal comparison
    // applies at every pixel and holds in the last column, whose right neighbour is outside.
    assert_ok(&edge(&["--threshold", "0.1", "--direction", "horizontal"]));
    assert_eq!(f.edges("bw.npy"), vec![]);
    let at = f.npy("at.npy", &vertical_step().t().to_owned());
    let out = filters(&[
        "edge",
        &at,
        "--threshold",
        "0.1",
        "--direction",
        "Horizontal",
        "-o",
        &bw,
    ]);
    assert_ok(&out);
    let mut row2: Vec<(usize, usize)> = (0..5).map(|c| (2, c)).collect();
    row2.insert(0, (1, 4));
    assert_eq!(f.edges("bw.npy"), row2);

    // The automatic threshold sqrt(4 · mean(b)) = sqrt(4 · 10 · 0.25 / 25) = sqrt(0.4),
    // printed and written as JSON; Gv = bx and Gh = by as .npy.
    let (t, gv, gh) = (f.arg("t.json"), f.arg("gv.npy"), f.arg("gh.npy"));
    let out = edge(&["--threshold-out", &t, "--gv", &gv, "--gh", &gh]);
    assert_ok(&out);
    let expected = 0.4f64.sqrt();
    let printed: f64 = stdout(&out)
        .trim()
        .strip_prefix("threshold ")
        .unwrap()
        .parse()
        .unwrap();
    assert!((printed - expected).abs() < 1e-15, "{printed}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(f.path("t.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "npar-edge-thresholds");
    assert_eq!(json["version"], 1);
    let written = json["thresholds"]["sobel"].as_array().unwrap();
    assert_eq!(written.len(), 1);
    assert!((written[0].as_f64().unwrap() - expected).abs() < 1e-15);
    let expected_gv = Array2::from_shape_fn((5, 5), |(_, c)| match c {
        1 | 2 => -0.5,
        _ => 0.0,
    });
    assert_eq!(f.read("gv.npy"), expected_gv);
    assert_eq!(f.read("gh.npy"), Array2::<f64>::zeros((5, 5)));
    // Canny writes its pair [low, high], the two values it prints, with low = 0.4 · high.
    let out = edge(&["--method", "canny", "--threshold-out", &t]);
    assert_ok(&out);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(f.path("t.json")).unwrap()).unwrap();
    let pair: Vec<f64> = json["thresholds"]["canny"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let printed: Vec<f64> = stdout(&out)
        .trim()
        .strip_prefix("threshold ")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(pair.len(), 2);
    assert!((pair[0] - printed[0]).abs() < 1e-15 && (pair[1] - printed[1]).abs() < 1e-15);
    assert!((pair[0] - 0.4 * pair[1]).abs() < 1e-15, "{pair:?}");
}

#[test]
fn edge_refuses_options_its_method_does_not_take() {
    let f = Files::new();
    let a = f.npy("a.npy", &vertical_step());
    let bw = f.arg("bw.npy");
    let gv = f.arg("gv.npy");
    // An unknown direction names the allowed ones.
    assert_refused(
        &filters(&["edge", &a, "--direction", "diagonal", "-o", &bw]),
        "expected one of: both, horizontal, vertical",
    );
    // Gv/Gh exist for the gradient methods only, and nothing is written.
    assert_refused(
        &filters(&["edge", &a, "--method", "canny", "--gv", &gv, "-o", &bw]),
        "--gv and --gh are outputs of sobel, prewitt and roberts, not of canny",
    );
    assert!(!Path::new(&bw).exists());
    assert_refused(
        &filters(&["edge", &a, "--method", "log", "--nothinning", "-o", &bw]),
        "does not take the option `thinning`",
    );
    assert_refused(
        &filters(&[
            "edge",
            &a,
            "--method",
            "canny",
            "--direction",
            "vertical",
            "-o",
            &bw,
        ]),
        "does not take the option `direction`",
    );
}

#[test]
fn help_lists_every_tool() {
    let out = filters(&["--help"]);
    assert_ok(&out);
    let help = stdout(&out);
    for tool in [
        "conv2",
        "imfilter",
        "padarray",
        "fspecial",
        "imgradient ",
        "imgradientxy",
        "edge",
    ] {
        assert!(help.contains(&format!("  {tool}")), "{tool}: {help}");
    }
    let out = filters(&["edge", "--help"]);
    assert_ok(&out);
    for flag in [
        "--direction",
        "--nothinning",
        "--threshold-out",
        "--gv",
        "--gh",
    ] {
        assert!(stdout(&out).contains(flag), "{flag}");
    }
}
