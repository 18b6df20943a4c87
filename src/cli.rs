//! The command line: argument parsing, reading files, rendering answers and
//! diagnostics, exit statuses. It calls the library and computes nothing.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};

use crate::automaton::{degeneralize, write_dot, write_hoa};
use crate::plan::SegmentCertificate;
use crate::product::{DecideOptions, Verdict};
use crate::spec::{self, Problem};
use crate::syntax::SpecErrors;

/// Exit status of `verify` for evidence that does not hold.
pub const EXIT_INVALID: i32 = 20;
/// Exit status of `verify` for evidence too large to re-check.
pub const EXIT_UNCHECKED: i32 = 30;
/// Exit status for bad input.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit status for an internal error.
pub const EXIT_INTERNAL: i32 = 1;

#[derive(Parser)]
#[command(
    name = "chainsynth",
    version,
    about = "Exact realizability and verified synthesis for chains of integrators under LTL"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Memory budget in MiB: a stage that would use more stops with UNKNOWN.
    #[arg(long, global = true, value_name = "MIB", default_value_t = crate::limits::DEFAULT_MEMORY_BUDGET >> 20)]
    max_memory: usize,
}

#[derive(clap::Args)]
struct ProblemArgs {
    /// A spec file or a version-0 fmrbenchmark JSON instance.
    file: PathBuf,
    /// Check this LTL formula over the file's regions instead of its own.
    #[arg(long)]
    formula: Option<String>,
}

#[derive(clap::Args)]
struct Limits {
    /// Give up (answer UNKNOWN) after this many seconds.
    #[arg(long, value_name = "SECONDS")]
    timeout: Option<f64>,
    /// Give up (answer UNKNOWN) beyond this many cells or product states.
    #[arg(long, value_name = "N", default_value_t = 2_000_000)]
    max_cells: usize,
}

