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
mod posechain;

pub use ccd::pose_limb_ccd;
pub use chain::{Chain, Goal};
pub use closest_point::{pose_limb_closest_point, pose_limb_closest_point_jacobian};
pub use fabrik::pose_limb_fabrik;
pub use jacobian::pose_limb_jacobian;
pub(crate) use posechain::{mirrored, search};
pub use posechain::{pose_limb, LimbOutcome};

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
    /// Two limb configurations are distinct when their joint-space distance (radians,
    /// root of the summed squared joint angles between them) exceeds this.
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
