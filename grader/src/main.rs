//! `npar-grade`: grades a submission folder against an assignment's fixtures. Parses
//! arguments, calls the `npar_grade` library, prints. See SPEC.md for the command lines and
//! exit statuses (0 graded, 1 below `--fail-under`, 2 the grader could not run).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{ArgMatches, Args, Command, FromArgMatches, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use npar_grade::batch;
use npar_grade::bundle::write_gradescope_bundle;
use npar_grade::calibrate;
use npar_grade::compare::{compare, CompareMetric};
use npar_grade::grade::{grade, grade_all, GradeContext};
use npar_grade::report::{
    color_from_env, render, render_html, write_report, Format, InputPhoto, Report, WriteOptions,
};
use npar_grade::run::{grade_program, CommandTemplate, Limits};
use npar_ref::assignment::{Assignment, ProjectRoot};

/// Options shared by every grading command.
#[derive(Args, Debug)]
struct GradeArgs {
    /// The submission folder (one subfolder per fixture input), or for `all` the repository
    /// holding a1/ .. a8/ (or the assignment folder names).
    dir: Option<PathBuf>,
    /// Fixtures folder (default: the project's fixtures/).
    #[arg(long)]
    fixtures: Option<PathBuf>,
    /// Report format: text, json, gradescope, junit, markdown, classroom (GitHub Classroom's
    /// base64 result), prairielearn (results.json), html (one self-contained page).
    #[arg(long, default_value = "text")]
    format: Format,
    /// Write the report here (and, for markdown, its images beside it) instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Exit with status 1 when the score is below this percentage.
    #[arg(long)]
    fail_under: Option<f64>,
}

/// Options of an assignment's command for running the student's program first.
#[derive(Args, Debug)]
struct RunArgs {
    /// Run this program once per fixture input, then grade what it wrote: a command line with
    /// {input} (the photo, with the handed-out intermediates beside it) and {outdir} (an empty
    /// folder to write into). Split like a shell would, run without one.
    #[arg(long, value_name = "CMD", conflicts_with = "dir")]
    run: Option<String>,
    /// Wall-clock seconds each run may take; the program and its children are killed then.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, requires = "run")]
    time_limit: f64,
    /// Bytes each run may write (files in its folders plus printed output).
    #[arg(long, value_name = "BYTES", default_value_t = Limits::default().output_bytes, requires = "run")]
    output_limit: u64,
    /// Bytes of the end of stdout and of stderr kept for the report.
    #[arg(long, value_name = "BYTES", default_value_t = Limits::default().log_bytes, requires = "run")]
    log_limit: usize,
}

/// `npar-grade batch`.
#[derive(Args, Debug)]
struct BatchArgs {
    /// The roster: one folder per student, each holding a1/ .. a8/ (or the assignment names).
    roster: PathBuf,
    /// Grade this many students at once (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Fixtures folder (default: the project's fixtures/).
    #[arg(long)]
    fixtures: Option<PathBuf>,
    /// Format of each student's report: text, json, gradescope, junit, markdown, ...
    #[arg(long, default_value = "json")]
    format: Format,
    /// Where the reports (OUT/<student>/...) and OUT/gradebook.csv go.
    #[arg(long, default_value = "grades")]
    out: PathBuf,
}

/// `npar-grade gradescope-bundle`.
#[derive(Args, Debug)]
struct BundleArgs {
    /// The assignment (a1 .. a8, a name or a folder name).
    assignment: String,
    /// The zip to write.
    #[arg(short, long, default_value = "autograder.zip")]
    out: PathBuf,
    /// Fixtures to bundle (default: the project's fixtures/; give private ones here).
    #[arg(long)]
    fixtures: Option<PathBuf>,
}

/// `npar-grade calibrate`.
#[derive(Args, Debug)]
struct CalibrateArgs {
    /// The assignment (a1 .. a8, a name or a folder name), or all.
    assignment: String,
    /// A folder of photos (every *.png); repeatable. Default: calibration/photos/ and
    /// fixtures/inputs/.
    #[arg(long, value_name = "DIR")]
    inputs: Vec<PathBuf>,
    /// Where calibration.md, calibration.json and plots/ go.
    #[arg(long, default_value = "calibration")]
    out: PathBuf,
    /// Also the two large synthetic photos (1–2 Mpx), drawn at run time.
    #[arg(long)]
    large: bool,
    /// Only these cases (ids, comma-separated); the reference is always graded.
    #[arg(long, value_delimiter = ',')]
    cases: Vec<String>,
    /// Keep the fixtures and submissions here (default: a temporary folder).
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
}