#[derive(Subcommand)]
enum Command {
    /// Decide realizability: prints REALIZABLE, UNREALIZABLE or UNKNOWN and a reason.
    Check {
        #[command(flatten)]
        problem: ProblemArgs,
        #[command(flatten)]
        limits: Limits,
        /// Print the answer as one JSON object.
        #[arg(long)]
        json: bool,
        /// Write the witness or refutation to this file.
        #[arg(long, value_name = "FILE")]
        certificate: Option<PathBuf>,
    },
    /// Decide, plan, control, simulate and verify; prints a summary.
    Synth(SynthArgs),
    /// Generate random benchmark instances (version-0 JSON) with the benchmark's distributions.
    Gen {
        #[command(flatten)]
        conf: ConfArgs,
        /// Seed of the first instance.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Number of instances (with --out).
        #[arg(long, default_value_t = 1)]
        count: usize,
        /// Write NNN.json files into this folder instead of printing one instance.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Run a trial campaign as the benchmark runs it, score it, and write trial data.
    Trials(TrialsArgs),
    /// Join shard data files of one campaign into one data file.
    Merge {
        /// Shard data files.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged data file.
        #[arg(short, long, value_name = "DATA.json")]
        output: PathBuf,
        /// Merge even if some trials of the campaign are missing.
        #[arg(long)]
        allow_partial: bool,
    },
    /// Translate an LTL formula into an automaton (HOA v1 by default).
    Translate {
        /// The formula (Spot or SPIN syntax); omit it with --from.
        formula: Option<String>,
        /// Read the formula of this spec file or JSON instance instead.
        #[arg(long, value_name = "FILE")]
        from: Option<PathBuf>,
        /// Print HOA v1 (the default).
        #[arg(long)]
        hoa: bool,
        /// Print Graphviz DOT.
        #[arg(long, conflicts_with = "hoa")]
        dot: bool,
        /// A state-based Büchi automaton instead of a TGBA.
        #[arg(long)]
        buchi: bool,
        /// Give up (exit 30) after this many seconds.
        #[arg(long, value_name = "SECONDS")]
        timeout: Option<f64>,
    },
    /// Check a run report (from `synth -o`) or a certificate (from `check --certificate`).
    Verify {
        #[command(flatten)]
        problem: ProblemArgs,
        /// The run report or certificate.
        evidence: PathBuf,
    },
    /// Print a spec file (or JSON instance) in canonical spec form.
    Fmt {
        /// The file.
        file: PathBuf,
        /// Print a version-0 JSON instance instead.
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args)]
struct SynthArgs {
    #[command(flatten)]
    problem: ProblemArgs,
    #[command(flatten)]
    limits: Limits,
    /// Write the run report (benchmark trial record plus chainsynth's fields).
    #[arg(short, long, value_name = "RUN.json")]
    output: Option<PathBuf>,
    /// Write a picture of the run.
    #[arg(long, value_name = "PLOT.svg")]
    svg: Option<PathBuf>,
    /// The projection of the picture's map, two axes counted from 1 (by
    /// default axes 1 and 2, or the three projections of a 3-D workspace).
    #[arg(long, value_name = "I,J", value_parser = parse_axes)]
    axes: Option<(usize, usize)>,
    /// Stepping model of the simulation and the report's rows.
    #[arg(long, value_enum, default_value = "euler")]
    model: ModelArg,
    /// Complete cycles to simulate, after the run's stem (the prefix, and
    /// the cycle's first pass when the cycle was searched again on its own).
    #[arg(long, default_value_t = 2)]
    cycles: usize,
    /// Simulated seconds instead of a number of cycles.
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// Keep at least this distance from every obstacle wherever the corridor
    /// allows (waypoints, shortcuts and blends); the summary states the
    /// clearance achieved.
    #[arg(long, value_name = "C", default_value_t = 0.0)]
    clearance: f64,
    /// The fastest kind of motion to try; a run that does not verify falls
    /// back to the next kind, down to stopping at every waypoint.
    #[arg(long, value_enum, default_value = "corridor")]
    motion: MotionArg,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MotionArg {
    /// Through the corridor of free boxes without stopping.
    Corridor,
    /// Rest-to-rest moves overlapping past waypoints where certified.
    Blend,
    /// At rest at every waypoint.
    Stop,
}

#[derive(clap::Args)]
struct TrialsArgs {
    /// A trial configuration (the benchmark's JSON).
    conf: PathBuf,
    /// Trial data file to write.
    #[arg(short, long, value_name = "DATA.json")]
    output: PathBuf,
    /// Seed of the campaign.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run these instances (sorted *.json files) instead of generating them.
    #[arg(long, value_name = "DIR")]
    instances: Option<PathBuf>,
    /// With --instances: reuse them in turn when there are fewer than number_trials.
    #[arg(long, requires = "instances")]
    repeat_instances: bool,
    /// The controller.
    #[arg(long, value_enum, default_value = "chainsynth")]
    controller: ControllerArg,
    /// Also run this controller on the same instances (data in DATA.<name>.json).
    #[arg(long, value_enum)]
    compare: Option<ControllerArg>,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Run only shard I of N (trials with index = I mod N).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Write campaign plots into this folder.
    #[arg(long, value_name = "DIR")]
    svg: Option<PathBuf>,
    /// Seconds each trial's decision may take (at most the trial's duration);
    /// a trial undecided by then declares nothing.
    #[arg(long, value_name = "SECONDS")]
    timeout: Option<f64>,
}

#[derive(clap::Args)]
struct ConfArgs {
    /// Read the bounds from a trial configuration (other options override it).
    #[arg(long, value_name = "CONF.json")]
    conf: Option<PathBuf>,
    /// Output dimension bounds.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    output_dim_bounds: Option<Vec<usize>>,
    /// Integrator count bounds.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    number_integrators_bounds: Option<Vec<usize>>,
    /// Goal count bounds.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    number_goals_bounds: Option<Vec<usize>>,
    /// Obstacle count bounds.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    number_obstacles_bounds: Option<Vec<usize>>,
    /// Period bounds (seconds).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    period_bounds: Option<Vec<f64>>,
    /// Half-width of Y per axis (the last repeats).
    #[arg(long = "Y", num_args = 1.., value_name = "H")]
    y: Option<Vec<f64>>,
    /// Half-width of U per axis (the last repeats).
    #[arg(long = "U", num_args = 1.., value_name = "H")]
    u: Option<Vec<f64>>,
    /// Shapes of goals and obstacles (chainsynth's extension; other than boxes only in 2-D and 3-D).
    #[arg(long, value_enum)]
    shapes: Option<ShapesArg>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ShapesArg {
    /// Axis-aligned boxes, as the benchmark draws them.
    Boxes,
    /// The benchmark's boxes turned about their centres.
    RotatedBoxes,
    /// Random convex polygons of 3 to 6 vertices.
    Polygons,
}

impl From<ShapesArg> for crate::trials::Shapes {
    fn from(s: ShapesArg) -> Self {
        match s {
            ShapesArg::Boxes => crate::trials::Shapes::Boxes,
            ShapesArg::RotatedBoxes => crate::trials::Shapes::RotatedBoxes,
            ShapesArg::Polygons => crate::trials::Shapes::Polygons,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ControllerArg {
    /// chainsynth's verified synthesis.
    Chainsynth,
    /// The benchmark's example LQR controller.
    ReferenceLqr,
}

impl From<ControllerArg> for crate::trials::Controller {
    fn from(c: ControllerArg) -> Self {
        match c {
            ControllerArg::Chainsynth => crate::trials::Controller::Chainsynth,
            ControllerArg::ReferenceLqr => crate::trials::Controller::ReferenceLqr,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    /// The benchmark's forward Euler stepping.
    Euler,
    /// The exact zero-order hold.
    Zoh,
}

/// Runs the command line and returns the exit status.
pub fn main() -> i32 {
    // Wide enough that a message with a long path stays on one line.
    let _ = miette::set_hook(Box::new(|_| {
        Box::new(miette::MietteHandlerOpts::new().width(160).build())
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return match e.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => 0,
                _ => EXIT_BAD_INPUT,
            };
        }
    };
    crate::limits::set_memory_budget(cli.max_memory.saturating_mul(1 << 20));
    match run(cli.command) {
        Ok(code) => code,
        Err(Failure::BadInput(message)) => {
            eprintln!("{message}");
            EXIT_BAD_INPUT
        }
        Err(Failure::Diagnostics(errors)) => {
            eprintln!("{:?}", miette::Report::new(errors.report()));
            EXIT_BAD_INPUT
        }
        Err(Failure::Internal(message)) => {
            eprintln!("internal error: {message}");
            EXIT_INTERNAL
        }
    }
}

enum Failure {
    BadInput(String),
    Diagnostics(SpecErrors),
    Internal(String),
}

impl From<SpecErrors> for Failure {
    fn from(e: SpecErrors) -> Self {
        Failure::Diagnostics(e)
    }
}

/// Reads a text file, rejecting bytes that are not UTF-8 with their offset.
pub fn read_text(path: &Path) -> Result<String, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("error: cannot read {}: {e}", path.display()))?;
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
        let (line, column) = crate::syntax::line_column(&text, offset);
        format!(
            "error: {}:{line}:{column}: the file is not valid UTF-8 (byte {offset})",
            path.display()
        )
    })
}

fn load(path: &Path) -> Result<Problem, Failure> {
    let src = read_text(path).map_err(Failure::BadInput)?;
    let name = path.display().to_string();
    Ok(spec::parse_any(
        &name,
        &src,
        spec::detect_format(path, &src),
    )?)
}

fn load_with_formula(args: &ProblemArgs) -> Result<Problem, Failure> {
    let problem = load(&args.file)?;
    match &args.formula {
        Some(f) => Ok(problem.with_formula(f)?),
        None => Ok(problem),
    }
}

/// Writes an output file (atomically, or through to a device, FIFO or
/// symlink target); a failure is bad input naming the file.
fn save(path: &Path, contents: &[u8]) -> Result<(), Failure> {
    crate::io::write_file(path, contents).map_err(|e| cannot_write(path, e))
}

fn cannot_write(path: &Path, e: std::io::Error) -> Failure {
    Failure::BadInput(format!("error: cannot write {}: {e}", path.display()))
}

/// Creates an output folder; a failure is bad input naming the folder.
fn make_dir(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::BadInput(format!("error: cannot create {}: {e}", dir.display())))
}

fn run(command: Command) -> Result<i32, Failure> {
    match command {
        Command::Check {
            problem,
            limits,
            json,
            certificate,
        } => check(&problem, &limits, json, certificate.as_deref()),
        Command::Gen {
            conf,
            seed,
            count,
            out,
        } => gen(&conf, seed, count, out.as_deref()),
        Command::Trials(args) => trials(&args),
        Command::Merge {
            shards,
            output,
            allow_partial,
        } => merge(&shards, &output, allow_partial),
        Command::Translate {
            formula,
            from,
            hoa: _,
            dot,
            buchi,
            timeout,
        } => translate(formula, from.as_deref(), dot, buchi, timeout),
        Command::Synth(args) => synth(&args),
        Command::Verify { problem, evidence } => verify(&problem, &evidence),
        Command::Fmt { file, json } => fmt(&file, json),
    }
}

fn check(
    problem: &ProblemArgs,
    limits: &Limits,
    json: bool,
    certificate: Option<&Path>,
) -> Result<i32, Failure> {
    let p = load_with_formula(problem)?;
    let options = decide_options(limits)?;
    let started = Instant::now();
    let checked = crate::synth::check(&p, &options);
    let elapsed = started.elapsed();
    let verdict = checked.verdict.verdict();
    if json {
        let unknown = match &checked.verdict {
            crate::product::Realizability::Unknown(why) => Some(why.kind()),
            _ => None,
        };
        let value = serde_json::json!({
            "verdict": verdict,
            "unknown": unknown,
            "reason": checked.reason,
            "formula": p.task(),
            "stats": checked.stats,
            "seconds": elapsed.as_secs_f64(),
        });
        say(&format!("{value}\n"));
    } else {
        say(&format!("{verdict}\n{}\n", checked.reason));
    }
    if let Some(path) = certificate {
        let text = serde_json::to_string_pretty(&crate::report::evidence(&p, &checked))
            .map_err(|e| Failure::Internal(e.to_string()))?;
        save(path, text.as_bytes())?;
    }
    Ok(verdict.exit_code())
}

fn gen(conf: &ConfArgs, seed: u64, count: usize, out: Option<&Path>) -> Result<i32, Failure> {
    let conf = trial_conf(conf)?;
    match out {
        None => say(&spec::to_json(&crate::trials::generate(&conf, seed, 0))),
        Some(dir) => {
            make_dir(dir)?;
            for k in 0..count {
                let p = crate::trials::generate(&conf, seed, k);
                save(
                    &dir.join(format!("{k:03}.json")),
                    spec::to_json(&p).as_bytes(),
                )?;
            }
        }
    }
    Ok(0)
}

fn trials(args: &TrialsArgs) -> Result<i32, Failure> {
    let text = read_text(&args.conf).map_err(Failure::BadInput)?;
    let name = args.conf.display().to_string();
    let conf = crate::trials::TrialConf::from_json(&name, &text)
        .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
    let conf_as_given: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Failure::Internal(e.to_string()))?;
    let shard = parse_shard(args.shard.as_deref())?;
    if conf.deadline_bounds.is_some() && args.instances.is_some() {
        return Err(Failure::BadInput(format!(
            "error: {name}: deadline_bounds draws timed-reach tasks for generated instances; --instances reads the benchmark's surveillance tasks"
        )));
    }
    let problems = match &args.instances {
        Some(dir) => Some(load_instances(dir, &conf, args.repeat_instances)?),
        None => None,
    };
    let mut controllers = vec![crate::trials::Controller::from(args.controller)];
    controllers.extend(args.compare.map(crate::trials::Controller::from));
    let campaign = crate::trials::campaign::Campaign {
        conf,
        conf_as_given,
        seed: args.seed,
        problems,
        shard,
        jobs: args.jobs.max(1),
        timeout: match args.timeout {
            Some(t) if !(t.is_finite() && t >= 0.0) => {
                return Err(Failure::BadInput(format!(
                    "error: --timeout must be a non-negative number of seconds, not {t}"
                )))
            }
            t => t,
        },
    };
    let mut totals = Vec::new();
    for (k, c) in controllers.iter().enumerate() {
        let path = if k == 0 {
            args.output.clone()
        } else {
            with_suffix(&args.output, c.name())
        };
        let bar = progress_bar(c.name(), campaign.shard_len());
        let mut out = crate::io::Output::create(&path).map_err(|e| cannot_write(&path, e))?;
        let summaries = campaign
            .run(*c, out.writer(), &|| bar.inc(1))
            .map_err(|e| Failure::BadInput(format!("error: {}: {e}", path.display())))?;
        bar.finish_and_clear();
        out.commit().map_err(|e| cannot_write(&path, e))?;
        say(&crate::trials::campaign::summary_table(
            c.name(),
            &summaries,
        ));
        totals.push((c.name(), summaries));
    }
    if let Some(dir) = &args.svg {
        make_dir(dir)?;
        let plots = crate::report::campaign_plots(&totals)
            .map_err(|e| Failure::Internal(format!("drawing the campaign plots failed: {e}")))?;
        for (name, text) in plots {
            save(&dir.join(name), text.as_bytes())?;
        }
    }
    Ok(0)
}

/// A progress bar on a terminal (indicatif hides it in pipes).
fn progress_bar(name: &str, len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} trials, {eta} left",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(name.to_string());
    bar
}

fn merge(shards: &[PathBuf], output: &Path, allow_partial: bool) -> Result<i32, Failure> {
    let texts: Vec<(String, String)> = shards
        .iter()
        .map(|p| read_text(p).map(|t| (p.display().to_string(), t)))
        .collect::<Result<_, _>>()
        .map_err(Failure::BadInput)?;
    let merged = crate::trials::campaign::merge(&texts, allow_partial)
        .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
    save(output, merged.as_bytes())?;
    Ok(0)
}

fn translate(
    formula: Option<String>,
    from: Option<&Path>,
    dot: bool,
    buchi: bool,
    timeout: Option<f64>,
) -> Result<i32, Failure> {
    let (f, name) = match (formula, from) {
        (Some(text), None) => (crate::ltl::parse_named("<formula>", &text)?.formula, text),
        (None, Some(path)) => {
            let p = load(path)?;
            if let Some(t) = p.timed.first() {
                return Err(Failure::BadInput(format!(
                    "error: {}: the task's timed conjunct `{t}` has no automaton; translate reads untimed LTL",
                    path.display()
                )));
            }
            (p.formula.clone(), p.formula.to_string())
        }
        _ => {
            return Err(Failure::BadInput(
                "error: give either a FORMULA or --from FILE".into(),
            ))
        }
    };
    let limits = crate::automaton::TranslateLimits {
        deadline: decide_options(&Limits {
            timeout,
            max_cells: usize::MAX,
        })?
        .deadline,
        max_states: None,
    };
    let mut a = match crate::automaton::translate_limited(&f, &limits) {
        Ok(a) => a,
        Err(e) => {
            say(&format!("UNKNOWN\n{e}\n"));
            return Ok(Verdict::Unknown.exit_code());
        }
    };
    if buchi {
        a = degeneralize(&a);
    }
    let mut out = std::io::stdout().lock();
    let written = if dot {
        write_dot(&a, &mut out)
    } else {
        write_hoa(&a, Some(&name), &mut out)
    };
    match written.and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::Internal(e.to_string()))
        }
        _ => Ok(0),
    }
}

