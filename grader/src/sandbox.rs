//! The sandbox a student's program runs in (`--run`, `--python`, `batch --python`, the
//! Gradescope bundle): [bubblewrap](https://github.com/containers/bubblewrap) (`bwrap`, Debian's
//! `bubblewrap`), the tool Flatpak and GNOME use to run untrusted code in Linux namespaces, and
//! the bounds no namespace gives (`setrlimit(2)`, a uid of its own, CPU time from `/proc`).
//!
//! With bubblewrap ([`Containment::Namespaces`]) each run gets
//! - its own **pid namespace** (`--unshare-pid`): it sees only its own processes, and when the
//!   grader kills `bwrap` (or the grader dies: `--die-with-parent`) the kernel kills every process
//!   of the namespace, however it forked, `setsid`'ed or hopped pids;
//! - its own **network namespace** (`--unshare-net`): a loopback of its own, no route out, no
//!   listener of the machine reachable (not even on 127.0.0.1); and its own IPC, UTS and cgroup
//!   namespaces;
//! - its own **mount namespace**, built from nothing: the system's `/usr`, `/etc`, `/opt` and the
//!   `/bin`, `/lib*` links read-only, fresh `/proc` and `/dev`, a private `/tmp` and `/dev/shm`
//!   (tmpfs, bounded, gone with the run), the folders the program needs read-only (its
//!   submission folder, the driver's staged folder, the interpreter's prefixes) and its scratch
//!   folder and `{outdir}` writable; nothing of the grader, the project, the fixtures or another
//!   student is mounted at all, and a grader binary that lies inside a mounted folder is replaced
//!   by a stub that says so on stderr ([`DENIED`]).
//!
//! Without it ([`Containment::Fallback`]: `bwrap` missing, or the platform refuses namespaces,
//! as Docker's default seccomp profile does) the program runs below the supervisor of
//! [`crate::run`] with what still holds.
//!
//! In both, when the grader runs as root each concurrent run gets a **uid of its own**
//! ([`UidSlot`]: from [`UID_BASE`], held by an `flock(2)` that dies with the grader), so two
//! students graded at once never share a user; after each run every process of that uid is
//! killed (`kill(-1)` as that user, which no pid-hopper escapes) and its files in `/tmp`,
//! `/var/tmp` and `/dev/shm` are removed. Limits ([`crate::run::Limits`]): address space
//! (`RLIMIT_AS`), processes (`RLIMIT_NPROC`, per uid), file size (`RLIMIT_FSIZE`), no core
//! dumps, and CPU time summed over the program's whole process tree ([`tree_cpu_seconds`]).
//!
//! SIGINT, SIGTERM and SIGHUP to the grader ([`interrupted`]) end the run being graded, remove
//! its folders and stop the grading (exit status 130); a second signal ends the grader at once.

use std::ffi::OsString;
use std::os::fd::AsRawFd;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// How the programs of this grading are contained.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Containment {
    /// Inside bubblewrap: this `bwrap` binary.
    Namespaces(PathBuf),
    /// The supervisor of [`crate::run`] alone, because bubblewrap could not be used: why.
    Fallback(String),
}

impl Containment {
    /// One line for the grader's stderr, naming what holds.
    pub fn describe(&self) -> String {
        match self {
            Containment::Namespaces(bwrap) => format!(
                "sandbox: bubblewrap ({}): own pid, network, mount, IPC and UTS namespaces; nothing of the grader or the fixtures mounted",
                bwrap.display()
            ),
            Containment::Fallback(why) => format!(
                "sandbox: bubblewrap not used ({why}); fallback: a subreaper supervisor, rlimits{}, a scrubbed environment; no namespaces (the program can use the network and see the machine's files its user can read)",
                if is_root() {
                    ", a uid of its own killed after each run, its /tmp files removed"
                } else {
                    ""
                }
            ),
        }
    }
}

/// Which containment `npar-grade` asks for (`--sandbox`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SandboxChoice {
    /// Bubblewrap when it works here, else the fallback (said on stderr).
    #[default]
    Auto,
    /// Bubblewrap or nothing: grading stops when it cannot be used (for CI that must not
    /// silently lose the namespaces).
    Require,
}

impl std::str::FromStr for SandboxChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "require" | "bwrap" => Ok(Self::Require),
            _ => Err(format!("{s:?}: expected auto or require")),
        }
    }
}

