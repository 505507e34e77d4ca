//! The articulated actor: hierarchy, rest pose, segments and forward kinematics.
//!
//! Composition order (as in Blender's `IK_solver.h`): for joint `j` with parent `p`,
//! `world_from_joint[j] = world_from_joint[p] * translate(offset_j) * rotate(local_j)`,
//! where `local_j = rest_rotation_j * delta_j` and limits constrain `delta_j`.
//! The root's parent frame is the pose's `world_from_model` placement.

use crate::error::Error;
use crate::limits::{Bounds, JointLimit};
use crate::prior::LimbPrior;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// A body segment carried by a joint: its mass and centre of mass in the joint's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub mass_kg: f64,
    pub com_local: Vector3<f64>,
}

/// One joint of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    /// Index of the parent joint; `None` only for the root (index 0).
    pub parent: Option<usize>,
    /// The joint's position in its parent's frame (metres); for the root, in the model frame.
    pub offset: Vector3<f64>,
    /// The joint frame's rotation relative to its parent frame in the rest pose.
    pub rest_rotation: UnitQuaternion<f64>,
    pub segment: Segment,
    pub limit: JointLimit,
    /// Part of the rigid torso used for orientation.
    pub torso: bool,
}

/// A validated hierarchy, parents before children, with derived bone directions.
#[derive(Debug, Clone)]
pub struct Skeleton {
    joints: Vec<Joint>,
    children: Vec<Vec<usize>>,
    bones: Vec<Unit<Vector3<f64>>>,
    /// Each joint's limit bounds, as the admission test compares them.
    bounds: Vec<Bounds>,
    /// The limbs' learned priors (none unless given, [`Skeleton::with_priors`]).
    priors: Vec<LimbPrior>,
}

/// A configuration of the actor: where the model sits in the world and every joint's
/// local rotation (relative to its parent frame, rest rotation included).
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub world_from_model: Isometry3<f64>,
    pub local_rotations: Vec<UnitQuaternion<f64>>,
}

impl Pose {
    /// This pose with `joints[i]` given the local rotation `rotations[i]`.
    pub fn with_rotations(&self, joints: &[usize], rotations: &[UnitQuaternion<f64>]) -> Pose {
        let mut pose = self.clone();
        for (&j, q) in joints.iter().zip(rotations) {
            pose.local_rotations[j] = *q;
        }
        pose
    }
}

impl Skeleton {
    /// Validates `joints`: one root at index 0, parents before children, unique names,
    /// finite numbers, non-negative masses, well-formed limits.
    pub fn new(joints: Vec<Joint>) -> Result<Self, Error> {
        let bad = |reason: String| Error::InvalidSkeleton { reason };
        if joints.is_empty() {
            return Err(bad("it has no joints".into()));
        }
        let mut children = vec![Vec::new(); joints.len()];
        let mut names = std::collections::HashSet::new();
        for (i, j) in joints.iter().enumerate() {
            if !names.insert(j.name.as_str()) {
                return Err(bad(format!("joint name {} is used twice", j.name)));
            }
            match (i, j.parent) {
                (0, None) => {}
                (0, Some(_)) => return Err(bad("the first joint must be the root".into())),
                (_, None) => {
                    return Err(bad(format!(
                        "{} has no parent; only the first joint may be the root",
                        j.name
                    )))
                }
                (_, Some(p)) if p >= i => {
                    return Err(bad(format!(
                        "{} comes before its parent; list parents first",
                        j.name
                    )))
                }
                (_, Some(p)) => children[p].push(i),
            }
            let finite = j
                .offset
                .iter()
                .chain(j.segment.com_local.iter())
                .all(|v| v.is_finite())
                && j.rest_rotation.coords.iter().all(|v| v.is_finite())
                && j.segment.mass_kg.is_finite();
            if !finite {
                return Err(bad(format!("{} has a non-finite number", j.name)));
            }
            if j.segment.mass_kg < 0.0 {
                return Err(bad(format!("{} has a negative mass", j.name)));
            }
            j.limit
                .validate()
                .map_err(|e| bad(format!("{}: {e}", j.name)))?;
        }
        let bones = (0..joints.len())
            .map(|i| {
                let toward = match children[i].first() {
                    Some(&c) => joints[c].offset,
                    // A leaf continues its parent's bone, expressed in its own rest frame.
                    None => joints[i].rest_rotation.inverse() * joints[i].offset,
                };
                Unit::try_new(toward, 1e-12).unwrap_or(Vector3::y_axis())
            })
            .collect();
        let bounds = joints.iter().map(|j| j.limit.bounds()).collect();
        Ok(Self {
            joints,
            children,
            bones,
            bounds,
            priors: Vec::new(),
        })
    }

