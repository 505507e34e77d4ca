//! Cyclic coordinate descent (Wang & Chen 1991) inside the joint limits, toward the
//! effector's ray or toward a point.
//!
//! One iteration is one sweep from the joint nearest the effector to the chain's root.
//! Each joint turns to bring the effector nearest its aim: a ball or free joint by the
//! minimal rotation onto the point of the effector's sphere about the joint nearest the
//! aim (of two crossings with a ray, the nearer to the effector); a hinge by the angle
//! about its axis; then the rotation is projected onto the joint's limits. Unlike
//! PoseChain, no turn is undone and no sub-chain is revisited within the sweep.

use super::circle::nearest_angles;
use super::linkage::{effector_ray, iterate, Aim, Linkage};
use super::{LimbOutcome, LimbProblem};
use crate::camera::Ray;
use crate::limits::JointLimit;
use crate::math::rotation_between;
use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

/// CCD of the problem's chain toward the effector's ray.
pub fn pose_limb_ccd(problem: &LimbProblem<'_>) -> LimbOutcome {
    ccd_to(problem, Aim::Ray(effector_ray(problem)))
}

/// CCD of the problem's chain toward `aim`; success is judged against the effector's ray.
pub(crate) fn ccd_to(problem: &LimbProblem<'_>, aim: Aim) -> LimbOutcome {
    iterate(
        problem,
        |e| aim.residual(e).norm_squared(),
        |l| {
            sweep(l, |l, k, e| match &aim {
                Aim::Ray(ray) => toward_ray(l, k, e, ray),
                Aim::Point(target) => toward_point(l, k, e, target),
            })
        },
    )
}

/// One sweep, effector end first; `turn_for` gives joint `k`'s world turn for the
/// effector at `e`.
fn sweep(
    l: &mut Linkage<'_>,
    turn_for: impl Fn(&Linkage<'_>, usize, &Point3<f64>) -> Option<UnitQuaternion<f64>>,
) {
    for k in (0..l.len()).rev() {
        if let Some(turn) = turn_for(l, k, &l.effector()) {
            l.turn(k, &turn);
            l.forward_from(k);
        }
    }
}

fn toward_ray(
    l: &Linkage<'_>,
    k: usize,
    e: &Point3<f64>,
    ray: &Ray,
) -> Option<UnitQuaternion<f64>> {
    let pivot = l.p[k];
    match l.limits[k] {
        JointLimit::Fixed => None,
        JointLimit::Hinge(h) => {
            let axis = l.hinge_axis(k, &h.axis);
            let best = nearest_angles(&pivot, &axis, e, ray).first()?.0;
            Some(UnitQuaternion::from_axis_angle(&axis, best))
        }
        JointLimit::Free | JointLimit::Ball(_) => {
            let s = sphere_point_nearest(&pivot, e, ray)?;
            Some(rotation_between(&(e - pivot), &(s - pivot)))
        }
    }
}

fn toward_point(
    l: &Linkage<'_>,
    k: usize,
    e: &Point3<f64>,
    target: &Point3<f64>,
) -> Option<UnitQuaternion<f64>> {
    let pivot = l.p[k];
    match l.limits[k] {
        JointLimit::Fixed => None,
        JointLimit::Hinge(h) => {
            let axis = l.hinge_axis(k, &h.axis);
            let flat = |v: Vector3<f64>| v - axis.into_inner() * axis.dot(&v);
            let (a, b) = (flat(e - pivot), flat(target - pivot));
            let angle = axis.dot(&a.cross(&b)).atan2(a.dot(&b));
            Some(UnitQuaternion::from_axis_angle(&axis, angle))
        }
        JointLimit::Free | JointLimit::Ball(_) => {
            Some(rotation_between(&(e - pivot), &(target - pivot)))
        }
    }
}

/// The point of the sphere about `pivot` through `e` nearest to `ray`: of its two
/// crossings with the ray the one nearer `e`, else its point nearest the ray.
fn sphere_point_nearest(pivot: &Point3<f64>, e: &Point3<f64>, ray: &Ray) -> Option<Point3<f64>> {
    let r = (e - pivot).norm();
    let foot = ray.closest_point(pivot);
    let h = (foot - pivot).norm();
    if r < 1e-12 {
        return None;
    }
    if h < r {
        let along = ray.direction.into_inner() * (r * r - h * h).sqrt();
        let (a, b) = (foot + along, foot - along);
        Some(if (a - e).norm() <= (b - e).norm() {
            a
        } else {
            b
        })
    } else {
        Unit::try_new(foot - pivot, 1e-12).map(|dir| pivot + dir.into_inner() * r)
    }
}
