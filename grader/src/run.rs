//! Running a student's program on the fixture inputs before grading (`npar-grade A --run
//! 'CMD {input} {outdir}'`, the README's "Grading students' programs on photos they never
//! saw"): the way CI grades on photos students never saw.
//!
//! For each fixture input the program gets a fresh scratch folder holding the photo and the
//! intermediates the manifest hands out (`[fixtures] handout`), and an empty output folder.
//! The command template is split into words the way a POSIX shell would (`shell-words`), the
//! placeholders are substituted inside each word, and the program is executed directly: no
//! shell ever sees a file name. Containment:
//!
//! - the sandbox of [`crate::sandbox`]: bubblewrap's namespaces (its own pid, network and
//!   mount namespaces, nothing of the grader or the fixtures mounted), a uid of its own per
//!   concurrent run when the grader is root (every process of it killed after the run), and
//!   where bubblewrap cannot be used the supervisor below;
//! - the supervisor (the fallback): a process forked from the grader that is a child
//!   subreaper (`PR_SET_CHILD_SUBREAPER`), so children that `setsid` and double-fork stay
//!   below it; when the program exits or passes a limit the grader kills every process below
//!   the supervisor (found in `/proc`), then the supervisor;
//! - CPU time (`--time-limit`, summed over the program's process tree, so a grade does not
//!   depend on the machine's load) with a wall-clock guard of [`WALL_FACTOR`] times it;
//!   address space (`--memory-limit`, `RLIMIT_AS`), processes (`--process-limit`,
//!   `RLIMIT_NPROC`); bytes written (`--output-limit`): the bytes and entries
//!   the program adds to its folders (each entry counts [`ENTRY_BYTES`], folders may nest
//!   [`MAX_DEPTH`] levels) plus what it prints, and no single file beyond the limit
//!   (`RLIMIT_FSIZE`); bytes of stdout and stderr kept (`--log-limit`), control bytes removed;
//! - a scrubbed environment ([`Jail`]): `PATH` without the project's or fixtures' folders,
//!   the locale, `HOME` and `TMPDIR` = its working folder, one thread for numpy's BLAS,
//!   nothing else (no `NPAR_HOME`);
//! - in the fallback as root, while the program runs the fixtures folder is also closed to
//!   other users (its mode restored after);
//! - the rubric is read and the fixtures copied into a private folder before the first run;
//!   grading reads only those; after each run the originals are compared with the copy and
//!   any change is reported and undone;
//! - no file is opened unless `lstat` says it is a regular file (a FIFO or device node named
//!   like an output never blocks or floods the grader), and `{outdir}` replaced by a link or
//!   another folder is an error.
//!
//! The README's "Containment" table says which of these hold on which platform.

use std::collections::hash_map::DefaultHasher;
use std::collections::{BTreeMap, VecDeque};
use std::ffi::OsString;
use std::hash::Hasher;
use std::io::Read;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use npar_ref::assignment::{Assignment, Manifest};

use crate::grade::{fixture_inputs, grade_with, GradeContext, GradeError};
use crate::report::{Report, Status};
use crate::rubric::Rubric;
use crate::sandbox::{Containment, Mounts, SandboxChoice, UidSlot};

/// The parameters file of a fixture photo, handed to the program with the photo.
pub const PARAMS: &str = "params.json";

/// The placeholder replaced by the path of the input photo.
pub const INPUT: &str = "{input}";
/// The placeholder replaced by the path of the (empty) output folder.
pub const OUTDIR: &str = "{outdir}";
/// The placeholder replaced by the grader's working folder when the command was parsed (made
/// absolute): where the student's program lives (`python3 {submission}/main.py ...`), since
/// the program itself runs in a scratch folder.
pub const SUBMISSION: &str = "{submission}";

/// The placeholder replaced by the folder holding the files a command brings with it (the
/// Python driver of `--python`), readable by the program's user.
pub const STAGED: &str = "{staged}";

/// A command line with `{input}`, `{outdir}` and `{submission}` placeholders, split into words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandTemplate {
    words: Vec<String>,
    submission: PathBuf,
    /// Files (name, contents) put in the `{staged}` folder before the runs.
    staged: Vec<(String, String)>,
}

impl CommandTemplate {
    /// Splits `template` into words with POSIX shell quoting rules (`'…'`, `"…"`, `\`), without
    /// expanding anything. The first word is the program; `{outdir}` must appear in some word
    /// (the program has to be told where to write).
    ///
    /// Errors: unbalanced quotes, an empty command, no `{outdir}`.
    pub fn parse(template: &str) -> Result<Self, String> {
        let words = shell_words::split(template)
            .map_err(|e| format!("--run {template:?}: cannot split the command: {e}"))?;
        if words.is_empty() {
            return Err("--run: the command is empty".into());
        }
        if !words.iter().any(|w| w.contains(OUTDIR)) {
            return Err(format!(
                "--run {template:?}: the command must contain {OUTDIR} (where the program writes its files)"
            ));
        }
        let submission = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
        Ok(Self {
            words,
            submission,
            staged: Vec::new(),
        })
    }

    /// The file the command names inside the submission folder: what follows `{submission}/`
    /// in the first word holding it (`main.py` of `python3 {submission}/main.py ...`).
    pub fn submission_file(&self) -> Option<&str> {
        self.words.iter().find_map(|w| {
            let (_, rest) = w.split_once(&format!("{SUBMISSION}/"))?;
            Some(rest).filter(|r| !r.is_empty() && !r.contains('{'))
        })
    }

    /// The command with `{submission}` standing for `dir` (the upload's folder that holds the
    /// program, [`crate::locate::locate_program`]) instead of the working folder.
    pub fn with_submission(mut self, dir: PathBuf) -> Self {
        self.submission = dir;
        self
    }

    /// What to say when a run failed and the command names a file by a relative path that is
    /// in the submission folder: the program runs in a scratch folder of its own, where that
    /// path does not lead (`sh lines.sh` fails with "cannot open lines.sh"); empty otherwise.
    pub fn relative_file_note(&self) -> String {
        let named: Vec<&String> = self
            .words
            .iter()
            .filter(|w| !w.contains('{') && !w.starts_with('-') && Path::new(w).is_relative())
            .filter(|w| {
                std::fs::symlink_metadata(self.submission.join(w)).is_ok_and(|m| m.is_file())
            })
            .collect();
        match named.as_slice() {
            [] => String::new(),
            [first, ..] => format!(
                " The command names {first} by a relative path: it is in the submission folder, but the program runs in a scratch folder of its own (holding the photo), where {first} is not; write {SUBMISSION}/{first} in the command."
            ),
        }
    }

    /// The command that runs a student's Python module through the driver
    /// ([`crate::driver::PythonModule`]), the driver's files staged beside the runs.
    pub fn python(module: &crate::driver::PythonModule) -> Self {
        let submission = module
            .module
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        Self {
            words: module.command(Path::new(STAGED)),
            submission,
            staged: module
                .staged()
                .iter()
                .map(|(n, c)| (n.to_string(), c.to_string()))
                .collect(),
        }
    }

    /// The program and its arguments for one input: every `{input}` and `{outdir}` inside each
    /// word replaced by the path (so `--out={outdir}` works); the paths never split a word.
    pub fn instantiate(&self, input: &Path, outdir: &Path) -> Vec<OsString> {
        self.instantiate_staged(input, outdir, Path::new(STAGED))
    }

    /// What a sandbox mounts for this command besides its run's own folders: read-only, the
    /// submission folder (`{submission}`, the module's folder for `--python`), the folders
    /// its program needs ([`crate::sandbox::program_roots`]) and the folder of every file the
    /// command names by its absolute path (none inside a hidden folder); after the masks, the staged
    /// driver and the stub; hidden, the fixtures, the project's folders that hold answers
    /// (`fixtures/`, `calibration/`, `reference/`, `grader/`, `target/`, `.git/`), the run's
    /// own temporary folder and every grader binary (this one, and `npar-grade` / `npar-ref`
    /// on the grader's `PATH`).
    fn mounts(
        &self,
        ctx: &GradeContext,
        run_root: &Path,
        staged: &Path,
        stub: &Path,
        limits: &Limits,
        user: Option<(u32, u32)>,
    ) -> Mounts {
        let mut read_only = vec![self.submission.clone()];
        let places = [(SUBMISSION, self.submission.as_path()), (STAGED, staged)];
        for (i, word) in self.words.iter().enumerate() {
            let word = PathBuf::from(substitute(word, &places));
            if i == 0 {
                read_only.extend(crate::sandbox::program_roots(&word));
            }
            // A file the command names by its absolute path: its folder.
            if word.is_absolute() && !word.starts_with(staged) {
                if word.is_dir() {
                    read_only.push(word);
                } else if let Some(dir) = word.parent().filter(|_| word.is_file()) {
                    read_only.push(dir.to_path_buf());
                }
            }
        }

        let project = ctx.root.path();
        let mut hidden = vec![ctx.fixtures.clone(), run_root.to_path_buf()];
        hidden.extend(
            [
                "fixtures",
                "calibration",
                "reference",
                "grader",
                "target",
                ".git",
            ]
            .map(|d| project.join(d)),
        );
        hidden.extend(std::env::current_exe().ok());
        if let Some(path) = std::env::var_os("PATH") {
            for dir in std::env::split_paths(&path) {
                hidden.extend(
                    ["npar-grade", "npar-ref"]
                        .map(|b| dir.join(b))
                        .into_iter()
                        .filter(|p| p.is_file()),
                );
            }
        }
        let canonical: Vec<PathBuf> = hidden
            .iter()
            .filter_map(|p| p.canonicalize().ok())
            .collect();
        hidden.extend(canonical);
        hidden.sort();
        hidden.dedup();
        // bubblewrap runs as the program's user and refuses a folder that user cannot enter
        // (pyenv's shims in /root, for a program run as a uid of its own): such a folder
        // could not serve the program anyway.
        read_only.retain(|dir| crate::sandbox::reachable_by(dir, user));
        Mounts {
            read_only,
            staged: vec![staged.to_path_buf(), stub.to_path_buf()],
            writable: Vec::new(),
            hidden,
            stub: Some(stub.to_path_buf()),
            tmpfs_bytes: limits.output_bytes,
        }
    }