/// The containment for this machine: bubblewrap when `bwrap` (`$NPAR_BWRAP`, else on `PATH`,
/// else `/usr/bin/bwrap`) starts a sandbox with every namespace, as the user the programs will
/// run as (probed once per process, with the first uid slot).
pub fn containment(slot: Option<&UidSlot>) -> Containment {
    static FOUND: OnceLock<Containment> = OnceLock::new();
    FOUND.get_or_init(|| probe(slot)).clone()
}

fn probe(slot: Option<&UidSlot>) -> Containment {
    let Some(bwrap) = find_bwrap() else {
        return Containment::Fallback(
            "no bwrap found: install Debian's or Ubuntu's bubblewrap, or set NPAR_BWRAP".into(),
        );
    };
    let mut command = std::process::Command::new(&bwrap);
    command
        .args(system_mounts())
        .args(["--proc", "/proc", "--dev", "/dev", "--", "true"])
        .env_clear()
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    let user = slot.map(UidSlot::ids);
    // SAFETY: only setgroups/setgid/setuid between fork and exec.
    unsafe {
        use std::os::unix::process::CommandExt;
        command.pre_exec(move || drop_to(user));
    }
    match command.output() {
        Ok(out) if out.status.success() => Containment::Namespaces(bwrap),
        Ok(out) => Containment::Fallback(format!(
            "{} cannot make namespaces here: {}",
            bwrap.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )),
        Err(e) => Containment::Fallback(format!("{}: {e}", bwrap.display())),
    }
}

fn find_bwrap() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("NPAR_BWRAP").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    std::env::var_os("PATH")
        .into_iter()
        .flat_map(|path| std::env::split_paths(&path).collect::<Vec<_>>())
        .map(|d| d.join("bwrap"))
        .chain([PathBuf::from("/usr/bin/bwrap")])
        .find(|p| p.is_file())
}

/// The top-level folders of the system mounted read-only into every sandbox (a link such as
/// Debian's `/bin -> usr/bin` is made as the same link).
const SYSTEM: [&str; 9] = [
    "/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32", "/etc", "/opt",
];

/// The folders a program needs of the system: `--ro-bind` each of [`SYSTEM`] that exists, or
/// `--symlink` it when it is a link.
fn system_mounts() -> Vec<OsString> {
    let mut args = Vec::new();
    for top in SYSTEM {
        let Ok(meta) = std::fs::symlink_metadata(top) else {
            continue;
        };
        if meta.file_type().is_symlink() {
            if let Ok(target) = std::fs::read_link(top) {
                args.extend([
                    OsString::from("--symlink"),
                    target.into_os_string(),
                    top.into(),
                ]);
            }
        } else if meta.is_dir() {
            args.extend(["--ro-bind", top, top].map(OsString::from));
        }
    }
    args
}

/// Whether `path` is inside one of the system folders every sandbox mounts.
fn in_system(path: &Path) -> bool {
    SYSTEM.iter().any(|top| path.starts_with(top))
}

/// What one run's sandbox mounts besides the system: read-only folders, writable folders and
/// paths hidden even when inside a mounted folder.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Mounts {
    /// Mounted read-only at the same path (the submission, the staged driver, the
    /// interpreter's prefixes).
    pub read_only: Vec<PathBuf>,
    /// Mounted read-only after the hidden paths are masked, so that they show even inside a
    /// hidden folder (the staged driver and the stub, inside the grader's run folder).
    pub staged: Vec<PathBuf>,
    /// Mounted writable at the same path, after the masks (the scratch folder and `{outdir}`).
    pub writable: Vec<PathBuf>,
    /// Folders replaced by an empty one and files replaced by the [`DENIED`] stub wherever
    /// they lie inside a mounted folder (the project, the fixtures, the grader's folders and
    /// binaries).
    pub hidden: Vec<PathBuf>,
    /// The stub program that replaces a hidden file (a script printing [`DENIED`]).
    pub stub: Option<PathBuf>,
    /// Bytes each of the private `/tmp` and `/dev/shm` may hold.
    pub tmpfs_bytes: u64,
}

/// What the stub that replaces a grader binary inside a sandbox prints on stderr: the report
/// shows it in the run's stderr, and [`crate::run::RunOutcome::tried_grader`] looks for it.
pub const DENIED: &str = "npar-grade sandbox: this program is not available to a graded run";

/// The stub's text (a POSIX shell script).
pub fn stub_script() -> String {
    format!("#!/bin/sh\necho \"{DENIED}: $0\" >&2\nexit 126\n")
}

