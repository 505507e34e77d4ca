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

use super::linkage::{effector_ray, iterate, Aim};
use super::{LimbOutcome, LimbProblem};
use crate::limits::JointLimit;
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};

/// Damping factor, as a fraction of the chain's length.
const DAMPING: f64 = 0.1;
/// The largest residual one step aims to remove, as a fraction of the chain's length.
const MAX_STEP: f64 = 0.2;

/// Damped-least-squares IK of the problem's chain onto the effector's ray.
pub fn pose_limb_jacobian(problem: &LimbProblem<'_>) -> LimbOutcome {
    solve_to(problem, Aim::Ray(effector_ray(problem)))
}

/// One column of the Jacobian: a turn of `joint` about the world `axis`.
struct Column {
    joint: usize,
    axis: Vector3<f64>,
    /// The residual's derivative along the turn's angle.
    d_residual: Vector3<f64>,
}

/// Damped least squares toward `aim`; success is still judged against the effector's ray.
pub(crate) fn solve_to(problem: &LimbProblem<'_>, aim: Aim) -> LimbOutcome {
    let length = problem.chain.length(problem.skeleton);
    let lambda2 = (DAMPING * length).powi(2);
    let max_step = MAX_STEP * length;
    let objective = move |e: &Point3<f64>| aim.residual(e).norm_squared();
    let mut columns: Vec<Column> = Vec::new();
    iterate(problem, objective, |l| {
        let e = l.effector();
        columns.clear();
        for k in 0..l.len() {
            let lever = e - l.p[k];
            let mut push = |axis: Vector3<f64>| {
                columns.push(Column {
                    joint: k,
                    axis,
                    d_residual: aim.along(axis.cross(&lever)),
                })
            };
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
                acc + c.d_residual * c.d_residual.transpose()
            });
        let Some(y) = jjt.lu().solve(&(-r)) else {
            return;
        };
        let mut turns = vec![Vector3::zeros(); l.len()];
        for c in &columns {
            turns[c.joint] += c.axis * c.d_residual.dot(&y);
        }
        // Every joint turns from the same configuration: `turn` reads the parents'
        // world rotations, which only `forward_from` updates.
        for (k, t) in turns.iter().enumerate() {
            l.turn(k, &UnitQuaternion::from_scaled_axis(*t));
        }
        l.forward_from(0);
    })
}
