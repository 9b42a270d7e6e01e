//! `imfilter(A, h, 'replicate')` against OpenCV's `filter2D` (replicate border, float64) and
//! SciPy's `ndimage.correlate` (`mode='nearest'`) on the same arrays, compute only, side by side
//! in one run: for every image size and kernel size, three rounds of (the peers' best of `reps`
//! calls, timed in their own process by `peers.py` on arrays already in memory; then ours, best
//! of `reps` calls of [`imfilter`] in this process), the best of each kept. Ratios > 1 mean
//! this project is faster. A 0–255 random image (a photo's range) and a random full-rank kernel
//! in [−0.5, 0.5) (neither side can split it into two passes); the largest difference from
//! OpenCV's output relative to the largest output is printed beside.
//!
//! `cargo bench -p npar-ref --bench peers [-- 512 1024 ... 3 7 ... noscipy]`: sizes are the
//! numbers ≥ 64 (default 512 1024 2048 4096), kernel sides the smaller ones (default 3 7 15
//! 31); `noscipy` leaves SciPy out (it is single-threaded and takes ~30 s at 4096², 31 × 31).
//! The interpreter is `$NPAR_PYTHON` or `python3`; without OpenCV or SciPy (`pip install
//! opencv-python-headless scipy`) the missing peer is reported and skipped. Not a Criterion
//! benchmark: the peers run in another process, so the rounds are interleaved by hand.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use npar_ref::filters::{imfilter, Boundary, ImfilterOptions};
use npar_ref::formats::npy;

mod support;
use support::noise;

/// The `peers.py` process and what it found.
struct Peers {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    /// The peers that are installed, among `opencv` and `scipy`.
    names: Vec<&'static str>,
}

impl Peers {
    fn start(scipy: bool) -> Option<Peers> {
        let python = std::env::var("NPAR_PYTHON").unwrap_or_else(|_| "python3".into());
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers.py");
        let mut child = match Command::new(&python)
            .arg(script)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
        {
            Ok(child) => child,
            Err(e) => {
                println!("skipped OpenCV and SciPy: cannot run {python}: {e}");
                return None;
            }
        };
        let stdin = child.stdin.take().expect("piped stdin");
        let mut stdout = BufReader::new(child.stdout.take().expect("piped stdout"));
        let mut ready = String::new();
        if stdout.read_line(&mut ready).is_err() || !ready.starts_with("ready") {
            println!("skipped OpenCV and SciPy: {python} {script} did not start (no NumPy?)");
            return None;
        }
        println!("peers: {}", ready.trim());
        let mut names = Vec::new();
        for (name, wanted) in [("opencv", true), ("scipy", scipy)] {
            if ready.contains(&format!("{name}=missing")) {
                println!(
                    "skipped {name}: not installed (pip install opencv-python-headless scipy)"
                );
            } else if wanted {
                names.push(name);
            }
        }
        Some(Peers {
            child,
            stdin,
            stdout,
            names,
        })
    }

    /// The best of `reps` calls of each peer in `names` on the saved arrays, seconds.
    fn time(
        &mut self,
        image: &Path,
        kernel: &Path,
        reps: usize,
        prefix: &Path,
        names: &[&str],
    ) -> Vec<(String, f64)> {
        if names.is_empty() {
            return Vec::new();
        }
        writeln!(
            self.stdin,
            "{} {} {reps} {} {}",
            image.display(),
            kernel.display(),
            prefix.display(),
            names.join(",")
        )
        .expect("peers.py takes a request");
        let mut line = String::new();
        self.stdout.read_line(&mut line).expect("peers.py answers");
        line.split_whitespace()
            .filter_map(|kv| {
                let (k, v) = kv.split_once('=')?;
                Some((k.to_string(), v.parse().ok()?))
            })
            .collect()
    }
}