impl Mounts {
    /// The `bwrap` arguments before the program's own: namespaces, the system, the private
    /// `/tmp` and `/dev/shm`, then [`Self::read_only`], the hidden paths inside anything
    /// mounted so far, then [`Self::writable`], then `--chdir cwd`.
    pub fn bwrap_args(&self, cwd: &Path) -> Vec<OsString> {
        let mut args: Vec<OsString> = [
            "--unshare-all",
            "--die-with-parent",
            "--new-session",
            "--hostname",
            "npar-sandbox",
        ]
        .map(OsString::from)
        .to_vec();
        args.extend(system_mounts());
        let size = self.tmpfs_bytes.max(1 << 20).to_string();
        args.extend(["--proc", "/proc", "--dev", "/dev"].map(OsString::from));
        for tmp in ["/tmp", "/dev/shm", "/var/tmp"] {
            args.extend(["--size", &size, "--tmpfs", tmp].map(OsString::from));
        }
        let mut mounted: Vec<&Path> = SYSTEM.iter().map(Path::new).collect();
        let mut hidden_order: Vec<&PathBuf> = self.hidden.iter().collect();
        // Folders before what they hold.
        hidden_order.sort_by_key(|p| p.components().count());
        // A folder that holds a system folder, `/tmp`, `/proc` or `/dev` (`/` itself, say) would
        // cover them: such a folder is never mounted whole.
        let covers = |dir: &Path| {
            SYSTEM
                .iter()
                .chain(&["/tmp", "/proc", "/dev", "/var/tmp"])
                .any(|top| Path::new(top).starts_with(dir))
        };
        // Nothing inside a hidden folder is mounted before the masks (the staged files are
        // mounted after them on purpose).
        let inside_hidden = |dir: &Path| {
            let real = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
            self.hidden
                .iter()
                .any(|h| dir.starts_with(h) || real.starts_with(h))
        };
        for dir in &self.read_only {
            if dir.exists() && !covers(dir) && !inside_hidden(dir) {
                args.extend([OsString::from("--ro-bind"), dir.into(), dir.into()]);
                mounted.push(dir);
            }
        }
        let mut masked: Vec<&Path> = Vec::new();
        for hidden in hidden_order {
            // Inside a folder masked already: hidden with it.
            if masked.iter().any(|m| hidden.starts_with(m)) {
                continue;
            }
            let inside = mounted.iter().any(|m| hidden.starts_with(m));
            match std::fs::metadata(hidden) {
                // A folder inside nothing mounted is not there at all.
                Ok(m) if m.is_dir() && !inside => {}
                Ok(m) if m.is_dir() => {
                    masked.push(hidden);
                    args.extend([OsString::from("--tmpfs"), hidden.into()]);
                    args.extend([OsString::from("--remount-ro"), hidden.into()]);
                }
                // A file (a grader binary) is replaced by the stub, or put there as the stub
                // when nothing mounted holds it: a program that runs it is told, and the run
                // records the attempt.
                Ok(_) => match &self.stub {
                    Some(stub) => {
                        args.extend([OsString::from("--ro-bind"), stub.into(), hidden.into()])
                    }
                    None => args.extend([
                        OsString::from("--ro-bind"),
                        OsString::from("/dev/null"),
                        hidden.into(),
                    ]),
                },
                Err(_) => {}
            }
        }
        for dir in self.staged.iter().filter(|d| d.exists()) {
            args.extend([OsString::from("--ro-bind"), dir.into(), dir.into()]);
        }
        for dir in &self.writable {
            args.extend([OsString::from("--bind"), dir.into(), dir.into()]);
        }
        // The sandbox's own root (a tmpfs of bubblewrap's, unbounded) is read-only: the program
        // writes only into its folders and the bounded /tmp, /var/tmp and /dev/shm.
        args.extend(["--remount-ro", "/"].map(OsString::from));
        args.extend([OsString::from("--chdir"), cwd.into()]);
        args.push("--".into());
        args
    }
}

