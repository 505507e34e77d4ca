//! PoseChain and PoseChainTop (paper §4.1, Algorithms 1-2; DESIGN §4.3).
//!
//! Each step turns the *virtual bone* from the current sub-chain root P to the end
//! effector Q onto the sphere of radius |PQ| about P where that sphere meets the target
//! ray (two points, "the two possible orientations" of step 9) or comes nearest to it; a
//! one-axis joint (a hinge) turns about its axis instead. The rotation is projected onto
//! the joint's limits, the sub-chain below is searched recursively, and the whole
//! sub-chain is restored when the step did not reduce the error. Deviations from the
//! paper: PoseChainTop starts from the current error, not infinity, and iterations stop
//! once a pass no longer reduces it, so that the error never grows; and an end-first
//! search that has not reached a ray within reach after `END_FIRST_PASSES` passes gives
//! way to one trying the whole chain first, with the passes left. From a straight start
//! the end-first order can let the hinge fold the limb towards a ray near its root, a
//! local minimum it cannot leave. Trying the whole chain first always avoids that but
//! moves the heavy root joints first: on the paper bench it raised PoseChain's mean work
//! from 6.7 J to 11.2 J (`docs/performance.md`).
//!
//! Intermediate ("via") marks split the chain into stages posed root first; in a later
//! stage the joint above the placed via mark may also swivel about the axis through it,
//! which keeps the via mark where it is (the paper's future-work "pole vector").

use super::chain::{Chain, Goal};
use super::circle::nearest_angles;
use super::linkage::{Linkage, PerJoint};
use super::{LimbOutcome, LimbProblem};
use crate::camera::Ray;
use crate::limits::clamp_angle;
use crate::limits::{HingeLimit, JointLimit};
use crate::math::{rotation_between, twist_angle, wrap_angle};
use crate::skeleton::{Pose, Skeleton};
use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};
use smallvec::SmallVec;

/// Steps per half turn when a joint's turn is scanned because the limits clamp it, and of
/// the via-mark swivel's scan. 6 fit the demo's via-mark limbs no better than 3 and cost
/// 1.4 times as much; 1 (no scan) fit them worse (a foot 10 px off instead of 0.1 px).
const SWING_STEPS: usize = 3;

/// Passes of the end-first search before the whole chain is tried first instead (when the
/// ray is within reach): 5 kept the paper bench's work (6.9 J against 6.7 J with no limit)
/// and brought the rest-pose arm bench's 95th percentile back from 41 passes to 6.
const END_FIRST_PASSES: usize = 5;

/// A pass that lowers a stage's error by less than this fraction ends the stage.
const STALL: f64 = 1e-3;

/// So do `CREEP_PASSES` passes that together lower it by less than `CREEP`: a limb
/// creeping towards a ray it cannot quite reach would otherwise run to the cap (the paper
/// bench's slowest solves, `docs/performance.md`).
const CREEP_PASSES: usize = 5;
const CREEP: f64 = 0.2;

/// Poses the problem's chain so that its goals land on their rays, starting from its
/// start pose.
///
/// ```
/// use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
/// use sketchpose_core::*;
///
/// // A straight two-bone arm along +X from the origin; the shoulder is free, the elbow a
/// // hinge about Z.
/// let joint = |name: &str, parent, offset: [f64; 3], limit| Joint {
///     name: name.into(),
///     parent,
///     offset: Vector3::from(offset),
///     rest_rotation: UnitQuaternion::identity(),
///     segment: Segment { mass_kg: 1.0, com_local: Vector3::new(0.15, 0.0, 0.0) },
///     limit,
///     torso: false,
/// };
/// let elbow = JointLimit::Hinge(HingeLimit { axis: Vector3::z_axis(), range: [0.0, 2.5] });
/// let skeleton = Skeleton::new(vec![
///     joint("shoulder", None, [0.0; 3], JointLimit::Free),
///     joint("elbow", Some(0), [0.3, 0.0, 0.0], elbow),
///     joint("hand", Some(1), [0.3, 0.0, 0.0], JointLimit::Fixed),
/// ])?;
/// let start = skeleton.rest_pose(Isometry3::identity());
/// let chain = Chain::for_effector(&skeleton, 2, "hand")?;
/// // An orthographic camera, 100 px per metre, the origin at pixel (320, 240).
/// let camera = Camera {
///     projection: Projection::WeakPerspective { scale: 100.0 },
///     principal: Vector2::new(320.0, 240.0),
/// };
/// // The hand's mark: 0.4 m right of the shoulder and 0.2 m up (image y points down).
/// let goals = [Goal { joint: 2, pixel: Vector2::new(360.0, 220.0) }];
/// let options = SolverOptions::default();
/// let outcome = pose_limb(&LimbProblem {
///     skeleton: &skeleton, start: &start, chain: &chain, goals: &goals,
///     camera: &camera, options: &options,
/// });
/// assert!(outcome.converged && outcome.error_px < 0.1);
/// let posed = start.with_rotations(&chain.joints, &outcome.local_rotations);
/// let hand = skeleton.positions(&posed)[2];
/// assert!((hand.x - 0.4).abs() < 1e-3 && (hand.y - 0.2).abs() < 1e-3);
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn pose_limb(problem: &LimbProblem<'_>) -> LimbOutcome {
    search(problem, &[], None)
}