/// `npar-grade compare`.
#[derive(Args, Debug)]
struct CompareArgs {
    /// First image (PNG).
    a: PathBuf,
    /// Second image (PNG); the reference for fmeasure's recall.
    b: PathBuf,
    #[arg(long, value_enum, default_value_t = MetricArg::Ssim)]
    metric: MetricArg,
    /// Blur σ in px for lowpass-ssim.
    #[arg(long, default_value_t = 2.0)]
    sigma: f64,
    /// Distance tolerance in px for fmeasure.
    #[arg(long, default_value_t = 1.0)]
    tolerance: f64,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MetricArg {
    Ssim,
    LowpassSsim,
    Fmeasure,
}

fn cli() -> Command {
    let mut cmd = Command::new("npar-grade")
        .version(env!("CARGO_PKG_VERSION"))
        .about("Grades NPAR course submissions against the assignments' fixtures")
        .subcommand_required(true)
        .arg_required_else_help(true)
        .subcommand(CompareArgs::augment_args(
            Command::new("compare").about("Print one metric for two images"),
        ))
        .subcommand(BundleArgs::augment_args(
            Command::new("gradescope-bundle").about(
                "Write a Gradescope autograder zip (setup.sh, run_autograder, grader, fixtures)",
            ),
        ))
        .subcommand(CalibrateArgs::augment_args(Command::new("calibrate").about(
            "Grade the reference, every legitimate variant and every typical bug on the calibration photos; write calibration.md",
        )))
        .subcommand(BatchArgs::augment_args(Command::new("batch").about(
            "Grade every student folder of a roster: one report each and gradebook.csv",
        )))
        .subcommand(
            GradeArgs::augment_args(
                Command::new("all").about("Grade every assignment folder present in a repository"),
            )
            .mut_arg("dir", |a| a.required(true)),
        );
    for a in Assignment::ALL {
        let about = format!("Grade assignment {} ({})", a.id(), a.name());
        let sub = Command::new(a.id())
            .about(about)
            .visible_alias(a.name())
            .alias(a.folder());
        let sub = RunArgs::augment_args(GradeArgs::augment_args(sub))
            .mut_arg("dir", |a| a.required_unless_present("run"));
        cmd = cmd.subcommand(sub);
    }
    cmd
}

fn main() -> ExitCode {
    let matches = cli().get_matches();
    match run(&matches) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("npar-grade: error: {message}");
            ExitCode::from(2)
        }
    }
}

fn run(matches: &ArgMatches) -> Result<ExitCode, String> {
    let Some((name, sub)) = matches.subcommand() else {
        return Err("a command is required".into());
    };
    if name == "compare" {
        let args = CompareArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
        let metric = match args.metric {
            MetricArg::Ssim => CompareMetric::Ssim,
            MetricArg::LowpassSsim => CompareMetric::LowpassSsim { sigma: args.sigma },
            MetricArg::Fmeasure => CompareMetric::Fmeasure {
                tolerance: args.tolerance,
            },
        };
        let value = compare(&args.a, &args.b, metric).map_err(|e| e.to_string())?;
        println!("{value:.6}");
        return Ok(ExitCode::SUCCESS);
    }
    if name == "batch" {
        return batch(sub);
    }
    if name == "calibrate" {
        return calibrate(sub);
    }
    if name == "gradescope-bundle" {
        let args = BundleArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
        let assignment: Assignment = args.assignment.parse()?;
        let root = ProjectRoot::discover()?;
        let fixtures = args.fixtures.unwrap_or_else(|| root.fixtures_dir());
        let ctx = GradeContext { root, fixtures };
        let exe = std::env::current_exe()
            .map_err(|e| format!("cannot find the npar-grade binary to bundle: {e}"))?;
        write_gradescope_bundle(&ctx, assignment, &exe, &args.out).map_err(|e| e.to_string())?;
        return Ok(ExitCode::SUCCESS);
    }
    let args = GradeArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
    let root = ProjectRoot::discover()?;
    let fixtures = args.fixtures.clone().unwrap_or_else(|| root.fixtures_dir());
    let ctx = GradeContext { root, fixtures };
    refuse_output_inside(&args)?;
    let report = match (name, &args.dir) {
        ("all", Some(dir)) => grade_all(&ctx, dir).map_err(|e| e.to_string())?,
        (_, Some(dir)) => {
            let assignment: Assignment = name.parse()?;
            grade(&ctx, assignment, dir, "").map_err(|e| e.to_string())?
        }
        (_, None) => {
            let assignment: Assignment = name.parse()?;
            run_and_grade(&ctx, assignment, sub)?
        }
    };
    emit(&report, &args, &ctx)?;
    let percent = if report.max_score > 0.0 {
        100.0 * report.score / report.max_score
    } else {
        0.0
    };
    match args.fail_under {
        Some(limit) if percent < limit => Ok(ExitCode::from(1)),
        _ => Ok(ExitCode::SUCCESS),
    }
}