/// The folders to mount read-only for `program` (the first word of a command) to start: for a
/// program outside the system folders, the folder its `bin/` is in (or its own folder), for
/// the path as given and with its links followed; for a Python interpreter, also its
/// `sys.prefix`, `sys.base_prefix` and the existing `sys.path` entries outside the system (a
/// virtualenv and the interpreter it was made from), asked of the interpreter itself
/// (`python -I`, which runs no site code of the user's).
pub fn program_roots(program: &Path) -> Vec<PathBuf> {
    let found = if program.components().count() > 1 {
        Some(program.to_path_buf())
    } else {
        std::env::var_os("PATH").and_then(|path| {
            std::env::split_paths(&path)
                .map(|d| d.join(program))
                .find(|p| p.is_file())
        })
    };
    let Some(found) = found else {
        return Vec::new();
    };
    let mut roots = Vec::new();
    let mut add = |p: &Path| {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        if !in_system(&p) && p != Path::new("/") && !roots.contains(&p) {
            roots.push(p);
        }
    };
    for path in [Some(found.clone()), found.canonicalize().ok()]
        .into_iter()
        .flatten()
    {
        if let Some(dir) = path.parent() {
            let root = if dir.file_name().is_some_and(|n| n == "bin") {
                dir.parent().unwrap_or(dir)
            } else {
                dir
            };
            add(root);
        }
    }
    let is_python = found
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("python"));
    if is_python {
        let asked = std::process::Command::new(&found)
            .args([
                "-I",
                "-c",
                "import sys\nfor p in [sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix] + sys.path: print(p)",
            ])
            .stdin(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .output();
        if let Ok(out) = asked {
            for line in String::from_utf8_lossy(&out.stdout).lines() {
                let p = Path::new(line);
                if p.is_absolute() && p.is_dir() {
                    add(p);
                }
            }
        }
    }
    roots
}

/// Whether `user` (`None`: the grader's own) can enter the folder `dir`: for another uid, it
/// and every folder above it (links followed) let others in (or are that uid's own).
pub fn reachable_by(dir: &Path, user: Option<(u32, u32)>) -> bool {
    use std::os::unix::fs::PermissionsExt;
    let Ok(real) = dir.canonicalize() else {
        return false;
    };
    match user {
        Some((uid, _)) => real.ancestors().all(|p| {
            std::fs::metadata(p).is_ok_and(|m| {
                let mode = m.permissions().mode();
                mode & 0o001 != 0 || (m.uid() == uid && mode & 0o100 != 0)
            })
        }),
        None => {
            let Ok(c) = std::ffi::CString::new(real.as_os_str().as_encoded_bytes()) else {
                return false;
            };
            // SAFETY: access(2) on a NUL-terminated path.
            unsafe { libc::access(c.as_ptr(), libc::R_OK | libc::X_OK) == 0 }
        }
    }
}

