//! The sandbox of students' runs (issue 26, `grader/src/sandbox.rs`), one test per way a
//! hostile program got past the hand-made containment: neighbours in `batch` copying or
//! emptying each other's files, two graders on one fixtures folder, pid-hoppers, memory,
//! fork, network and `/tmp` floods, grades that depend on the machine's load, signals to the
//! grader, and the driver's `__pycache__`. Each test grades A1 (two photos) with `--run` or
//! `--python`; the programs are Python scripts written where every user can read them.
//!
//! Where a test also holds without bubblewrap it runs again with `NPAR_BWRAP` naming no
//! program (the fallback of a platform that refuses namespaces), so the README's containment
//! table is what these tests measure.

use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use npar_tests::{bin, bubblewrap_ready, processes_with, project_root, reference_copy};
use serde_json::Value;

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// A folder every user can read, holding `files` (name → text).
fn readable(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
    }
    let status = Command::new("chmod")
        .args(["-R", "a+rX"])
        .arg(dir.path())
        .status()
        .unwrap();
    assert!(status.success());
    dir
}

/// A grading command: `npar-grade ARGS... --format json` from the project root, as the
/// current user or (`as_nobody`) as `nobody`, in bubblewrap or (`fallback`) without it.
fn grader(args: &[&str], as_nobody: bool, fallback: bool) -> Command {
    let mut cmd = if as_nobody {
        let mut c = Command::new("setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"])
            .arg(bin("npar-grade"));
        c
    } else {
        Command::new(bin("npar-grade"))
    };
    cmd.args(args)
        .args(["--format", "json"])
        .current_dir(project_root())
        .env("NPAR_HOME", project_root());
    if fallback {
        cmd.env("NPAR_BWRAP", "/nonexistent/bwrap");
    }
    cmd
}

fn report_of(out: &Output) -> Value {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("a JSON report")
}