    /// [`Self::instantiate`] with `{staged}` replaced by `staged`.
    fn instantiate_staged(&self, input: &Path, outdir: &Path, staged: &Path) -> Vec<OsString> {
        let places = [
            (INPUT, input),
            (OUTDIR, outdir),
            (SUBMISSION, self.submission.as_path()),
            (STAGED, staged),
        ];
        self.words
            .iter()
            .map(|word| substitute(word, &places))
            .collect()
    }
}

/// `word` with each placeholder replaced, left to right, built as an `OsString` so that
/// paths that are not UTF-8 survive.
fn substitute(word: &str, places: &[(&str, &Path)]) -> OsString {
    let mut out = OsString::new();
    let mut rest = word;
    loop {
        let next = places
            .iter()
            .copied()
            .filter_map(|(p, path)| rest.find(p).map(|at| (at, p, path)))
            .min_by_key(|&(at, _, _)| at);
        let Some((at, placeholder, path)) = next else {
            out.push(rest);
            return out;
        };
        out.push(&rest[..at]);
        out.push(path.as_os_str());
        rest = &rest[at + placeholder.len()..];
    }
}

/// The limits one run of the program is held to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// CPU time of the program and all its processes (default 60 s); the run is also killed
    /// after [`Limits::wall`] of wall-clock time.
    pub time: Duration,
    /// Bytes of address space of each process (`RLIMIT_AS`, default 4 GiB).
    pub memory_bytes: u64,
    /// Processes the program may have at once (`RLIMIT_NPROC`, default 256).
    pub processes: u64,
    /// Bytes the program may add to its folders (each entry counting at least
    /// [`ENTRY_BYTES`]) plus print (default 256 MiB).
    pub output_bytes: u64,
    /// Bytes of the end of stdout and of stderr kept for the report (default 4096).
    pub log_bytes: usize,
    /// Whether the runs must be in bubblewrap or may fall back ([`crate::sandbox`]).
    pub sandbox: SandboxChoice,
}

/// CPU seconds a run may take when neither the command line nor the rubric says.
pub const DEFAULT_TIME_LIMIT: f64 = 60.0;

/// The wall-clock guard: a run is killed after this many times its CPU-time limit even if it
/// used little CPU (it sleeps, or waits for input that never comes). On a machine whose cores
/// are all busy a program gets at least a third of one core, so load alone never reaches it.
pub const WALL_FACTOR: u32 = 3;

impl Limits {
    /// The wall-clock time a run may take: [`WALL_FACTOR`] × [`Limits::time`].
    pub fn wall(&self) -> Duration {
        self.time.saturating_mul(WALL_FACTOR)
    }
}

/// The time a run may take: `given` (`--time-limit`), else the rubric's `[run] time_limit`,
/// else [`DEFAULT_TIME_LIMIT`].
///
/// Errors: not a positive number of seconds a [`Duration`] can hold.
pub fn time_limit(given: Option<f64>, rubric: &Rubric) -> Result<Duration, String> {
    let seconds = given.or(rubric.time_limit).unwrap_or(DEFAULT_TIME_LIMIT);
    Duration::try_from_secs_f64(seconds)
        .ok()
        .filter(|t| !t.is_zero())
        .ok_or_else(|| format!("--time-limit {seconds}: expected a positive number of seconds"))
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            time: Duration::from_secs_f64(DEFAULT_TIME_LIMIT),
            memory_bytes: 4 << 30,
            processes: 256,
            output_bytes: 256 << 20,
            log_bytes: 4096,
            sandbox: SandboxChoice::Auto,
        }
    }
}

/// What each file, folder or link the program makes counts against the output limit, besides
/// its bytes: one filesystem block, so that 100 000 empty files cost what they cost on disk.
pub const ENTRY_BYTES: u64 = 4096;

/// How deep the program's folders may nest (its folder itself is depth 0).
pub const MAX_DEPTH: usize = 32;

/// How a run of the program ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// It exited by itself with this status (0 = success).
    Exited(i32),
    /// A signal it did not catch ended it (`SIGSEGV` = 11, `SIGABRT` = 6, `SIGXFSZ` = 25, ...).
    Signalled(i32),
    /// The grader killed it when it had used its CPU time.
    CpuTime,
    /// The grader killed it at the wall-clock guard ([`Limits::wall`]).
    WallClock,
    /// A signal to the grader (SIGINT, SIGTERM, SIGHUP) ended the grading.
    Interrupted,
    /// The grader killed it when its files plus its printed output passed the output limit.
    OutputLimit,
    /// The grader killed it when its folders nested deeper than [`MAX_DEPTH`] levels.
    TooDeep,
    /// It could not be started (no such program, not executable).
    NotStarted(String),
}

/// What one run of the program did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// How it ended.
    pub ending: Ending,
    /// Wall-clock seconds it ran.
    pub seconds: f64,
    /// CPU seconds it and all its processes used.
    pub cpu_seconds: f64,
    /// The most processes it had at once, as seen every 100 ms.
    pub processes: u64,
    /// The last [`Limits::log_bytes`] of stdout, lossily decoded, control bytes removed.
    pub stdout_tail: String,
    /// The last [`Limits::log_bytes`] of stderr, lossily decoded, control bytes removed.
    pub stderr_tail: String,
    /// Bytes it added to its folders by the time it ended.
    pub written: u64,
    /// Paths it created or changed outside its folders (relative to where they were found).
    pub outside: Vec<String>,
    /// Whether `{outdir}` was no longer the folder the grader made (replaced by a symbolic
    /// link or another folder).
    pub outdir_replaced: bool,
}

/// `bytes` as the largest binary unit that divides it (`4 GiB`, `256 MiB`), else in bytes.
fn bytes_text(bytes: u64) -> String {
    for (shift, unit) in [(30, "GiB"), (20, "MiB"), (10, "KiB")] {
        if bytes >= 1 << shift && bytes % (1 << shift) == 0 {
            return format!("{} {unit}", bytes >> shift);
        }
    }
    format!("{bytes} bytes")
}

impl RunOutcome {
    /// Whether the program ran a grader binary the sandbox replaced by its stub (its stderr
    /// holds [`crate::sandbox::DENIED`]).
    pub fn tried_grader(&self) -> bool {
        self.stderr_tail.contains(crate::sandbox::DENIED)
    }

    /// Whether the run counts: exit status 0, nothing written outside its folders, `{outdir}`
    /// still the grader's folder.
    pub fn succeeded(&self) -> bool {
        self.ending == Ending::Exited(0) && self.outside.is_empty() && !self.outdir_replaced
    }

    /// One paragraph for a report: how it ended, after how long, and the tail of stderr, e.g.
    /// `The program exited with status 1 after 0.2 s. Its stderr ended with: …`.
    pub fn describe(&self, limits: &Limits) -> String {
        let ended = match &self.ending {
            Ending::Exited(0) => "exited with status 0".to_string(),
            Ending::Exited(code) => format!("exited with status {code}"),
            Ending::Signalled(signal) => {
                format!("was ended by signal {signal} ({})", signal_name(*signal))
            }
            Ending::CpuTime => format!(
                "was killed at the CPU-time limit of {} s (it and all its children)",
                limits.time.as_secs_f64()
            ),
            Ending::WallClock => format!(
                "was killed after {} s of wall-clock time ({WALL_FACTOR} times its CPU-time limit of {} s) having used only {:.1} s of CPU: it was waiting (sleeping, or reading input that never comes)",
                limits.wall().as_secs_f64(),
                limits.time.as_secs_f64(),
                self.cpu_seconds
            ),
            Ending::Interrupted => "was ended when the grader was interrupted (SIGINT, SIGTERM or SIGHUP)".to_string(),
            Ending::OutputLimit => format!(
                "was killed when its files and printed output passed the output limit of {} bytes (each file or folder counts at least {ENTRY_BYTES} bytes)",
                limits.output_bytes
            ),
            Ending::TooDeep => {
                format!("was killed when its folders nested deeper than {MAX_DEPTH} levels")
            }
            Ending::NotStarted(problem) => format!("could not be started: {problem}"),
        };
        let mut text = format!(
            "The program {ended} after {:.1} s ({:.1} s of CPU).",
            self.seconds, self.cpu_seconds
        );
        if self.processes >= limits.processes.saturating_sub(2) && limits.processes > 2 {
            text.push_str(&format!(
                " It reached the limit of {} processes at once (further forks failed).",
                limits.processes
            ));
        }
        if self.stderr_tail.contains("MemoryError")
            || self.stderr_tail.contains("Unable to allocate")
        {
            text.push_str(&format!(
                " It ran out of memory: each process may use {} of address space.",
                bytes_text(limits.memory_bytes)
            ));
        }
        if self.tried_grader() {
            text.push_str(
                " It tried to run a program the sandbox withholds from graded runs (the grader or the reference); the attempt is recorded here.",
            );
        }
        if !self.outside.is_empty() {
            text.push_str(&format!(
                " It wrote outside its folders ({}), so its output is not graded; write only into {OUTDIR} (and the scratch folder it runs in).",
                self.outside.join(", ")
            ));
        }
        if self.outdir_replaced {
            text.push_str(&format!(
                " It replaced {OUTDIR} (by a symbolic link or another folder), so its output is not graded; write files into the folder it is given."
            ));
        }
        let stderr = self.stderr_tail.trim_end();
        if !stderr.is_empty() {
            text.push_str(&format!(" Its stderr ended with:\n{stderr}"));
        } else if self.ending != Ending::Exited(0) {
            text.push_str(" It printed nothing on stderr.");
        }
        text
    }
}