/// Whether the grader runs as root (it then runs programs as a uid of their own).
pub fn is_root() -> bool {
    // SAFETY: geteuid(2) has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// The first uid handed to students' programs by a grader running as root; [`SLOTS`] uids
/// from it, skipping any the password database names.
pub const UID_BASE: u32 = 52_000;

/// How many uids the grader may hand out at once.
pub const SLOTS: u32 = 4096;

/// A uid (and a gid of the same number) held for one grading while it runs a student's
/// programs, by an exclusive `flock(2)` on `/run/npar-grade/uid-<N>.lock` (or the same under
/// the temporary folder when `/run` cannot be written), which the kernel releases when the
/// grader exits however it exits. Graders on one machine never share a uid.
#[derive(Debug)]
pub struct UidSlot {
    uid: u32,
    _lock: std::fs::File,
}

impl UidSlot {
    /// Takes the first free uid, or `Ok(None)` when the grader is not root.
    ///
    /// Errors: no lock folder can be made, or every slot is taken.
    pub fn take() -> Result<Option<Self>, String> {
        if !is_root() {
            return Ok(None);
        }
        let dir = lock_dir()?;
        for uid in UID_BASE..UID_BASE + SLOTS {
            if named_user(uid) {
                continue;
            }
            let path = dir.join(format!("uid-{uid}.lock"));
            let Ok(file) = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
            else {
                continue;
            };
            // SAFETY: flock(2) on a descriptor this function owns.
            let locked =
                unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0;
            if locked {
                let slot = Self { uid, _lock: file };
                // Whatever a grader that died left behind under this uid goes first.
                slot.clean();
                return Ok(Some(slot));
            }
        }
        Err(format!(
            "all {SLOTS} uids from {UID_BASE} are held by other gradings ({})",
            dir.display()
        ))
    }

    /// The uid and gid.
    pub fn ids(&self) -> (u32, u32) {
        (self.uid, self.uid)
    }

    /// Kills every process of this uid and removes its files from `/tmp`, `/var/tmp` and
    /// `/dev/shm` (the fallback's only way to find them; inside bubblewrap those are private
    /// already).
    pub fn clean(&self) {
        kill_user(self.uid);
        for dir in ["/tmp", "/var/tmp", "/dev/shm"] {
            remove_owned(Path::new(dir), self.uid);
        }
    }
}

impl Drop for UidSlot {
    fn drop(&mut self) {
        self.clean();
    }
}

/// `/run/npar-grade` (root's own), else `npar-grade-uids` in the temporary folder, which must
/// then be root's and closed to others (a folder another user made is refused).
fn lock_dir() -> Result<PathBuf, String> {
    use std::os::unix::fs::PermissionsExt;
    let candidates = [
        PathBuf::from("/run/npar-grade"),
        std::env::temp_dir().join("npar-grade-uids"),
    ];
    let mut why = Vec::new();
    for dir in candidates {
        let _ = std::fs::create_dir(&dir);
        match std::fs::symlink_metadata(&dir) {
            Ok(m) if m.is_dir() && m.uid() == 0 => {
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
                return Ok(dir);
            }
            Ok(_) => why.push(format!("{}: not a folder of root's", dir.display())),
            Err(e) => why.push(format!("{}: {e}", dir.display())),
        }
    }
    Err(format!(
        "cannot make a folder for the uid locks: {}",
        why.join("; ")
    ))
}

/// Whether the password database names `uid` (such a uid is a real user's, never handed out).
fn named_user(uid: u32) -> bool {
    // SAFETY: getpwuid(3) returns a pointer into static storage or null; only null is tested.
    unsafe { !libc::getpwuid(uid).is_null() }
}

/// Drops to `user` (no supplementary groups) when given: between fork and exec.
///
/// # Safety
/// Only async-signal-safe calls; for a `pre_exec` closure.
pub unsafe fn drop_to(user: Option<(u32, u32)>) -> std::io::Result<()> {
    if let Some((uid, gid)) = user {
        if libc::setgroups(0, std::ptr::null()) != 0
            || libc::setgid(gid) != 0
            || libc::setuid(uid) != 0
        {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// Kills every process of `uid` with `SIGKILL`: a child of the grader becomes that user and
/// calls `kill(-1, SIGKILL)` (every process it may signal, i.e. every process of the uid but
/// itself) until none is left, so a program that forks while being killed is killed too.
fn kill_user(uid: u32) {
    // SAFETY: between fork and _exit the child calls only setgid, setuid, kill and _exit
    // (async-signal-safe); the parent waits for it.
    unsafe {
        let pid = libc::fork();
        if pid == 0 {
            if libc::setgid(uid) != 0 || libc::setuid(uid) != 0 {
                libc::_exit(255);
            }
            // kill(-1) fails with ESRCH once no process of the uid is left.
            let mut rounds = 0;
            while libc::kill(-1, libc::SIGKILL) == 0 && rounds < 10_000 {
                rounds += 1;
            }
            libc::_exit(0);
        }
        if pid > 0 {
            let mut status = 0;
            while libc::waitpid(pid, &mut status, 0) < 0
                && std::io::Error::last_os_error().raw_os_error() == Some(libc::EINTR)
            {}
        }
    }
}

/// Removes the entries of `dir` owned by `uid` (links themselves, never what they point to).
fn remove_owned(dir: &Path, uid: u32) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.uid() != uid {
            continue;
        }
        crate::run::remove_tree(&path);
    }
}

/// The CPU seconds used by `root` and every process below it, the dead included: for each
/// live process of the tree its own user and system time and its waited-for children's
/// (`/proc/<pid>/stat` fields 14–17). A process that ends is waited for by its parent or, an
/// orphan, by the tree's reaper (the supervisor, or bubblewrap's init), so its time stays in
/// the sum.
pub fn tree_cpu_seconds(root: libc::pid_t, below: &[libc::pid_t]) -> f64 {
    // SAFETY: sysconf(3) has no preconditions.
    let ticks = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    let total: u64 = std::iter::once(root)
        .chain(below.iter().copied())
        .map(process_ticks)
        .sum();
    total as f64 / ticks
}

fn process_ticks(pid: libc::pid_t) -> u64 {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return 0;
    };
    // "pid (comm) state ppid ...": fields after the comm start at field 3 (state).
    let Some(rest) = stat.rfind(')').map(|at| &stat[at + 1..]) else {
        return 0;
    };
    rest.split_whitespace()
        .skip(11) // state(3) .. cmajflt(13)
        .take(4) // utime, stime, cutime, cstime
        .filter_map(|f| f.parse::<i64>().ok())
        .map(|t| t.max(0) as u64)
        .sum()
}

/// The number of processes of the grader's own user, for a grader that is not root: its
/// `RLIMIT_NPROC` counts them all, so a program's limit is this plus its own allowance.
pub fn own_processes() -> u64 {
    // SAFETY: getuid(2) has no preconditions.
    let me = unsafe { libc::getuid() };
    std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_str()
                .is_some_and(|n| n.parse::<u32>().is_ok())
        })
        .filter(|e| e.metadata().is_ok_and(|m| m.uid() == me))
        .count() as u64
}