fn synth(args: &SynthArgs) -> Result<i32, Failure> {
    let p = load_with_formula(&args.problem)?;
    if let Some(axes) = args.axes {
        crate::report::check_axes(axes, p.dims)
            .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
    }
    let model = match args.model {
        ModelArg::Euler => crate::control::Model::Euler,
        ModelArg::Zoh => crate::control::Model::Zoh,
    };
    if let Some(t) = args.duration {
        if !(t.is_finite() && t > 0.0) {
            return Err(Failure::BadInput(format!(
                "error: --duration must be a positive number of seconds, not {t}"
            )));
        }
    }
    if !(args.clearance.is_finite() && args.clearance >= 0.0) {
        return Err(Failure::BadInput(format!(
            "error: --clearance must be a non-negative distance, not {}",
            args.clearance
        )));
    }
    let defaults = crate::plan::PlanOptions::default();
    let options = crate::synth::SynthOptions {
        decide: decide_options(&args.limits)?,
        plan: crate::plan::PlanOptions {
            margin: defaults.margin.max(args.clearance),
            clearance: defaults.clearance.max(args.clearance),
            ..defaults
        },
        clearance: args.clearance,
        motion: match args.motion {
            MotionArg::Corridor => crate::sim::MotionKind::Corridor,
            MotionArg::Blend => crate::sim::MotionKind::Blend,
            MotionArg::Stop => crate::sim::MotionKind::Stop,
        },
        sim: crate::sim::SimOptions {
            model,
            cycles: args.cycles.max(1),
            duration: args.duration,
            ..Default::default()
        },
        ..Default::default()
    };
    let run = crate::synth::synthesize(&p, &options);
    say(&summary(&run));
    if let Some(path) = &args.output {
        let report = crate::report::run_report(&p, &run, model);
        let text = serde_json::to_string(&report).map_err(|e| Failure::Internal(e.to_string()))?;
        save(path, text.as_bytes())?;
    }
    if let Some(path) = &args.svg {
        let title = args
            .problem
            .file
            .file_name()
            .map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
        let picture = crate::report::picture_on(&p, &run, &title, args.axes)
            .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
        save(path, picture.as_bytes())?;
    }
    Ok(match run.verdict.verdict() {
        // A proven answer without a verified run is a failure of synthesis.
        Verdict::Realizable if !run.verified() => EXIT_INTERNAL,
        verdict => verdict.exit_code(),
    })
}

