//! The plausibility of a full-body solution (`docs/algorithms.md`, "Plausibility"): terms
//! in joules that add to the paper's physical work, so that among alternatives that fit
//! the marks alike the one a person would hold ranks first.
//!
//! - **Comfort**: each posed joint's [`strain`] (0 at its neutral, 1 on its limit),
//!   weighted by the weight it carries times its lever arm at rest (`m g l`): holding a
//!   joint on its limit costs as much as raising what it carries by its lever.
//! - **Self-intersection**: capsules around the segments ([`segment_capsule`]); the depth
//!   by which two of them overlap beyond their overlap at rest, times the body's weight
//!   (`M g`): a body cannot pass through itself, and 1 cm costs about what raising an arm
//!   by 20 cm does. Segments next to each other in the hierarchy (parent and child or
//!   grandchild) are not compared: they meet at a joint.
//! - **Balance**: when both feet are marked and stand on one level, the horizontal
//!   distance of the centre of mass outside their support ([`outside_support_m`]), times
//!   the body's weight: the moment that would topple it, over one radian. The support is
//!   half a foot around the feet, widened by how far a camera tilted by up to 15° could
//!   move the centre of mass across the picture's up ([`GRAVITY_TILT_RAD`]).
//!
//! - **Prior**: the limbs' surprise under the pose prior learned from motion capture
//!   ([`LimbPrior`], when the skeleton has one), times [`PRIOR_J_PER_NAT`].
//!
//! Comfort, the prior and the intersections of a limb with itself and with the unposed body are
//! separable per limb; the intersections between limbs and the balance depend on the
//! combination, and are added for the best combinations by the separable cost only
//! ([`crate::solve`]).

use crate::balance::outside_support_m;
use crate::capsule::Capsule;
use crate::comfort::strain;
use crate::ik::Chain;
use crate::metrics::GRAVITY;
use crate::prior::LimbPrior;
use crate::skeleton::{Pose, Skeleton};
use crate::solutions::LimbSolution;
use nalgebra::{Isometry3, Point3, Vector3};

/// The plausibility terms of a solution, joules (their sum adds to the work).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Plausibility {
    /// The centre of mass outside the feet's support, times the body's weight.
    pub balance_j: f64,
    /// The segments' overlap beyond the rest pose's, times the body's weight.
    pub intersection_j: f64,
    /// The posed joints' strains, each times the weight it carries and its lever arm.
    pub comfort_j: f64,
    /// The limbs' surprise under the learned pose prior, times [`PRIOR_J_PER_NAT`].
    pub prior_j: f64,
}

impl Plausibility {
    /// The sum of the terms.
    ///
    /// ```
    /// use sketchpose_core::Plausibility;
    /// let p = Plausibility { balance_j: 1.0, intersection_j: 2.0, comfort_j: 0.5, prior_j: 0.25 };
    /// assert_eq!(p.total_j(), 3.75);
    /// ```
    pub fn total_j(&self) -> f64 {
        self.balance_j + self.intersection_j + self.comfort_j + self.prior_j
    }
}

impl std::ops::Add for Plausibility {
    type Output = Plausibility;
    fn add(self, o: Plausibility) -> Plausibility {
        Plausibility {
            balance_j: self.balance_j + o.balance_j,
            intersection_j: self.intersection_j + o.intersection_j,
            comfort_j: self.comfort_j + o.comfort_j,
            prior_j: self.prior_j + o.prior_j,
        }
    }
}

