//! Inverse kinematics onto target rays.
//!
//! [`pose_limb`] is the paper's search-based IK (PoseChain / PoseChainTop, Algorithms 1-2);
//! the baselines of §5 live beside it, one file each (`docs/methods.md`).

mod ccd;
mod chain;
mod circle;
mod closest_point;
mod fabrik;
mod jacobian;
mod linkage;
mod method;
mod pole;
mod posechain;

pub use ccd::pose_limb_ccd;
pub use chain::{Chain, Goal};
pub use closest_point::{pose_limb_closest_point, pose_limb_closest_point_jacobian};
pub use fabrik::pose_limb_fabrik;
pub use jacobian::pose_limb_jacobian;
pub use method::Method;
pub(crate) use pole::{has_middle, off_pole, toward_pole};
pub use posechain::pose_limb;
pub(crate) use posechain::{depth_orders, search};

use crate::camera::Camera;
use crate::skeleton::{Pose, Skeleton};
use nalgebra::UnitQuaternion;

/// One limb to pose: what every method is handed, as plain borrowed data (the model is
/// three.js's CCDIKSolver config, `{target, effector, links, iteration}`).
#[derive(Debug, Clone, Copy)]
pub struct LimbProblem<'a> {
    pub skeleton: &'a Skeleton,
    /// The full-body pose the limb starts from.
    pub start: &'a Pose,
    pub chain: &'a Chain,
    /// Exactly one goal is the chain's effector; every other is a joint of the chain below
    /// its root (checked by [`crate::solve`]).
    pub goals: &'a [Goal],
    /// Back-projects each goal's pixel to its ray.
    pub camera: &'a Camera,
    pub options: &'a SolverOptions,
}

/// The result of posing one limb.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbOutcome {
    /// Local rotations of the chain's joints, root first.
    pub local_rotations: Vec<UnitQuaternion<f64>>,
    /// Whether the end effector reached its ray within the tolerance.
    pub converged: bool,
    pub iterations: usize,
    /// Distance from the end effector to its ray, metres.
    pub error_m: f64,
    /// The largest reprojection distance over the limb's marks, pixels.
    pub error_px: f64,
    /// The branch taken at each two-way choice (0 = the better candidate).
    pub(crate) decisions: Vec<u8>,
    /// Whether the search that found it tried the whole chain first.
    pub(crate) root_first: bool,
}

/// Stopping rule shared by every method (DESIGN §4.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Iteration cap. One iteration is one PoseChainTop pass per goal stage.
    pub max_iterations: usize,
    /// Success when the end effector is within `tolerance * chain length` of its ray.
    pub tolerance: f64,
    /// How many solves the search for alternative solutions may run per limb and solution
    /// asked for.
    pub search_per_solution: usize,
    /// Two limb configurations are distinct when one of the chain's joints lies further
    /// apart in them than this fraction of the chain's length.
    pub distinct: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-3,
            search_per_solution: 2,
            distinct: 0.05,
        }
    }
}
