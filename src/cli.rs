//! The command line: argument parsing, reading files, rendering answers and
//! diagnostics, exit statuses. It calls the library and computes nothing.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};

use crate::automaton::{degeneralize, translate, write_dot, write_hoa};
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

#[derive(Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    /// The benchmark's forward Euler stepping.
    Euler,
    /// The exact zero-order hold.
    Zoh,
}

/// Runs the command line and returns the exit status.
pub fn main() -> i32 {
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
                write_atomically(&path, text.as_bytes()).map_err(|e| {
                    Failure::BadInput(format!("error: cannot write {}: {e}", path.display()))
                })?;
            }
            Ok(code)
        }
        Command::Translate {
            formula,
            from,
            hoa: _,
            dot,
            buchi,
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
            let mut a = translate(&f);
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
                write_atomically(&path, report.to_string().as_bytes()).map_err(|e| {
                    Failure::BadInput(format!("error: cannot write {}: {e}", path.display()))
                })?;
            }
            if let Some(path) = svg {
                write_atomically(&path, crate::report::picture(&p, &run).as_bytes()).map_err(
                    |e| Failure::BadInput(format!("error: cannot write {}: {e}", path.display())),
                )?;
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