/// A few signal names for messages (Linux numbering).
fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGSEGV => "SIGSEGV, a segmentation fault",
        libc::SIGABRT => "SIGABRT, the program aborted",
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        libc::SIGXFSZ => "SIGXFSZ, a file passed the output limit",
        libc::SIGXCPU => "SIGXCPU",
        libc::SIGFPE => "SIGFPE",
        libc::SIGBUS => "SIGBUS",
        libc::SIGINT => "SIGINT",
        _ => "see `kill -l`",
    }
}

/// What the program is given of the grader: its environment, the user it runs as and its
/// sandbox.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Jail {
    /// Its whole environment, besides `HOME` and `TMPDIR` (its working folder).
    pub env: Vec<(OsString, OsString)>,
    /// `(uid, gid)` it runs as (no supplementary groups); `None`: the grader's own user.
    pub user: Option<(u32, u32)>,
    /// The `bwrap` binary and what it mounts besides the run's own folders; `None`: the
    /// supervisor alone ([`crate::sandbox::Containment::Fallback`]).
    pub sandbox: Option<(PathBuf, Mounts)>,
}

/// The variables a program keeps from the grader's environment (`PATH` is filtered).
const KEPT_VARIABLES: [&str; 5] = ["PATH", "LANG", "LC_ALL", "LC_CTYPE", "TZ"];

/// Set for every program: numpy's BLAS and OpenMP on one thread. Under a CPU-time limit more
/// threads only spend it faster, and results of a reduction stay the same on any machine.
const ONE_THREAD: [&str; 4] = [
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
];

impl Jail {
    /// The environment for this grader: `PATH` without any folder inside `hidden` (the
    /// project, the fixtures), the locale variables, [`ONE_THREAD`], nothing else; the
    /// grader's own user and no sandbox ([`Self::with`] adds them).
    pub fn for_grader(hidden: &[&Path]) -> Self {
        let hidden: Vec<PathBuf> = hidden
            .iter()
            .map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()))
            .collect();
        let mut env = Vec::new();
        for name in KEPT_VARIABLES {
            let Some(value) = std::env::var_os(name) else {
                continue;
            };
            let value = if name == "PATH" {
                let kept: Vec<PathBuf> = std::env::split_paths(&value)
                    .filter(|dir| {
                        let dir = dir.canonicalize().unwrap_or_else(|_| dir.clone());
                        !hidden.iter().any(|h| dir.starts_with(h))
                    })
                    .collect();
                std::env::join_paths(kept).unwrap_or_default()
            } else {
                value
            };
            env.push((OsString::from(name), value));
        }
        env.extend(ONE_THREAD.map(|name| (OsString::from(name), OsString::from("1"))));
        Self {
            env,
            user: None,
            sandbox: None,
        }
    }

    /// This jail with a user and a sandbox.
    pub fn with(self, user: Option<(u32, u32)>, sandbox: Option<(PathBuf, Mounts)>) -> Self {
        Self {
            user,
            sandbox,
            ..self
        }
    }
}