fn verify(problem: &ProblemArgs, evidence: &Path) -> Result<i32, Failure> {
    let p = load_with_formula(problem)?;
    let text = read_text(evidence).map_err(Failure::BadInput)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        Failure::BadInput(format!(
            "error: {}:{}:{}: invalid JSON: {e}",
            evidence.display(),
            e.line(),
            e.column()
        ))
    })?;
    if value.get("chainsynth").is_some() {
        return verify_run(&p, evidence, &text);
    }
    let cert: crate::certificate::Certificate = serde_json::from_value(value).map_err(|e| {
        Failure::BadInput(format!(
            "error: {}: not a chainsynth certificate or run report: {e}",
            evidence.display()
        ))
    })?;
    Ok(match crate::verify::verify_certificate(&p, &cert) {
        crate::verify::CertificateCheck::Valid => {
            say(&format!(
                "VALID\nthe {} certificate holds\n",
                cert.verdict.word().to_lowercase()
            ));
            0
        }
        crate::verify::CertificateCheck::Invalid(why) => {
            say(&format!("INVALID\n{why}\n"));
            EXIT_INVALID
        }
        crate::verify::CertificateCheck::Unchecked(why) => {
            say(&format!("UNCHECKED\n{why}\n"));
            EXIT_UNCHECKED
        }
    })
}

