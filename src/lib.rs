//! chainsynth: exact realizability checking and verified synthesis for chains
//! of integrators under LTL specifications (the "Scaling chains of
//! integrators" domain of the ICRA 2016 Formal Methods for Robotics Challenge).
//!
//! ```
//! use chainsynth::product::{decide, DecideOptions, Realizability};
//!
//! let problem = chainsynth::spec::parse("example.spec", "
//!     system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
//!     workspace box [-10, 10]^2
//!     region goal = box [4, 6]^2
//!     obstacle wall = box [1, 2] x [-10, 8]
//!     init [0, 0]
//!     spec G F goal & G !wall").unwrap();
//! let (answer, _) = decide(&problem, &DecideOptions::default());
//! assert!(matches!(answer, Realizability::Realizable(_)));
//! ```
//!
//! # Semantics
//!
//! The state is `x[i * d + j]`, the i-th derivative of output coordinate j.
//! Regions are closed boxes or polytopes; the label of a point is the set of
//! regions that contain it, and the word of a continuous trajectory is its
//! sequence of labels with stuttering removed, so touching a boundary for an
//! instant is a visit and the next operator `X` is rejected. `G (y in Y)` and
//! `G !(any obstacle)` are always conjoined. Automata are transition-based
//! generalized Büchi (`automaton`); a state-based Büchi automaton is produced
//! on request. Answers are exact for box worlds whose start is at rest with 0
//! inside the input set; elsewhere only proven answers are given, and UNKNOWN
//! otherwise.

#![warn(missing_docs)]

pub mod abstraction;
pub mod automaton;
pub mod certificate;
pub mod cli;
pub mod control;
pub mod exact;
pub mod geometry;
pub mod io;
pub mod limits;
pub mod ltl;
pub mod plan;
pub mod product;
pub mod record;
pub mod report;
pub(crate) mod scc;
pub mod sim;
pub(crate) mod sparse;
pub mod spec;
pub mod syntax;
pub mod synth;
pub mod trials;
pub mod verify;
