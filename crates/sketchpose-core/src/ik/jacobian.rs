//! The paper's "blind" Jacobian IK (§4, §5): damped least squares (Buss & Kim 2005) on
//! the effector's residual, inside the joint limits.
//!
//! Columns: three per ball or free joint (turns about the world axes through the joint),
//! one per hinge (its world axis), none for a fixed joint. The residual is the effector's
//! offset from the ray (its component perpendicular to the ray; the ray itself is the
//! goal) or, for the closest-point variant, from a point. One iteration is one step
//! `dtheta = J^T (J J^T + lambda^2 I)^-1 (-r)` with `lambda = DAMPING * L` (L the chain's
//! rest length) and `r` clamped to `MAX_STEP * L`, applied to every joint from the same
//! configuration and projected onto the limits.

use super::chain::{Chain, Goal};
use super::linkage::{effector_ray, iterate, Aim, Linkage};
use super::posechain::LimbOutcome;
use super::SolverOptions;
use crate::camera::Camera;
use crate::limits::JointLimit;
use crate::skeleton::{Pose, Skeleton};
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};

/// Damping factor, as a fraction of the chain's length.
const DAMPING: f64 = 0.1;
/// The largest residual one step aims to remove, as a fraction of the chain's length.
const MAX_STEP: f64 = 0.2;

/// Damped-least-squares IK of `chain` onto the effector's ray.
pub fn pose_limb_jacobian(
    skeleton: &Skeleton,
    start: &Pose,
    chain: &Chain,
    goals: &[Goal],
    camera: &Camera,
    options: &SolverOptions,
) -> LimbOutcome {
    let ray = effector_ray(chain, goals, camera);
    solve_to(
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
        Aim::Ray(ray),
    )
}

/// Damped least squares toward `aim`; success is still judged against the effector's ray.
pub(crate) fn solve_to(
    skeleton: &Skeleton,
    start: &Pose,
    chain: &Chain,
    goals: &[Goal],
    camera: &Camera,
    options: &SolverOptions,
    aim: Aim,
) -> LimbOutcome {
    let ray = effector_ray(chain, goals, camera);
    let length = chain.length(skeleton);
    let lambda2 = (DAMPING * length).powi(2);
    let max_step = MAX_STEP * length;
    let linkage = Linkage::new(skeleton, start, chain);
    let objective = move |e: &Point3<f64>| aim.residual(e).norm_squared();
    let mut columns: Vec<(usize, Vector3<f64>, Vector3<f64>)> = Vec::new();
    iterate(
        linkage,
        skeleton,
        chain,
        goals,
        camera,
        &ray,
        options,
        objective,
        |l| {
            let e = l.effector();
            // (joint, world axis, d residual / d angle)
            columns.clear();
            for k in 0..l.len() {
                let lever = e - l.p[k];
                let mut push =
                    |axis: Vector3<f64>| columns.push((k, axis, aim.along(axis.cross(&lever))));
                match l.limits[k] {
                    JointLimit::Fixed => {}
                    JointLimit::Hinge(h) => push(l.hinge_axis(k, &h.axis).into_inner()),
                    JointLimit::Free | JointLimit::Ball(_) => {
                        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
                            push(axis);
                        }
                    }
                }
            }
            let mut r = aim.residual(&e);
            if r.norm() > max_step {
                r *= max_step / r.norm();
            }
            let jjt = columns
                .iter()
                .fold(Matrix3::identity() * lambda2, |acc, c| {
                    acc + c.2 * c.2.transpose()
                });
            let Some(y) = jjt.lu().solve(&(-r)) else {
                return;
            };
            let mut turns = vec![Vector3::zeros(); l.len()];
            for (k, axis, d) in &columns {
                turns[*k] += axis * d.dot(&y);
            }
            // Every joint turns from the same configuration: `turn` reads the parents'
            // world rotations, which only `forward_from` updates.
            for (k, t) in turns.iter().enumerate() {
                l.turn(k, &UnitQuaternion::from_scaled_axis(*t));
            }
            l.forward_from(0);
        },
    )
}