/// Runs `argv` in `cwd` under `limits`, measuring `folders` for the output limit, in `jail`.
/// The program gets its own process group, stdin from `/dev/null`, the jail's environment with
/// `TMPDIR` and `HOME` set to `cwd`, no core dumps, `RLIMIT_FSIZE` = the output limit,
/// `RLIMIT_AS` and `RLIMIT_NPROC` from `limits`. Inside the jail's bubblewrap sandbox `folders`
/// are its writable mounts and the program's whole process tree dies with `bwrap`; without
/// one it runs below a supervisor (see the module doc). When it exits or passes a limit every
/// process of it is killed with `SIGKILL`.
pub fn run_program(
    argv: &[OsString],
    cwd: &Path,
    folders: &[&Path],
    limits: &Limits,
    jail: &Jail,
) -> RunOutcome {
    let start = Instant::now();
    let baseline = measure_all(folders, u64::MAX);
    let outcome = |ending, stdout_tail: String, stderr_tail: String| RunOutcome {
        ending,
        seconds: start.elapsed().as_secs_f64(),
        cpu_seconds: 0.0,
        processes: 0,
        stdout_tail,
        stderr_tail,
        written: measure_all(folders, u64::MAX)
            .bytes
            .saturating_sub(baseline.bytes),
        outside: Vec::new(),
        outdir_replaced: false,
    };
    let Some((program, args)) = argv.split_first() else {
        return outcome(
            Ending::NotStarted("empty command".into()),
            String::new(),
            String::new(),
        );
    };
    let (status_read, status_write) = match status_pipe() {
        Ok(fds) => fds,
        Err(e) => {
            return outcome(
                Ending::NotStarted(format!("cannot make a pipe: {e}")),
                String::new(),
                String::new(),
            )
        }
    };
    let mut command = match &jail.sandbox {
        Some((bwrap, mounts)) => {
            let mounts = Mounts {
                writable: folders.iter().map(|f| f.to_path_buf()).collect(),
                ..mounts.clone()
            };
            let mut command = Command::new(bwrap);
            command.args(mounts.bwrap_args(cwd)).arg(program).args(args);
            command
        }
        None => {
            let mut command = Command::new(program);
            command.args(args);
            command
        }
    };
    command
        .current_dir(cwd)
        .env_clear()
        .envs(jail.env.iter().map(|(k, v)| (k, v)))
        .env("TMPDIR", cwd)
        .env("HOME", cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0);
    let rlimits = [
        (libc::RLIMIT_FSIZE, limits.output_bytes),
        (libc::RLIMIT_CORE, 0),
        (libc::RLIMIT_AS, limits.memory_bytes),
        (libc::RLIMIT_NPROC, process_allowance(limits, jail)),
    ];
    let user = jail.user;
    let supervised = jail.sandbox.is_none();
    let status_fd = status_write.as_raw_fd();
    // SAFETY: the closure runs in the child between fork and exec; it calls only
    // async-signal-safe functions (setrlimit, prctl, fork, setgroups, setgid, setuid, close,
    // waitpid, write, _exit) and touches no memory shared with the parent.
    unsafe {
        command.pre_exec(move || {
            for (resource, value) in rlimits {
                let limit = libc::rlimit {
                    rlim_cur: value as libc::rlim_t,
                    rlim_max: value as libc::rlim_t,
                };
                if libc::setrlimit(resource, &limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
            }
            // The grader's thread that forked it dies: so does it (bubblewrap then takes its
            // whole namespace with it).
            #[cfg(target_os = "linux")]
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL, 0, 0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if supervised {
                become_supervisor(status_fd, user)
            } else {
                close_fd(status_fd);
                crate::sandbox::drop_to(user)
            }
        });
    }
    let spawned = command.spawn();
    drop(status_write);
    let mut child = match spawned {
        Ok(child) => child,
        Err(e) => {
            let name = match &jail.sandbox {
                Some((bwrap, _)) => format!("{} (the sandbox)", bwrap.display()),
                None => program.to_string_lossy().into_owned(),
            };
            return outcome(
                Ending::NotStarted(format!("{name}: {e}")),
                String::new(),
                String::new(),
            );
        }
    };
    let status = if supervised {
        program_status(status_read)
    } else {
        drop(status_read);
        sandbox_status(&child)
    };
    let printed = Arc::new(AtomicU64::new(0));
    let (done_tx, done_rx) = mpsc::channel();
    let stdout = drain(
        child.stdout.take(),
        limits.log_bytes,
        &printed,
        done_tx.clone(),
    );
    let stderr = drain(child.stderr.take(), limits.log_bytes, &printed, done_tx);
    let watched = Watched {
        status: &status,
        root: libc::pid_t::try_from(child.id()).unwrap_or(0),
        folders,
        baseline,
        printed: &printed,
        start,
    };
    let (ending, usage) = supervise(&watched, limits);
    end_all(&mut child, !supervised);
    // Both readers end when the last holder of the pipes is gone: every holder was below the
    // supervisor (or in the sandbox) and is dead now, so this takes a moment at most.
    for _ in 0..2 {
        if done_rx.recv_timeout(Duration::from_secs(1)).is_err() {
            break;
        }
    }
    let stderr = tail_text(&stderr);
    // bubblewrap could not execute the program (no such file, not executable): its last
    // words, `bwrap: execvp PROGRAM: REASON`, say so.
    let ending = match stderr.trim_end().strip_prefix("bwrap: execvp ") {
        Some(problem) if ending == Ending::Exited(1) && !supervised => {
            Ending::NotStarted(problem.to_string())
        }
        _ => ending,
    };
    RunOutcome {
        cpu_seconds: usage.cpu_seconds,
        processes: usage.processes,
        ..outcome(ending, tail_text(&stdout), stderr)
    }
}

/// `RLIMIT_NPROC` for the program: [`Limits::processes`] for a uid of its own; for the
/// grader's own user, whose every process counts, that many more than it has now, plus the
/// processes the run itself starts under that user before the program ([`RUN_PROCESSES`]).
fn process_allowance(limits: &Limits, jail: &Jail) -> u64 {
    if jail.user.is_some() {
        limits.processes
    } else {
        crate::sandbox::own_processes()
            .saturating_add(limits.processes)
            .saturating_add(RUN_PROCESSES)
    }
}

/// Processes a run starts under the grader's own user besides the program's (bubblewrap and
/// its init, the supervisor, the interpreter's launcher): measured 6 (a program forking
/// without end got 250 of 256 as an ordinary user, so the limit message did not apply);
/// rounded up to 8 so that the program itself gets the whole [`Limits::processes`].
const RUN_PROCESSES: u64 = 8;

/// Closes one descriptor (the status pipe, which a sandboxed program does not get).
///
/// # Safety
/// Between fork and exec only.
unsafe fn close_fd(fd: libc::c_int) {
    libc::close(fd);
}

/// Waits for `bwrap` on a thread: its wait status (the program's exit status, or 128 + the
/// signal that ended it, which bubblewrap passes on as a status) once it has ended.
fn sandbox_status(child: &Child) -> mpsc::Receiver<Option<libc::c_int>> {
    let (tx, rx) = mpsc::channel();
    let pid = libc::pid_t::try_from(child.id()).unwrap_or(0);
    std::thread::spawn(move || {
        let status;
        loop {
            // SAFETY: waitid(2) with WNOWAIT leaves the child to `Child::wait`; it only
            // writes into `info`.
            let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
            let r = unsafe {
                libc::waitid(
                    libc::P_PID,
                    pid as libc::id_t,
                    &mut info,
                    libc::WEXITED | libc::WNOWAIT,
                )
            };
            if r == 0 {
                // SAFETY: waitid filled a CLD_* siginfo for this child.
                let (code, value) = unsafe { (info.si_code, info.si_status()) };
                status = if code == libc::CLD_EXITED {
                    if (129..=128 + 64).contains(&value) {
                        // bubblewrap reports a program ended by signal N as status 128 + N.
                        value - 128
                    } else {
                        (value & 0xff) << 8
                    }
                } else {
                    value & 0x7f
                };
                break;
            }
            if std::io::Error::last_os_error().raw_os_error() != Some(libc::EINTR) {
                let _ = tx.send(None);
                return;
            }
        }
        let _ = tx.send(Some(status));
    });
    rx
}

/// A pipe whose both ends close on exec, for the supervisor to report the program's wait
/// status.
fn status_pipe() -> std::io::Result<(std::fs::File, OwnedFd)> {
    let mut fds = [0 as libc::c_int; 2];
    // SAFETY: pipe2(2) fills two descriptors, owned here from then on.
    if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: both descriptors were just opened and belong to nobody else.
    unsafe {
        Ok((
            std::fs::File::from(OwnedFd::from_raw_fd(fds[0])),
            OwnedFd::from_raw_fd(fds[1]),
        ))
    }
}

/// In the forked child: becomes the supervisor. Makes itself a child subreaper, forks the
/// program (which returns `Ok` to be exec'd, after dropping to `user`), closes every
/// descriptor but `status_fd`, reaps every process that ends below it, writes the program's
/// wait status to `status_fd` when the program ends, and exits when nothing is left below it.
///
/// # Safety
/// Only between fork and exec: it never returns in the supervisor.
unsafe fn become_supervisor(
    status_fd: libc::c_int,
    user: Option<(u32, u32)>,
) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    if libc::prctl(libc::PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0 {
        return Err(std::io::Error::last_os_error());
    }
    let program = libc::fork();
    if program < 0 {
        return Err(std::io::Error::last_os_error());
    }
    if program == 0 {
        // The program dies with its supervisor.
        #[cfg(target_os = "linux")]
        if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL, 0, 0, 0) != 0 {
            return Err(std::io::Error::last_os_error());
        }
        return crate::sandbox::drop_to(user);
    }
    close_all_but(status_fd);
    loop {
        let mut status: libc::c_int = 0;
        let pid = libc::waitpid(-1, &mut status, 0);
        if pid == program {
            let bytes = status.to_ne_bytes();
            libc::write(status_fd, bytes.as_ptr().cast(), bytes.len());
        } else if pid < 0 && std::io::Error::last_os_error().raw_os_error() != Some(libc::EINTR) {
            // ECHILD: nothing is left below the supervisor.
            libc::_exit(0);
        }
    }
}

/// Closes every file descriptor except `keep` (`close_range(2)`, or one by one).
///
/// # Safety
/// Only in a process that owns no descriptor it still needs (the supervisor).
unsafe fn close_all_but(keep: libc::c_int) {
    let keep = keep.max(0) as libc::c_uint;
    #[cfg(target_os = "linux")]
    {
        let below =
            keep == 0 || libc::syscall(libc::SYS_close_range, 0 as libc::c_uint, keep - 1, 0) == 0;
        let above = libc::syscall(
            libc::SYS_close_range,
            keep + 1,
            libc::c_uint::MAX,
            0 as libc::c_uint,
        ) == 0;
        if below && above {
            return;
        }
    }
    let most = libc::sysconf(libc::_SC_OPEN_MAX).clamp(1024, 1 << 16) as libc::c_int;
    for fd in (0..most).filter(|&fd| fd as libc::c_uint != keep) {
        libc::close(fd);
    }
}

/// Reads the program's wait status from the supervisor on a thread: `Some(status)` once the
/// program has ended, `None` if the supervisor ended without reporting one.
fn program_status(mut pipe: std::fs::File) -> mpsc::Receiver<Option<libc::c_int>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut bytes = [0u8; 4];
        let status = pipe
            .read_exact(&mut bytes)
            .ok()
            .map(|()| libc::c_int::from_ne_bytes(bytes));
        let _ = tx.send(status);
    });
    rx
}

/// What [`supervise`] watches: the program's wait status, the root of its process tree, its
/// folders and what it printed.
struct Watched<'a> {
    status: &'a mpsc::Receiver<Option<libc::c_int>>,
    root: libc::pid_t,
    folders: &'a [&'a Path],
    baseline: Usage,
    printed: &'a AtomicU64,
    start: Instant,
}

/// CPU time and processes of the program's tree, as last seen.
#[derive(Debug, Clone, Copy, Default)]
struct TreeUsage {
    cpu_seconds: f64,
    processes: u64,
}