fn fmt(file: &Path, json: bool) -> Result<i32, Failure> {
    let p = load(file)?;
    if json {
        // The instance format says nothing of formulas: it means the benchmark's.
        if !p.has_benchmark_formula() {
            let goals: Vec<String> = p.regions.iter().map(|r| r.name.clone()).collect();
            let obstacles: Vec<String> = p.obstacles.iter().map(|r| r.name.clone()).collect();
            return Err(Failure::BadInput(format!(
                "error: {}: the formula `{}` cannot be written as a version-0 instance, whose formula is always the benchmark's `{}`",
                file.display(),
                p.task(),
                crate::ltl::surveillance(&goals, &obstacles)
            )));
        }
        say(&spec::to_json(&p));
    } else {
        say(&spec::print(&p));
    }
    Ok(0)
}

/// The trial configuration from `--conf` and the bound options; defaults are
/// the benchmark's mc-small configuration.
fn trial_conf(args: &ConfArgs) -> Result<crate::trials::TrialConf, Failure> {
    let mut conf = match &args.conf {
        Some(path) => {
            let text = read_text(path).map_err(Failure::BadInput)?;
            crate::trials::TrialConf::from_json(&path.display().to_string(), &text)
                .map_err(|e| Failure::BadInput(format!("error: {e}")))?
        }
        None => crate::trials::TrialConf::mc_small(),
    };
    let pair = |v: &Option<Vec<usize>>, into: &mut [usize; 2]| {
        if let Some(v) = v {
            *into = [v[0], v[1]];
        }
    };
    pair(&args.output_dim_bounds, &mut conf.output_dim_bounds);
    pair(
        &args.number_integrators_bounds,
        &mut conf.number_integrators_bounds,
    );
    pair(&args.number_goals_bounds, &mut conf.number_goals_bounds);
    pair(
        &args.number_obstacles_bounds,
        &mut conf.number_obstacles_bounds,
    );
    if let Some(v) = &args.period_bounds {
        conf.period_bounds = [v[0], v[1]];
    }
    if let Some(v) = &args.y {
        conf.y = v.clone();
    }
    if let Some(v) = &args.u {
        conf.u = v.clone();
    }
    if let Some(shapes) = args.shapes {
        conf.shapes = shapes.into();
    }
    conf.validate()
        .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
    Ok(conf)
}

