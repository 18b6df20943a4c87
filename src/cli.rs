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
    /// Check a certificate written by `check --certificate` against its problem.
    Verify {
        #[command(flatten)]
        problem: ProblemArgs,
        /// The certificate.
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
        Command::Verify { problem, evidence } => {
            let p = load_with_formula(&problem)?;
            let text = read_text(&evidence).map_err(Failure::BadInput)?;
            let cert: crate::certificate::Certificate =
                serde_json::from_str(&text).map_err(|e| {
                    Failure::BadInput(format!(
                        "error: {}:{}:{}: not a chainsynth certificate: {e}",
                        evidence.display(),
                        e.line(),
                        e.column()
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
