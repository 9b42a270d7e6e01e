//! The pre-flight tests of a graded program run (`npar-grade A --run CMD` or `--python
//! MODULE.py`): was the upload's program found, did it start (its module import), did it
//! write the rubric's files? Each is a [`Preflight`] that the Gradescope format shows first,
//! visible and worth 0 points, so that a student whose checks on private photos are hidden
//! until publication still learns at once whether the program ran at all.
//!
//! They only restate what the runs measured ([`crate::run::ProgramGrade`]): how each run ended
//! and which files it left; the stderr of a run stays in the checks of its photo.

use crate::locate::FoundProgram;
use crate::report::Preflight;
use crate::run::{Ending, ProgramGrade};

/// How many missing file names one photo's line lists before `...`.
const SHOWN_MISSING: usize = 5;

/// The pre-flight tests of `graded`: the upload (when `found` says where the program was
/// found in it), the program started (`python`: the module imported) and the files written.
pub fn tests(found: Option<&FoundProgram>, python: bool, graded: &ProgramGrade) -> Vec<Preflight> {
    let mut tests = Vec::new();
    if let Some(found) = found {
        tests.push(Preflight {
            name: "Pre-flight: the program is in the upload".into(),
            passed: true,
            message: format!("Found {}.", found.shown),
        });
    }
    let mut started = true;
    let mut lines = Vec::new();
    for ((stem, outcome), output) in graded.runs.iter().zip(&graded.outputs) {
        let ended = match &outcome.ending {
            Ending::NotStarted(problem) => {
                started = false;
                format!("could not be started: {problem}")
            }
            Ending::Exited(code) => format!("started (exit status {code})"),
            Ending::Signalled(signal) => format!("started (ended by signal {signal})"),
            Ending::CpuTime => "started (killed at the CPU-time limit)".into(),
            Ending::WallClock => "started (killed at the wall-clock limit)".into(),
            Ending::Interrupted => "started (the grading was interrupted)".into(),
            Ending::OutputLimit => "started (killed at the output limit)".into(),
            Ending::TooDeep => "started (killed: its folders nested too deep)".into(),
        };
        let line = match (&output.import_failure, python) {
            (Some(failure), true) => {
                started = false;
                format!("{stem}: the module could not be imported: {failure}")
            }
            _ => format!("{stem}: {ended}"),
        };
        lines.push(line);
    }
    tests.push(Preflight {
        name: if python {
            "Pre-flight: the module imported".into()
        } else {
            "Pre-flight: the program started".into()
        },
        passed: started && !graded.runs.is_empty(),
        message: format!(
            "{}. What each run printed on stderr is in the first check of its photo.",
            lines.join("; ")
        ),
    });
    let mut complete = true;
    let mut written = Vec::new();
    for ((stem, _), output) in graded.runs.iter().zip(&graded.outputs) {
        let mut line = format!(
            "{stem}: {} of the {} files",
            output.files.len(),
            output.files.len() + output.missing.len()
        );
        if !output.missing.is_empty() {
            complete = false;
            if output.files.is_empty() {
                line.push_str(" (none written)");
            }
        }
        written.push(line);
    }
    let missing = graded
        .outputs
        .iter()
        .find(|o| !o.files.is_empty() && !o.missing.is_empty());
    let mut message = format!("{}.", written.join("; "));
    if let Some(output) = missing {
        let names: Vec<&String> = output.missing.iter().take(SHOWN_MISSING).collect();
        message.push_str(&format!(
            " Missing on the first such photo: {}{}.",
            names
                .iter()
                .map(|n| n.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            if output.missing.len() > SHOWN_MISSING {
                ", ..."
            } else {
                ""
            }
        ));
    }
    tests.push(Preflight {
        name: "Pre-flight: the files were written".into(),
        passed: complete && !graded.runs.is_empty(),
        message,
    });
    tests
}
