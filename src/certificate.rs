//! The evidence file of `check --certificate`: the answer with its witness or
//! refutation, and the formula it is for; read back by `verify`.

use serde::{Deserialize, Serialize};

use crate::product::{Realizability, Refutation, Witness};
use crate::spec::Problem;

/// A decided answer with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Format version (1).
    pub version: u32,
    /// `REALIZABLE`, `UNREALIZABLE` or `UNKNOWN`.
    pub verdict: String,
    /// The formula decided, in Spot syntax.
    pub formula: String,
    /// The lasso of cells, for a realizable answer.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub witness: Option<Witness>,
    /// The refutation, for an unrealizable answer.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub refutation: Option<Refutation>,
}

impl Certificate {
    /// The certificate of an answer about `problem`.
    pub fn new(problem: &Problem, verdict: &Realizability) -> Certificate {
        let (word, witness, refutation) = match verdict {
            Realizability::Realizable(w) => ("REALIZABLE", Some(w.clone()), None),
            Realizability::Unrealizable(r) => ("UNREALIZABLE", None, Some(r.clone())),
            Realizability::Unknown(_) => ("UNKNOWN", None, None),
        };
        Certificate {
            version: 1,
            verdict: word.to_string(),
            formula: problem.formula.to_string(),
            witness,
            refutation,
        }
    }
}
