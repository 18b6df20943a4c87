//! The evidence file of `check --certificate`: the answer with its witness or
//! refutation, and the formula it is for; read back by `verify`.

use serde::{Deserialize, Serialize};

use crate::product::{Realizability, Refutation, Verdict, Witness};
use crate::spec::Problem;

/// The version of the certificate format.
pub const CERTIFICATE_VERSION: u32 = 1;

/// A decided answer with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Format version ([`CERTIFICATE_VERSION`]).
    pub version: u32,
    /// The answer.
    pub verdict: Verdict,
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
        let (witness, refutation) = match verdict {
            Realizability::Realizable(w) => (Some(w.clone()), None),
            Realizability::Unrealizable(r) => (None, Some(r.clone())),
            Realizability::Unknown(_) => (None, None),
        };
        Certificate {
            version: CERTIFICATE_VERSION,
            verdict: verdict.verdict(),
            formula: problem.formula.to_string(),
            witness,
            refutation,
        }
    }
}