/// [`pose_limb`] taking the branches in `prefix` at
/// the first two-way choices and the better candidate after them. With `root_first` given,
/// one search in that order (to follow an earlier outcome's branches). Without it, the
/// search runs end first, each stage capped at [`END_FIRST_PASSES`] passes; when the
/// effector's ray is within the chain's reach and that has not reached it, the whole chain
/// is tried first with the passes left, and the better of the two is kept (with the passes
/// of both).
pub(crate) fn search(
    problem: &LimbProblem<'_>,
    prefix: &[u8],
    root_first: Option<bool>,
) -> LimbOutcome {
    let LimbProblem {
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
    } = *problem;
    let effector = goals
        .iter()
        .find(|g| g.joint == chain.effector)
        .expect("the effector is a goal");
    let limb = || Limb::new(skeleton, start, chain, options.tolerance, prefix);
    let first = limb();
    let reachable = camera
        .ray(&effector.pixel)
        .distance_squared(&first.link.p[0])
        .sqrt()
        <= chain.length(skeleton);
    let run = |limb, root_first, max_iterations| {
        search_once(
            limb,
            problem,
            Order {
                root_first,
                reachable,
            },
            max_iterations,
        )
    };
    if let Some(order) = root_first {
        return run(first, order, options.max_iterations);
    }
    if !reachable {
        return run(first, false, options.max_iterations);
    }
    let end_first = run(first, false, options.max_iterations.min(END_FIRST_PASSES));
    let left = options.max_iterations.saturating_sub(end_first.iterations);
    if end_first.converged || left == 0 {
        return end_first;
    }
    // The second order gets the passes the first left, so that a capped search is the
    // same search stopped early.
    let mut root_first = run(limb(), true, left);
    root_first.iterations += end_first.iterations;
    if root_first.converged || root_first.error_m < end_first.error_m {
        root_first
    } else {
        LimbOutcome {
            iterations: root_first.iterations,
            ..end_first
        }
    }
}

/// How one search runs.
#[derive(Debug, Clone, Copy)]
struct Order {
    /// The first pass tries the whole chain before the sub-chains from the end up.
    root_first: bool,
    /// The effector's ray passes within the chain's reach of its root.
    reachable: bool,
}

/// One search of `problem`'s limb, capped at `max_iterations` passes per stage.
fn search_once(
    mut limb: Limb<'_>,
    problem: &LimbProblem<'_>,
    order: Order,
    max_iterations: usize,
) -> LimbOutcome {
    let LimbProblem {
        chain,
        goals,
        camera,
        ..
    } = *problem;
    limb.root_first = order.root_first;
    let mut staged: SmallVec<[(usize, Ray, Goal); 4]> = goals
        .iter()
        .filter_map(|g| {
            chain
                .depth_of(g.joint)
                .map(|depth| (depth, camera.ray(&g.pixel), *g))
        })
        .collect();
    staged.sort_by_key(|&(depth, _, _)| depth);
    debug_assert_eq!(
        staged.last().map(|&(depth, _, _)| depth),
        Some(chain.joints.len())
    );
    let stages: SmallVec<[(usize, Ray); 4]> =
        staged.iter().map(|&(depth, ray, _)| (depth, ray)).collect();

    let mut iterations = 0;
    for stage in 0..stages.len() {
        iterations += limb.run_stage(&stages, stage, max_iterations);
    }
    let (depth, ray) = *stages.last().expect("the effector is a goal");
    // Via marks guide the limb; when holding them keeps the effector off its ray (a
    // sketch's proportions), the whole chain is posed for the effector alone, and kept
    // if that reaches the ray; a ray beyond the chain's reach never is.
    if stages.len() > 1
        && ray.distance_squared(&limb.link.p[depth]) >= limb.threshold2
        && order.reachable
    {
        let staged = limb.link.locals.clone();
        iterations += limb.run_stage(&[(depth, ray)], 0, max_iterations);
        if ray.distance_squared(&limb.link.p[depth]) >= limb.threshold2 {
            limb.link.locals = staged;
            limb.link.forward_from(0);
        }
    }
    let error2 = ray.distance_squared(&limb.link.p[depth]);
    let error_px = staged
        .iter()
        .map(|(d, _, g)| (camera.project(&limb.link.p[*d]) - g.pixel).norm())
        .fold(0.0, f64::max);
    LimbOutcome {
        converged: error2 < limb.threshold2,
        local_rotations: limb.link.locals.to_vec(),
        iterations,
        error_m: error2.sqrt(),
        error_px,
        decisions: limb.decisions.to_vec(),
        root_first: order.root_first,
    }
}

