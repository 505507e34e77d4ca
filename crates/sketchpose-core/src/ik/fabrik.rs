//! FABRIK (Aristidou & Lasenby 2011) toward the ray's point nearest the effector at the
//! start (FABRIK reaches points, not lines), with the same joint limits as every method.
//!
//! One iteration is one backward pass (effector placed on the target, joints pulled
//! towards it), one forward pass (root put back) and the fit of the rotations to the new
//! positions: root first, each joint takes the minimal turn that points its bone at its
//! child's new position, projected onto its limits. The fit keeps bone lengths exact and
//! the pose inside the limits, which FABRIK's positions alone would not.

use super::linkage::{effector_ray, iterate, start_effector};
use super::{LimbOutcome, LimbProblem};
use crate::limits::JointLimit;
use crate::math::rotation_between;
use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

/// FABRIK of the problem's chain toward the ray's point nearest its effector at the start.
pub fn pose_limb_fabrik(problem: &LimbProblem<'_>) -> LimbOutcome {
    let target = effector_ray(problem).closest_point(&start_effector(problem));
    let mut q: Vec<Point3<f64>> = Vec::with_capacity(problem.chain.joints.len() + 1);
    iterate(
        problem,
        |e| (e - target).norm_squared(),
        |l| {
            let m = l.len();
            q.clear();
            q.extend_from_slice(&l.p);
            q[m] = target;
            for i in (0..m).rev() {
                q[i] = q[i + 1] + toward(q[i] - q[i + 1], l.p[i] - l.p[i + 1]) * l.bone_length(i);
            }
            q[0] = l.p[0];
            for i in 0..m {
                q[i + 1] = q[i] + toward(q[i + 1] - q[i], l.p[i + 1] - l.p[i]) * l.bone_length(i);
            }
            for k in 0..m {
                let turn = rotation_between(&(l.p[k + 1] - l.p[k]), &(q[k + 1] - l.p[k]));
                l.turn(k, &turn);
                l.forward_from(k);
                // A ball joint's twist about its bone is free in FABRIK's positions: use it
                // to bring the next bone into the plane of its new position, so that a hinge
                // below can bend towards it.
                if k + 2 <= m && !matches!(l.limits[k], JointLimit::Hinge(_) | JointLimit::Fixed) {
                    if let Some(axis) = Unit::try_new(l.p[k + 1] - l.p[k], 1e-12) {
                        let flat = |v: Vector3<f64>| v - axis.into_inner() * axis.dot(&v);
                        let (a, b) = (flat(l.p[k + 2] - l.p[k + 1]), flat(q[k + 2] - l.p[k + 1]));
                        let angle = axis.dot(&a.cross(&b)).atan2(a.dot(&b));
                        l.turn(k, &UnitQuaternion::from_axis_angle(&axis, angle));
                        l.forward_from(k);
                    }
                }
            }
        },
    )
}

/// The direction of `v`, or of `fallback` (the bone as it is) when two points coincide.
fn toward(v: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    v.try_normalize(1e-12)
        .or_else(|| fallback.try_normalize(1e-12))
        .unwrap_or_else(Vector3::x)
}