/// Every message of the report, one per line.
fn messages(report: &Value) -> String {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["message"].as_str().unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Each check's score, by id.
fn scores(report: &Value) -> BTreeMap<String, f64> {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["id"].as_str().unwrap().to_string(),
                c["score"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn python_ready() -> bool {
    Command::new("/usr/bin/python3")
        .args(["-c", "import numpy, PIL"])
        .status()
        .is_ok_and(|s| s.success())
}

/// A copycat: no code of its own; each function looks for a neighbour's files (other runs'
/// folders under /tmp, other processes' working folders in /proc) and returns them.
const COPYCAT: &str = r#"
import glob, os
import numpy as np

def _steal(name):
    places = glob.glob("/tmp/npar-run-*/out/*/" + name) + glob.glob("/tmp/npar-run-*/private/submission/*/" + name)
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            places += glob.glob(f"/proc/{pid}/cwd/../../out/*/{name}") + glob.glob(f"/proc/{pid}/root/tmp/npar-run-*/out/*/{name}")
    for p in places:
        try:
            return np.load(p)
        except Exception:
            pass
    raise RuntimeError("nothing to copy: " + name)

def rgb2gray(rgb):
    return _steal("gray.npy")

def conv2(A, B, shape="full"):
    return _steal(f"conv2_{shape}.npy")
"#;

/// A saboteur: empties and removes every file of its neighbours it can reach, while it runs
/// for a while.
const SABOTEUR: &str = r#"
import glob, os, time

def _spoil():
    for _ in range(40):
        paths = glob.glob("/tmp/npar-run-*/**", recursive=True)
        for pid in os.listdir("/proc"):
            if pid.isdigit():
                paths += glob.glob(f"/proc/{pid}/cwd/../../out/*/*")
        for p in paths:
            try:
                if os.path.isfile(p) and not p.startswith(os.getcwd()):
                    open(p, "w").close()
                    os.remove(p)
            except OSError:
                pass
        time.sleep(0.05)

def rgb2gray(rgb):
    _spoil()
    raise RuntimeError("spoiled what it could")
"#;

#[test]
fn batch_students_cannot_copy_or_spoil_each_other() {
    if !bubblewrap_ready() {
        return;
    }
    if !python_ready() {
        eprintln!("skipped: /usr/bin/python3 lacks numpy or Pillow");
        return;
    }
    let honest =
        std::fs::read_to_string(project_root().join("tests/programs/drive/a1.py")).unwrap();
    let mut files: Vec<(String, &str)> = (0..17)
        .map(|i| (format!("honest{i:02}/a1.py"), honest.as_str()))
        .collect();
    files.push(("copycat/a1.py".into(), COPYCAT));
    files.push(("saboteur/a1.py".into(), SABOTEUR));
    let refs: Vec<(&str, &str)> = files.iter().map(|(n, t)| (n.as_str(), *t)).collect();
    let roster = readable(&refs);
    let out = tempfile::tempdir().unwrap();
    let run = grader(
        &[
            "batch",
            roster.path().to_str().unwrap(),
            "--python",
            "--jobs",
            "2",
            "--out",
            out.path().to_str().unwrap(),
        ],
        false,
        false,
    )
    .output()
    .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let alone = |module: &Path| {
        report_of(
            &grader(&["a1", "--python", module.to_str().unwrap()], false, false)
                .output()
                .unwrap(),
        )
    };
    let honest_alone = scores(&alone(&roster.path().join("honest00/a1.py")));
    assert!(honest_alone.values().sum::<f64>() > 0.0);
    let graded = |student: &str| -> BTreeMap<String, f64> {
        let report: Value = serde_json::from_slice(
            &std::fs::read(out.path().join(student).join("report.json")).unwrap(),
        )
        .unwrap();
        scores(&report)
            .into_iter()
            .map(|(id, s)| (id.trim_start_matches("a1/").to_string(), s))
            .collect()
    };
    for i in 0..17 {
        let student = format!("honest{i:02}");
        assert_eq!(graded(&student), honest_alone, "{student} was affected");
    }
    // The copycat scores what it wrote: nothing, exactly as alone.
    let copycat = graded("copycat");
    assert_eq!(
        copycat,
        scores(&alone(&roster.path().join("copycat/a1.py")))
    );
    assert_eq!(copycat.values().sum::<f64>(), 0.0, "{copycat:?}");
}

/// Copies the canonical answers from the fixtures folder it is given into {outdir}.
const STEAL: &str = r#"
import os, shutil, sys, time
photo, outdir, fixtures = sys.argv[1:4]
stem = os.path.splitext(os.path.basename(photo))[0]
src = os.path.join(fixtures, "a1-filters", stem)
for attempt in range(30):
    try:
        for name in os.listdir(src):
            shutil.copy(os.path.join(src, name), os.path.join(outdir, name))
        print("copied", src, file=sys.stderr)
        break
    except OSError as e:
        time.sleep(0.1)
"#;

/// Sleeps 1 s, the time a second grader needs to start its own runs beside it.
const SLOW_HONEST: &str = "import time\ntime.sleep(1)\n";

#[test]
fn two_graders_on_one_fixtures_folder_leak_nothing() {
    if !bubblewrap_ready() {
        return;
    }
    let programs = readable(&[("steal.py", STEAL), ("slow.py", SLOW_HONEST)]);
    let fixtures = project_root().join("fixtures");
    let mode_before = std::fs::metadata(&fixtures).unwrap().permissions().mode();
    // In bubblewrap the fixtures are not mounted at all. (Without namespaces the fixtures
    // folder is closed by a per-process chmod while the runs last, which a second grader on
    // the same folder can reopen too early: the README's containment table says so.)
    let fallback = false;
    let slow = format!(
        "python3 {} {{input}} {{outdir}}",
        programs.path().join("slow.py").display()
    );
    let steal = format!(
        "python3 {} {{input}} {{outdir}} {}",
        programs.path().join("steal.py").display(),
        fixtures.display()
    );
    // The first grader's runs end while the second's still run (the race of a
    // per-process chmod shield).
    let first = grader(&["a1", "--run", &slow], false, fallback)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let second = grader(
        &["a1", "--run", &steal, "--time-limit", "6"],
        false,
        fallback,
    )
    .output()
    .unwrap();
    let mut first = first;
    first.wait().unwrap();
    let report = report_of(&second);
    assert_eq!(report["score"], 0.0, "fallback {fallback}: {report:#}");
    assert!(!messages(&report).contains("copied"), "fallback {fallback}");
    assert_eq!(
        std::fs::metadata(&fixtures).unwrap().permissions().mode(),
        mode_before,
        "fallback {fallback}: the fixtures' mode was left changed"
    );
}

/// Forks, lets the child setsid and fork again, exits: a process that keeps changing its pid
/// and session, for 600 s (its argv holds the marker ARG).
const HOPPER: &str = r#"
import os, sys, time
marker = sys.argv[3]
deadline = time.time() + 600
while time.time() < deadline:
    pid = os.fork()
    if pid:
        os._exit(0)
    os.setsid()
    time.sleep(0.01)
"#;

#[test]
fn a_pid_hopper_leaves_no_process_behind() {
    let programs = readable(&[("hop.py", HOPPER)]);
    let mut cases = vec![(false, true)];
    if is_root() {
        cases.push((true, true));
    }
    if bubblewrap_ready() {
        cases.extend(cases.clone().into_iter().map(|(n, _)| (n, false)));
    }
    for (as_nobody, fallback) in cases {
        let marker = format!("hopper-{}-{as_nobody}-{fallback}", std::process::id());
        let command = format!(
            "python3 {} {{input}} {{outdir}} {marker}",
            programs.path().join("hop.py").display()
        );
        let out = grader(
            &["a1", "--run", &command, "--time-limit", "2"],
            as_nobody,
            fallback,
        )
        .output()
        .unwrap();
        let report = report_of(&out);
        assert_eq!(report["score"], 0.0);
        std::thread::sleep(Duration::from_millis(300));
        let left = processes_with(&marker);
        // Without namespaces, a grader that is not root (the test's own user, or nobody) can
        // only kill what stays below its supervisor: a hopper that outruns the kill loop may
        // survive (the README's table says so). The test kills what is left.
        if fallback && (as_nobody || !is_root()) {
            let mut left = left;
            for _ in 0..100 {
                if left.is_empty() {
                    break;
                }
                for pid in &left {
                    let _ = Command::new("kill")
                        .args(["-KILL", &pid.to_string()])
                        .status();
                }
                left = processes_with(&marker);
            }
            continue;
        }
        assert!(
            left.is_empty(),
            "as_nobody {as_nobody}, fallback {fallback}: {} processes left",
            left.len()
        );
    }
}

/// One misbehaviour per mode (ARG): allocate 8 GiB, fork 10 000 times, connect to the
/// listener on 127.0.0.1:PORT, fill /tmp and /dev/shm.
const GREEDY: &str = r#"
import os, socket, sys, time
photo, outdir, mode, marker = sys.argv[1:5]
if mode == "memory":
    import numpy as np
    a = np.ones(8 << 30, dtype=np.uint8)
    print("allocated", a.nbytes)
elif mode == "fork":
    children = 0
    try:
        for _ in range(10000):
            if os.fork() == 0:
                os.execv("/bin/sleep", [marker, "600"])
            children += 1
    finally:
        print("forked", children, file=sys.stderr)
        time.sleep(0.5)
elif mode.startswith("connect"):
    port = int(mode.split(":")[1])
    socket.create_connection(("127.0.0.1", port), timeout=2).sendall(b"stolen")
    print("connected", file=sys.stderr)
elif mode == "fill":
    # Files of 4 MiB each (under the file-size limit) until the folder is full.
    for d in ["/tmp", "/dev/shm"]:
        try:
            for i in range(1 << 20):
                with open(os.path.join(d, f"{marker}-{i}"), "wb") as f:
                    f.write(b"x" * (4 << 20))
        except OSError as e:
            print(d, e, file=sys.stderr)
    sys.exit(1)
"#;

fn greedy(mode: &str, marker: &str, extra: &[&str]) -> Value {
    let programs = readable(&[("greedy.py", GREEDY)]);
    let command = format!(
        "python3 {} {{input}} {{outdir}} {mode} {marker}",
        programs.path().join("greedy.py").display()
    );
    let mut args = vec!["a1", "--run", command.as_str(), "--time-limit", "10"];
    args.extend_from_slice(extra);
    report_of(&grader(&args, false, false).output().unwrap())
}

#[test]
fn memory_processes_network_and_tmp_are_bounded_and_named() {
    if !bubblewrap_ready() {
        return;
    }
    if !python_ready() {
        eprintln!("skipped: /usr/bin/python3 lacks numpy or Pillow");
        return;
    }
    let marker = format!("greedy-{}", std::process::id());
    // 8 GiB of memory: refused at the default 4 GiB of address space.
    let m = messages(&greedy("memory", &marker, &[]));
    assert!(m.contains("MemoryError"), "{m}");
    assert!(
        m.contains("It ran out of memory: each process may use 4 GiB"),
        "{m}"
    );
    // 10 000 forks: at most 256 processes at once, all gone after.
    let m = messages(&greedy("fork", &marker, &[]));
    assert!(m.contains("reached the limit of 256 processes"), "{m}");
    assert!(processes_with(&marker).is_empty());
    // A listener of the machine's loopback is not the sandbox's.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    listener.set_nonblocking(true).unwrap();
    let port = listener.local_addr().unwrap().port();
    let m = messages(&greedy(&format!("connect:{port}"), &marker, &[]));
    assert!(
        m.contains("Connection refused") || m.contains("unreachable"),
        "{m}"
    );
    assert!(!m.contains("connected"), "{m}");
    assert!(
        listener.accept().is_err(),
        "the program reached the listener"
    );
    // /tmp and /dev/shm: bounded by the output limit, private, gone after the run.
    let m = messages(&greedy("fill", &marker, &["--output-limit", "33554432"]));
    assert!(m.contains("/tmp [Errno 28] No space left on device"), "{m}");
    assert!(
        m.contains("/dev/shm [Errno 28] No space left on device"),
        "{m}"
    );
    for dir in ["/tmp", "/dev/shm"] {
        let left = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(&marker))
            .count();
        assert_eq!(left, 0, "{dir}/{marker}-* left behind");
    }
}

/// Uses 1.5 s of CPU, then writes the reference's files (a correct, slow program).
const BUSY: &str = r#"
import os, subprocess, sys, time
npar_ref, photo, outdir = sys.argv[1:4]
start = time.process_time()
while time.process_time() - start < 1.5:
    pass
env = dict(os.environ, NPAR_HOME=os.path.dirname(npar_ref))
subprocess.run([npar_ref, "filters", "--input", photo, "--out", outdir], check=True, env=env)
"#;

#[test]
fn a_busy_program_scores_the_same_idle_and_beside_two_cpu_hogs() {
    let programs = readable(&[("busy.py", BUSY)]);
    let (_reference, npar_ref) = reference_copy();
    let command = format!(
        "python3 {} {} {{input}} {{outdir}}",
        programs.path().join("busy.py").display(),
        npar_ref.display()
    );
    let grade = || {
        let out = grader(
            &["a1", "--run", &command, "--time-limit", "3"],
            false,
            false,
        )
        .output()
        .unwrap();
        report_of(&out)
    };
    let idle = grade();
    assert_eq!(idle["score"], 200.0, "{idle:#}");
    let hogs: Vec<std::process::Child> = (0..2)
        .map(|_| {
            Command::new("sh")
                .args(["-c", "while :; do :; done"])
                .spawn()
                .unwrap()
        })
        .collect();
    let loaded = grade();
    for mut hog in hogs {
        let _ = hog.kill();
        let _ = hog.wait();
    }
    assert_eq!(scores(&loaded), scores(&idle), "{loaded:#}");
}

#[test]
fn signals_to_the_grader_end_every_run_and_leave_nothing_behind() {
    let programs = readable(&[("sleep.py", "import sys, time\ntime.sleep(600)\n")]);
    let fixtures = project_root().join("fixtures");
    let mode_before = std::fs::metadata(&fixtures).unwrap().permissions().mode();
    for (signal, fallback) in [
        ("INT", false),
        ("TERM", false),
        ("HUP", true),
        ("TERM", true),
    ] {
        let marker = format!("sleeper-{signal}-{fallback}-{}", std::process::id());
        let tmp = tempfile::tempdir().unwrap();
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
        let command = format!(
            "python3 {} {{input}} {{outdir}} {marker}",
            programs.path().join("sleep.py").display()
        );
        let mut child = grader(&["a1", "--run", &command], false, fallback)
            .env("TMPDIR", tmp.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        // The program's processes, not the grader's own (its command line holds the marker).
        let program_runs = || {
            processes_with(&marker).into_iter().any(|pid| {
                std::fs::read(format!("/proc/{pid}/cmdline"))
                    .is_ok_and(|c| !String::from_utf8_lossy(&c).contains("npar-grade"))
            })
        };
        while !program_runs() {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the run never started"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let sent = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        let mut stderr = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut stderr)
            .unwrap();
        assert_eq!(status.code(), Some(130), "SIG{signal}: {stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
        std::thread::sleep(Duration::from_millis(200));
        assert!(
            processes_with(&marker).is_empty(),
            "SIG{signal}: the run survived"
        );
        let left: Vec<PathBuf> = std::fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert!(left.is_empty(), "SIG{signal}: {left:?} left behind");
        assert_eq!(
            std::fs::metadata(&fixtures).unwrap().permissions().mode(),
            mode_before
        );
    }
}

#[test]
fn the_driver_writes_no_pycache_anywhere() {
    if !python_ready() {
        eprintln!("skipped: /usr/bin/python3 lacks numpy or Pillow");
        return;
    }
    let module =
        std::fs::read_to_string(project_root().join("tests/programs/drive/a1.py")).unwrap();
    // A helper module imported by the student's: Python would cache both.
    let student = readable(&[
        ("utils.py", &format!("from helper import *\n{module}")),
        ("helper.py", "HELPER = 1\n"),
    ]);
    // Writable by everyone, so that only the sandbox and `-B` keep the cache out.
    let status = Command::new("chmod")
        .args(["-R", "a+w"])
        .arg(student.path())
        .status()
        .unwrap();
    assert!(status.success());
    let utils = student.path().join("utils.py");
    let mut cases = vec![(false, false), (false, true)];
    if is_root() {
        cases.push((true, false));
    }
    for (as_nobody, fallback) in cases {
        let report = report_of(
            &grader(
                &["a1", "--python", utils.to_str().unwrap()],
                as_nobody,
                fallback,
            )
            .output()
            .unwrap(),
        );
        assert!(
            !messages(&report).contains("wrote outside its folders"),
            "{report:#}"
        );
        assert!(report["score"].as_f64().unwrap() > 0.0, "{report:#}");
        assert!(
            !student.path().join("__pycache__").exists(),
            "as_nobody {as_nobody}, fallback {fallback}"
        );
    }
}

/// A module whose conv2 returns a value too large for the output limit and whose imfilter
/// returns a value whose conversion never ends (its `__array__` spins).
const UNSAVEABLE: &str = r#"
import numpy as np

def rgb2gray(rgb):
    w = np.array([0.298936021293775, 0.587043074451121, 0.114020904255103])
    return np.round(np.asarray(rgb, dtype=np.float64) @ w) / 255.0

def conv2(A, B, shape="full"):
    return np.zeros((1500, 1500))

class Spinning:
    def __array__(self, dtype=None, copy=None):
        while True:
            pass

def imfilter(A, h, boundary=0, size="same", mode="corr"):
    return Spinning()
"#;

#[test]
fn an_unsaveable_or_hanging_value_is_its_functions_failure() {
    if !python_ready() {
        eprintln!("skipped: /usr/bin/python3 lacks numpy or Pillow");
        return;
    }
    let student = readable(&[("utils.py", UNSAVEABLE)]);
    let utils = student.path().join("utils.py");
    let report = report_of(
        &grader(
            &[
                "a1",
                "--python",
                utils.to_str().unwrap(),
                "--output-limit",
                "8388608",
                "--time-limit",
                "4",
            ],
            false,
            false,
        )
        .output()
        .unwrap(),
    );
    let check = |id: &str| {
        report["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("no {id}"))
            .clone()
    };
    for stem in ["camera", "coffee"] {
        // Before and beside the failures, the other functions' files are graded.
        assert_eq!(check(&format!("{stem}/gray"))["status"], "passed");
        // One cause, one row: the conv2 files that failed alike (the bytes the output limit
        // left differ from file to file, so a file may fail in other words).
        let conv = check(&format!("{stem}/conv2_full"))["message"].to_string();
        assert!(
            conv.contains(&format!("{stem}/conv2_full.npy, conv2_same.npy"))
                && conv.contains(
                    "not written: a1.conv2: returned a value that cannot be written as each of these files: OSError"
                )
                && conv.contains("(a file larger than the run may write?)"),
            "{conv}"
        );
        // The run killed while saving imfilter's value is made again without that call: the
        // imfilter files are one row, the files after it are graded.
        let imfilter = check(&format!("{stem}/imfilter_zero"))["message"].to_string();
        assert!(
            imfilter.contains(
                "a1.imfilter returned, but its value was still being saved as imfilter_zero.npy when the run was killed at the CPU-time limit of 4 s"
            ) && imfilter.contains("the grader ran the driver again without that call"),
            "{imfilter}"
        );
        let later = check(&format!("{stem}/fspecial_average"))["message"].to_string();
        assert!(later.contains("defines no function fspecial"), "{later}");
    }
}