/// The limb of `from` placed in each depth order its marks admit: every marked joint, in
/// turn down the chain, moved to either point where the sphere about the mark above it
/// (or the root) meets its ray, in front of or behind it (the paper's Fig. 5), the marks
/// above it kept. Two marks give four orders; a ray that misses its sphere, one (its
/// nearest point). The first mark is placed by turning the root. A later one below a
/// hinge (the elbow, the knee) bends the hinge to the span the point needs and swivels
/// the joint of the mark above (the root for the second) about the line to the hinge,
/// which keeps the marks above in place; below a ball joint, that joint turns. A turn
/// outside the limits becomes the nearest feasible one: a start from which the search can
/// still find the order. The search roots at each ([`crate::enumerate_limb`]): the
/// search alone, from the start, finds one order and rarely a bone flipped on its own.
/// The problem's options are not used.
pub(crate) fn depth_orders(problem: &LimbProblem<'_>, from: &Pose) -> SmallVec<[Pose; 4]> {
    let LimbProblem {
        skeleton,
        chain,
        goals,
        camera,
        ..
    } = *problem;
    let mut marked: SmallVec<[(usize, Ray); 4]> = goals
        .iter()
        .filter_map(|g| chain.depth_of(g.joint).map(|d| (d, camera.ray(&g.pixel))))
        .collect();
    marked.sort_by_key(|g| g.0);
    let mut poses: SmallVec<[Pose; 4]> = smallvec::smallvec![from.clone()];
    let (mut above, mut pivot) = (0, 0);
    for (depth, ray) in marked {
        let mut placed = SmallVec::new();
        for pose in &poses {
            let limb = Limb::new(skeleton, pose, chain, 1.0, &[]);
            for point in sphere_points(&limb.link.p[pivot], &limb.link.p[depth], &ray) {
                let mut link = Linkage::new(skeleton, pose, chain);
                match limb.link.limits[pivot] {
                    JointLimit::Hinge(h) if pivot > 0 => {
                        swivel_onto(&mut link, h, [above, pivot, depth], &point);
                    }
                    _ => {
                        link.locals[pivot] = limb
                            .reaching_turn(pivot, depth, &point)
                            .unwrap_or_else(|| limb.least_clamped_turn(pivot, depth, &point));
                    }
                }
                placed.push(pose.with_rotations(&chain.joints, &link.locals));
            }
        }
        if !placed.is_empty() {
            poses = placed;
        }
        (above, pivot) = (pivot, depth);
    }
    poses
}

