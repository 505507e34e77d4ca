//! The working state PoseChain and the baselines share: a chain's local rotations and the
//! positions they give; for the baselines, the limit projection after every update and their
//! common stopping rule.

use super::chain::Chain;
use super::{LimbOutcome, LimbProblem};
use crate::camera::Ray;
use crate::limits::{Bounds, JointLimit};
use crate::skeleton::{Pose, Skeleton};
use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};
use smallvec::SmallVec;

/// An iteration that lowers the method's objective by less than this fraction ends the
/// solve (PoseChain's stall rule).
const STALL: f64 = 1e-3;

/// Per-joint storage of a chain, inline for chains of up to four joints (a limb).
pub(crate) type PerJoint<T> = SmallVec<[T; 4]>;

/// A chain's joints, root first, with their rotations and world positions: the working
/// state of PoseChain and of the baselines.
pub(crate) struct Linkage<'a> {
    /// The frame of the chain root's parent (the model's frame for the skeleton's root).
    pub(crate) base: Isometry3<f64>,
    /// Offsets of the chain joints and, last, of the effector.
    pub(crate) offsets: PerJoint<Vector3<f64>>,
    pub(crate) rest: PerJoint<UnitQuaternion<f64>>,
    pub(crate) bones: PerJoint<Unit<Vector3<f64>>>,
    pub(crate) limits: PerJoint<&'a JointLimit>,
    pub(crate) bounds: PerJoint<&'a Bounds>,
    pub(crate) locals: PerJoint<UnitQuaternion<f64>>,
    /// Positions of the chain joints and, last, of the effector.
    pub(crate) p: PerJoint<Point3<f64>>,
    /// World rotations of the chain joints.
    pub(crate) w: PerJoint<UnitQuaternion<f64>>,
}

impl<'a> Linkage<'a> {
    pub(crate) fn new(skeleton: &'a Skeleton, start: &Pose, chain: &Chain) -> Self {
        let joint = |j: usize| skeleton.joint(j);
        let base = joint(chain.joints[0])
            .parent
            .map_or(start.world_from_model, |p| {
                skeleton.world_from_joint(start, p)
            });
        let mut offsets: PerJoint<_> = chain.joints.iter().map(|&j| joint(j).offset).collect();
        offsets.push(joint(chain.effector).offset);
        let m = chain.joints.len();
        let mut linkage = Linkage {
            base,
            offsets,
            rest: chain
                .joints
                .iter()
                .map(|&j| joint(j).rest_rotation)
                .collect(),
            bones: chain.joints.iter().map(|&j| *skeleton.bone(j)).collect(),
            limits: chain.joints.iter().map(|&j| &joint(j).limit).collect(),
            bounds: chain.joints.iter().map(|&j| skeleton.bounds(j)).collect(),
            locals: chain
                .joints
                .iter()
                .map(|&j| start.local_rotations[j])
                .collect(),
            p: smallvec::smallvec![Point3::origin(); m + 1],
            w: smallvec::smallvec![UnitQuaternion::identity(); m],
        };
        linkage.forward_from(0);
        linkage
    }

    pub(crate) fn len(&self) -> usize {
        self.locals.len()
    }

    pub(crate) fn effector(&self) -> Point3<f64> {
        self.p[self.len()]
    }

    /// The length of the bone from joint `k` to the next joint (or the effector).
    pub(crate) fn bone_length(&self, k: usize) -> f64 {
        self.offsets[k + 1].norm()
    }

    /// Recomputes positions and world rotations from joint `k` down.
    pub(crate) fn forward_from(&mut self, k: usize) {
        for i in k..self.len() {
            let (pos, parent) = if i == 0 {
                (
                    self.base * Point3::from(self.offsets[0]),
                    self.base.rotation,
                )
            } else {
                (
                    self.p[i - 1] + self.w[i - 1] * self.offsets[i],
                    self.w[i - 1],
                )
            };
            self.p[i] = pos;
            self.w[i] = parent * self.locals[i];
        }
        let m = self.len();
        self.p[m] = self.p[m - 1] + self.w[m - 1] * self.offsets[m];
    }

