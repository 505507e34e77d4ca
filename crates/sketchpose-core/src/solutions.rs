//! Alternative solutions (paper §4.2, DESIGN §4.5): the two-way choices of PoseChain form
//! a search tree, enumerated depth first with the better branch first; distinct successful
//! configurations are kept and ranked by physical work.

use crate::ik::{Chain, LimbOutcome, LimbProblem};
use crate::limits::JointLimit;
use crate::metrics::{physical_work, Work};
use crate::skeleton::{Pose, Skeleton};
use nalgebra::{Isometry3, UnitQuaternion, Vector2};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::time::Instant;

/// One configuration of a limb, with its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbSolution {
    pub outcome: LimbOutcome,
    /// Work from the start pose to this configuration, over the limb and all it carries.
    pub work: Work,
    /// Time of the solve that found it, microseconds.
    pub time_us: f64,
    /// Its middle joint shows on the other side of the limb's line in the picture than
    /// the target's pole hint (always false without one): it ranks after those that do
    /// not, among those that fit as well.
    pub off_pole: bool,
}

/// Up to `count` distinct configurations of `chain` reaching its goals: least work first
/// among those that fit the marks as well as the best ([`fits_as_well`]), then the rest.
/// When none reaches the effector's ray, the single best attempt is returned (with
/// `converged == false`).
pub fn enumerate_limb(problem: &LimbProblem<'_>, count: usize) -> Vec<LimbSolution> {
    enumerate_limb_after(
        problem,
        &problem.skeleton.forward(problem.start),
        &problem.skeleton.subtree(problem.chain.joints[0]),
        count,
        None,
    )
}

/// [`enumerate_limb`] given the start's frames, the joints the limb carries and, when
/// already known, its first solve: the plain [`crate::pose_limb`] from the start with its
/// work and time.
pub(crate) fn enumerate_limb_after(
    problem: &LimbProblem<'_>,
    start_frames: &[Isometry3<f64>],
    carried: &[usize],
    count: usize,
    mut first: Option<LimbSolution>,
) -> Vec<LimbSolution> {
    let LimbProblem {
        skeleton,
        start,
        chain,
        goals,
        camera,
        options,
    } = *problem;
    let cost = |outcome: &LimbOutcome| {
        limb_work(
            skeleton,
            start,
            start_frames,
            carried,
            chain,
            &outcome.local_rotations,
        )
    };

    // A mark beyond the limb's reach has one answer, the limb pointed at it: no search.
    let reach = chain.length(skeleton);
    let root_at = start_frames[chain.joints[0]].translation.vector.into();
    let out_of_reach = goals
        .iter()
        .any(|g| camera.ray(&g.pixel).distance_squared(&root_at).sqrt() > reach);
    let mut budget = if out_of_reach {
        1
    } else {
        options.search_per_solution.max(1) * count.max(1)
    };
    let mut found: Vec<LimbSolution> = Vec::new();
    let mut best_failure: Option<LimbSolution> = None;
    // Depth-first over (branch prefix, start configuration). The roots are the start pose,
    // then, with via marks, the limb placed in each depth order of its marks, the other
    // depth orders of every solution found and, once that search is spent with solutions
    // still missing, restarts with the limb's hinges at other points of their ranges
    // (another extension of the limb, tried whole chain first).
    let mut roots: Vec<Pose> = vec![start.clone()];
    // Each entry: the branch prefix, the root, and the search order to follow (`None` for
    // a fresh search).
    let mut stack: Vec<(Vec<u8>, usize, Option<bool>)> = vec![(Vec::new(), 0, None)];
    let mut solves = 0;
    let mut restarted = false;
    loop {
        let exhausted = solves >= budget || stack.is_empty();
        // Restarts only while fewer than two alternatives were found (the front/back pair).
        let enough = found.len() >= count.min(2);
        if found.len() >= count || (exhausted && (restarted || out_of_reach || enough)) {
            break;
        }
        if exhausted {
            restarted = true;
            stack.clear();
            // Pushed in reverse so that they are tried in the order listed.
            for fraction in RESTARTS.into_iter().rev() {
                roots.push(with_hinges_at(skeleton, start, chain, fraction));
                stack.push((Vec::new(), roots.len() - 1, Some(true)));
            }
            budget = solves + 2 * RESTARTS.len();
            continue;
        }
        let Some((prefix, root, order)) = stack.pop() else {
            break;
        };
        // A fresh root that already is a configuration found needs no search: it would end
        // there (a depth order whose crossings coincide, in the picture plane).
        if root > 0 && prefix.is_empty() && order.is_none() {
            let rotations: Vec<_> = chain
                .joints
                .iter()
                .map(|&j| roots[root].local_rotations[j])
                .collect();
            if found
                .iter()
                .any(|f| apart(problem, &f.outcome.local_rotations, &rotations) <= options.distinct)
            {
                continue;
            }
        }
        solves += 1;
        let (outcome, time_us, known_work) = first.take().map_or_else(
            || {
                let clock = Instant::now();
                let from = &roots[root];
                let outcome = crate::ik::search(
                    &LimbProblem {
                        start: from,
                        ..*problem
                    },
                    &prefix,
                    order,
                );
                (outcome, clock.elapsed().as_secs_f64() * 1e6, None)
            },
            |f| (f.outcome, f.time_us, Some(f.work)),
        );
        // Children: flip each choice made after the prefix; the deepest is explored first.
        for i in prefix.len()..outcome.decisions.len() {
            let mut child = outcome.decisions[..i].to_vec();
            child.push(1 - outcome.decisions[i]);
            stack.push((child, root, Some(outcome.root_first)));
        }
        if solves == 1 && goals.len() > 1 {
            for order in crate::ik::depth_orders(problem, start) {
                roots.push(order);
                stack.push((Vec::new(), roots.len() - 1, None));
            }
        }
        let distinct = |s: &LimbSolution| {
            apart(
                problem,
                &s.outcome.local_rotations,
                &outcome.local_rotations,
            ) > options.distinct
        };
        if outcome.converged {
            if found.iter().all(distinct) {
                // Without via marks, each solution's other depth order (its own order is
                // a root that is found already, and is passed over when popped).
                if goals.len() == 1 {
                    let posed = start.with_rotations(&chain.joints, &outcome.local_rotations);
                    for order in crate::ik::depth_orders(problem, &posed) {
                        roots.push(order);
                        stack.push((Vec::new(), roots.len() - 1, None));
                    }
                }
                let work = known_work.unwrap_or_else(|| cost(&outcome));
                found.push(LimbSolution {
                    outcome,
                    work,
                    time_us,
                    off_pole: false,
                });
            }
        } else if best_failure
            .as_ref()
            .is_none_or(|b| outcome.error_m < b.outcome.error_m)
        {
            let work = known_work.unwrap_or_else(|| cost(&outcome));
            best_failure = Some(LimbSolution {
                outcome,
                work,
                time_us,
                off_pole: false,
            });
        }
    }
    if found.is_empty() {
        found.extend(best_failure);
    }
    order_by_fit_then_work(&mut found, |f| f.outcome.error_px, |f| f.work.work_j);
    found
}

