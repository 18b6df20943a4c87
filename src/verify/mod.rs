//! Independent checks: of `check` certificates and of run reports. Nothing
//! here calls the code whose results it checks; labels, freedom, adjacency and
//! cover tests are re-derived from the regions with plain arithmetic.

mod certificate;
mod cover;
mod grid;
mod plane;
mod run;
mod tableau;
mod timed;
mod trajectory;

pub use certificate::{verify_certificate, CertificateCheck};
pub use run::{verify_run_report, RunCheck};

/// Whether some path satisfies the formula in a world of convex polygons in
/// the plane, decided by verify's own brute force on the whole arrangement
/// of the polygons' lines; `None` outside the plane or beyond its size limit.
/// The re-check of plane refutations, and an oracle for tests.
pub fn plane_realizable(problem: &crate::spec::Problem) -> Option<bool> {
    plane::realizable(problem)
}
pub use tableau::exists_accepting_run;
pub use timed::DeadlineCheck;
pub use trajectory::{verify_trajectory, Stepping, TrajectoryCheck, Violation};
