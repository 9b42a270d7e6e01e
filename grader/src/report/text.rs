//! The `text` format: a summary line, then one aligned line per check (status word, id,
//! score), with the message indented below every check that did not pass. ANSI colour only
//! when asked for; the choice follows the NO_COLOR (<https://no-color.org>) and
//! CLICOLOR_FORCE (<https://bixense.com/clicolors/>) conventions.

use std::ffi::OsStr;
use std::fmt::Write;

use super::{format_score, Report, Status, WriteOptions, NEUTRAL};

const GREEN: &str = "\x1b[32m";
const YELLOW: &str = "\x1b[33m";
const RED: &str = "\x1b[31m";
const BOLD: &str = "\x1b[1m";
const RESET: &str = "\x1b[0m";

/// Whether the `text` format should use colour, from the environment: see
/// [`color_from_vars`], with `NO_COLOR` and `CLICOLOR_FORCE` read from the process.
///
/// Parameters: `is_tty` — whether standard output is a terminal (`std::io::IsTerminal`).
pub fn color_from_env(is_tty: bool) -> bool {
    color_from_vars(
        is_tty,
        std::env::var_os("NO_COLOR").as_deref(),
        std::env::var_os("CLICOLOR_FORCE").as_deref(),
    )
}

/// Whether to use colour given the terminal state and the two variables' values (`None` when
/// unset): a non-empty `NO_COLOR` disables colour; otherwise a `CLICOLOR_FORCE` that is set,
/// non-empty and not `0` enables it even off a terminal; otherwise colour is on exactly when
/// `is_tty`.
pub fn color_from_vars(
    is_tty: bool,
    no_color: Option<&OsStr>,
    clicolor_force: Option<&OsStr>,
) -> bool {
    if no_color.is_some_and(|v| !v.is_empty()) {
        return false;
    }
    if clicolor_force.is_some_and(|v| !v.is_empty() && v != "0") {
        return true;
    }
    is_tty
}

/// Renders `report` as text, ending in a newline.
pub(super) fn render(report: &Report, opts: &WriteOptions) -> Vec<u8> {
    let paint = |code: &str, text: &str| {
        if opts.color {
            format!("{code}{text}{RESET}")
        } else {
            text.to_owned()
        }
    };
    let mut out = String::new();
    let _ = writeln!(out, "{}", paint(BOLD, &printable(&report.summary())));
    let id_width = report
        .checks
        .iter()
        .map(|c| c.id.chars().count())
        .max()
        .unwrap_or(0);
    for check in &report.checks {
        let neutral = check.status == Status::Passed && check.message.starts_with(NEUTRAL);
        let (word, color) = match check.status {
            Status::Passed if neutral => ("NEUTRAL", GREEN),
            Status::Passed => ("PASS", GREEN),
            Status::Partial => ("PARTIAL", YELLOW),
            Status::Failed => ("FAIL", RED),
            Status::Error => ("ERROR", RED),
        };
        // Pad outside the colour codes so columns line up with and without colour.
        let padding = " ".repeat("PARTIAL".len() - word.len());
        let id_padding = " ".repeat(id_width - check.id.chars().count());
        let _ = writeln!(
            out,
            "  {}{padding}  {}{id_padding}  {} / {}",
            paint(color, word),
            printable(&check.id),
            format_score(check.score),
            format_score(check.max_score)
        );
        // A neutral check says why (the photo cannot tell), so instructors see which checks a
        // photo leaves out.
        if check.status != Status::Passed || neutral {
            for line in check.message.lines() {
                let _ = writeln!(out, "      {}", printable(line));
            }
        }
    }
    out.into_bytes()
}

/// `text` with control characters (other than tab) replaced by U+FFFD, so a file name or
/// message cannot move the cursor or change colours on the reader's terminal.
fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() && c != '\t' {
                '\u{FFFD}'
            } else {
                c
            }
        })
        .collect()
}
