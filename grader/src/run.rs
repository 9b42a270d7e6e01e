//! Running a student's program on the fixture inputs before grading (`npar-grade A --run
//! 'CMD {input} {outdir}'`, the README's "Grading students' programs on photos they never
//! saw"): the way CI grades on photos students never saw.
//!
//! For each fixture input the program gets a fresh scratch folder holding the photo and the
//! intermediates the manifest hands out (`[fixtures] handout`), and an empty output folder.
//! The command template is split into words the way a POSIX shell would (`shell-words`), the
//! placeholders are substituted inside each word, and the program is executed directly: no
//! shell ever sees a file name. Limits (POSIX `setrlimit(2)`, `kill(2)` on a process group):
//!
//! - wall-clock time (`--time-limit`): the program and every child in its process group are
//!   killed with `SIGKILL` when it runs out, and also when the program exits (children left
//!   behind do not outlive it);
//! - bytes written (`--output-limit`): the scratch and output folders are measured while it
//!   runs, and no single file may grow beyond the limit (`RLIMIT_FSIZE`); bytes printed on
//!   stdout and stderr count against the same limit;
//! - bytes of stdout and stderr kept for the report (`--log-limit`): the tail of each.
//!
//! After each run the grader checks that nothing appeared beside the program's folders and
//! that the fixtures it grades against are unchanged. This is containment, not a security
//! sandbox: a program running as the grader's user can still reach other files. Isolate the
//! whole job (one CI container per student) when students are not trusted.

use std::collections::hash_map::DefaultHasher;
use std::collections::{BTreeMap, VecDeque};
use std::ffi::OsString;
use std::hash::Hasher;
use std::io::Read;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use npar_ref::assignment::{Assignment, Manifest};

use crate::grade::{fixture_inputs, grade, GradeContext, GradeError};
use crate::report::{Report, Status};

/// The placeholder replaced by the path of the input photo.
pub const INPUT: &str = "{input}";
/// The placeholder replaced by the path of the (empty) output folder.
pub const OUTDIR: &str = "{outdir}";
/// The placeholder replaced by the grader's working folder when the command was parsed (made
/// absolute): where the student's program lives (`python3 {submission}/main.py ...`), since
/// the program itself runs in a scratch folder.
pub const SUBMISSION: &str = "{submission}";

/// A command line with `{input}`, `{outdir}` and `{submission}` placeholders, split into words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandTemplate {
    words: Vec<String>,
    submission: PathBuf,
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
        Ok(Self { words, submission })
    }

    /// The program and its arguments for one input: every `{input}` and `{outdir}` inside each
    /// word replaced by the path (so `--out={outdir}` works); the paths never split a word.
    pub fn instantiate(&self, input: &Path, outdir: &Path) -> Vec<OsString> {
        self.words
            .iter()
            .map(|word| substitute(word, input, outdir, &self.submission))
            .collect()
    }
}

/// `word` with each placeholder replaced, left to right, built as an `OsString` so that
/// paths that are not UTF-8 survive.
fn substitute(word: &str, input: &Path, outdir: &Path, submission: &Path) -> OsString {
    let mut out = OsString::new();
    let mut rest = word;
    loop {
        let next = [(INPUT, input), (OUTDIR, outdir), (SUBMISSION, submission)]
            .into_iter()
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
    /// Wall-clock time (default 60 s).
    pub time: Duration,
    /// Bytes the program may write into its folders plus print (default 256 MiB).
    pub output_bytes: u64,
    /// Bytes of the end of stdout and of stderr kept for the report (default 4096).
    pub log_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            time: Duration::from_secs(60),
            output_bytes: 256 << 20,
            log_bytes: 4096,
        }
    }
}

/// How a run of the program ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// It exited by itself with this status (0 = success).
    Exited(i32),
    /// A signal it did not catch ended it (`SIGSEGV` = 11, `SIGABRT` = 6, `SIGXFSZ` = 25, ...).
    Signalled(i32),
    /// The grader killed it at the time limit.
    TimedOut,
    /// The grader killed it when its files plus its printed output passed the output limit.
    OutputLimit,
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
    /// The last [`Limits::log_bytes`] of stdout, lossily decoded.
    pub stdout_tail: String,
    /// The last [`Limits::log_bytes`] of stderr, lossily decoded.
    pub stderr_tail: String,
    /// Bytes found in its folders when it ended.
    pub written: u64,
    /// Paths it created or changed outside its folders (relative to where they were found).
    pub outside: Vec<String>,
}