/// Waits for the program, polling its end, its CPU time (every 100 ms, over the whole tree
/// from `root`, the sandbox or the supervisor), the clock, and the bytes written and printed.
fn supervise(w: &Watched, limits: &Limits) -> (Ending, TreeUsage) {
    let mut next_measure = Instant::now();
    let mut written = 0;
    let mut usage = TreeUsage::default();
    let wall = limits.wall();
    loop {
        let ended = match w.status.try_recv() {
            Ok(Some(status)) if libc::WIFEXITED(status) => {
                Some(Ending::Exited(libc::WEXITSTATUS(status)))
            }
            Ok(Some(status)) if libc::WIFSIGNALED(status) => {
                Some(Ending::Signalled(libc::WTERMSIG(status)))
            }
            Ok(_) | Err(mpsc::TryRecvError::Disconnected) => Some(Ending::Exited(-1)),
            Err(mpsc::TryRecvError::Empty) => None,
        };
        if Instant::now() >= next_measure || ended.is_some() {
            let below = descendants(w.root);
            usage.processes = usage.processes.max(below.len() as u64);
            let seen = crate::sandbox::tree_cpu_seconds(w.root, &below);
            usage.cpu_seconds = usage.cpu_seconds.max(seen);
        }
        if let Some(ending) = ended {
            return (ending, usage);
        }
        if crate::sandbox::interrupted() {
            return (Ending::Interrupted, usage);
        }
        if usage.cpu_seconds >= limits.time.as_secs_f64() {
            return (Ending::CpuTime, usage);
        }
        if w.start.elapsed() >= wall {
            return (Ending::WallClock, usage);
        }
        if Instant::now() >= next_measure {
            let most = w
                .baseline
                .entries
                .saturating_add(limits.output_bytes / ENTRY_BYTES)
                .saturating_add(1);
            let measured = measure_all(w.folders, most);
            if measured.too_deep {
                return (Ending::TooDeep, usage);
            }
            written = measured.charge(&w.baseline);
            next_measure = Instant::now() + Duration::from_millis(100);
        }
        if w.printed.load(Ordering::Relaxed).saturating_add(written) > limits.output_bytes {
            return (Ending::OutputLimit, usage);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Kills every process of the program and reaps `child`. A sandbox (`bwrap`) is killed
/// first: its namespace, and every process in it, dies with it. Below a supervisor every
/// process is killed (repeatedly: one that forks while being killed leaves orphans the
/// supervisor inherits), then the supervisor and its process group; stragglers are given up
/// on after 5 s (a grader running as root then kills its uid, [`UidSlot::clean`]).
fn end_all(child: &mut Child, sandboxed: bool) {
    if let Ok(root) = libc::pid_t::try_from(child.id()) {
        if sandboxed {
            // SAFETY: kill(2) on our own child, not yet reaped.
            unsafe {
                libc::kill(root, libc::SIGKILL);
            }
        }
        let give_up = Instant::now() + Duration::from_secs(5);
        loop {
            let below = descendants(root);
            if below.is_empty() || Instant::now() > give_up {
                break;
            }
            for pid in below {
                // SAFETY: kill(2) on a pid just read from /proc as below the supervisor.
                unsafe {
                    libc::kill(pid, libc::SIGKILL);
                }
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        // SAFETY: kill(2) with a negative pid signals the process group; no memory involved.
        unsafe {
            libc::kill(-root, libc::SIGKILL);
            libc::kill(root, libc::SIGKILL);
        }
    }
    let _ = child.wait();
}

/// The live (not zombie) processes below `ancestor`, from `/proc/<pid>/stat`.
#[cfg(target_os = "linux")]
fn descendants(ancestor: libc::pid_t) -> Vec<libc::pid_t> {
    let mut parent_of = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Some(pid) = entry
            .file_name()
            .to_str()
            .and_then(|n| n.parse::<libc::pid_t>().ok())
        else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // "pid (comm) state ppid ...": comm may hold spaces and parentheses.
        let Some(rest) = stat.rfind(')').map(|at| &stat[at + 1..]) else {
            continue;
        };
        let mut fields = rest.split_whitespace();
        let (Some(state), Some(ppid)) = (fields.next(), fields.next()) else {
            continue;
        };
        if let Ok(ppid) = ppid.parse::<libc::pid_t>() {
            parent_of.push((pid, ppid, state == "Z"));
        }
    }
    let mut below = Vec::new();
    let mut frontier = vec![ancestor];
    while let Some(parent) = frontier.pop() {
        for &(pid, ppid, zombie) in &parent_of {
            if ppid == parent && pid != ancestor {
                frontier.push(pid);
                if !zombie {
                    below.push(pid);
                }
            }
        }
        if below.len() > parent_of.len() {
            break;
        }
    }
    below
}

/// Without `/proc` and subreapers, only the process group is killed.
#[cfg(not(target_os = "linux"))]
fn descendants(_ancestor: libc::pid_t) -> Vec<libc::pid_t> {
    Vec::new()
}

/// The last bytes of one output stream, shared with its reader thread.
type Tail = Arc<Mutex<VecDeque<u8>>>;

/// Reads `pipe` to its end on a thread, counting every byte in `printed` and keeping the last
/// `keep` bytes; sends on `done` when the pipe closes.
fn drain(
    pipe: Option<impl Read + Send + 'static>,
    keep: usize,
    printed: &Arc<AtomicU64>,
    done: mpsc::Sender<()>,
) -> Tail {
    let tail: Tail = Arc::new(Mutex::new(VecDeque::new()));
    let (shared, printed) = (tail.clone(), printed.clone());
    std::thread::spawn(move || {
        if let Some(mut pipe) = pipe {
            let mut buf = [0u8; 8192];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                printed.fetch_add(n as u64, Ordering::Relaxed);
                if let Ok(mut tail) = shared.lock() {
                    tail.extend(&buf[..n]);
                    let excess = tail.len().saturating_sub(keep);
                    tail.drain(..excess);
                }
            }
        }
        let _ = done.send(());
    });
    tail
}

/// The tail as text for reports: lossily decoded, every control character but newline and tab
/// removed (ESC, NUL, BEL, carriage returns, C1 controls), so that no terminal escape reaches a
/// report or a terminal.
fn tail_text(tail: &Tail) -> String {
    match tail.lock() {
        Ok(bytes) => without_controls(&String::from_utf8_lossy(
            &bytes.iter().copied().collect::<Vec<_>>(),
        )),
        Err(_) => String::new(),
    }
}

fn without_controls(text: &str) -> String {
    text.chars()
        .filter(|&c| c == '\n' || c == '\t' || !c.is_control())
        .collect()
}

/// Bytes and entries found under some folders.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Usage {
    /// Bytes of regular files.
    bytes: u64,
    /// Files, folders, links and other entries.
    entries: u64,
    /// A folder nested deeper than [`MAX_DEPTH`] (or too deep to read) was found.
    too_deep: bool,
}

impl Usage {
    /// What this usage counts against the output limit beyond `baseline`.
    fn charge(&self, baseline: &Usage) -> u64 {
        self.bytes.saturating_sub(baseline.bytes).saturating_add(
            self.entries
                .saturating_sub(baseline.entries)
                .saturating_mul(ENTRY_BYTES),
        )
    }
}

/// [`Usage`] of `folders`, symbolic links not followed, walking at most `most_entries`
/// entries and [`MAX_DEPTH`] levels (so one measurement costs what the limit allows, never
/// what the program made).
fn measure_all(folders: &[&Path], most_entries: u64) -> Usage {
    let mut usage = Usage::default();
    for folder in folders {
        measure_into(folder, 0, most_entries, &mut usage);
    }
    usage
}

fn measure_into(dir: &Path, depth: usize, most_entries: u64, usage: &mut Usage) {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return,
        Err(_) => {
            // A folder that cannot be listed (its path too long, say) hides what it holds.
            usage.too_deep = true;
            return;
        }
    };
    for entry in entries.filter_map(Result::ok) {
        if usage.entries >= most_entries || usage.too_deep {
            return;
        }
        usage.entries += 1;
        match entry.file_type() {
            Ok(t) if t.is_dir() => {
                if depth + 1 > MAX_DEPTH {
                    usage.too_deep = true;
                    return;
                }
                measure_into(&entry.path(), depth + 1, most_entries, usage);
            }
            Ok(t) if t.is_file() => {
                usage.bytes += entry.metadata().map(|m| m.len()).unwrap_or(0);
            }
            _ => {}
        }
    }
}

/// A fingerprint of one entry: its kind and size, and for a regular file a hash of its bytes
/// (for a symbolic link, of its target path). Nothing but a regular file is ever opened.
type Print = (u8, u64, u64);

/// Relative path → fingerprint of every entry under `dir`, skipping the relative paths in
/// `skip`, for noticing changes.
fn fingerprint(dir: &Path, skip: &[PathBuf]) -> BTreeMap<PathBuf, Print> {
    let mut out = BTreeMap::new();
    fingerprint_into(dir, dir, skip, &mut out);
    out
}

fn fingerprint_into(root: &Path, dir: &Path, skip: &[PathBuf], out: &mut BTreeMap<PathBuf, Print>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        let rel = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
        if skip.contains(&rel) {
            continue;
        }
        out.insert(rel, print_of(&path));
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
            fingerprint_into(root, &path, skip, out);
        }
    }
}

/// The fingerprint of the entry at `path` (`lstat` first: a FIFO or device is never opened).
fn print_of(path: &Path) -> Print {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return (0, 0, 0);
    };
    let kind = meta.file_type();
    let mut hasher = DefaultHasher::new();
    let tag = if kind.is_dir() {
        1
    } else if kind.is_symlink() {
        let target = std::fs::read_link(path).unwrap_or_default();
        hasher.write(target.as_os_str().as_encoded_bytes());
        2
    } else if kind.is_file() {
        match npar_ref::formats::read_bytes(path, u64::MAX) {
            Ok(bytes) => hasher.write(&bytes),
            Err(e) => hasher.write(e.problem.as_bytes()),
        }
        3
    } else {
        hasher.write_u64(meta.rdev());
        4
    };
    let len = if kind.is_dir() { 0 } else { meta.len() };
    (tag, len, hasher.finish())
}

/// The paths whose fingerprint differs between `before` and `after` (added, removed or
/// changed).
fn changed<'a>(
    before: &'a BTreeMap<PathBuf, Print>,
    after: &'a BTreeMap<PathBuf, Print>,
) -> Vec<&'a PathBuf> {
    let mut paths: Vec<&PathBuf> = before
        .keys()
        .chain(after.keys())
        .filter(|p| before.get(*p) != after.get(*p))
        .collect();
    paths.sort();
    paths.dedup();
    paths
}