/// `npar-grade batch`: grades the roster with a progress bar, writes reports and gradebook.
fn batch(sub: &ArgMatches) -> Result<ExitCode, String> {
    let args = BatchArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
    let root = ProjectRoot::discover()?;
    let fixtures = args.fixtures.clone().unwrap_or_else(|| root.fixtures_dir());
    let ctx = GradeContext { root, fixtures };
    if let (Ok(roster), Ok(out)) = (args.roster.canonicalize(), absolute(&args.out)) {
        if out.starts_with(&roster) {
            return Err(format!(
                "--out {} is inside the roster; the grader never writes there",
                args.out.display()
            ));
        }
    }
    let count = batch::students(&args.roster)
        .map_err(|e| e.to_string())?
        .len();
    let bar = ProgressBar::new(count as u64).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let jobs = args.jobs.map(|j| usize::try_from(j).unwrap_or(usize::MAX));
    let grades = batch::grade_roster(&ctx, &args.roster, jobs, &|student| {
        bar.set_message(student.to_string());
        bar.inc(1);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    batch::write_batch(&grades, args.format, &args.out).map_err(|e| e.to_string())?;
    eprintln!(
        "npar-grade: graded {count} students; {}",
        args.out.join(batch::GRADEBOOK).display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `npar-grade calibrate`: runs the harness with a progress bar and writes its table; exits 1
/// when a promise is broken (each one is listed on stderr).
fn calibrate(sub: &ArgMatches) -> Result<ExitCode, String> {
    let args = CalibrateArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
    let root = ProjectRoot::discover()?;
    let assignments = match args.assignment.as_str() {
        "all" => Assignment::ALL.to_vec(),
        one => vec![one.parse::<Assignment>()?],
    };
    let photos = if args.inputs.is_empty() {
        calibrate::default_photos(&root)
    } else {
        args.inputs
            .iter()
            .map(|d| calibrate::pngs_in(d))
            .collect::<Result<Vec<_>, _>>()
            .map(|v| v.concat())
    }
    .map_err(|e| e.to_string())?;
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let opts = calibrate::Options {
        assignments,
        photos,
        large: args.large,
        only_cases: args.cases,
        work: args
            .keep
            .clone()
            .unwrap_or_else(|| scratch.path().to_path_buf()),
    };
    let bar = ProgressBar::new(calibrate::steps(&opts) as u64).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let started = std::time::Instant::now();
    let results = calibrate::calibrate(&root, &opts, &|step| {
        bar.set_message(step.to_string());
        bar.inc(1);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let command = format!(
        "{} ({} photos, {:.0} s)",
        command.replace(&*root.path().to_string_lossy(), "."),
        opts.photos.len() + if opts.large { 2 } else { 0 },
        started.elapsed().as_secs_f64()
    );
    calibrate::write(&results, &args.out, &command).map_err(|e| e.to_string())?;
    let violations: Vec<&String> = results.iter().flat_map(|a| &a.violations).collect();
    for v in &violations {
        eprintln!("npar-grade: calibration: {v}");
    }
    eprintln!(
        "npar-grade: calibration written to {} ({} violations)",
        args.out.join("calibration.md").display(),
        violations.len()
    );
    Ok(if violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `path` made absolute with its existing part canonical (the rest need not exist yet).
fn absolute(path: &Path) -> std::io::Result<PathBuf> {
    let mut existing = std::path::absolute(path)?;
    let mut rest = Vec::new();
    while !existing.exists() {
        let Some(name) = existing.file_name().map(|n| n.to_os_string()) else {
            break;
        };
        rest.push(name);
        existing.pop();
    }
    let mut out = existing.canonicalize()?;
    out.extend(rest.into_iter().rev());
    Ok(out)
}

/// `--run`: runs the student's program on every fixture input, then grades its output.
fn run_and_grade(
    ctx: &GradeContext,
    assignment: Assignment,
    sub: &ArgMatches,
) -> Result<Report, String> {
    let args = RunArgs::from_arg_matches(sub).map_err(|e| e.to_string())?;
    let Some(command) = &args.run else {
        return Err("give a SUBMISSION_DIR or --run CMD".into());
    };
    let template = CommandTemplate::parse(command)?;
    let time = Duration::try_from_secs_f64(args.time_limit)
        .ok()
        .filter(|t| !t.is_zero())
        .ok_or_else(|| {
            format!(
                "--time-limit {}: expected a positive number of seconds",
                args.time_limit
            )
        })?;
    let limits = Limits {
        time,
        output_bytes: args.output_limit,
        log_bytes: args.log_limit,
    };
    let graded = grade_program(ctx, assignment, &template, &limits).map_err(|e| e.to_string())?;
    for (stem, outcome) in &graded.runs {
        eprintln!(
            "npar-grade: {stem}: {}",
            outcome.describe(&limits).lines().next().unwrap_or_default()
        );
    }
    Ok(graded.report)
}

/// The grader never writes into a submission.
fn refuse_output_inside(args: &GradeArgs) -> Result<(), String> {
    let (Some(out), Some(dir)) = (&args.out, &args.dir) else {
        return Ok(());
    };
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let (Ok(dir), Ok(parent)) = (dir.canonicalize(), parent.canonicalize()) {
        if parent.starts_with(&dir) {
            return Err(format!(
                "--out {} is inside the submission folder; the grader never writes there",
                out.display()
            ));
        }
    }
    Ok(())
}

fn emit(report: &Report, args: &GradeArgs, ctx: &GradeContext) -> Result<(), String> {
    if args.format == Format::Html {
        let html = render_html(report, &input_photos(report, ctx)).map_err(|e| e.to_string())?;
        return match &args.out {
            Some(out) => npar_ref::formats::write_atomic(out, &html).map_err(|e| e.to_string()),
            None => std::io::stdout()
                .write_all(&html)
                .map_err(|e| e.to_string()),
        };
    }
    match &args.out {
        Some(out) => {
            let opts = WriteOptions { color: false };
            write_report(report, args.format, &opts, out).map_err(|e| e.to_string())
        }
        None => {
            let opts = WriteOptions {
                color: color_from_env(std::io::stdout().is_terminal()),
            };
            let rendered = render(report, args.format, &opts).map_err(|e| e.to_string())?;
            std::io::stdout()
                .write_all(&rendered.main)
                .map_err(|e| e.to_string())
        }
    }
}

/// The fixture photo of every input the report's checks are on (keyed by the check ids' part
/// before the last `/`), for the HTML report; photos that cannot be read are left out.
fn input_photos(report: &Report, ctx: &GradeContext) -> Vec<InputPhoto> {
    let mut keys: Vec<&str> = report
        .checks
        .iter()
        .filter_map(|c| c.id.rsplit_once('/').map(|(k, _)| k))
        .collect();
    keys.dedup();
    keys.into_iter()
        .filter_map(|key| {
            let stem = key.rsplit('/').next()?;
            let path = ctx.fixtures.join("inputs").join(format!("{stem}.png"));
            let png = std::fs::read(path).ok()?;
            Some(InputPhoto {
                key: key.to_string(),
                png,
            })
        })
        .collect()
}