impl RunOutcome {
    /// Whether the run counts: exit status 0 and nothing written outside its folders.
    pub fn succeeded(&self) -> bool {
        self.ending == Ending::Exited(0) && self.outside.is_empty()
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
            Ending::TimedOut => format!(
                "was killed at the time limit of {} s (it and all its children)",
                limits.time.as_secs_f64()
            ),
            Ending::OutputLimit => format!(
                "was killed when its files and printed output passed the output limit of {} bytes",
                limits.output_bytes
            ),
            Ending::NotStarted(problem) => format!("could not be started: {problem}"),
        };
        let mut text = format!("The program {ended} after {:.1} s.", self.seconds);
        if !self.outside.is_empty() {
            text.push_str(&format!(
                " It wrote outside its folders ({}), so its output is not graded; write only into {OUTDIR} (and the scratch folder it runs in).",
                self.outside.join(", ")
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

/// Runs `argv` in `cwd` under `limits`, measuring `folders` for the output limit. The
/// program gets its own process group, stdin from `/dev/null`, `TMPDIR` and `HOME` set to
/// `cwd`, no core dumps and `RLIMIT_FSIZE` = the output limit; its whole group is killed with
/// `SIGKILL` when it exits or passes a limit.
pub fn run_program(
    argv: &[OsString],
    cwd: &Path,
    folders: &[&Path],
    limits: &Limits,
) -> RunOutcome {
    let start = Instant::now();
    let outcome = |ending, stdout_tail: String, stderr_tail: String| RunOutcome {
        ending,
        seconds: start.elapsed().as_secs_f64(),
        stdout_tail,
        stderr_tail,
        written: folders.iter().map(|f| folder_bytes(f)).sum(),
        outside: Vec::new(),
    };
    let Some((program, args)) = argv.split_first() else {
        return outcome(
            Ending::NotStarted("empty command".into()),
            String::new(),
            String::new(),
        );
    };
    let mut command = Command::new(program);
    command
        .args(args)
        .current_dir(cwd)
        .env("TMPDIR", cwd)
        .env("HOME", cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0);
    let file_limit = limits.output_bytes;
    // SAFETY: the closure runs in the child between fork and exec and calls only setrlimit,
    // which is async-signal-safe; it touches no memory shared with the parent.
    unsafe {
        command.pre_exec(move || {
            let fsize = libc::rlimit {
                rlim_cur: file_limit as libc::rlim_t,
                rlim_max: file_limit as libc::rlim_t,
            };
            let no_core = libc::rlimit {
                rlim_cur: 0,
                rlim_max: 0,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &fsize) != 0
                || libc::setrlimit(libc::RLIMIT_CORE, &no_core) != 0
            {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = match command.spawn() {
        Ok(child) => child,
        Err(e) => {
            let name = program.to_string_lossy();
            return outcome(
                Ending::NotStarted(format!("{name}: {e}")),
                String::new(),
                String::new(),
            );
        }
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
    let ending = supervise(&mut child, folders, limits, &printed, start);
    kill_group(&child);
    // Reap the child in case the kill raced its exit (harmless if already reaped).
    let _ = child.wait();
    // Both readers end when the last holder of the pipes is gone; a grandchild that left the
    // process group could hold them, so wait a moment at most.
    for _ in 0..2 {
        if done_rx.recv_timeout(Duration::from_secs(1)).is_err() {
            break;
        }
    }
    outcome(ending, tail_text(&stdout), tail_text(&stderr))
}

/// Waits for the child, polling its exit, the clock, and the bytes written and printed.
fn supervise(
    child: &mut Child,
    folders: &[&Path],
    limits: &Limits,
    printed: &AtomicU64,
    start: Instant,
) -> Ending {
    let mut next_measure = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                return match (status.code(), status.signal()) {
                    (Some(code), _) => Ending::Exited(code),
                    (None, Some(signal)) => Ending::Signalled(signal),
                    (None, None) => Ending::Exited(-1),
                }
            }
            Ok(None) => {}
            Err(e) => return Ending::NotStarted(format!("cannot wait for it: {e}")),
        }
        if start.elapsed() >= limits.time {
            return Ending::TimedOut;
        }
        let mut used = printed.load(Ordering::Relaxed);
        if Instant::now() >= next_measure {
            used += folders.iter().map(|f| folder_bytes(f)).sum::<u64>();
            next_measure = Instant::now() + Duration::from_millis(100);
        }
        if used > limits.output_bytes {
            return Ending::OutputLimit;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// `SIGKILL` to the child's whole process group (its pid, as `process_group(0)` made it).
fn kill_group(child: &Child) {
    if let Ok(pgid) = libc::pid_t::try_from(child.id()) {
        // SAFETY: kill(2) with a negative pid signals the process group; no memory involved.
        unsafe {
            libc::kill(-pgid, libc::SIGKILL);
        }
    }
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

fn tail_text(tail: &Tail) -> String {
    match tail.lock() {
        Ok(bytes) => {
            String::from_utf8_lossy(&bytes.iter().copied().collect::<Vec<_>>()).into_owned()
        }
        Err(_) => String::new(),
    }
}

/// Bytes of the regular files under `dir` (symbolic links not followed).
fn folder_bytes(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .filter_map(Result::ok)
        .map(|entry| match entry.file_type() {
            Ok(t) if t.is_dir() => folder_bytes(&entry.path()),
            Ok(t) if t.is_file() => entry.metadata().map(|m| m.len()).unwrap_or(0),
            _ => 0,
        })
        .sum()
}

/// Relative path → fingerprint (size and content hash) of every file under `dir`, for
/// noticing changes. Symbolic links count by their target path.
fn fingerprint(dir: &Path) -> BTreeMap<PathBuf, (u64, u64)> {
    let mut out = BTreeMap::new();
    fingerprint_into(dir, dir, &mut out);
    out
}

fn fingerprint_into(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, (u64, u64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        let rel = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.is_dir() {
            out.insert(rel, (0, 0));
            fingerprint_into(root, &path, out);
            continue;
        }
        let bytes = if meta.file_type().is_symlink() {
            std::fs::read_link(&path)
                .map(|t| t.into_os_string().into_encoded_bytes())
                .unwrap_or_default()
        } else {
            std::fs::read(&path).unwrap_or_default()
        };
        let mut hasher = DefaultHasher::new();
        hasher.write(&bytes);
        out.insert(rel, (meta.len(), hasher.finish()));
    }
}

/// The paths whose fingerprint differs between `before` and `after` (added, removed or
/// changed), each shown under `shown`.
fn changed(
    before: &BTreeMap<PathBuf, (u64, u64)>,
    after: &BTreeMap<PathBuf, (u64, u64)>,
    shown: &Path,
) -> Vec<String> {
    let mut paths: Vec<&PathBuf> = before
        .keys()
        .chain(after.keys())
        .filter(|p| before.get(*p) != after.get(*p))
        .collect();
    paths.sort();
    paths.dedup();
    paths
        .into_iter()
        .map(|p| shown.join(p).display().to_string())
        .collect()
}

/// The result of [`grade_program`]: the report and what each run did, by input stem.
#[derive(Debug)]
pub struct ProgramGrade {
    /// The graded output, with every check of a failed run turned into an `error`.
    pub report: Report,
    /// Each fixture input's run, in input order.
    pub runs: Vec<(String, RunOutcome)>,
}

/// Runs the student's program once per fixture input of `assignment` (the subfolders of
/// `ctx.fixtures/<assignment folder>`), one after the other, then grades what it wrote.
///
/// Each run gets, in a fresh temporary folder, a scratch folder `work/<stem>/` (its working
/// directory) holding `<stem>.png` (the photo, `{input}`) and the files of the manifest's
/// `[fixtures] handout` list copied from the fixture folder, and an empty `{outdir}` =
/// `submission/<stem>/`. The `submission/` folder is then graded with [`grade`]. A run that
/// did not succeed ([`RunOutcome::succeeded`]) makes every check of that input an `error`
/// scoring 0, the first with [`RunOutcome::describe`] and the others marked as blocked by it
/// ([`Report::group_errors`]); after a successful run, the first check of an input whose file
/// could not be read also carries that description (its stderr may say why).
///
/// Errors: the grader's own problems (manifest, fixtures, temporary folder) as [`GradeError`].
pub fn grade_program(
    ctx: &GradeContext,
    assignment: Assignment,
    template: &CommandTemplate,
    limits: &Limits,
) -> Result<ProgramGrade, GradeError> {
    let manifest = Manifest::load(&ctx.root, assignment)?;
    let fixture_dir = ctx.fixtures.join(assignment.folder());
    let inputs = fixture_inputs(&fixture_dir)?;
    let temp = tempfile::Builder::new()
        .prefix("npar-run-")
        .tempdir()
        .map_err(|e| GradeError(format!("cannot make a scratch folder: {e}")))?;
    let root = temp.path();
    let submission = root.join("submission");
    let guarded = [fixture_dir.clone(), ctx.fixtures.join("inputs")];
    let mut runs = Vec::new();
    for stem in &inputs {
        let work = root.join("work").join(stem);
        let outdir = submission.join(stem);
        for dir in [&work, &outdir] {
            std::fs::create_dir_all(dir)
                .map_err(|e| GradeError(format!("{}: cannot create: {e}", dir.display())))?;
        }
        let photo = ctx.fixtures.join("inputs").join(format!("{stem}.png"));
        let input = work.join(format!("{stem}.png"));
        copy(&photo, &input)?;
        for name in &manifest.fixtures.handout {
            copy(&fixture_dir.join(stem).join(name), &work.join(name))?;
        }
        let before_root = fingerprint(root);
        let before_fixtures: Vec<_> = guarded.iter().map(|d| fingerprint(d)).collect();
        let argv = template.instantiate(&input, &outdir);
        let mut outcome = run_program(&argv, &work, &[&work, &outdir], limits);
        outcome.outside = outside_writes(root, stem, &before_root);
        for (dir, before) in guarded.iter().zip(&before_fixtures) {
            outcome
                .outside
                .extend(changed(before, &fingerprint(dir), dir));
        }
        runs.push((stem.clone(), outcome));
    }
    let mut report = grade(ctx, assignment, &submission, "")?;
    // The run is described once per photo: on its first check when the run failed (every
    // check of the photo is then blocked by it), on its first error otherwise.
    let mut described: Vec<&str> = Vec::new();
    for check in &mut report.checks {
        let stem = check.id.split('/').next().unwrap_or_default();
        let Some((stem, outcome)) = runs.iter().find(|(s, _)| s == stem) else {
            continue;
        };
        if !outcome.succeeded() {
            check.status = Status::Error;
            check.score = 0.0;
            check.value = None;
            check.images = None;
            check.message = format!("Not graded: {}", outcome.describe(limits));
        } else if check.status == Status::Error && !described.contains(&stem.as_str()) {
            described.push(stem);
            check.message = format!("{} {}", check.message, outcome.describe(limits));
        }
    }
    let mut report = Report::new(report.assignment, report.checks);
    report.group_errors();
    Ok(ProgramGrade { report, runs })
}

/// What changed in the run folder `root` outside `work/<stem>/` and `submission/<stem>/`.
/// Stray entries beside `work/` and `submission/` are removed afterwards, so the next run
/// starts clean and is judged on what it writes itself.
fn outside_writes(root: &Path, stem: &str, before: &BTreeMap<PathBuf, (u64, u64)>) -> Vec<String> {
    let own = [
        Path::new("work").join(stem),
        Path::new("submission").join(stem),
    ];
    let inside = |p: &PathBuf| own.iter().any(|o| p.starts_with(o));
    let after: BTreeMap<_, _> = fingerprint(root)
        .into_iter()
        .filter(|(p, _)| !inside(p))
        .collect();
    let before: BTreeMap<_, _> = before
        .iter()
        .filter(|(p, _)| !inside(p))
        .map(|(p, f)| (p.clone(), *f))
        .collect();
    let found = changed(&before, &after, Path::new("<run folder>"));
    for entry in std::fs::read_dir(root).into_iter().flatten().flatten() {
        let name = entry.file_name();
        if name != "work" && name != "submission" {
            let path = entry.path();
            let _ = std::fs::remove_dir_all(&path).or_else(|_| std::fs::remove_file(&path));
        }
    }
    found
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
        let s = substitute(
            "{outdir}/{input}{outdir}{submission}",
            Path::new("I"),
            Path::new("O"),
            Path::new("S"),
        );
        assert_eq!(s, OsString::from("O/IOS"));
    }

    #[test]
    fn exit_status_and_tails() {
        let dir = tempfile::tempdir().unwrap();
        let limits = Limits {
            log_bytes: 5,
            ..Limits::default()
        };
        let argv = ["sh", "-c", "echo hello; echo oops-error >&2; exit 3"].map(OsString::from);
        let out = run_program(&argv, dir.path(), &[dir.path()], &limits);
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
        let out = run_program(&argv, dir.path(), &[dir.path()], &limits);
        assert_eq!(out.ending, Ending::TimedOut);
        assert!(out.seconds < 5.0, "{}", out.seconds);
    }

    #[test]
    fn missing_program_is_not_started() {
        let dir = tempfile::tempdir().unwrap();
        let argv = ["/nonexistent/prog"].map(OsString::from);
        let out = run_program(&argv, dir.path(), &[dir.path()], &Limits::default());
        assert!(
            matches!(out.ending, Ending::NotStarted(_)),
            "{:?}",
            out.ending
        );
    }
}