/// The plausibility terms of `pose`, whose limbs, those of the end effectors `targets`,
/// were posed from `start`: `pose` is `start` but for the rotations of those limbs' chains
/// (any other difference is not seen). The terms are those [`crate::solve`] reports.
///
/// ```
/// use sketchpose_core::*;
/// # use nalgebra::{Isometry3, UnitQuaternion, Vector3};
/// # let joint = |name: &str, parent, offset: [f64; 3], kg: f64, torso| Joint {
/// #     name: name.into(),
/// #     parent,
/// #     offset: Vector3::from(offset),
/// #     rest_rotation: UnitQuaternion::identity(),
/// #     segment: Segment { mass_kg: kg, com_local: Vector3::new(0.0, 0.0, 0.0) },
/// #     limit: JointLimit::Free,
/// #     torso,
/// # };
/// // A trunk and one arm: at rest nothing overlaps more than at rest, nothing is strained.
/// let skeleton = Skeleton::new(vec![
///     joint("hips", None, [0.0, 1.0, 0.0], 30.0, true),
///     joint("chest", Some(0), [0.0, 0.5, 0.0], 0.0, true),
///     joint("arm", Some(1), [0.3, 0.0, 0.0], 2.0, false),
///     joint("hand", Some(2), [0.5, 0.0, 0.0], 0.0, false),
/// ])?;
/// let rest = skeleton.rest_pose(Isometry3::identity());
/// let terms = plausibility(&skeleton, &rest, &rest, &[3])?;
/// assert_eq!(terms.total_j(), 0.0);
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn plausibility(
    skeleton: &Skeleton,
    start: &Pose,
    pose: &Pose,
    targets: &[usize],
) -> Result<Plausibility, crate::Error> {
    let chains = targets
        .iter()
        .enumerate()
        .map(|(i, &t)| Chain::for_effector(skeleton, t, &format!("targets[{i}]")))
        .collect::<Result<Vec<Chain>, _>>()?;
    let solutions: Vec<[LimbSolution; 1]> = chains
        .iter()
        .map(|c| {
            [LimbSolution {
                outcome: crate::ik::LimbOutcome {
                    local_rotations: c.joints.iter().map(|&j| pose.local_rotations[j]).collect(),
                    converged: true,
                    iterations: 0,
                    error_m: 0.0,
                    error_px: 0.0,
                    decisions: Vec::new(),
                    root_first: true,
                },
                work: crate::metrics::Work::default(),
                time_us: 0.0,
                off_pole: false,
            }]
        })
        .collect();
    let views: Vec<LimbView<'_>> = targets
        .iter()
        .zip(&chains)
        .zip(&solutions)
        .map(|((&target, chain), s)| LimbView {
            target,
            chain,
            solutions: s,
        })
        .collect();
    let start_frames = skeleton.forward(start);
    Ok(Scorer::new(skeleton, start, &start_frames, &views).score(&vec![0; targets.len()]))
}

/// What one nat of a limb's surprise under the learned pose prior costs, joules: about
/// what raising a forearm and hand (2 kg) by half a metre does, so that among alternatives
/// that fit alike the one people hold more often ranks first unless it costs far more
/// work. Chosen on the prior's training clips only (`docs/algorithms.md`, "Pose prior").
pub const PRIOR_J_PER_NAT: f64 = 10.0;

/// Body density, kg/m^3 (whole-body density is about 1.0 to 1.1 g/cm^3; Dempster 1955).
const DENSITY_KG_M3: f64 = 1000.0;

/// Half a foot's length, as a share of the rest joints' height span (toe to skull base,
/// about 0.89 of stature): de Leva's foot is 0.148 of stature, so about 0.083 of the span.
const SUPPORT_MARGIN_PER_SPAN: f64 = 0.08;

/// How far the picture's up may be from gravity's (a camera pitched or rolled by this
/// much, as hand-held photographs are), radians: the centre of mass, seen at a height `h`
/// above the feet, may then lie `h tan` of it further out than it seems, so the support
/// is widened by that much before the balance term counts.
const GRAVITY_TILT_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Two feet stand on one level when their heights differ by at most this share of the
/// span (about 15 cm at 1.75 m: a kerb, not a stair of a ladder).
const LEVEL_PER_SPAN: f64 = 0.1;

/// A foot is a marked end effector within this share of the span above the lowest joint
/// at rest (ankles and toes, not knees or hanging hands).
const FOOT_PER_SPAN: f64 = 0.15;