    pub(crate) fn parent_rotation(&self, k: usize) -> UnitQuaternion<f64> {
        if k == 0 {
            self.base.rotation
        } else {
            self.w[k - 1]
        }
    }

    /// Turns joint `k` by `world_turn` about its own position, then projects its rotation
    /// onto its limits. Positions are not updated (call [`Linkage::forward_from`]), so
    /// several joints can be turned from the same configuration.
    pub(crate) fn turn(&mut self, k: usize, world_turn: &UnitQuaternion<f64>) {
        let wp = self.parent_rotation(k);
        let wanted = wp.inverse() * world_turn * wp * self.locals[k];
        let delta = self.rest[k].inverse() * wanted;
        self.locals[k] =
            self.rest[k] * self.limits[k].project_within(&delta, &self.bones[k], self.bounds[k]);
    }

    /// The world axis of hinge joint `k`.
    pub(crate) fn hinge_axis(
        &self,
        k: usize,
        local_axis: &Unit<Vector3<f64>>,
    ) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.parent_rotation(k) * (self.rest[k] * local_axis.into_inner()))
    }
}

/// Runs `step` on the problem's limb until the effector is within the success threshold of
/// its ray, an iteration lowers `objective` (squared metres, of the effector) by less than
/// [`STALL`], or the iteration cap; returns the best configuration visited.
pub(crate) fn iterate(
    problem: &LimbProblem<'_>,
    objective: impl Fn(&Point3<f64>) -> f64,
    mut step: impl FnMut(&mut Linkage<'_>),
) -> LimbOutcome {
    let LimbProblem {
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
    } = *problem;
    let ray = effector_ray(problem);
    let mut linkage = Linkage::new(skeleton, start, chain);
    let threshold2 = (options.tolerance * chain.length(skeleton)).powi(2);
    let mut best = (objective(&linkage.effector()), linkage.locals.clone());
    let mut iterations = 0;
    while iterations < options.max_iterations
        && ray.distance_squared(&linkage.effector()) >= threshold2
    {
        iterations += 1;
        let before = objective(&linkage.effector());
        step(&mut linkage);
        let after = objective(&linkage.effector());
        if after < best.0 {
            best = (after, linkage.locals.clone());
        }
        if after >= before * (1.0 - STALL) || after.is_nan() {
            break;
        }
    }
    linkage.locals = best.1;
    linkage.forward_from(0);
    let error2 = ray.distance_squared(&linkage.effector());
    let error_px = goals
        .iter()
        .filter_map(|g| chain.depth_of(g.joint).map(|d| (d, g.pixel)))
        .map(|(d, pixel)| (camera.project(&linkage.p[d]) - pixel).norm())
        .fold(0.0, f64::max);
    LimbOutcome {
        local_rotations: linkage.locals.to_vec(),
        converged: error2 < threshold2,
        iterations,
        error_m: error2.sqrt(),
        error_px,
        decisions: Vec::new(),
        root_first: false,
    }
}

/// The effector's ray: the goal on the chain's effector.
pub(crate) fn effector_ray(problem: &LimbProblem<'_>) -> Ray {
    let goal = problem
        .goals
        .iter()
        .find(|g| g.joint == problem.chain.effector)
        .expect("the effector is a goal");
    problem.camera.ray(&goal.pixel)
}

/// The effector's position in the problem's start pose.
pub(crate) fn start_effector(problem: &LimbProblem<'_>) -> Point3<f64> {
    Linkage::new(problem.skeleton, problem.start, problem.chain).effector()
}

/// What a baseline brings the effector to (its residual, and the objective it lowers).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Aim {
    Ray(Ray),
    Point(Point3<f64>),
}

impl Aim {
    pub(crate) fn residual(&self, e: &Point3<f64>) -> Vector3<f64> {
        match self {
            Aim::Ray(ray) => e - ray.closest_point(e),
            Aim::Point(t) => e - t,
        }
    }

    /// The residual's derivative along a displacement `v` of the effector.
    pub(crate) fn along(&self, v: Vector3<f64>) -> Vector3<f64> {
        match self {
            Aim::Ray(ray) => {
                let d = ray.direction.into_inner();
                v - d * d.dot(&v)
            }
            Aim::Point(_) => v,
        }
    }
}