fn parse_shard(text: Option<&str>) -> Result<(u64, u64), Failure> {
    let Some(text) = text else { return Ok((0, 1)) };
    let bad = || {
        Failure::BadInput(format!(
            "error: --shard takes I/N with 0 <= I < N, not `{text}`"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// The sorted *.json instances of `dir`; fewer than the configuration's
/// trials is an error unless `repeat` allows reusing them in turn.
fn load_instances(
    dir: &Path,
    conf: &crate::trials::TrialConf,
    repeat: bool,
) -> Result<Vec<Problem>, Failure> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| Failure::BadInput(format!("error: cannot read {}: {e}", dir.display())))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::BadInput(format!(
            "error: {} holds no *.json instance",
            dir.display()
        )));
    }
    if (files.len() as u64) < conf.number_trials && !repeat {
        return Err(Failure::BadInput(format!(
            "error: {} holds {} instances but the configuration asks for {} trials; add instances, lower number_trials, or pass --repeat-instances",
            dir.display(),
            files.len(),
            conf.number_trials
        )));
    }
    files.iter().map(|f| load(f)).collect()
}

fn with_suffix(path: &Path, name: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let extension = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.{name}{extension}"))
}

/// `--axes I,J`: two axis numbers.
fn parse_axes(text: &str) -> Result<(usize, usize), String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [i, j] => match (i.parse(), j.parse()) {
            (Ok(i), Ok(j)) => Ok((i, j)),
            _ => Err(format!("`{text}`: axes are whole numbers, as in 1,3")),
        },
        _ => Err(format!("`{text}`: give two axes, as in 1,3")),
    }
}