/// The capsule around joint `index`'s segment in its own frame: its ends and radius, or
/// `None` for a joint without mass.
///
/// The axis runs from the joint to its first child when the segment's centre of mass lies
/// between them, else to twice the centre of mass (a segment symmetric about it: a hand,
/// the head). The radius is that of a cylinder of that length, the segment's mass and
/// body density ([`DENSITY_KG_M3`]), no wider than a sphere of that mass.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// use sketchpose_core::*;
/// let joint = |name: &str, parent, y: f64, kg: f64| Joint {
///     name: name.into(),
///     parent,
///     offset: Vector3::new(0.0, y, 0.0),
///     rest_rotation: UnitQuaternion::identity(),
///     segment: Segment { mass_kg: kg, com_local: Vector3::new(0.0, -0.15, 0.0) },
///     limit: JointLimit::Free,
///     torso: false,
/// };
/// let s = Skeleton::new(vec![joint("arm", None, 0.0, 2.0), joint("elbow", Some(0), -0.3, 0.0)])?;
/// // 2 kg over 0.3 m: r = sqrt(2 / (1000 pi 0.3)), about 4.6 cm.
/// let (a, b, r) = segment_capsule(&s, 0).unwrap();
/// assert!((b - a - Vector3::new(0.0, -0.3, 0.0)).norm() < 1e-12);
/// assert!((r - (2.0 / (1000.0 * std::f64::consts::PI * 0.3)).sqrt()).abs() < 1e-12);
/// assert!(segment_capsule(&s, 1).is_none());
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn segment_capsule(
    skeleton: &Skeleton,
    index: usize,
) -> Option<(Point3<f64>, Point3<f64>, f64)> {
    let segment = &skeleton.joint(index).segment;
    if segment.mass_kg <= 0.0 {
        return None;
    }
    let com = segment.com_local;
    let to_child = skeleton
        .children(index)
        .first()
        .map(|&c| skeleton.joint(c).offset)
        .filter(|v| {
            let t = com.dot(v) / v.norm_squared().max(1e-300);
            t > 0.0 && t < 1.0
        });
    let end = to_child.unwrap_or(com * 2.0);
    let sphere = (3.0 * segment.mass_kg / (4.0 * std::f64::consts::PI * DENSITY_KG_M3)).cbrt();
    let length = end.norm();
    let radius = if length > 0.0 {
        (segment.mass_kg / (DENSITY_KG_M3 * std::f64::consts::PI * length))
            .sqrt()
            .min(sphere)
    } else {
        sphere
    };
    Some((Point3::origin(), Point3::from(end), radius))
}

/// A segment's capsule model: its joint, its ends in the joint's frame and radius.
struct CapsuleModel {
    joint: usize,
    a: Point3<f64>,
    b: Point3<f64>,
    radius_m: f64,
}

impl CapsuleModel {
    fn at(&self, frames: &[Isometry3<f64>]) -> Capsule {
        let f = &frames[self.joint];
        Capsule {
            a: f * self.a,
            b: f * self.b,
            radius_m: self.radius_m,
        }
    }
}

/// What one limb solution contributes: its capsules in the world, its mass moment and
/// effector, and its separable terms.
struct SolutionTerms {
    capsules: Vec<Capsule>,
    /// Sum of mass times centre of mass over the joints it carries (world, kg m).
    moment: Vector3<f64>,
    effector: Point3<f64>,
    separable: Plausibility,
}

/// Two limbs' capsule pairs to compare, with each pair's overlap at rest, and the
/// overlap found for each pair of their solutions so far.
struct LimbPair {
    limbs: [usize; 2],
    pairs: Vec<(usize, usize, f64)>,
    found: Vec<Option<f64>>,
}

/// A posed limb as the scorer reads it: its effector, its chain and its solutions.
pub(crate) struct LimbView<'a> {
    pub(crate) target: usize,
    pub(crate) chain: &'a Chain,
    pub(crate) solutions: &'a [LimbSolution],
}

/// Scores the combinations of one request's limb solutions.
pub(crate) struct Scorer {
    weight_n: f64,
    mass_kg: f64,
    /// Mass moment of the joints no limb moves (world, kg m).
    still_moment: Vector3<f64>,
    solutions: Vec<Vec<SolutionTerms>>,
    pairs: Vec<LimbPair>,
    /// The limbs of two feet, when two are marked.
    feet: Option<[usize; 2]>,
    level_m: f64,
    margin_m: f64,
}