    /// The same actor with the limbs' learned priors (the plausibility's `prior_j`), each
    /// checked to name joints of this skeleton; a bone-scaled copy keeps them.
    pub fn with_priors(mut self, priors: Vec<LimbPrior>) -> Result<Self, Error> {
        let n = self.joints.len();
        if let Some(p) = priors
            .iter()
            .find(|p| p.joints.iter().chain(&p.frame).any(|&j| j >= n))
        {
            return Err(Error::InvalidSkeleton {
                reason: format!(
                    "a pose prior names joint {}, beyond its {n} joints",
                    p.joints.iter().chain(&p.frame).max().copied().unwrap_or(0)
                ),
            });
        }
        self.priors = priors;
        Ok(self)
    }

    /// The limbs' learned priors.
    pub fn priors(&self) -> &[LimbPrior] {
        &self.priors
    }

    /// The same actor with each joint's offset (the bone from its parent) multiplied by
    /// `scales[j]`, and the centre of mass of a segment whose one bone is scaled moved
    /// along with it; masses, rotations and limits are kept. Bone lengths are then exactly
    /// the rest lengths times the factors.
    ///
    /// ```
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// use sketchpose_core::{Joint, JointLimit, Segment, Skeleton};
    /// let joint = |name: &str, parent, y: f64| Joint {
    ///     name: name.into(),
    ///     parent,
    ///     offset: Vector3::new(0.0, y, 0.0),
    ///     rest_rotation: UnitQuaternion::identity(),
    ///     segment: Segment { mass_kg: 1.0, com_local: Vector3::new(0.0, -0.2, 0.0) },
    ///     limit: JointLimit::Free,
    ///     torso: false,
    /// };
    /// let leg = Skeleton::new(vec![joint("hip", None, 1.0), joint("knee", Some(0), -0.4)])?;
    /// let short = leg.with_bone_scales(&[1.0, 0.5]);
    /// assert_eq!(short.joint(1).offset.y, -0.2);
    /// assert_eq!(short.joint(0).segment.com_local.y, -0.1);
    /// # Ok::<(), sketchpose_core::Error>(())
    /// ```
    pub fn with_bone_scales(&self, scales: &[f64]) -> Skeleton {
        let mut scaled = self.clone();
        for (j, &factor) in scales.iter().enumerate() {
            if factor == 1.0 {
                continue;
            }
            scaled.joints[j].offset *= factor;
            if let Some(p) = self.joints[j]
                .parent
                .filter(|&p| self.children[p].len() == 1)
            {
                scaled.joints[p].segment.com_local *= factor;
            }
        }
        scaled
    }

    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    pub fn len(&self) -> usize {
        self.joints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    pub fn joint(&self, index: usize) -> &Joint {
        &self.joints[index]
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn children(&self, index: usize) -> &[usize] {
        &self.children[index]
    }

    /// The rest bone direction of a joint in its own rest frame (towards its first child).
    pub fn bone(&self, index: usize) -> &Unit<Vector3<f64>> {
        &self.bones[index]
    }

    /// Joint `index`'s limit bounds for [`crate::JointLimit::admits_within`].
    pub(crate) fn bounds(&self, index: usize) -> &Bounds {
        &self.bounds[index]
    }

    /// The total mass of all segments.
    pub fn mass_kg(&self) -> f64 {
        self.joints.iter().map(|j| j.segment.mass_kg).sum()
    }

    /// `index` and every joint below it, in hierarchy order.
    pub fn subtree(&self, index: usize) -> Vec<usize> {
        let mut inside = vec![false; self.len()];
        inside[index] = true;
        let mut out = vec![index];
        for i in index + 1..self.len() {
            if let Some(p) = self.joints[i].parent {
                if inside[p] {
                    inside[i] = true;
                    out.push(i);
                }
            }
        }
        out
    }

    /// Whether `ancestor` is a strict ancestor of `index`.
    pub fn is_ancestor(&self, ancestor: usize, index: usize) -> bool {
        let mut j = self.joints[index].parent;
        while let Some(p) = j {
            if p == ancestor {
                return true;
            }
            j = self.joints[p].parent;
        }
        false
    }

    /// The rest pose placed by `world_from_model`.
    pub fn rest_pose(&self, world_from_model: Isometry3<f64>) -> Pose {
        Pose {
            world_from_model,
            local_rotations: self.joints.iter().map(|j| j.rest_rotation).collect(),
        }
    }

    /// `world_from_joint` for every joint of `pose`.
    ///
    /// ```
    /// use nalgebra::{Isometry3, UnitQuaternion, Vector3};
    /// use sketchpose_core::{Joint, JointLimit, Segment, Skeleton};
    /// let joint = |name: &str, parent, x: f64| Joint {
    ///     name: name.into(),
    ///     parent,
    ///     offset: Vector3::new(x, 0.0, 0.0),
    ///     rest_rotation: UnitQuaternion::identity(),
    ///     segment: Segment { mass_kg: 1.0, com_local: Vector3::zeros() },
    ///     limit: JointLimit::Free,
    ///     torso: false,
    /// };
    /// let s = Skeleton::new(vec![joint("root", None, 0.0), joint("tip", Some(0), 2.0)])?;
    /// // The root turned a quarter turn about Z carries its child from +X to +Y.
    /// let mut pose = s.rest_pose(Isometry3::translation(1.0, 0.0, 0.0));
    /// pose.local_rotations[0] =
    ///     UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    /// let frames = s.forward(&pose);
    /// assert!((frames[1].translation.vector - Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-12);
    /// # Ok::<(), sketchpose_core::Error>(())
    /// ```
    pub fn forward(&self, pose: &Pose) -> Vec<Isometry3<f64>> {
        debug_assert_eq!(pose.local_rotations.len(), self.len());
        let mut out = vec![Isometry3::identity(); self.len()];
        self.forward_joints(pose, &mut out, 0..self.len());
        out
    }

    /// Composes `world_from_joint[j]` of `pose` for each of `joints` (parents before
    /// children), reading every other joint's frame from `world_from_joint` as it is.
    pub(crate) fn forward_joints(
        &self,
        pose: &Pose,
        world_from_joint: &mut [Isometry3<f64>],
        joints: impl IntoIterator<Item = usize>,
    ) {
        for index in joints {
            let world_from_parent = self.joints[index]
                .parent
                .map_or(pose.world_from_model, |p| world_from_joint[p]);
            world_from_joint[index] = world_from_parent * self.parent_from_joint(pose, index);
        }
    }

    /// `world_from_joint` of joint `index` of `pose`, composed along its ancestors only.
    pub fn world_from_joint(&self, pose: &Pose, index: usize) -> Isometry3<f64> {
        let world_from_parent = self.joints[index]
            .parent
            .map_or(pose.world_from_model, |p| self.world_from_joint(pose, p));
        world_from_parent * self.parent_from_joint(pose, index)
    }

    fn parent_from_joint(&self, pose: &Pose, index: usize) -> Isometry3<f64> {
        parent_from_joint(&self.joints[index].offset, &pose.local_rotations[index])
    }

    /// Joint positions in the world for `pose`.
    pub fn positions(&self, pose: &Pose) -> Vec<Point3<f64>> {
        self.forward(pose)
            .iter()
            .map(|t| t.translation.vector.into())
            .collect()
    }

    /// Segment centres of mass in the world, given `world_from_joint` from [`Self::forward`].
    pub fn centres_of_mass(&self, world_from_joint: &[Isometry3<f64>]) -> Vec<Point3<f64>> {
        self.joints
            .iter()
            .zip(world_from_joint)
            .map(|(j, t)| t * Point3::from(j.segment.com_local))
            .collect()
    }
}

/// A joint's frame in its parent's: its offset, then its local rotation.
fn parent_from_joint(offset: &Vector3<f64>, rotation: &UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(*offset), *rotation)
}

/// `world_from_joint` of a bare joint tree, as a file describes one (no segments, no limits,
/// any number of roots): joint `j` has `parents[j]` (parents first; a root's parent is the
/// world), `offsets[j]` in its parent's frame and local rotation `rotations[j]`.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// // Two joints: the root at (1, 0, 0) turned a quarter turn about Z, its child 2 m along
/// // its own X, which the turn points along world Y.
/// let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
/// let frames = sketchpose_core::forward_tree(
///     &[None, Some(0)],
///     &[Vector3::new(1.0, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0)],
///     &[turn, UnitQuaternion::identity()],
/// )?;
/// assert!((frames[1].translation.vector - Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-12);
/// assert!(frames[1].rotation.angle_to(&turn) < 1e-12);
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn forward_tree(
    parents: &[Option<usize>],
    offsets: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
) -> Result<Vec<Isometry3<f64>>, Error> {
    let bad = |reason: String| Error::InvalidSkeleton { reason };
    if offsets.len() != parents.len() || rotations.len() != parents.len() {
        return Err(bad(format!(
            "{} parents, {} offsets and {} rotations must be as many",
            parents.len(),
            offsets.len(),
            rotations.len()
        )));
    }
    let mut out: Vec<Isometry3<f64>> = Vec::with_capacity(parents.len());
    for (j, parent) in parents.iter().enumerate() {
        let world_from_parent = match *parent {
            None => Isometry3::identity(),
            Some(p) if p < j => out[p],
            Some(_) => return Err(bad(format!("joint {j} comes before its parent"))),
        };
        out.push(world_from_parent * parent_from_joint(&offsets[j], &rotations[j]));
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod fixtures {
    use super::*;
    use crate::limits::{BallLimit, HingeLimit};
    use std::f64::consts::PI;

    fn joint(
        name: &str,
        parent: Option<usize>,
        offset: [f64; 3],
        mass: f64,
        limit: JointLimit,
        torso: bool,
    ) -> Joint {
        let o = Vector3::from(offset);
        Joint {
            name: name.into(),
            parent,
            offset: o,
            rest_rotation: UnitQuaternion::identity(),
            segment: Segment {
                mass_kg: mass,
                com_local: Vector3::zeros(),
            },
            limit,
            torso,
        }
    }

    /// A small humanoid for unit tests: torso, one arm with an elbow hinge, one leg.
    pub(crate) fn humanoid() -> Skeleton {
        let ball = |axis: Vector3<f64>, reference: Vector3<f64>, swing: f64| {
            JointLimit::Ball(BallLimit {
                axis: Unit::new_normalize(axis),
                reference: Unit::new_normalize(reference),
                swing: [swing, swing],
                twist: [-PI / 2.0, PI / 2.0],
            })
        };
        let mut joints = vec![
            joint("Hips", None, [0.0, 0.95, 0.0], 11.0, JointLimit::Free, true),
            joint(
                "Spine",
                Some(0),
                [0.0, 0.1, 0.01],
                12.0,
                JointLimit::Fixed,
                true,
            ),
            joint(
                "Spine1",
                Some(1),
                [0.0, 0.25, -0.02],
                12.0,
                JointLimit::Fixed,
                true,
            ),
            joint(
                "Neck",
                Some(2),
                [0.0, 0.18, 0.0],
                5.0,
                ball(Vector3::y(), Vector3::z(), 0.6),
                true,
            ),
            joint(
                "Head",
                Some(3),
                [0.0, 0.1, 0.02],
                0.0,
                JointLimit::Free,
                false,
            ),
            joint(
                "LeftShoulder",
                Some(2),
                [0.05, 0.15, 0.0],
                0.0,
                JointLimit::Fixed,
                true,
            ),
            joint(
                "LeftArm",
                Some(5),
                [0.13, 0.0, 0.0],
                2.0,
                ball(Vector3::new(1.0, 0.0, 0.5), Vector3::y(), 2.2),
                false,
            ),
            joint(
                "LeftForeArm",
                Some(6),
                [0.30, 0.0, 0.0],
                1.2,
                JointLimit::Hinge(HingeLimit {
                    axis: -Vector3::y_axis(),
                    range: [0.0, 2.5],
                }),
                false,
            ),
            joint(
                "LeftHand",
                Some(7),
                [0.26, 0.0, 0.0],
                0.5,
                JointLimit::Free,
                false,
            ),
            joint(
                "LeftUpLeg",
                Some(0),
                [0.09, -0.05, 0.0],
                10.0,
                ball(Vector3::new(0.0, -1.0, 0.6), Vector3::x(), 1.3),
                false,
            ),
            joint(
                "LeftLeg",
                Some(9),
                [0.0, -0.42, 0.0],
                3.2,
                JointLimit::Hinge(HingeLimit {
                    axis: Vector3::x_axis(),
                    range: [0.0, 2.4],
                }),
                false,
            ),
            joint(
                "LeftFoot",
                Some(10),
                [0.0, -0.42, 0.0],
                1.0,
                JointLimit::Free,
                false,
            ),
        ];
        // Centres of mass halfway down the limb segments.
        for j in &mut joints {
            j.segment.com_local = match j.name.as_str() {
                "LeftArm" => Vector3::new(0.15, 0.0, 0.0),
                "LeftForeArm" => Vector3::new(0.13, 0.0, 0.0),
                "LeftUpLeg" | "LeftLeg" => Vector3::new(0.0, -0.21, 0.0),
                _ => Vector3::zeros(),
            };
        }
        Skeleton::new(joints).expect("fixture is valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_kinematics_composes_offsets_and_rotations() {
        let s = fixtures::humanoid();
        let mut pose = s.rest_pose(Isometry3::identity());
        let arm = s.find("LeftArm").unwrap();
        pose.local_rotations[arm] =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let p = s.positions(&pose);
        let fore = s.find("LeftForeArm").unwrap();
        // Rotating the shoulder 90 deg about +Z turns the upper arm (+X) to point up (+Y).
        let d = p[fore] - p[arm];
        assert!((d - Vector3::new(0.0, 0.30, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn rejects_children_before_parents() {
        let s = fixtures::humanoid();
        let mut joints = s.joints().to_vec();
        joints[3].parent = Some(5);
        assert!(matches!(
            Skeleton::new(joints),
            Err(Error::InvalidSkeleton { .. })
        ));
    }

    #[test]
    fn subtree_and_ancestry() {
        let s = fixtures::humanoid();
        let arm = s.find("LeftArm").unwrap();
        let names: Vec<_> = s
            .subtree(arm)
            .iter()
            .map(|&i| s.joint(i).name.clone())
            .collect();
        assert_eq!(names, ["LeftArm", "LeftForeArm", "LeftHand"]);
        assert!(s.is_ancestor(0, arm));
        assert!(!s.is_ancestor(arm, 0));
    }
}