/// Moves `p[depth]` onto `target` with `p[pivot]` kept: hinge `pivot` (limit `h`) bent so
/// that the distance from `p[above]` to `p[depth]` is its distance to `target` (the
/// nearest within the range), then joint `above` swivelled about the line to `p[pivot]`,
/// within its limits.
fn swivel_onto(
    link: &mut Linkage<'_>,
    h: &HingeLimit,
    [above, pivot, depth]: [usize; 3],
    target: &Point3<f64>,
) {
    let anchor = link.p[above];
    let axis = link.hinge_axis(pivot, &h.axis).into_inner();
    let now = twist_angle(&(link.rest[pivot].inverse() * link.locals[pivot]), &h.axis);
    // The span squared after a bend by d: k + a cos d + b sin d (the hinge turns
    // p[depth] about its axis through p[pivot]).
    let (c, v) = (link.p[pivot] - anchor, link.p[depth] - link.p[pivot]);
    let along = axis * axis.dot(&v);
    let across = v - along;
    let (k, a, b) = (
        c.norm_squared() + v.norm_squared() + 2.0 * c.dot(&along),
        2.0 * c.dot(&across),
        2.0 * c.dot(&axis.cross(&across)),
    );
    let wanted = (target - anchor).norm_squared();
    let span = |d: f64| k + a * d.cos() + b * d.sin();
    let phase = b.atan2(a);
    let spread = ((wanted - k) / a.hypot(b).max(1e-300))
        .clamp(-1.0, 1.0)
        .acos();
    let angle = [phase + spread, phase - spread]
        .into_iter()
        .map(|d| wrap_angle(now + wrap_angle(d)))
        .chain(h.range)
        .map(|at| clamp_angle(at, h.range))
        .min_by(|x, y| {
            (span(x - now) - wanted)
                .abs()
                .total_cmp(&(span(y - now) - wanted).abs())
        })
        .expect("four candidates");
    link.locals[pivot] = link.rest[pivot] * UnitQuaternion::from_axis_angle(&h.axis, angle);
    link.forward_from(pivot);
    let swivel = twist_about(
        &(link.p[pivot] - anchor),
        &(link.p[depth] - anchor),
        &(target - anchor),
    );
    link.turn(above, &swivel);
    link.forward_from(above);
}

/// The turn about `line` that carries the direction `from` nearest `to`.
fn twist_about(line: &Vector3<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> UnitQuaternion<f64> {
    let Some(axis) = Unit::try_new(*line, 1e-12) else {
        return UnitQuaternion::identity();
    };
    let flat = |v: &Vector3<f64>| v - axis.into_inner() * axis.dot(v);
    let (f, t) = (flat(from), flat(to));
    UnitQuaternion::from_axis_angle(&axis, f.cross(&t).dot(&axis).atan2(f.dot(&t)))
}

/// The chain's working state: local rotations and the positions they give.
struct Limb<'a> {
    link: Linkage<'a>,
    saved: PerJoint<UnitQuaternion<f64>>,
    threshold2: f64,
    prefix: &'a [u8],
    decisions: SmallVec<[u8; 16]>,
    root_first: bool,
}

impl<'a> Limb<'a> {
    fn new(
        skeleton: &'a Skeleton,
        start: &Pose,
        chain: &Chain,
        tolerance: f64,
        prefix: &'a [u8],
    ) -> Self {
        Limb {
            link: Linkage::new(skeleton, start, chain),
            saved: PerJoint::new(),
            threshold2: (tolerance * chain.length(skeleton)).powi(2),
            prefix,
            decisions: SmallVec::new(),
            root_first: false,
        }
    }

    /// The local rotation of joint `k` after turning it by `world_turn` about its own
    /// position, before any limit.
    fn wanted(&self, k: usize, world_turn: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        let wp = self.link.parent_rotation(k);
        wp.inverse() * world_turn * wp * self.link.locals[k]
    }

    /// The local rotation of joint `k` after turning it by `world_turn` about its own
    /// position, projected onto its limits, and whether the projection changed it.
    fn turned(&self, k: usize, world_turn: &UnitQuaternion<f64>) -> (UnitQuaternion<f64>, bool) {
        let wanted = self.wanted(k, world_turn);
        let delta = self.link.rest[k].inverse() * wanted;
        let projected = self.link.rest[k]
            * self.link.limits[k].project_within(&delta, &self.link.bones[k], self.link.bounds[k]);
        (projected, crate::math::differ(&projected, &wanted))
    }

    fn set(&mut self, k: usize, local: UnitQuaternion<f64>) {
        self.link.locals[k] = local;
        self.link.forward_from(k);
    }

    /// Where the effector at `p[hi]` moves when joint `k` takes the local rotation `local`:
    /// the joint's change of world rotation turns everything below it about `p[k]`.
    fn effector_with(&self, k: usize, hi: usize, local: &UnitQuaternion<f64>) -> Point3<f64> {
        let turn = self.link.parent_rotation(k) * local * self.link.w[k].inverse();
        self.link.p[k] + turn * (self.link.p[hi] - self.link.p[k])
    }

    /// The branch to take at the next two-way choice.
    fn choose(&mut self) -> u8 {
        let choice = self.prefix.get(self.decisions.len()).copied().unwrap_or(0);
        self.decisions.push(choice);
        choice
    }

