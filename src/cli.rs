//! The command line: argument parsing, reading files, rendering answers and
//! diagnostics, exit statuses. It calls the library and computes nothing.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};

use crate::automaton::{degeneralize, write_dot, write_hoa};
use crate::product::{self, DecideOptions, Realizability};
use crate::spec::{self, Problem};
use crate::syntax::SpecErrors;

/// Exit status of a realizable answer (reactive synthesis competition convention).
pub const EXIT_REALIZABLE: i32 = 10;
/// Exit status of an unrealizable answer.
pub const EXIT_UNREALIZABLE: i32 = 20;
/// Exit status of an unknown answer.
pub const EXIT_UNKNOWN: i32 = 30;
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
    Synth {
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
        /// Stepping model of the simulation and the report's rows.
        #[arg(long, value_enum, default_value = "euler")]
        model: ModelArg,
        /// Complete cycles to simulate.
        #[arg(long, default_value_t = 2)]
        cycles: usize,
        /// Simulated seconds instead of a number of cycles.
        #[arg(long, value_name = "SECONDS")]
        duration: Option<f64>,
    },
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
    Trials {
        /// A trial configuration (benchmark JSON).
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
    },
    /// Join shard data files of one campaign into one data file.
    Merge {
        /// Shard data files.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged data file.
        #[arg(short, long, value_name = "DATA.json")]
        output: PathBuf,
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

/// Writes a file atomically: a temporary file beside it, then a rename.
pub fn write_atomically(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&temporary, contents)?;
    std::fs::rename(&temporary, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&temporary);
    })
}