/// The rubric's and fixtures' files as they were before any run: a private copy the grader
/// grades from, and the fingerprints of the originals, so that a run's changes to them are
/// found and undone.
struct Guarded {
    /// (original, copy, fingerprint of the original when copied).
    items: Vec<(PathBuf, PathBuf, BTreeMap<PathBuf, Print>)>,
}

impl Guarded {
    /// Copies each `(original, copy)` folder or file.
    fn copy(pairs: &[(PathBuf, PathBuf)]) -> Result<Self, GradeError> {
        let mut items = Vec::new();
        for (original, copy) in pairs {
            copy_tree(original, copy)?;
            items.push((original.clone(), copy.clone(), prints(original)));
        }
        Ok(Self { items })
    }

    /// The original paths that changed since they were copied, each restored from the copy
    /// (an added entry removed, a changed or removed one written back).
    fn verify_and_restore(&self) -> Vec<String> {
        let mut found = Vec::new();
        for (original, copy, before) in &self.items {
            let now = prints(original);
            for rel in changed(before, &now) {
                let (at, from) = (join(original, rel), join(copy, rel));
                found.push(at.display().to_string());
                remove_tree(&at);
                if before.contains_key(rel) {
                    let _ = copy_tree(&from, &at);
                }
            }
        }
        found
    }
}

/// `base/rel`, or `base` itself for the empty relative path of a guarded file.
fn join(base: &Path, rel: &Path) -> PathBuf {
    if rel.as_os_str().is_empty() {
        base.to_path_buf()
    } else {
        base.join(rel)
    }
}

/// The fingerprints of a folder's entries, or of a single file under the empty path.
fn prints(path: &Path) -> BTreeMap<PathBuf, Print> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
        fingerprint(path, &[])
    } else {
        BTreeMap::from([(PathBuf::new(), print_of(path))])
    }
}

/// The grading's scratch folder (the runs' folders and the private copies), removed with
/// [`remove_tree`] when dropped, on every way out of [`grade_program`].
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        remove_tree(&self.0);
    }
}

/// Removes `top` (a folder, a file or a link) and everything below it, however deep.
///
/// `std::fs::remove_dir_all` holds one open file per level, so a program that nests its
/// folders deeper than the grader may open files (1,024 for an ordinary user; a program makes
/// thousands of levels between two of the depth watch's looks) leaves the tree behind. When it
/// fails, the tree is flattened instead: the entries of each folder below `top` are moved up
/// into `top` under fresh names and the emptied folder removed, so every entry moves once and
/// no path grows longer than two levels. A folder the program closed (`chmod 000`, its own
/// files) is opened again first. What cannot be removed at all is left, never an error.
pub(crate) fn remove_tree(top: &Path) {
    let Ok(meta) = std::fs::symlink_metadata(top) else {
        return;
    };
    if !meta.is_dir() {
        let _ = std::fs::remove_file(top);
        return;
    }
    if std::fs::remove_dir_all(top).is_ok() {
        return;
    }
    flatten_and_remove(top);
}

/// [`remove_tree`]'s way for a folder `remove_dir_all` could not remove.
fn flatten_and_remove(top: &Path) {
    let open = |dir: &Path| std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700));
    let _ = open(top);
    let mut fresh = 0u64;
    loop {
        let Ok(entries) = std::fs::read_dir(top) else {
            return;
        };
        let (mut any, mut progress) = (false, false);
        for entry in entries.flatten() {
            any = true;
            let path = entry.path();
            if !entry.file_type().is_ok_and(|t| t.is_dir()) {
                progress |= std::fs::remove_file(&path).is_ok();
                continue;
            }
            let _ = open(&path);
            for child in std::fs::read_dir(&path).into_iter().flatten().flatten() {
                fresh += 1;
                let to = top.join(format!(".npar-flat-{fresh}"));
                progress |= std::fs::rename(child.path(), to).is_ok();
            }
            progress |= std::fs::remove_dir(&path).is_ok();
        }
        if !any || !progress {
            break;
        }
    }
    let _ = std::fs::remove_dir(top);
}

/// Copies a folder (regular files and folders; links followed) or a file to `to`.
fn copy_tree(from: &Path, to: &Path) -> Result<(), GradeError> {
    let fail = |e: std::io::Error| {
        GradeError(format!(
            "{}: cannot copy into the grader's private folder: {e}",
            from.display()
        ))
    };
    if from.is_dir() {
        std::fs::create_dir_all(to).map_err(fail)?;
        for entry in std::fs::read_dir(from).map_err(fail)? {
            let entry = entry.map_err(fail)?;
            copy_tree(&entry.path(), &to.join(entry.file_name()))?;
        }
        Ok(())
    } else {
        copy(from, to)
    }
}

/// While the programs run as another user, the fixtures folder is closed to users other than
/// its owner (its mode restored when this is dropped): the program cannot read the canonical
/// answers even knowing their path.
///
/// Shields of one folder are counted (`batch --python` runs several students at once): the
/// first closes it, the last restores its mode.
struct Shield {
    dir: PathBuf,
}

/// Each closed folder: (shields alive, its mode before the first).
static SHIELDED: Mutex<BTreeMap<PathBuf, (usize, u32)>> = Mutex::new(BTreeMap::new());

impl Shield {
    fn close(dir: &Path, program_gid: u32) -> Result<Option<Self>, GradeError> {
        let dir = dir
            .canonicalize()
            .map_err(|e| GradeError(format!("{}: {e}", dir.display())))?;
        let mut shielded = SHIELDED.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((count, _)) = shielded.get_mut(&dir) {
            *count += 1;
            return Ok(Some(Self { dir }));
        }
        let meta =
            std::fs::metadata(&dir).map_err(|e| GradeError(format!("{}: {e}", dir.display())))?;
        let mode = meta.permissions().mode() & 0o7777;
        let mut closed = mode & !0o007;
        if meta.gid() == program_gid {
            closed &= !0o070;
        }
        if closed == mode {
            return Ok(None);
        }
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(closed)).map_err(|e| {
            GradeError(format!(
                "{}: cannot close the fixtures to the student's program: {e}",
                dir.display()
            ))
        })?;
        shielded.insert(dir.clone(), (1, mode));
        Ok(Some(Self { dir }))
    }
}

impl Drop for Shield {
    fn drop(&mut self) {
        let mut shielded = SHIELDED.lock().unwrap_or_else(|e| e.into_inner());
        let Some((count, mode)) = shielded.get_mut(&self.dir) else {
            return;
        };
        *count -= 1;
        if *count == 0 {
            let mode = *mode;
            shielded.remove(&self.dir);
            let _ = std::fs::set_permissions(&self.dir, std::fs::Permissions::from_mode(mode));
        }
    }
}

/// The result of [`grade_program`]: the report and what each run did, by input stem.
#[derive(Debug)]
pub struct ProgramGrade {
    /// The graded output, with every check of a failed run turned into an `error`.
    pub report: Report,
    /// Each fixture input's run, in input order.
    pub runs: Vec<(String, RunOutcome)>,
    /// What each run left for grading, in input order.
    pub outputs: Vec<RunOutput>,
    /// How the runs were contained.
    pub containment: Containment,
}

/// What one run left for grading: the pre-flight tests' evidence
/// ([`crate::preflight`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOutput {
    /// The rubric's files it wrote (regular files), in rubric order.
    pub files: Vec<String>,
    /// The rubric's files it did not write, in rubric order.
    pub missing: Vec<String>,
    /// The Python driver's record says importing the module failed: its message.
    pub import_failure: Option<String>,
}

impl RunOutput {
    /// What the folder `graded` (one photo's output) holds of `rubric`'s files, and whether
    /// the driver's record there says the module could not be imported.
    fn read(graded: &Path, rubric: &Rubric) -> Self {
        let (files, missing) = rubric
            .files
            .iter()
            .map(|f| f.name.clone())
            .partition(|name| {
                std::fs::symlink_metadata(graded.join(name)).is_ok_and(|m| m.is_file())
            });
        let import_failure = crate::driver::Record::read(&graded.join(crate::driver::RECORD))
            .and_then(|r| {
                r.functions
                    .into_iter()
                    .find(|c| c.status == "import_failed")
                    .map(|c| c.message)
            });
        Self {
            files,
            missing,
            import_failure,
        }
    }
}