/// The summary `synth` prints.
fn summary(run: &crate::synth::Run) -> String {
    let t = &run.timings;
    let mut out = format!(
        "{}\n{}\ntimings: decide {:.3} ms, plan {:.3} ms, control {:.3} ms, simulate {:.3} ms, verify {:.3} ms\n",
        run.verdict.verdict(),
        run.reason,
        t.decide_ms,
        t.plan_ms,
        t.control_ms,
        t.simulate_ms,
        t.verify_ms
    );
    if let Some(p) = &run.polyline {
        out.push_str(&format!(
            "plan: {} waypoints ({} in the prefix, {} in the cycle), {} certified segments{}\n",
            p.prefix.len() + p.cycle.len(),
            p.prefix.len(),
            p.cycle.len(),
            p.certificates.len(),
            if p.optimized {
                ", placed by the SOCP"
            } else if p
                .certificates
                .iter()
                .any(|c| matches!(c, SegmentCertificate::ExactInPlane))
            {
                ", at cell centres, checked in exact arithmetic"
            } else {
                ", at cell centres (the SOCP did not solve)"
            }
        ));
    }
    if let Some(g) = &run.gain {
        out.push_str(&format!(
            "control: LQR residual {:.1e}, closed-loop spectral radius {:.6}\n",
            g.residual, g.spectral_radius
        ));
    }
    if let Some(m) = run.motion {
        out.push_str(&match run.hold_steps {
            // A timed task's run starts once it is ready (and proven).
            0 => format!("motion: {}, from the first row\n", m.describe()),
            held => format!(
                "motion: {}, after {:.3} s held at rest while planning\n",
                m.describe(),
                held as f64 * run.dt
            ),
        });
    }
    if let Some(c) = &run.check {
        out.push_str(&check_summary(c));
    }
    if let Some(f) = &run.failure {
        out.push_str(&format!("failure: {f}\n"));
    }
    out
}