impl Scorer {
    /// The terms of every limb solution of `limbs`, posed from `start` (whose frames are
    /// `start_frames`), and what the combinations need.
    pub(crate) fn new(
        skeleton: &Skeleton,
        start: &Pose,
        start_frames: &[Isometry3<f64>],
        limbs: &[LimbView<'_>],
    ) -> Self {
        let n = skeleton.len();
        // The limb that moves each joint (parents come before children).
        let mut owner: Vec<Option<usize>> = vec![None; n];
        for j in 0..n {
            owner[j] = limbs
                .iter()
                .position(|l| l.chain.joints[0] == j)
                .or_else(|| skeleton.joint(j).parent.and_then(|p| owner[p]));
        }
        let models: Vec<CapsuleModel> = (0..n)
            .filter_map(|j| {
                segment_capsule(skeleton, j).map(|(a, b, radius_m)| CapsuleModel {
                    joint: j,
                    a,
                    b,
                    radius_m,
                })
            })
            .collect();
        let near = |i: usize, j: usize| {
            let up = |k: usize, steps: usize| {
                let mut at = Some(k);
                for _ in 0..steps {
                    at = at.and_then(|a| skeleton.joint(a).parent);
                }
                at
            };
            i == j
                || [1, 2]
                    .iter()
                    .any(|&s| up(i, s) == Some(j) || up(j, s) == Some(i))
        };
        let rest_capsules: Vec<Capsule> = models.iter().map(|m| m.at(start_frames)).collect();
        let rest_overlap = |a: usize, b: usize| rest_capsules[a].penetration_m(&rest_capsules[b]);
        let still: Vec<usize> = (0..models.len())
            .filter(|&c| owner[models[c].joint].is_none())
            .collect();
        let of_limb: Vec<Vec<usize>> = (0..limbs.len())
            .map(|l| {
                (0..models.len())
                    .filter(|&c| owner[models[c].joint] == Some(l))
                    .collect()
            })
            .collect();
        let comparable = |a: usize, b: usize| !near(models[a].joint, models[b].joint);

        // Mass and mass moment of each joint's subtree at rest, for comfort's weights.
        let coms = skeleton.centres_of_mass(start_frames);
        let mut sub_mass: Vec<f64> = skeleton
            .joints()
            .iter()
            .map(|j| j.segment.mass_kg)
            .collect();
        let mut sub_moment: Vec<Vector3<f64>> =
            (0..n).map(|j| coms[j].coords * sub_mass[j]).collect();
        for j in (1..n).rev() {
            if let Some(p) = skeleton.joint(j).parent {
                sub_mass[p] += sub_mass[j];
                let m = sub_moment[j];
                sub_moment[p] += m;
            }
        }
        let lever_weight = |j: usize| {
            if sub_mass[j] <= 0.0 {
                return 0.0;
            }
            let at: Point3<f64> = start_frames[j].translation.vector.into();
            let lever = (Point3::from(sub_moment[j] / sub_mass[j]) - at).norm();
            sub_mass[j] * GRAVITY * lever
        };
        let mass_kg = sub_mass[0];
        let weight_n = mass_kg * GRAVITY;

        let mut still_moment = sub_moment[0];
        let solutions: Vec<Vec<SolutionTerms>> = limbs
            .iter()
            .enumerate()
            .map(|(l, limb)| {
                let root = limb.chain.joints[0];
                still_moment -= sub_moment[root];
                let carried = skeleton.subtree(root);
                let weights: Vec<f64> =
                    limb.chain.joints.iter().map(|&j| lever_weight(j)).collect();
                let own = &of_limb[l];
                // The priors of the limbs this one moves: their middle and end joints.
                let limb_priors: Vec<&LimbPrior> = skeleton
                    .priors()
                    .iter()
                    .filter(|p| p.joints[1..].iter().all(|j| carried.contains(j)))
                    .collect();
                let self_pairs: Vec<(usize, usize, f64)> = own
                    .iter()
                    .enumerate()
                    .flat_map(|(k, &a)| own[k + 1..].iter().map(move |&b| (a, b)))
                    .chain(own.iter().flat_map(|&a| still.iter().map(move |&b| (a, b))))
                    .filter(|&(a, b)| comparable(a, b))
                    .map(|(a, b)| (a, b, rest_overlap(a, b)))
                    .collect();
                limb.solutions
                    .iter()
                    .map(|s| {
                        let pose =
                            start.with_rotations(&limb.chain.joints, &s.outcome.local_rotations);
                        let mut frames = start_frames.to_vec();
                        skeleton.forward_joints(&pose, &mut frames, carried.iter().copied());
                        let mut capsules = rest_capsules.clone();
                        for &c in own {
                            capsules[c] = models[c].at(&frames);
                        }
                        let intersection: f64 = self_pairs
                            .iter()
                            .map(|&(a, b, rest)| {
                                (capsules[a].penetration_m(&capsules[b]) - rest).max(0.0)
                            })
                            .sum();
                        let comfort: f64 = limb
                            .chain
                            .joints
                            .iter()
                            .zip(&s.outcome.local_rotations)
                            .zip(&weights)
                            .map(|((&j, q), w)| {
                                let joint = skeleton.joint(j);
                                let delta = joint.rest_rotation.inverse() * q;
                                w * strain(&joint.limit, &delta, skeleton.bone(j))
                            })
                            .sum();
                        let moment = carried
                            .iter()
                            .map(|&j| {
                                let m = skeleton.joint(j).segment.mass_kg;
                                (frames[j] * Point3::from(skeleton.joint(j).segment.com_local))
                                    .coords
                                    * m
                            })
                            .sum();
                        SolutionTerms {
                            capsules,
                            moment,
                            effector: frames[limb.target].translation.vector.into(),
                            separable: Plausibility {
                                balance_j: 0.0,
                                intersection_j: weight_n * intersection,
                                comfort_j: comfort,
                                prior_j: PRIOR_J_PER_NAT
                                    * limb_priors
                                        .iter()
                                        .filter_map(|p| {
                                            let at = |j: usize| frames[j].translation.vector.into();
                                            p.features(at).map(|f| p.surprise(&f))
                                        })
                                        .sum::<f64>(),
                            },
                        }
                    })
                    .collect()
            })
            .collect();

        let mut pairs = Vec::new();
        for a in 0..limbs.len() {
            for b in a + 1..limbs.len() {
                let list: Vec<(usize, usize, f64)> = of_limb[a]
                    .iter()
                    .flat_map(|&x| of_limb[b].iter().map(move |&y| (x, y)))
                    .filter(|&(x, y)| comparable(x, y))
                    .map(|(x, y)| (x, y, rest_overlap(x, y)))
                    .collect();
                if !list.is_empty() {
                    pairs.push(LimbPair {
                        limbs: [a, b],
                        pairs: list,
                        found: vec![None; limbs[a].solutions.len() * limbs[b].solutions.len()],
                    });
                }
            }
        }

        // Feet: the two lowest marked effectors near the lowest joint at rest.
        let rest = skeleton.positions(&skeleton.rest_pose(Isometry3::identity()));
        let (low, high) = rest
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        let span = (high - low).max(0.0);
        let mut feet: Vec<usize> = (0..limbs.len())
            .filter(|&l| rest[limbs[l].target].y <= low + FOOT_PER_SPAN * span)
            .collect();
        feet.sort_by(|&a, &b| rest[limbs[a].target].y.total_cmp(&rest[limbs[b].target].y));
        Scorer {
            weight_n,
            mass_kg,
            still_moment,
            solutions,
            pairs,
            feet: (feet.len() >= 2).then(|| [feet[0], feet[1]]),
            level_m: LEVEL_PER_SPAN * span,
            margin_m: SUPPORT_MARGIN_PER_SPAN * span,
        }
    }

    /// The separable terms of limb `limb`'s solution `pick`.
    pub(crate) fn separable(&self, limb: usize, pick: usize) -> Plausibility {
        self.solutions[limb][pick].separable
    }

    /// All the terms of the combination `picks` (one solution per limb).
    pub(crate) fn score(&mut self, picks: &[usize]) -> Plausibility {
        let mut total = picks
            .iter()
            .enumerate()
            .map(|(l, &p)| self.solutions[l][p].separable)
            .fold(Plausibility::default(), |a, b| a + b);
        for pair in &mut self.pairs {
            let [a, b] = pair.limbs;
            let slot = picks[a] * self.solutions[b].len() + picks[b];
            let (sa, sb) = (&self.solutions[a][picks[a]], &self.solutions[b][picks[b]]);
            let overlap = *pair.found[slot].get_or_insert_with(|| {
                pair.pairs
                    .iter()
                    .map(|&(x, y, rest)| {
                        (sa.capsules[x].penetration_m(&sb.capsules[y]) - rest).max(0.0)
                    })
                    .sum()
            });
            total.intersection_j += self.weight_n * overlap;
        }
        if let Some([l, r]) = self.feet {
            let (left, right) = (
                &self.solutions[l][picks[l]].effector,
                &self.solutions[r][picks[r]].effector,
            );
            if (left.y - right.y).abs() <= self.level_m && self.mass_kg > 0.0 {
                let moment = picks
                    .iter()
                    .enumerate()
                    .map(|(l, &p)| self.solutions[l][p].moment)
                    .fold(self.still_moment, |a, b| a + b);
                let com = Point3::from(moment / self.mass_kg);
                let height = (com.y - (left.y + right.y) / 2.0).max(0.0);
                let margin = self.margin_m + height * GRAVITY_TILT_RAD.tan();
                total.balance_j = self.weight_n * outside_support_m(&com, left, right, margin);
            }
        }
        total
    }
}