/// Whether a solution with reprojection error `error_px` fits the marks as well as the
/// best one (`best_px`): within 1 px or 10 %. Solutions are ranked by work among those
/// that fit as well as the best, and those that fit worse (a via mark given up so the end
/// effector reaches its ray) come after.
pub fn fits_as_well(error_px: f64, best_px: f64) -> bool {
    error_px <= best_px + (0.1 * best_px).max(1.0)
}

/// A cost larger than any work and smaller than a worse fit's: a limb solution whose
/// middle joint is off its pole's side ranks after every one on it that fits as well.
pub(crate) const OFF_POLE_J: f64 = 1e6;

/// A limb's `solutions` with its pole hint applied: each swivelled toward the `pole`
/// ([`crate::ik::toward_pole`]) and its work measured again; those that became one
/// configuration merged; ordered by fit, then the pole's side, then work.
pub(crate) fn toward_pole(
    problem: &LimbProblem<'_>,
    start_frames: &[Isometry3<f64>],
    carried: &[usize],
    solutions: Vec<LimbSolution>,
    pole: &Vector2<f64>,
) -> Vec<LimbSolution> {
    let mut out: Vec<LimbSolution> = Vec::with_capacity(solutions.len());
    for s in solutions {
        let outcome = crate::ik::toward_pole(problem, &s.outcome, pole);
        if out.iter().any(|o| {
            apart(
                problem,
                &o.outcome.local_rotations,
                &outcome.local_rotations,
            ) <= problem.options.distinct
        }) {
            continue;
        }
        let work = limb_work(
            problem.skeleton,
            problem.start,
            start_frames,
            carried,
            problem.chain,
            &outcome.local_rotations,
        );
        let off_pole = crate::ik::off_pole(problem, &outcome.local_rotations, pole);
        out.push(LimbSolution {
            outcome,
            work,
            off_pole,
            ..s
        });
    }
    order_by_fit_then_work(
        &mut out,
        |f| f.outcome.error_px,
        |f| f.work.work_j + if f.off_pole { OFF_POLE_J } else { 0.0 },
    );
    out
}

/// Where [`enumerate_limb`]'s restarts put the limb's hinges, as fractions of their ranges.
const RESTARTS: [f64; 3] = [0.8, 0.2, 0.5];