    /// Step 9-12 of PoseChain: turn joint `k` so the effector at `p[hi]` nears `ray`.
    fn step(&mut self, k: usize, hi: usize, ray: &Ray) {
        let candidates: SmallVec<[(UnitQuaternion<f64>, bool); 2]> = match self.link.limits[k] {
            JointLimit::Fixed => return,
            JointLimit::Hinge(h) => {
                let axis = Unit::new_normalize(
                    self.link.parent_rotation(k) * (self.link.rest[k] * h.axis.into_inner()),
                );
                // A turn about the hinge's own axis only changes its angle: clamp that.
                let angle = twist_angle(
                    &(self.link.rest[k].inverse() * self.link.locals[k]),
                    &h.axis,
                );
                nearest_angles(&self.link.p[k], &axis, &self.link.p[hi], ray)
                    .iter()
                    .map(|(t, _)| {
                        let wanted = wrap_angle(angle + t);
                        let clamped = wanted < h.range[0] || wanted > h.range[1];
                        let at = if clamped {
                            clamp_angle(wanted, h.range)
                        } else {
                            wanted
                        };
                        (
                            self.link.rest[k] * UnitQuaternion::from_axis_angle(&h.axis, at),
                            clamped,
                        )
                    })
                    .collect()
            }
            JointLimit::Free | JointLimit::Ball(_) => {
                let points = sphere_points(&self.link.p[k], &self.link.p[hi], ray);
                // A point the limits keep the effector from is dropped while another is
                // reached: clamped, it would land off the ray, so it could not do better.
                let reached: SmallVec<[_; 2]> = points
                    .iter()
                    .filter_map(|s| self.reaching_turn(k, hi, s).map(|local| (local, false)))
                    .collect();
                if reached.is_empty() {
                    points
                        .iter()
                        .map(|s| (self.least_clamped_turn(k, hi, s), true))
                        .collect()
                } else {
                    reached
                }
            }
        };
        if candidates.is_empty() {
            return;
        }
        let current = self.link.locals[k];
        let mut scored: SmallVec<[Turn; 2]> = candidates
            .into_iter()
            .map(|(local, clamped)| Turn {
                error: ray.distance_squared(&self.effector_with(k, hi, &local)),
                local,
                clamped,
            })
            .collect();
        // Lower error first; on a tie (equal to rounding, as for the mirror-image minima
        // of a hinge whose plane holds the ray) the smaller rotation.
        let tie = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.max(b) + 1e-12 * self.threshold2;
        scored.sort_by(|a, b| {
            if tie(a.error, b.error) {
                a.local
                    .angle_to(&current)
                    .total_cmp(&b.local.angle_to(&current))
            } else {
                a.error.total_cmp(&b.error)
            }
        });
        let two_way = scored.len() == 2
            && !scored[0].clamped
            && !scored[1].clamped
            && scored[0].local.angle_to(&scored[1].local) > 1e-3;
        let pick = if two_way {
            usize::from(self.choose())
        } else {
            0
        };
        self.set(k, scored[pick.min(scored.len() - 1)].local);
    }

    /// The rotations of ball joint `k` relative to its rest rotation (as its limits take
    /// them) that carry the effector at `p[hi]` onto `target` and are tried: any rotation
    /// about the line from the joint to `target` keeps the effector there, so the minimal
    /// turn, then that turned by ±π/n, ±2π/n, ..., π about the line (n = [`SWING_STEPS`]),
    /// nearest to the minimal turn first.
    fn carrying_deltas(
        &self,
        k: usize,
        hi: usize,
        target: &Point3<f64>,
    ) -> impl Iterator<Item = UnitQuaternion<f64>> {
        let minimal = rotation_between(
            &(self.link.p[hi] - self.link.p[k]),
            &(target - self.link.p[k]),
        );
        let first = self.link.rest[k].inverse() * self.wanted(k, &minimal);
        // A turn about the world line is one about the line in the joint's rest frame,
        // applied to the delta: one quaternion product per member.
        let world_from_rest = self.link.parent_rotation(k) * self.link.rest[k];
        let axis = Unit::try_new(world_from_rest.inverse() * (target - self.link.p[k]), 1e-12);
        let step = axis.map(|a| {
            UnitQuaternion::from_axis_angle(&a, std::f64::consts::PI / SWING_STEPS as f64)
        });
        let others = step.map_or(0, |_| 2 * SWING_STEPS - 1);
        let mut power = UnitQuaternion::identity();
        std::iter::once(first).chain((1..=others).map(move |i| {
            if i % 2 == 1 {
                power *= step.expect("others > 0");
                power * first
            } else {
                power.inverse() * first
            }
        }))
    }

