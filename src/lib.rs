//! chainsynth: exact realizability checking and verified synthesis for chains
//! of integrators under LTL specifications (the "Scaling chains of
//! integrators" domain of the ICRA 2016 Formal Methods for Robotics Challenge).

#![warn(missing_docs)]

pub mod abstraction;
pub mod automaton;
pub mod certificate;
pub mod cli;
pub mod geometry;
pub mod ltl;
pub mod product;
pub mod scc;
pub mod spec;
pub mod syntax;