/// `start` with every hinge of `chain` at `fraction` of its range.
fn with_hinges_at(skeleton: &Skeleton, start: &Pose, chain: &Chain, fraction: f64) -> Pose {
    let mut pose = start.clone();
    for &j in &chain.joints {
        if let JointLimit::Hinge(h) = &skeleton.joint(j).limit {
            let angle = h.range[0] + fraction * (h.range[1] - h.range[0]);
            pose.local_rotations[j] =
                skeleton.joint(j).rest_rotation * UnitQuaternion::from_axis_angle(&h.axis, angle);
        }
    }
    pose
}

/// The work to pose `chain` with `local_rotations` from `start` (whose frames are
/// `start_frames`), over `carried`: the limb and everything it carries.
pub(crate) fn limb_work(
    skeleton: &Skeleton,
    start: &Pose,
    start_frames: &[Isometry3<f64>],
    carried: &[usize],
    chain: &Chain,
    local_rotations: &[UnitQuaternion<f64>],
) -> Work {
    // Only the carried joints move: their frames alone are composed again.
    let end = start.with_rotations(&chain.joints, local_rotations);
    let mut end_frames = start_frames.to_vec();
    skeleton.forward_joints(&end, &mut end_frames, carried.iter().copied());
    physical_work(skeleton, start_frames, &end_frames, carried)
}

/// Orders `items` by fit, then work: least work first among those that fit the marks as
/// well as the best ([`fits_as_well`]), then the rest, least work first.
pub(crate) fn order_by_fit_then_work<T>(
    items: &mut [T],
    error_px: impl Fn(&T) -> f64,
    work_j: impl Fn(&T) -> f64,
) {
    let best = items.iter().map(&error_px).fold(f64::INFINITY, f64::min);
    items.sort_by(|a, b| {
        let key = |s: &T| (!fits_as_well(error_px(s), best), work_j(s));
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
}

/// How far apart two configurations of the problem's limb put its joints: the largest
/// distance between the same joint's positions, over the chain's length. Twists that move
/// no joint (about a bone, or the swivel's when the marks pin it) are one configuration.
fn apart(problem: &LimbProblem<'_>, a: &[UnitQuaternion<f64>], b: &[UnitQuaternion<f64>]) -> f64 {
    let LimbProblem {
        skeleton,
        start,
        chain,
        ..
    } = *problem;
    let at =
        |r: &[UnitQuaternion<f64>]| skeleton.positions(&start.with_rotations(&chain.joints, r));
    let (pa, pb) = (at(a), at(b));
    let most = chain.joints[1..]
        .iter()
        .chain(std::iter::once(&chain.effector))
        .map(|&j| (pa[j] - pb[j]).norm())
        .fold(0.0, f64::max);
    most / chain.length(skeleton).max(f64::MIN_POSITIVE)
}

/// The `count` cheapest ways to pick one entry from each list of `costs` (each list sorted
/// ascending), cheapest total first: a best-first search, not the full product.
pub fn best_combinations(costs: &[Vec<f64>], count: usize) -> Vec<Vec<usize>> {
    if costs.iter().any(|c| c.is_empty()) {
        return Vec::new();
    }
    let total = |pick: &Vec<usize>| pick.iter().zip(costs).map(|(&i, c)| c[i]).sum::<f64>();
    let start = vec![0; costs.len()];
    let mut heap = BinaryHeap::from([(Reverse(Ordered(total(&start))), start.clone())]);
    let mut seen = HashSet::from([start]);
    let mut out = Vec::new();
    while let Some((_, pick)) = heap.pop() {
        for limb in 0..costs.len() {
            if pick[limb] + 1 < costs[limb].len() {
                let mut next = pick.clone();
                next[limb] += 1;
                if seen.insert(next.clone()) {
                    heap.push((Reverse(Ordered(total(&next))), next));
                }
            }
        }
        out.push(pick);
        if out.len() >= count {
            break;
        }
    }
    out
}

/// An `f64` ordered by `total_cmp`, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ordered(f64);
impl Eq for Ordered {}
impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_come_cheapest_first_and_match_brute_force() {
        let costs = vec![vec![1.0, 2.0, 7.0], vec![0.5, 0.6], vec![3.0, 3.1, 3.2]];
        let picks = best_combinations(&costs, 18);
        let mut brute: Vec<f64> = Vec::new();
        for a in &costs[0] {
            for b in &costs[1] {
                for c in &costs[2] {
                    brute.push(a + b + c);
                }
            }
        }
        brute.sort_by(f64::total_cmp);
        let got: Vec<f64> = picks
            .iter()
            .map(|p| p.iter().zip(&costs).map(|(&i, c)| c[i]).sum())
            .collect();
        assert_eq!(got.len(), brute.len());
        for (g, b) in got.iter().zip(&brute) {
            assert!((g - b).abs() < 1e-12);
        }
    }
}
