//! Limbs without marks, held as people hold them (`docs/algorithms.md`, "Pose prior"):
//! an arm that the picture hides (behind a helmet, out of the frame) would otherwise stay
//! in the rest pose, straight out sideways in a T-pose. Each unmarked limb that has a
//! learned prior takes the directions of its mixture's heaviest component instead, bone
//! by bone, inside its joints' limits.

use crate::math::rotation_between;
use crate::skeleton::{Pose, Skeleton};

/// `pose` with every limb of `skeleton`'s priors that no joint of `moved` belongs to
/// turned onto its prior's likeliest directions: its root bone first, then the next,
/// each joint's turn projected into its limit.
///
/// ```
/// use sketchpose_core::{relax_unmarked, Skeleton};
/// # use sketchpose_core::{Joint, JointLimit, Segment};
/// # use nalgebra::{Isometry3, UnitQuaternion, Vector3};
/// # let joint = |name: &str, parent, offset: [f64; 3]| Joint {
/// #     name: name.into(), parent, offset: Vector3::from(offset),
/// #     rest_rotation: UnitQuaternion::identity(),
/// #     segment: Segment { mass_kg: 1.0, com_local: Vector3::zeros() },
/// #     limit: JointLimit::Free, torso: false,
/// # };
/// // Without priors nothing moves.
/// let s = Skeleton::new(vec![joint("root", None, [0.0, 1.0, 0.0]), joint("tip", Some(0), [0.5, 0.0, 0.0])])?;
/// let rest = s.rest_pose(Isometry3::identity());
/// assert_eq!(relax_unmarked(&s, rest.clone(), &[]), rest);
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn relax_unmarked(skeleton: &Skeleton, mut pose: Pose, moved: &[usize]) -> Pose {
    for prior in skeleton.priors() {
        if prior.joints.iter().any(|j| moved.contains(j)) {
            continue;
        }
        let at = skeleton.positions(&pose);
        let Some(world_from_torso) = prior.world_from_torso(|j| at[j]) else {
            continue;
        };
        let [d1, d2] = prior.likeliest();
        for (k, d) in [d1, d2].into_iter().enumerate() {
            let (joint, child) = (prior.joints[k], prior.joints[k + 1]);
            let frames = skeleton.forward(&pose);
            let now = frames[child].translation.vector - frames[joint].translation.vector;
            let wanted = world_from_torso * d;
            if now.norm() < 1e-12 {
                continue;
            }
            let turn = rotation_between(&now, &wanted);
            let parent = skeleton
                .joint(joint)
                .parent
                .map_or(pose.world_from_model.rotation, |p| frames[p].rotation);
            let local = parent.inverse() * turn * frames[joint].rotation;
            let j = skeleton.joint(joint);
            let delta = j
                .limit
                .project(&(j.rest_rotation.inverse() * local), skeleton.bone(joint));
            pose.local_rotations[joint] = j.rest_rotation * delta;
        }
    }
    pose
}