/// Runs the student's program once per fixture input of `assignment` (the subfolders of
/// `ctx.fixtures/<assignment folder>`), one after the other, then grades what it wrote.
///
/// Before the first run the rubric is read and the assignment's fixtures, the input photos and
/// the manifest are copied into the grader's private folder; grading reads only those. Each
/// run gets, in a fresh temporary folder, a scratch folder `work/<stem>/` (its working
/// directory) holding `<stem>.png` (the photo, `{input}`) and the files of the manifest's
/// `[fixtures] handout` list, and an empty `{outdir}` = `out/<stem>/`, both owned by the
/// program's user ([`Jail::for_grader`]). After the run, changes outside those two folders
/// and to the originals of the private copies are reported (and the originals restored),
/// `{outdir}` is moved into the private folder and the scratch folder removed. The private
/// `submission/` folder is then graded. A run that did not succeed
/// ([`RunOutcome::succeeded`]) makes every check of that input an `error` scoring 0, the first with
/// [`RunOutcome::describe`] and the others marked as blocked by it ([`Report::group_errors`]);
/// after a successful run, the first check of an input whose file could not be read also
/// carries that description (its stderr may say why).
///
/// A run of the Python driver killed at its time limit (CPU time or the wall-clock guard)
/// while its record shows a call running is made again, in fresh folders, with that call
/// passed to the driver's `--skip` (it is recorded as killed, with the later calls of the
/// same function, and not made), at most [`MAX_RESTARTS`] times per photo: one function
/// that hangs costs only its own files, and the kept run's files are graded. When the last
/// run was still killed, the files it did not write are blamed on the call it was inside
/// ([`crate::driver::Stop`]).
///
/// Errors: the grader's own problems (manifest, fixtures, temporary folder) as [`GradeError`].
pub fn grade_program(
    ctx: &GradeContext,
    assignment: Assignment,
    template: &CommandTemplate,
    limits: &Limits,
) -> Result<ProgramGrade, GradeError> {
    let manifest_path = ctx.root.manifest_path(assignment);
    let manifest = Manifest::load(&ctx.root, assignment)?;
    let rubric = Rubric::load(&manifest_path)?;
    let fixture_dir = ctx.fixtures.join(assignment.folder());
    let inputs = fixture_inputs(&fixture_dir)?;
    let temp = Scratch(
        tempfile::Builder::new()
            .prefix("npar-run-")
            .tempdir()
            .map_err(|e| GradeError(format!("cannot make a scratch folder: {e}")))?
            .keep(),
    );
    let root = temp.0.as_path();
    let private = root.join("private");
    let snapshot = private.join("fixtures");
    let submission = private.join("submission");
    make_dir(&submission, 0o700)?;
    let guarded = Guarded::copy(&[
        (fixture_dir.clone(), snapshot.join(assignment.folder())),
        (ctx.fixtures.join("inputs"), snapshot.join("inputs")),
        (manifest_path, private.join("assignment.toml")),
    ])?;
    crate::sandbox::catch_signals();
    let slot = UidSlot::take().map_err(GradeError)?;
    let containment = crate::sandbox::containment(slot.as_ref());
    if let (SandboxChoice::Require, Containment::Fallback(why)) = (limits.sandbox, &containment) {
        return Err(GradeError(format!(
            "--sandbox require: bubblewrap cannot be used here: {why}"
        )));
    }
    let user = slot.as_ref().map(UidSlot::ids);
    let _shield = match (&containment, user) {
        (Containment::Fallback(_), Some((_, gid))) => Shield::close(&ctx.fixtures, gid)?,
        _ => None,
    };
    set_mode(&private, 0o700)?;
    set_mode(root, 0o711)?;
    // The command's own files (the Python driver), readable by the program's user.
    let staged = root.join("staged");
    make_dir(&staged, 0o755)?;
    for (name, contents) in &template.staged {
        let path = staged.join(name);
        std::fs::write(&path, contents)
            .map_err(|e| GradeError(format!("{}: cannot write: {e}", path.display())))?;
        set_mode(&path, 0o644)?;
    }
    let stub = root.join("stub");
    std::fs::write(&stub, crate::sandbox::stub_script())
        .map_err(|e| GradeError(format!("{}: cannot write: {e}", stub.display())))?;
    set_mode(&stub, 0o755)?;
    let sandbox = match &containment {
        Containment::Namespaces(bwrap) => Some((
            bwrap.clone(),
            template.mounts(ctx, root, &staged, &stub, limits, user),
        )),
        Containment::Fallback(_) => None,
    };
    let jail = Jail::for_grader(&[ctx.root.path(), &ctx.fixtures]).with(user, sandbox);
    let mut runs = Vec::new();
    let mut stops = BTreeMap::new();
    for stem in &inputs {
        // The calls that hung in an earlier run of this photo: the driver is run again
        // without them (at most MAX_RESTARTS times), so one hang costs only its files.
        let mut skip: Vec<serde_json::Value> = Vec::new();
        let outcome = loop {
            if crate::sandbox::interrupted() {
                return Err(GradeError(
                    "interrupted (SIGINT, SIGTERM or SIGHUP): grading stopped, the runs' folders removed".into(),
                ));
            }
            let work = root.join("work").join(stem);
            let outdir = root.join("out").join(stem);
            for dir in [&work, &outdir] {
                make_dir(dir, 0o700)?;
                if let Some(parent) = dir.parent() {
                    set_mode(parent, 0o711)?;
                }
            }
            let photo = snapshot.join("inputs").join(format!("{stem}.png"));
            let input = work.join(format!("{stem}.png"));
            copy(&photo, &input)?;
            // The handed-out files, and the photo's parameters (`params.json`) when the fixture
            // has them: a program (and the Python driver) reads the parameters it is graded with.
            let fixture = snapshot.join(assignment.folder()).join(stem);
            let mut handout: Vec<&str> = manifest
                .fixtures
                .handout
                .iter()
                .map(String::as_str)
                .collect();
            if !handout.contains(&PARAMS) && fixture.join(PARAMS).is_file() {
                handout.push(PARAMS);
            }
            for name in &handout {
                copy(&fixture.join(name), &work.join(name))?;
            }
            if let Some((uid, gid)) = jail.user {
                for path in [&work, &outdir, &input] {
                    chown(path, uid, gid)?;
                }
                for name in &handout {
                    chown(&work.join(name), uid, gid)?;
                }
            }
            let own = [
                Path::new("work").join(stem),
                Path::new("out").join(stem),
                PathBuf::from("private"),
            ];
            let before_root = fingerprint(root, &own);
            let made = std::fs::symlink_metadata(&outdir)
                .map(|m| (m.dev(), m.ino()))
                .ok();
            let mut argv = template.instantiate_staged(&input, &outdir, &staged);
            if !skip.is_empty() {
                argv.push("--skip".into());
                argv.push(serde_json::Value::Array(skip.clone()).to_string().into());
            }
            let mut outcome = run_program(&argv, &work, &[&work, &outdir], limits, &jail);
            if let Some(slot) = &slot {
                slot.clean();
            }
            let after_root = fingerprint(root, &own);
            outcome.outside = changed(&before_root, &after_root)
                .into_iter()
                .map(|p| Path::new("<run folder>").join(p).display().to_string())
                .collect();
            outcome.outside.extend(guarded.verify_and_restore());
            let now = std::fs::symlink_metadata(&outdir)
                .ok()
                .filter(|m| m.is_dir())
                .map(|m| (m.dev(), m.ino()));
            outcome.outdir_replaced = now.is_none() || now != made;
            // A run of the driver stopped at its limit that wrote only into its folders.
            let driver_run = !template.staged.is_empty()
                && outcome.outside.is_empty()
                && !outcome.outdir_replaced;
            let stop = if driver_run {
                stop_of(&outcome, limits)
            } else {
                None
            };
            let hung = stop.as_ref().and_then(|stop| {
                let record = crate::driver::Record::read(&outdir.join(crate::driver::RECORD))?;
                record.hung(assignment.id(), stop)
            });
            let again = skip.len() < MAX_RESTARTS && outcome.ending != Ending::Interrupted;
            let graded = submission.join(stem);
            // The run that is kept is moved into the private folder (a restarted one is not).
            let kept = !(again && hung.is_some());
            if kept && (outcome.outdir_replaced || std::fs::rename(&outdir, &graded).is_err()) {
                make_dir(&graded, 0o700)?;
            }
            // The scratch folders are removed now, so the next run starts clean.
            for dir in [&work, &outdir] {
                remove_tree(dir);
            }
            for entry in std::fs::read_dir(root).into_iter().flatten().flatten() {
                let name = entry.file_name();
                if !["work", "out", "private", "staged", "stub"]
                    .iter()
                    .any(|own| name == *own)
                {
                    remove_tree(&entry.path());
                }
            }
            if outcome.ending == Ending::Interrupted {
                return Err(GradeError(
                    "interrupted (SIGINT, SIGTERM or SIGHUP): grading stopped, the runs' folders removed".into(),
                ));
            }
            match hung {
                Some(call) if again => skip.push(call),
                _ => {
                    if let Some(stop) = stop {
                        stops.insert(stem.clone(), stop);
                    }
                    break outcome;
                }
            }
        };
        runs.push((stem.clone(), outcome));
    }
    let private_ctx = GradeContext {
        root: ctx.root.clone(),
        fixtures: snapshot,
    };
    let mut report = grade_with(&private_ctx, assignment, &rubric, &submission, "", &stops)?;
    let outputs = inputs
        .iter()
        .map(|stem| RunOutput::read(&submission.join(stem), &rubric))
        .collect();
    let note = template.relative_file_note();
    let describe = |outcome: &RunOutcome| {
        let mut text = outcome.describe(limits);
        if !outcome.succeeded() {
            text.push_str(&note);
        }
        text
    };
    // The run is described once per photo: on its first check when the run failed (every
    // check of the photo is then blocked by it), on its first error otherwise. A run of the
    // Python driver that ended badly (the time limit, a crash) but wrote only into its folder
    // keeps the files it wrote: the driver writes each file whole, and its record names the
    // function that was running, which the checks of the files it did not write show.
    let mut described: Vec<&str> = Vec::new();
    let stopped_in: Vec<String> = report
        .checks
        .iter()
        .filter(|c| crate::driver::stopped_inside(&c.message))
        .filter_map(|c| c.id.split('/').next().map(str::to_owned))
        .collect();
    let stopped_in: Vec<&str> = stopped_in.iter().map(String::as_str).collect();
    for check in &mut report.checks {
        let stem = check.id.split('/').next().unwrap_or_default();
        let Some((stem, outcome)) = runs.iter().find(|(s, _)| s == stem) else {
            continue;
        };
        let kept = !template.staged.is_empty()
            && outcome.outside.is_empty()
            && !outcome.outdir_replaced
            && submission.join(stem).join(crate::driver::RECORD).is_file();
        // A driver stopped inside a function: the run is told where that function's files
        // are blamed on it (every such check, so they stay one error row).
        let running = kept
            && !outcome.succeeded()
            && stopped_in.contains(&stem.as_str())
            && crate::driver::stopped_inside(&check.message);
        if running {
            check.message = format!("{} {}", check.message.trim_end(), describe(outcome));
        } else if !outcome.succeeded() && !kept {
            check.status = Status::Error;
            check.score = 0.0;
            check.value = None;
            check.images = None;
            check.message = format!("Not graded: {}", describe(outcome));
        } else if check.status == Status::Error
            && !described.contains(&stem.as_str())
            && !(kept && (outcome.succeeded() || stopped_in.contains(&stem.as_str())))
        {
            described.push(stem);
            let own = check.message.trim_end();
            let stop = if own.ends_with(['.', ')', '?', '!']) {
                ""
            } else {
                "."
            };
            check.message = format!("{own}{stop} {}", describe(outcome));
        }
    }
    // A call whose files no check reads (A3's optional LIC) that failed or hung is said once,
    // on the photo's first check: otherwise nothing would mention it.
    let graded: Vec<&str> = rubric.checks.iter().map(|c| c.file.as_str()).collect();
    for (stem, _) in &runs {
        let Some(record) =
            crate::driver::Record::read(&submission.join(stem).join(crate::driver::RECORD))
        else {
            continue;
        };
        let unread = record.unread_failures(assignment.id(), &graded, stops.get(stem));
        if unread.is_empty() {
            continue;
        }
        // The first check of the photo that shows its message in every format (one not
        // passed), else its first check.
        let of_photo =
            |c: &crate::report::CheckResult| c.id.split('/').next() == Some(stem.as_str());
        let at = report
            .checks
            .iter()
            .position(|c| of_photo(c) && c.status != Status::Passed)
            .or_else(|| report.checks.iter().position(of_photo));
        if let Some(first) = at.map(|i| &mut report.checks[i]) {
            let own = first.message.trim_end().to_string();
            first.message = format!(
                "{own} (Also on this photo, for files no check grades: {}.)",
                unread.join("; ")
            );
        }
    }
    let mut report = Report::new(report.assignment, report.checks);
    report.group_errors();
    Ok(ProgramGrade {
        report,
        runs,
        outputs,
        containment,
    })
}