/// Writes an output file atomically; a failure is bad input naming the file.
fn save(path: &Path, contents: &[u8]) -> Result<(), Failure> {
    write_atomically(path, contents)
        .map_err(|e| Failure::BadInput(format!("error: cannot write {}: {e}", path.display())))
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
        } => {
            let p = load_with_formula(&problem)?;
            let options = decide_options(&limits)?;
            let started = Instant::now();
            let (verdict, stats) = product::decide(&p, &options);
            let elapsed = started.elapsed();
            let reason = product::reason(&verdict, &p);
            let (word, code) = match &verdict {
                Realizability::Realizable(_) => ("REALIZABLE", EXIT_REALIZABLE),
                Realizability::Unrealizable(_) => ("UNREALIZABLE", EXIT_UNREALIZABLE),
                Realizability::Unknown(_) => ("UNKNOWN", EXIT_UNKNOWN),
            };
            if json {
                let value = serde_json::json!({
                    "verdict": word,
                    "reason": reason,
                    "formula": p.formula.to_string(),
                    "stats": stats,
                    "seconds": elapsed.as_secs_f64(),
                });
                say(&format!("{value}\n"));
            } else {
                say(&format!("{word}\n{reason}\n"));
            }
            if let Some(path) = certificate {
                let cert = crate::certificate::Certificate::new(&p, &verdict);
                let text = serde_json::to_string_pretty(&cert)
                    .map_err(|e| Failure::Internal(e.to_string()))?;
                save(&path, text.as_bytes())?;
            }
            Ok(code)
        }
        Command::Gen {
            conf,
            seed,
            count,
            out,
        } => {
            let conf = trial_conf(&conf)?;
            match out {
                None => say(&spec::to_json(&crate::trials::generate(&conf, seed, 0))),
                Some(dir) => {
                    make_dir(&dir)?;
                    for k in 0..count {
                        let p = crate::trials::generate(&conf, seed, k);
                        let path = dir.join(format!("{k:03}.json"));
                        save(&path, spec::to_json(&p).as_bytes())?;
                    }
                }
            }
            Ok(0)
        }
        Command::Trials {
            conf,
            output,
            seed,
            instances,
            controller,
            compare,
            jobs,
            shard,
            svg,
        } => {
            let text = read_text(&conf).map_err(Failure::BadInput)?;
            let parsed: crate::trials::TrialConf = serde_json::from_str(&text).map_err(|e| {
                Failure::BadInput(format!(
                    "error: {}:{}:{}: not a trial configuration: {e}",
                    conf.display(),
                    e.line(),
                    e.column()
                ))
            })?;
            parsed
                .validate()
                .map_err(|e| Failure::BadInput(format!("error: {}: {e}", conf.display())))?;
            let shard = parse_shard(shard.as_deref())?;
            let problems = match instances {
                Some(dir) => Some(load_instances(&dir)?),
                None => None,
            };
            let mut controllers = vec![crate::trials::Controller::from(controller)];
            if let Some(c) = compare {
                controllers.push(c.into());
            }
            let campaign = crate::trials::campaign::Campaign {
                conf: parsed,
                seed,
                problems,
                shard,
                jobs: jobs.max(1),
            };
            let mut totals = Vec::new();
            for (k, c) in controllers.iter().enumerate() {
                let results = campaign.run(*c).map_err(Failure::Internal)?;
                let path = if k == 0 {
                    output.clone()
                } else {
                    with_suffix(&output, c.name())
                };
                let data = campaign.data_file(&results);
                save(&path, data.as_bytes())?;
                let summaries: Vec<_> = results.into_iter().map(|r| r.summary).collect();
                say(&crate::trials::campaign::summary_table(
                    c.name(),
                    &summaries,
                ));
                totals.push((c.name(), summaries));
            }
            if let Some(dir) = svg {
                make_dir(&dir)?;
                for (name, text) in crate::report::campaign_plots(&totals) {
                    let path = dir.join(name);
                    save(&path, text.as_bytes())?;
                }
            }
            Ok(0)
        }
        Command::Merge { shards, output } => {
            let texts: Vec<(String, String)> = shards
                .iter()
                .map(|p| read_text(p).map(|t| (p.display().to_string(), t)))
                .collect::<Result<_, _>>()
                .map_err(Failure::BadInput)?;
            let merged = crate::trials::campaign::merge(&texts)
                .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
            save(&output, merged.as_bytes())?;
            Ok(0)
        }
        Command::Translate {
            formula,
            from,
            hoa: _,
            dot,
            buchi,
            timeout,
        } => {
            let (f, name) = match (formula, from) {
                (Some(text), None) => (crate::ltl::parse_named("<formula>", &text)?.formula, text),
                (None, Some(path)) => {
                    let p = load(&path)?;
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
                    return Ok(EXIT_UNKNOWN);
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
                    return Err(Failure::Internal(e.to_string()))
                }
                _ => {}
            }
            Ok(0)
        }
        Command::Synth {
            problem,
            limits,
            output,
            svg,
            model,
            cycles,
            duration,
        } => {
            let p = load_with_formula(&problem)?;
            let model = match model {
                ModelArg::Euler => crate::control::Model::Euler,
                ModelArg::Zoh => crate::control::Model::Zoh,
            };
            if let Some(t) = duration {
                if !(t.is_finite() && t > 0.0) {
                    return Err(Failure::BadInput(format!(
                        "error: --duration must be a positive number of seconds, not {t}"
                    )));
                }
            }
            let options = crate::synth::SynthOptions {
                decide: decide_options(&limits)?,
                sim: crate::sim::SimOptions {
                    model,
                    cycles: cycles.max(1),
                    duration,
                    ..Default::default()
                },
                ..Default::default()
            };
            let run = crate::synth::synthesize(&p, &options);
            say(&summary(&run));
            if let Some(path) = output {
                let report = crate::report::run_report(&p, &run, model);
                save(&path, report.to_string().as_bytes())?;
            }
            if let Some(path) = svg {
                save(&path, crate::report::picture(&p, &run).as_bytes())?;
            }
            Ok(match (&run.verdict, &run.failure) {
                (Realizability::Realizable(_), Some(_)) => EXIT_INTERNAL,
                (Realizability::Realizable(_), None) => EXIT_REALIZABLE,
                (Realizability::Unrealizable(_), _) => EXIT_UNREALIZABLE,
                (Realizability::Unknown(_), _) => EXIT_UNKNOWN,
            })
        }
        Command::Verify { problem, evidence } => {
            let p = load_with_formula(&problem)?;
            let text = read_text(&evidence).map_err(Failure::BadInput)?;
            let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
                Failure::BadInput(format!(
                    "error: {}:{}:{}: invalid JSON: {e}",
                    evidence.display(),
                    e.line(),
                    e.column()
                ))
            })?;
            if value.get("trajectory").is_some() {
                return verify_run(&p, &evidence, value);
            }
            let cert: crate::certificate::Certificate =
                serde_json::from_value(value).map_err(|e| {
                    Failure::BadInput(format!(
                        "error: {}: not a chainsynth certificate or run report: {e}",
                        evidence.display()
                    ))
                })?;
            Ok(match crate::verify::verify_certificate(&p, &cert) {
                crate::verify::CertificateCheck::Valid => {
                    say(&format!(
                        "VALID\nthe {} certificate holds\n",
                        cert.verdict.to_lowercase()
                    ));
                    0
                }
                crate::verify::CertificateCheck::Invalid(why) => {
                    say(&format!("INVALID\n{why}\n"));
                    EXIT_UNREALIZABLE
                }
                crate::verify::CertificateCheck::Unchecked(why) => {
                    say(&format!("UNCHECKED\n{why}\n"));
                    EXIT_UNKNOWN
                }
            })
        }
        Command::Fmt { file, json } => {
            let p = load(&file)?;
            say(&if json {
                spec::to_json(&p)
            } else {
                spec::print(&p)
            });
            Ok(0)
        }
    }
}