impl Drop for Peers {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let numbers: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let mut sizes: Vec<usize> = numbers.iter().copied().filter(|&n| n >= 64).collect();
    let mut taps: Vec<usize> = numbers.iter().copied().filter(|&n| n < 64).collect();
    if sizes.is_empty() {
        sizes = vec![512, 1024, 2048, 4096];
    }
    if taps.is_empty() {
        taps = vec![3, 7, 15, 31];
    }
    let scipy = !args.iter().any(|a| a == "noscipy");
    let mut peers = Peers::start(scipy);
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let opts = ImfilterOptions {
        boundary: Boundary::Replicate,
        ..Default::default()
    };
    println!(
        "threads: ours {} (rayon); compute only, best of the rounds; ratio = peer time / ours",
        rayon::current_num_threads()
    );
    println!("| N | kernel | ours ms | OpenCV ms | SciPy ms | vs OpenCV | vs SciPy | max diff / max out (OpenCV) |");
    println!("|---|---|---|---|---|---|---|---|");
    for &n in &sizes {
        let a = noise((n, n), 1) * 255.0;
        let image = tmp.path().join(format!("a{n}.npy"));
        npy::write_f64(&image, &a).expect("image.npy");
        for &k in &taps {
            let h = noise((k, k), 2) - 0.5;
            let kernel = tmp.path().join(format!("h{k}.npy"));
            npy::write_f64(&kernel, &h).expect("kernel.npy");
            let prefix = tmp.path().join(format!("out{n}_{k}"));
            // One call to size the repetitions: about a quarter of a second per batch.
            let started = Instant::now();
            let ours_out = imfilter(a.view(), h.view(), &opts);
            let once = started.elapsed().as_secs_f64();
            let reps = ((0.25 / once).ceil() as usize).clamp(2, 30);
            let mut best: Vec<(String, f64)> = Vec::new();
            let mut ours = f64::INFINITY;
            for round in 0..3 {
                if let Some(p) = peers.as_mut() {
                    // SciPy is single-threaded and slow on large kernels: one round of one call
                    // when a call takes more than a few seconds.
                    let work = (n * n * k * k) as f64;
                    let names: Vec<&str> = p
                        .names
                        .iter()
                        .copied()
                        .filter(|&name| name != "scipy" || round == 0 || work < 2e9)
                        .collect();
                    let peer_reps = if work > 2e9 { 1 } else { reps };
                    for (name, secs) in
                        p.time(&image, &kernel, peer_reps.min(reps), &prefix, &names)
                    {
                        match best.iter_mut().find(|(b, _)| *b == name) {
                            Some((_, b)) => *b = b.min(secs),
                            None => best.push((name, secs)),
                        }
                    }
                }
                for _ in 0..reps {
                    let started = Instant::now();
                    let out = imfilter(a.view(), h.view(), &opts);
                    drop(out);
                    ours = ours.min(started.elapsed().as_secs_f64());
                }
            }
            let peer = |name: &str| best.iter().find(|(b, _)| b == name).map(|(_, s)| *s);
            let ms = |s: Option<f64>| s.map_or("–".into(), |s| format!("{:.2}", s * 1e3));
            let ratio = |s: Option<f64>| s.map_or("–".into(), |s| format!("{:.2}", s / ours));
            let diff = peer("opencv").map_or("–".into(), |_| {
                let cv = npy::read_f64_2d(&prefix.with_extension("opencv.npy"))
                    .expect("OpenCV's output");
                let largest = ours_out.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let worst = (&cv - &ours_out).iter().fold(0.0f64, |m, v| m.max(v.abs()));
                format!("{:.1e}", worst / largest)
            });
            println!(
                "| {n}² | {k}×{k} | {:.2} | {} | {} | {} | {} | {diff} |",
                ours * 1e3,
                ms(peer("opencv")),
                ms(peer("scipy")),
                ratio(peer("opencv")),
                ratio(peer("scipy")),
            );
        }
    }
}
