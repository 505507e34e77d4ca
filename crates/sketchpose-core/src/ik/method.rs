//! The posing methods by name, and one limb posed with any of them.

use super::ccd::pose_limb_ccd;
use super::closest_point::{pose_limb_closest_point, pose_limb_closest_point_jacobian};
use super::fabrik::pose_limb_fabrik;
use super::jacobian::pose_limb_jacobian;
use super::posechain::pose_limb;
use super::{LimbOutcome, LimbProblem, SolverOptions};

/// The posing method. The baselines of paper §5 (`docs/methods.md`) pose each limb with one
/// solve and return no alternatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's PoseChain / PoseChainTop.
    PoseChain,
    /// Damped least squares onto the ray ("blind" IK).
    Jacobian,
    /// Chaudhuri et al. 2004: the ray's point nearest the start effector, then CCD.
    ClosestPoint,
    /// The same point, then damped least squares.
    ClosestPointJacobian,
    /// Cyclic coordinate descent toward the ray.
    Ccd,
    /// FABRIK toward the ray's point nearest the start effector.
    Fabrik,
}

impl Method {
    /// Every method, PoseChain first.
    pub const ALL: [Method; 6] = [
        Method::PoseChain,
        Method::Jacobian,
        Method::ClosestPoint,
        Method::ClosestPointJacobian,
        Method::Ccd,
        Method::Fabrik,
    ];

    /// The name used in requests (`docs/request-v1.md`).
    pub fn name(self) -> &'static str {
        match self {
            Method::PoseChain => "posechain",
            Method::Jacobian => "jacobian",
            Method::ClosestPoint => "closest-point",
            Method::ClosestPointJacobian => "closest-point-jacobian",
            Method::Ccd => "ccd",
            Method::Fabrik => "fabrik",
        }
    }

    /// The method called `name`, if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Poses one limb from its start pose (one solve, no alternatives). Baselines aim at
    /// the effector's mark only; via marks count in the outcome's `error_px`.
    pub fn pose_limb(self, problem: &LimbProblem<'_>) -> LimbOutcome {
        let solve = match self {
            Method::PoseChain => pose_limb,
            Method::Jacobian => pose_limb_jacobian,
            Method::ClosestPoint => pose_limb_closest_point,
            Method::ClosestPointJacobian => pose_limb_closest_point_jacobian,
            Method::Ccd => pose_limb_ccd,
            Method::Fabrik => pose_limb_fabrik,
        };
        solve(problem)
    }

    /// The effector's distance to its ray (metres) after each iteration: entry `k - 1`
    /// is the outcome of the same solve capped at `k` iterations, until the uncapped solve
    /// stops on its own.
    pub fn error_trace(self, problem: &LimbProblem<'_>) -> Vec<f64> {
        let mut trace = Vec::new();
        for cap in 1..=problem.options.max_iterations {
            let capped = SolverOptions {
                max_iterations: cap,
                ..*problem.options
            };
            let outcome = self.pose_limb(&LimbProblem {
                options: &capped,
                ..*problem
            });
            trace.push(outcome.error_m);
            if outcome.converged || outcome.iterations < cap {
                break;
            }
        }
        trace
    }
}