/// The trial configuration from `--conf` and the bound options; defaults are
/// the benchmark's mc-small configuration.
fn trial_conf(args: &ConfArgs) -> Result<crate::trials::TrialConf, Failure> {
    let mut conf = match &args.conf {
        Some(path) => {
            let text = read_text(path).map_err(Failure::BadInput)?;
            serde_json::from_str(&text).map_err(|e| {
                Failure::BadInput(format!(
                    "error: {}:{}:{}: not a trial configuration: {e}",
                    path.display(),
                    e.line(),
                    e.column()
                ))
            })?
        }
        None => crate::trials::TrialConf {
            output_dim_bounds: [1, 3],
            number_integrators_bounds: [1, 3],
            number_goals_bounds: [1, 10],
            number_obstacles_bounds: [0, 4],
            period_bounds: [0.01, 0.05],
            y: vec![10.0],
            u: vec![1.0],
            duration_bounds: [30.0, 60.0],
            number_trials: 1,
        },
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
    conf.validate()
        .map_err(|e| Failure::BadInput(format!("error: {e}")))?;
    Ok(conf)
}

fn parse_shard(text: Option<&str>) -> Result<(usize, usize), Failure> {
    let Some(text) = text else { return Ok((0, 1)) };
    let bad = || {
        Failure::BadInput(format!(
            "error: --shard takes I/N with 0 <= I < N, not `{text}`"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

fn load_instances(dir: &Path) -> Result<Vec<Problem>, Failure> {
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

/// The summary `synth` prints.
fn summary(run: &crate::synth::Run) -> String {
    let t = &run.timings;
    let mut out = format!(
        "{}\n{}\ntimings: decide {:.3} ms, plan {:.3} ms, control {:.3} ms, simulate {:.3} ms, verify {:.3} ms\n",
        crate::report::verdict_word(&run.verdict),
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
    if let Some(c) = &run.check {
        match (c.all_visited_at.first(), c.cycle_time) {
            (Some(first), Some((lo, hi))) => out.push_str(&format!(
                "cycle time: first {first:.2} s, min {lo:.2} s, max {hi:.2} s\n"
            )),
            _ => out.push_str("cycle time: no region to visit\n"),
        }
        out.push_str(&format!(
            "verification: {} ({} violations, formula {})\n",
            if c.passed() { "passed" } else { "FAILED" },
            c.violations.len(),
            match c.formula_holds {
                Some(true) => "holds",
                Some(false) => "does not hold",
                None => "not evaluated",
            }
        ));
    }
    if let Some(f) = &run.failure {
        out.push_str(&format!("failure: {f}\n"));
    }
    out
}

/// `verify FILE RUN.json`: re-checks the trajectory of a run report.
fn verify_run(p: &Problem, path: &Path, value: serde_json::Value) -> Result<i32, Failure> {
    let bad = |m: String| Failure::BadInput(format!("error: {}: {m}", path.display()));
    let file: crate::report::RunFile =
        serde_json::from_value(value).map_err(|e| bad(format!("not a run report: {e}")))?;
    if file.chainsynth.formula != p.formula.to_string() {
        return Err(bad(format!(
            "the run is for `{}`, not `{}`",
            file.chainsynth.formula, p.formula
        )));
    }
    if !(file.chainsynth.dt.is_finite() && file.chainsynth.dt > 0.0) {
        return Err(bad("dt must be a positive number".into()));
    }
    let (states, inputs) =
        crate::report::split_rows(&file.trajectory, p.dims, p.order).map_err(bad)?;
    let stepping = match file.chainsynth.model {
        crate::control::Model::Euler => crate::verify::Stepping::Euler,
        crate::control::Model::Zoh => crate::verify::Stepping::Zoh,
    };
    let cycles = file.chainsynth.cycle_starts.unwrap_or_default();
    let check = crate::verify::verify_trajectory(
        p,
        &states,
        &inputs,
        file.chainsynth.dt,
        stepping,
        &cycles,
    );
    let mut out = String::from(if check.passed() {
        "VALID\n"
    } else {
        "INVALID\n"
    });
    for v in check.violations.iter().take(10) {
        out.push_str(&format!("sample {}: {}\n", v.sample, v.what));
    }
    if check.violations.len() > 10 {
        out.push_str(&format!(
            "... and {} more violations\n",
            check.violations.len() - 10
        ));
    }
    if check.formula_holds == Some(false) {
        out.push_str("the formula does not hold on the run's word\n");
    }
    if check.passed() {
        out.push_str(&format!(
            "{} samples: no violation; formula {}\n",
            states.len(),
            if check.formula_holds == Some(true) {
                "holds"
            } else {
                "not evaluated (no complete cycle)"
            }
        ));
    }
    say(&out);
    Ok(if check.passed() { 0 } else { EXIT_UNREALIZABLE })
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