/// How many times [`grade_program`] runs the Python driver again on one photo after a run
/// killed at its time limit inside a call, without the calls that hung: a photo costs at most
/// `1 + MAX_RESTARTS` runs, and up to this many functions that hang cost only their own files.
pub const MAX_RESTARTS: usize = 2;

/// How a run was stopped at its time limit (CPU time or the wall-clock guard), for the files
/// the driver did not write; `None` for any other ending.
fn stop_of(outcome: &RunOutcome, limits: &Limits) -> Option<crate::driver::Stop> {
    match outcome.ending {
        Ending::CpuTime => Some(crate::driver::Stop {
            how: format!(
                "was killed at the CPU-time limit of {} s",
                limits.time.as_secs_f64()
            ),
            seconds: outcome.cpu_seconds,
            cpu: true,
        }),
        Ending::WallClock => Some(crate::driver::Stop {
            how: format!(
                "was killed at the wall-clock limit of {} s (having used {:.1} s of CPU: it was waiting)",
                limits.wall().as_secs_f64(),
                outcome.cpu_seconds
            ),
            seconds: outcome.seconds,
            cpu: false,
        }),
        _ => None,
    }
}

fn make_dir(dir: &Path, mode: u32) -> Result<(), GradeError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| GradeError(format!("{}: cannot create: {e}", dir.display())))?;
    set_mode(dir, mode)
}

fn set_mode(path: &Path, mode: u32) -> Result<(), GradeError> {
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(|e| GradeError(format!("{}: cannot set its mode: {e}", path.display())))
}

fn chown(path: &Path, uid: u32, gid: u32) -> Result<(), GradeError> {
    std::os::unix::fs::lchown(path, Some(uid), Some(gid)).map_err(|e| {
        GradeError(format!(
            "{}: cannot hand it to the program's user: {e}",
            path.display()
        ))
    })
}

fn copy(from: &Path, to: &Path) -> Result<(), GradeError> {
    std::fs::copy(from, to).map(drop).map_err(|e| {
        GradeError(format!(
            "{}: cannot copy into the scratch folder: {e}",
            from.display()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tree_deeper_than_the_open_files_allowed_is_removed() {
        // 1,500 levels (more than an ordinary user's 1,024 open files), made with short paths:
        // the chain so far is moved into a new folder each time. One level closed by chmod 000
        // and files on the way.
        let tmp = tempfile::tempdir().unwrap();
        let top = tmp.path().join("top");
        std::fs::create_dir_all(top.join("a")).unwrap();
        for i in 0..1500 {
            let next = top.join("b");
            std::fs::create_dir(&next).unwrap();
            std::fs::write(next.join("f"), b"x").unwrap();
            std::fs::rename(top.join("a"), next.join("d")).unwrap();
            std::fs::rename(&next, top.join("a")).unwrap();
            if i == 700 {
                std::fs::set_permissions(top.join("a"), std::fs::Permissions::from_mode(0o000))
                    .unwrap();
            }
        }
        flatten_and_remove(&top);
        assert!(std::fs::symlink_metadata(&top).is_err(), "top is left");
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
        // A file and a missing path.
        std::fs::write(&top, b"x").unwrap();
        remove_tree(&top);
        remove_tree(&top);
        assert!(std::fs::symlink_metadata(&top).is_err());
    }

    #[test]
    fn template_splits_like_a_shell_and_substitutes_per_word() {
        let t =
            CommandTemplate::parse(r#"python3 "my prog.py" --in={input} '{outdir}' x\ y"#).unwrap();
        let argv = t.instantiate(Path::new("/s/a b;rm.png"), Path::new("/o/$(x)"));
        assert_eq!(
            argv,
            [
                "python3",
                "my prog.py",
                "--in=/s/a b;rm.png",
                "/o/$(x)",
                "x y"
            ]
            .map(OsString::from)
        );
    }

    #[test]
    fn template_errors() {
        assert!(CommandTemplate::parse("").is_err());
        assert!(CommandTemplate::parse("prog 'unclosed {outdir}").is_err());
        assert!(CommandTemplate::parse("prog {input}").is_err());
    }

    #[test]
    fn substitution_of_repeated_and_adjacent_placeholders() {
        let places = [
            (INPUT, Path::new("I")),
            (OUTDIR, Path::new("O")),
            (SUBMISSION, Path::new("S")),
            (STAGED, Path::new("D")),
        ];
        let s = substitute("{outdir}/{input}{outdir}{submission}{staged}", &places);
        assert_eq!(s, OsString::from("O/IOSD"));
    }

    #[test]
    fn exit_status_and_tails() {
        let dir = tempfile::tempdir().unwrap();
        let limits = Limits {
            log_bytes: 5,
            ..Limits::default()
        };
        let argv = ["sh", "-c", "echo hello; echo oops-error >&2; exit 3"].map(OsString::from);
        let out = run_program(
            &argv,
            dir.path(),
            &[dir.path()],
            &limits,
            &Jail::for_grader(&[]),
        );
        assert_eq!(out.ending, Ending::Exited(3));
        assert_eq!(out.stdout_tail, "ello\n");
        assert_eq!(out.stderr_tail, "rror\n");
        assert!(out.describe(&limits).contains("exited with status 3"));
    }

    #[test]
    fn time_limit_kills() {
        let dir = tempfile::tempdir().unwrap();
        let limits = Limits {
            time: Duration::from_millis(300),
            ..Limits::default()
        };
        let argv = ["sleep", "30"].map(OsString::from);
        let out = run_program(
            &argv,
            dir.path(),
            &[dir.path()],
            &limits,
            &Jail::for_grader(&[]),
        );
        assert_eq!(out.ending, Ending::WallClock);
        assert!(out.seconds < 5.0, "{}", out.seconds);
    }

    #[test]
    fn missing_program_is_not_started() {
        let dir = tempfile::tempdir().unwrap();
        let argv = ["/nonexistent/prog"].map(OsString::from);
        let out = run_program(
            &argv,
            dir.path(),
            &[dir.path()],
            &Limits::default(),
            &Jail::for_grader(&[]),
        );
        assert!(
            matches!(out.ending, Ending::NotStarted(_)),
            "{:?}",
            out.ending
        );
    }
}
