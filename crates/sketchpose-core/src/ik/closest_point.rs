//! The closest-point method of Chaudhuri, Kalra & Banerjee (2004): the ray's point nearest
//! the effector at the start becomes a fixed point target, reached with ordinary point IK
//! (CCD, or damped least squares for the Jacobian variant). Success is judged against the
//! ray, like every other method. One iteration is one iteration of the point IK.

use super::ccd::ccd_to;
use super::chain::{Chain, Goal};
use super::jacobian::solve_to;
use super::linkage::{effector_ray, Aim, Linkage};
use super::posechain::LimbOutcome;
use super::SolverOptions;
use crate::camera::Camera;
use crate::skeleton::{Pose, Skeleton};
use nalgebra::Point3;

/// The ray's point nearest the effector in `start`.
fn closest_point(
    skeleton: &Skeleton,
    start: &Pose,
    chain: &Chain,
    goals: &[Goal],
    camera: &Camera,
) -> Point3<f64> {
    let effector = Linkage::new(skeleton, start, chain).effector();
    effector_ray(chain, goals, camera).closest_point(&effector)
}

/// Closest point, then CCD to it.
pub fn pose_limb_closest_point(
    skeleton: &Skeleton,
    start: &Pose,
    chain: &Chain,
    goals: &[Goal],
    camera: &Camera,
    options: &SolverOptions,
) -> LimbOutcome {
    let target = closest_point(skeleton, start, chain, goals, camera);
    ccd_to(
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
        Aim::Point(target),
    )
}

/// Closest point, then damped least squares to it.
pub fn pose_limb_closest_point_jacobian(
    skeleton: &Skeleton,
    start: &Pose,
    chain: &Chain,
    goals: &[Goal],
    camera: &Camera,
    options: &SolverOptions,
) -> LimbOutcome {
    let target = closest_point(skeleton, start, chain, goals, camera);
    solve_to(
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
        Aim::Point(target),
    )
}