/// The lines of the summary that report the independent check of a run.
fn check_summary(c: &crate::verify::TrajectoryCheck) -> String {
    let mut out = String::new();
    match (c.all_visited_at.first(), c.cycle_time) {
        (Some(first), Some((lo, hi))) => out.push_str(&format!(
            "cycle time: first {first:.2} s, min {lo:.2} s, max {hi:.2} s\n"
        )),
        _ => out.push_str("cycle time: no region to visit\n"),
    }
    if let Some(clearance) = c.clearance {
        out.push_str(&format!(
            "clearance: at least {clearance:.4} from every obstacle\n"
        ));
    }
    for d in &c.deadlines {
        out.push_str(&format!(
            "deadline: {} {}\n",
            d.constraint,
            match (d.holds, d.met_at) {
                (true, Some(t)) => format!("met at {t:.2} s"),
                (true, None) => "holds throughout".to_string(),
                (false, _) => format!("MISSED: {}", d.why.as_deref().unwrap_or("not met")),
            }
        ));
    }
    if !c.deadlines.is_empty() && !c.first_visits.is_empty() {
        let visits: Vec<String> = c
            .first_visits
            .iter()
            .map(|(name, t)| format!("{name} {t:.2} s"))
            .collect();
        out.push_str(&format!("first visits: {}\n", visits.join(", ")));
    }
    let deadlines_met = c.deadlines.iter().all(|d| d.holds);
    out.push_str(&format!(
        "verification: {} ({} violations, formula {}{})\n",
        match (c.passed() && deadlines_met, c.formula_holds, c.periodic) {
            (true, Some(true), true) => "passed",
            (true, _, _) => "incomplete",
            (false, _, _) => "FAILED",
        },
        c.violations.len(),
        match c.formula_holds {
            Some(true) => "holds",
            Some(false) => "does not hold",
            None => "not evaluated",
        },
        match (c.deadlines.is_empty(), deadlines_met) {
            (true, _) => "",
            (false, true) => ", every deadline met",
            (false, false) => ", a deadline missed",
        }
    ));
    out
}

/// `verify FILE RUN.json`: re-checks a run report.
fn verify_run(p: &Problem, path: &Path, text: &str) -> Result<i32, Failure> {
    let report: crate::record::RunReport = serde_json::from_str(text).map_err(|e| {
        Failure::BadInput(format!(
            "error: {}:{}:{}: not a run report in dynamaestro's layout: {e}",
            path.display(),
            e.line(),
            e.column()
        ))
    })?;
    let check = crate::verify::verify_run_report(p, &report).map_err(|e| {
        let (line, column) = row_position(text, e.row);
        Failure::BadInput(format!("error: {}:{line}:{column}: {e}", path.display()))
    })?;
    Ok(match check {
        crate::verify::RunCheck::Valid(check) => {
            let cycles = report.chainsynth.cycle_starts.map_or(0, |c| c.len());
            say(&format!(
                "VALID\n{} samples: no violation; the formula holds on the last of {} complete cycles{}\n",
                report.record.trajectory.map_or(0, |t| t.len() + 1),
                cycles.saturating_sub(1),
                check
                    .all_visited_at
                    .first()
                    .map_or(String::new(), |t| format!("; every goal visited by {t:.2} s"))
            ));
            0
        }
        crate::verify::RunCheck::Invalid(why) => {
            say(&format!("INVALID\n{}\n", why.join("\n")));
            EXIT_INVALID
        }
    })
}

/// Line and column of row `k` of the `trajectory` array in a run report's
/// text (1:1 when it cannot be found).
fn row_position(text: &str, k: usize) -> (usize, usize) {
    let Some(key) = text.find("\"trajectory\"") else {
        return (1, 1);
    };
    let Some(open) = text[key..].find('[').map(|i| key + i) else {
        return (1, 1);
    };
    let (mut depth, mut row) = (0usize, 0usize);
    for (i, c) in text[open..].char_indices() {
        match c {
            '[' => {
                depth += 1;
                if depth == 2 {
                    if row == k {
                        return crate::syntax::line_column(text, open + i);
                    }
                    row += 1;
                }
            }
            ']' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            _ => {}
        }
    }
    (1, 1)
}

/// Writes to standard output; a closed pipe (as with `| head`) is not an error.
fn say(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

fn decide_options(limits: &Limits) -> Result<DecideOptions, Failure> {
    let deadline = match limits.timeout {
        Some(t) if t.is_finite() && t >= 0.0 => Some(Instant::now() + Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(Failure::BadInput(format!(
                "error: --timeout must be a non-negative number of seconds, not {t}"
            )))
        }
        None => None,
    };
    Ok(DecideOptions {
        max_cells: limits.max_cells,
        deadline,
    })
}
