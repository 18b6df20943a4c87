//! Independent checks: of `check` certificates and of run reports. Nothing
//! here calls the code whose results it checks; labels, freedom, adjacency and
//! cover tests are re-derived from the regions with plain arithmetic.

mod certificate;
mod grid;
mod plane;
mod run;
mod tableau;
mod timed;
mod trajectory;

pub use certificate::{verify_certificate, CertificateCheck};
pub use run::{verify_run_report, RunCheck};
pub use tableau::exists_accepting_run;
pub use timed::DeadlineCheck;
pub use trajectory::{verify_trajectory, Stepping, TrajectoryCheck, Violation};