/// Set by SIGINT, SIGTERM or SIGHUP once [`catch_signals`] has run.
static INTERRUPTED: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// From now on SIGINT, SIGTERM and SIGHUP set [`interrupted`] (a second one ends the grader at
/// once with status 130): the run being graded is then ended and its folders removed by the
/// grading itself, which stops.
pub fn catch_signals() {
    let flag = INTERRUPTED.get_or_init(|| Arc::new(AtomicBool::new(false)));
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for signal in [
            signal_hook::consts::SIGINT,
            signal_hook::consts::SIGTERM,
            signal_hook::consts::SIGHUP,
        ] {
            let _ = signal_hook::flag::register_conditional_shutdown(signal, 130, flag.clone());
            let _ = signal_hook::flag::register(signal, flag.clone());
        }
    });
}

/// Whether a signal asked the grader to stop ([`catch_signals`]).
pub fn interrupted() -> bool {
    INTERRUPTED
        .get()
        .is_some_and(|flag| flag.load(Ordering::Relaxed))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// This process's user + system CPU seconds and its waited-for children's, from
    /// getrusage(2) (other tests of this process run programs).
    fn rusage_seconds() -> f64 {
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        [libc::RUSAGE_SELF, libc::RUSAGE_CHILDREN]
            .into_iter()
            .map(|who| {
                // SAFETY: getrusage fills the struct it is given.
                let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
                unsafe { libc::getrusage(who, &mut usage) };
                tv(usage.ru_utime) + tv(usage.ru_stime)
            })
            .sum()
    }

    #[test]
    fn stat_fields_are_the_cpu_times() {
        // Spin until getrusage says 0.3 s of CPU were used; /proc must say the same, in
        // seconds (not ticks), to within its 10 ms ticks and the time between the two reads
        // (other tests' threads and children keep using CPU meanwhile).
        while rusage_seconds() < 0.3 {}
        let before = rusage_seconds();
        let seen = tree_cpu_seconds(std::process::id() as libc::pid_t, &[]);
        let after = rusage_seconds();
        // /proc's times are sampled in ticks per thread, getrusage's are exact: 5 % apart
        // at most, or 50 ms.
        let slack = (0.05 * after).max(0.05);
        assert!(
            seen >= before - slack && seen <= after + slack,
            "{before} <= {seen} <= {after}"
        );
    }

    #[test]
    fn hidden_paths_are_masked_only_inside_a_mount() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("submission");
        let inner = sub.join("fixtures");
        std::fs::create_dir_all(&inner).unwrap();
        let outside = tempfile::tempdir().unwrap();
        let mounts = Mounts {
            read_only: vec![sub.clone()],
            hidden: vec![inner.clone(), outside.path().to_path_buf()],
            ..Mounts::default()
        };
        let args: Vec<String> = mounts
            .bwrap_args(&sub)
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let at = |needle: &str| args.iter().position(|a| a == needle);
        let tmpfs_inner = args
            .windows(2)
            .position(|w| w[0] == "--tmpfs" && w[1] == inner.to_string_lossy())
            .expect("the fixtures inside the submission are masked");
        let bind_sub = args
            .windows(2)
            .position(|w| w[0] == "--ro-bind" && w[1] == sub.to_string_lossy())
            .unwrap();
        assert!(bind_sub < tmpfs_inner, "the mask comes after the mount");
        assert!(!args.iter().any(|a| a == &outside.path().to_string_lossy()));
        assert!(at("--unshare-all").is_some() && at("--die-with-parent").is_some());
        assert_eq!(args.last().map(String::as_str), Some("--"));
    }
}
