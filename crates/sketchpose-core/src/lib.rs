//! sketchpose-core: pose an articulated 3D actor from marks on a 2D picture.
//!
//! The pipeline follows *Vision-based posing of 3D virtual actors*:
//! [`orient`] recovers the camera and the actor's gross orientation from five or more
//! torso marks, [`Camera::ray`] back-projects each end-effector mark to a 3D ray,
//! [`pose_limb`] moves a limb onto its ray with the paper's search-based IK
//! (PoseChain / PoseChainTop) inside the joint limits, and [`enumerate_limb`] returns the
//! discrete alternatives ranked from least to most physical work. [`solve`] runs the
//! whole request.
//!
//! Conventions (see `docs/conventions.md`): metres, kilograms, radians; right-handed
//! world with +Y up and gravity along -Y; the camera looks along world -Z with image-up =
//! world +Y; pixels have their origin at the top-left, x right, y down. Transforms are
//! named by their frames: `world_from_joint` maps joint coordinates to world coordinates.
//!
//! No I/O and no Python live here: the bindings and the package do that.

mod balance;
mod camera;
mod capsule;
mod comfort;
mod error;
mod face;
mod ik;
mod limits;
mod math;
mod metrics;
mod orient;
mod plausibility;
mod poly;
mod prior;
mod proportions;
mod rank_by;
mod relax;
mod skeleton;
mod solutions;
mod solve;
mod torso;

pub use crate::balance::outside_support_m;
pub use crate::camera::{Camera, Projection, Ray};
pub use crate::capsule::{segment_distance, Capsule};
pub use crate::comfort::strain;
pub use crate::error::Error;
pub use crate::ik::{
    pose_limb, pose_limb_ccd, pose_limb_closest_point, pose_limb_closest_point_jacobian,
    pose_limb_fabrik, pose_limb_jacobian, Chain, Goal, LimbOutcome, LimbProblem, Method,
    SolverOptions,
};
pub use crate::limits::{BallLimit, HingeLimit, JointLimit};
pub use crate::math::{rotation_between, swing_twist};
pub use crate::metrics::{physical_work, Work, GRAVITY};
pub use crate::orient::{
    orient, CameraModel, OrientOptions, Orientation, MIN_ORIENT_MARKS, UPRIGHT_PRIOR,
};
pub use crate::plausibility::{plausibility, segment_capsule, Plausibility, PRIOR_J_PER_NAT};
pub use crate::prior::{LimbPrior, PriorComponent, LIMB_FEATURES};
pub use crate::proportions::{Proportions, DRAWN_UPRIGHT_FACTOR, MAX_BONE_SCALE, MIN_BONE_SCALE};
pub use crate::rank_by::RankBy;
pub use crate::relax::relax_unmarked;
pub use crate::skeleton::{forward_tree, Joint, Pose, Segment, Skeleton};
pub use crate::solutions::{best_combinations, enumerate_limb, fits_as_well, LimbSolution};
pub use crate::solve::{
    solve, solve_in_view, solve_views, BodySolution, LimbResult, Mark, Request, Response, Target,
    ViewChoice, MARK_MARGIN, MAX_CAMERA_PX, MAX_IMAGE_SIDE_PX, MAX_SOLUTIONS, RIGID_RETRY_PX,
};
pub use crate::torso::{start_pose, Torso, TorsoStart};
