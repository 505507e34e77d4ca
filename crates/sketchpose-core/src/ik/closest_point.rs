//! The closest-point method of Chaudhuri, Kalra & Banerjee (2004): the ray's point nearest
//! the effector at the start becomes a fixed point target, reached with ordinary point IK
//! (CCD, or damped least squares for the Jacobian variant). Success is judged against the
//! ray, like every other method. One iteration is one iteration of the point IK.

use super::ccd::ccd_to;
use super::jacobian::solve_to;
use super::linkage::{effector_ray, start_effector, Aim};
use super::{LimbOutcome, LimbProblem};

/// The ray's point nearest the effector in the start pose.
fn closest_point(problem: &LimbProblem<'_>) -> Aim {
    Aim::Point(effector_ray(problem).closest_point(&start_effector(problem)))
}

/// Closest point, then CCD to it.
pub fn pose_limb_closest_point(problem: &LimbProblem<'_>) -> LimbOutcome {
    ccd_to(problem, closest_point(problem))
}

/// Closest point, then damped least squares to it.
pub fn pose_limb_closest_point_jacobian(problem: &LimbProblem<'_>) -> LimbOutcome {
    solve_to(problem, closest_point(problem))
}