    /// The local rotation of ball joint `k` that carries the effector at `p[hi]` onto
    /// `target` within the limits: the first of [`Self::carrying_deltas`] they admit.
    fn reaching_turn(
        &self,
        k: usize,
        hi: usize,
        target: &Point3<f64>,
    ) -> Option<UnitQuaternion<f64>> {
        let (limit, bone, bounds) = (
            self.link.limits[k],
            &self.link.bones[k],
            self.link.bounds[k],
        );
        self.carrying_deltas(k, hi, target)
            .find(|delta| limit.admits_within(delta, bone, bounds))
            .map(|delta| self.link.rest[k] * delta)
    }

    /// When the limits admit none of [`Self::carrying_deltas`], the one the projection
    /// onto them changes least, projected, as a local rotation. Only the limits are
    /// evaluated (no kinematics).
    fn least_clamped_turn(&self, k: usize, hi: usize, target: &Point3<f64>) -> UnitQuaternion<f64> {
        let (limit, bone) = (self.link.limits[k], &self.link.bones[k]);
        let projected = self
            .carrying_deltas(k, hi, target)
            .map(|delta| {
                let projected = limit.project(&delta, bone);
                (projected, projected.angle_to(&delta))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("the minimal turn is tried")
            .0;
        self.link.rest[k] * projected
    }

    /// Algorithm 1, PoseChain, over the sub-chain `k..hi` whose effector is `p[hi]`.
    fn pose_chain(&mut self, k: usize, hi: usize, ray: &Ray, error: &mut f64) -> bool {
        if *error < self.threshold2 {
            return true;
        }
        if k >= hi {
            return false;
        }
        let mark = self.saved.len();
        self.saved.extend_from_slice(&self.link.locals[k..hi]);
        self.step(k, hi, ray);
        let mut local_error = ray.distance_squared(&self.link.p[hi]);
        if self.pose_chain(k + 1, hi, ray, &mut local_error) {
            self.saved.truncate(mark);
            return true;
        }
        if local_error < *error {
            *error = local_error;
        } else {
            // Restore the whole sub-chain, not only its root, so the children stay consistent.
            for (i, q) in self.saved[mark..].iter().enumerate() {
                self.link.locals[k + i] = *q;
            }
            self.link.forward_from(k);
        }
        self.saved.truncate(mark);
        false
    }

    /// Summed squared distances of goals `0..=stage` to their rays.
    fn total_error(&self, stages: &[(usize, Ray)], stage: usize) -> f64 {
        stages[..=stage]
            .iter()
            .map(|(d, ray)| ray.distance_squared(&self.link.p[*d]))
            .sum()
    }

    /// Poses one stage (Algorithm 2 repeated); returns the iterations used.
    fn run_stage(&mut self, stages: &[(usize, Ray)], stage: usize, max_iterations: usize) -> usize {
        let (hi, ray) = stages[stage];
        if ray.distance_squared(&self.link.p[hi]) < self.threshold2 {
            return 0; // a start already on its ray keeps its depth order (a root's)
        }
        let lo = if stage == 0 { 0 } else { stages[stage - 1].0 };
        // The joint that may swivel about the axis through the via mark just placed.
        let swivel = (stage > 0).then(|| if stage == 1 { 0 } else { stages[stage - 2].0 });
        let limit = self.link.limits[lo];
        if let (Some(j), JointLimit::Hinge(hinge)) = (swivel, limit) {
            if hi == lo + 1
                && max_iterations > 0
                && self.bend_and_swivel(j, lo, hinge, stages, stage)
            {
                return 1;
            }
        }
        let mut iterations = 0;
        let mut history: SmallVec<[f64; CREEP_PASSES]> = SmallVec::new();
        while iterations < max_iterations {
            if ray.distance_squared(&self.link.p[hi]) < self.threshold2 {
                break;
            }
            let before = self.total_error(stages, stage);
            if history.len() == CREEP_PASSES {
                if before >= history[0] * (1.0 - CREEP) {
                    break;
                }
                history.remove(0);
            }
            history.push(before);
            iterations += 1;
            if let Some(j) = swivel {
                self.swivel(j, stages, stage, before, iterations == 1);
            }
            self.pass(lo, hi, &ray);
            let after = self.total_error(stages, stage);
            if after >= before * (1.0 - STALL) || after.is_nan() {
                break;
            }
        }
        iterations
    }

    /// A stage that is one hinge `k` below a placed via mark, with joint `j` free to
    /// swivel about the axis from it to the mark, solved in closed form. The effector can
    /// then reach any point of the sphere about the mark through it whose bend the hinge's
    /// range allows: the bend fixes the effector's height along the swivel axis (one
    /// equation in the angle, two roots), and the swivel its azimuth. The points aimed at
    /// are where the sphere meets the ray (front and back: a two-way choice) or its point
    /// nearest the ray. Candidates are ranked as a PoseChain step ranks its own (the
    /// stage's error, then the smaller turn); the best is kept when it lowers the stage's
    /// error. Returns whether it was kept; if not, the iterative stage runs instead.
    fn bend_and_swivel(
        &mut self,
        j: usize,
        k: usize,
        hinge: &HingeLimit,
        stages: &[(usize, Ray)],
        stage: usize,
    ) -> bool {
        let ray = stages[stage].1;
        let mark = self.link.p[k];
        let v = self.link.p[k + 1] - mark;
        let Some(u) = Unit::try_new(mark - self.link.p[j], 1e-12) else {
            return false;
        };
        let axis = Unit::new_normalize(
            self.link.parent_rotation(k) * (self.link.rest[k] * hinge.axis.into_inner()),
        );
        let angle = twist_angle(
            &(self.link.rest[k].inverse() * self.link.locals[k]),
            &hinge.axis,
        );
        // Height along u after a bend by d: a + b cos d + c sin d.
        let along = axis.into_inner() * axis.dot(&v);
        let (a, b, c) = (u.dot(&along), u.dot(&(v - along)), u.dot(&axis.cross(&v)));
        let amplitude = b.hypot(c);
        if amplitude < 1e-12 {
            return false;
        }
        let before = self.total_error(stages, stage);
        let saved = (self.link.locals[j], self.link.locals[k]);
        let flat = |x: Vector3<f64>| x - u.into_inner() * u.dot(&x);
        let mut scored: SmallVec<[Bent; 4]> = SmallVec::new();
        for target in sphere_points(&mark, &self.link.p[k + 1], &ray) {
            let x = target - mark;
            let cos = ((u.dot(&x) - a) / amplitude).clamp(-1.0, 1.0);
            let phase = c.atan2(b);
            for bend in [phase + cos.acos(), phase - cos.acos()] {
                let bend = wrap_angle(bend);
                let at = wrap_angle(angle + bend);
                if at < hinge.range[0] || at > hinge.range[1] {
                    continue;
                }
                let w = UnitQuaternion::from_axis_angle(&axis, bend) * v;
                let (wf, xf) = (flat(w), flat(x));
                let turn = u.cross(&wf).dot(&xf).atan2(wf.dot(&xf));
                let (swivel, clamped) = self.turned(j, &UnitQuaternion::from_axis_angle(&u, turn));
                let hinged = self.link.rest[k] * UnitQuaternion::from_axis_angle(&hinge.axis, at);
                self.link.locals[j] = swivel;
                self.link.locals[k] = hinged;
                self.link.forward_from(j);
                let error = self.total_error(stages, stage);
                scored.push(Bent {
                    swivel,
                    hinged,
                    clamped,
                    error,
                    size: turn.abs() + bend.abs(),
                });
            }
        }
        self.link.locals[j] = saved.0;
        self.link.locals[k] = saved.1;
        self.link.forward_from(j);
        let tie = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.max(y) + 1e-12 * self.threshold2;
        scored.sort_by(|x, y| {
            if tie(x.error, y.error) {
                x.size.total_cmp(&y.size)
            } else {
                x.error.total_cmp(&y.error)
            }
        });
        let Some(best) = scored.first() else {
            return false;
        };
        if best.error >= before {
            return false;
        }
        let two_way = scored.len() >= 2
            && !scored[0].clamped
            && !scored[1].clamped
            && tie(scored[0].error, scored[1].error)
            && scored[0].swivel.angle_to(&scored[1].swivel)
                + scored[0].hinged.angle_to(&scored[1].hinged)
                > 1e-3;
        let pick = if two_way {
            usize::from(self.choose())
        } else {
            0
        };
        let Bent { swivel, hinged, .. } = scored[pick];
        self.link.locals[j] = swivel;
        self.link.locals[k] = hinged;
        self.link.forward_from(j);
        true
    }

    /// Algorithm 2, PoseChainTop: sub-chains of `lo..hi` rooted ever higher, from
    /// end.parent up (after the whole chain first when `root_first` asks for it).
    fn pass(&mut self, lo: usize, hi: usize, ray: &Ray) {
        let mut error = ray.distance_squared(&self.link.p[hi]);
        if std::mem::take(&mut self.root_first) && self.pose_chain(lo, hi, ray, &mut error) {
            return;
        }
        for k in (lo..hi).rev() {
            if self.pose_chain(k, hi, ray, &mut error) {
                return;
            }
        }
    }

    /// Turns joint `j` about the axis from it to the via mark placed by the stage before
    /// `stage` (at `p[anchor]`) so that the stage's goal (at `p[hi]`) nears its ray; kept
    /// only when the stage's total error, `before` the turn, falls.
    /// Each turn is judged after a PoseChainTop pass of the stage below, as PoseChain
    /// judges a step after its recursion: a straight limb's swivel changes nothing until
    /// its hinge bends. The turns tried are the exact minima of the distance and, when
    /// none of them helps and `scan_circle` (a stage's first iteration, where a straight
    /// limb starts), a scan of the whole circle.
    fn swivel(
        &mut self,
        j: usize,
        stages: &[(usize, Ray)],
        stage: usize,
        before: f64,
        scan_circle: bool,
    ) {
        let (hi, ray) = (stages[stage].0, &stages[stage].1);
        let anchor = stages[stage - 1].0;
        let Some(axis) = Unit::try_new(self.link.p[anchor] - self.link.p[j], 1e-12) else {
            return;
        };
        let saved: PerJoint<UnitQuaternion<f64>> =
            self.link.locals[j..hi].iter().copied().collect();
        let restore = |limb: &mut Self| {
            limb.link.locals[j..hi].copy_from_slice(&saved);
            limb.link.forward_from(j);
        };
        let minima = nearest_angles(&self.link.p[j], &axis, &self.link.p[hi], ray);
        let scan = (1..2 * SWING_STEPS)
            .map(|i| std::f64::consts::PI * (i as f64 / SWING_STEPS as f64 - 1.0));
        let mut best: Option<(UnitQuaternion<f64>, f64)> = None;
        // Trial passes take the better branch at every choice and record none.
        let recorded = self.decisions.len();
        let prefix = std::mem::take(&mut self.prefix);
        let root_first = self.root_first;
        for (n, angle) in minima.iter().map(|m| m.0).chain(scan).enumerate() {
            if n == minima.len() && (best.is_some() || !scan_circle) {
                break;
            }
            let (local, _) = self.turned(j, &UnitQuaternion::from_axis_angle(&axis, angle));
            self.set(j, local);
            self.root_first = false;
            self.pass(anchor, hi, ray);
            let total = self.total_error(stages, stage);
            if total < best.map_or(before, |b| b.1) {
                best = Some((local, total));
            }
            restore(self);
        }
        self.decisions.truncate(recorded);
        self.prefix = prefix;
        self.root_first = root_first;
        if let Some((local, _)) = best {
            self.set(j, local);
        }
    }
}

/// A candidate of a PoseChain step: a joint's local rotation, whether the limits clamped
/// it, and the effector's squared distance to the ray after it.
struct Turn {
    local: UnitQuaternion<f64>,
    clamped: bool,
    error: f64,
}

/// A candidate of [`Limb::bend_and_swivel`].
#[derive(Clone, Copy)]
struct Bent {
    /// The swivel joint's local rotation.
    swivel: UnitQuaternion<f64>,
    /// The hinge's local rotation.
    hinged: UnitQuaternion<f64>,
    /// Whether the swivel was clamped by its limits.
    clamped: bool,
    /// The stage's error.
    error: f64,
    /// The turn's size (swivel plus bend, radians).
    size: f64,
}

/// Where the sphere about `pivot` through `effector` meets `ray` (two points), or its point
/// nearest the ray (one point).
fn sphere_points(
    pivot: &Point3<f64>,
    effector: &Point3<f64>,
    ray: &Ray,
) -> SmallVec<[Point3<f64>; 2]> {
    let r = (effector - pivot).norm();
    if r < 1e-12 {
        return SmallVec::new();
    }
    let foot = ray.closest_point(pivot);
    let h = (foot - pivot).norm();
    if h < r {
        let along = ray.direction.into_inner() * (r * r - h * h).sqrt();
        smallvec::smallvec![foot + along, foot - along]
    } else if h > 1e-12 {
        smallvec::smallvec![pivot + (foot - pivot) * (r / h)]
    } else {
        SmallVec::new()
    }
}
