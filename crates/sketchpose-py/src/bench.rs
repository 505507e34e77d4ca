//! `solve_chain`: one chain posed by one method, timed inside Rust, for the benchmarks
//! (`sketchpose bench`): Python's call overhead stays out of the measured time.

use crate::errors::{input_error, method_named};
use crate::panics::guard;
use crate::skeleton::{quaternion, rotation_rows, rotations_array, vector3, PySkeleton};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sketchpose_core as core;
use std::time::Instant;

/// One chain to pose, as the Python dict `ChainProblem` (`_native.pyi`): the core's
/// `LimbProblem` in plain data, with one goal, the effector's pixel.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct ChainProblem<'py> {
    /// Rotating joints, root first, each the parent of the next, then `effector`.
    chain: Vec<usize>,
    effector: usize,
    /// The full-body start pose: every joint's local rotation `(n, 4)` and the placement.
    local_rotations: PyReadonlyArray2<'py, f64>,
    root_rotation: PyReadonlyArray1<'py, f64>,
    root_translation: PyReadonlyArray1<'py, f64>,
    /// `weak-perspective` (`intrinsic` is px per metre) or `perspective` (the focal, px).
    camera: String,
    intrinsic: f64,
    principal_px: (f64, f64),
    pixel: (f64, f64),
    max_iterations: usize,
    tolerance: f64,
}

/// Poses `problem`'s chain from its full-body start pose onto the ray of its pixel with
/// `method`.
///
/// Returns `error_m`, `error_px`, `start_error_m`, `work_j`, `net_potential_j`,
/// `iterations`, `converged`, `time_us` (the median of `repeats` identical solves),
/// `local_rotations` (the chain's, `(m, 4)`) and, with `trace`, `trace_m`: the error after
/// each iteration (`Method::error_trace`).
#[pyfunction]
#[pyo3(signature = (skeleton, problem, *, method, repeats = 1, trace = false))]
pub(crate) fn solve_chain<'py>(
    py: Python<'py>,
    skeleton: &PySkeleton,
    problem: ChainProblem<'py>,
    method: &str,
    repeats: usize,
    trace: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard("solve_chain", || {
        let s = &skeleton.inner;
        let method = method_named(method)?;
        let ChainProblem {
            chain, effector, ..
        } = problem;
        let parent_ok = |j: usize, p: usize| j < s.len() && s.joint(j).parent == Some(p);
        let linked = !chain.is_empty()
            && chain[0] < s.len()
            && chain.windows(2).all(|w| parent_ok(w[1], w[0]))
            && parent_ok(effector, chain[chain.len() - 1]);
        if !linked {
            return Err(input_error(
                "chain",
                "must be joints each the parent of the next, the last the effector's parent".into(),
            ));
        }
        let start = core::Pose {
            world_from_model: Isometry3::from_parts(
                Translation3::from(vector3(
                    problem.root_translation.as_array().to_vec(),
                    "root_translation",
                )?),
                quaternion(&problem.root_rotation.as_array().to_vec(), "root_rotation")?,
            ),
            local_rotations: every_joint_rotation(s, &problem.local_rotations)?,
        };
        let projection = match problem.camera.as_str() {
            "weak-perspective" => core::Projection::WeakPerspective {
                scale: problem.intrinsic,
            },
            "perspective" => core::Projection::Perspective {
                focal: problem.intrinsic,
            },
            other => {
                return Err(input_error(
                    "camera",
                    format!(
                    "unknown camera model '{other}'; expected 'weak-perspective' or 'perspective'"
                ),
                ))
            }
        };
        let camera = core::Camera {
            projection,
            principal: Vector2::new(problem.principal_px.0, problem.principal_px.1),
        };
        let chain = core::Chain {
            joints: chain,
            effector,
        };
        let goals = [core::Goal {
            joint: effector,
            pixel: Vector2::new(problem.pixel.0, problem.pixel.1),
        }];
        let options = core::SolverOptions {
            max_iterations: problem.max_iterations,
            tolerance: problem.tolerance,
            ..Default::default()
        };
        let limb = core::LimbProblem {
            skeleton: s,
            start: &start,
            chain: &chain,
            goals: &goals,
            camera: &camera,
            options: &options,
        };

        let (outcome, mut times, errors) = py.allow_threads(|| {
            let mut times = Vec::with_capacity(repeats.max(1));
            let mut outcome = None;
            for _ in 0..repeats.max(1) {
                let clock = Instant::now();
                let out = method.pose_limb(&limb);
                times.push(clock.elapsed().as_secs_f64() * 1e6);
                outcome = Some(out);
            }
            let errors = trace.then(|| method.error_trace(&limb));
            (outcome.expect("at least one solve"), times, errors)
        });
        times.sort_by(f64::total_cmp);
        let start_frames = s.forward(&start);
        let end = start.with_rotations(&chain.joints, &outcome.local_rotations);
        let work = core::physical_work(
            s,
            &start_frames,
            &s.forward(&end),
            &s.subtree(chain.joints[0]),
        );
        let ray = camera.ray(&goals[0].pixel);

        let d = PyDict::new(py);
        d.set_item(intern!(py, "error_m"), outcome.error_m)?;
        d.set_item(intern!(py, "error_px"), outcome.error_px)?;
        d.set_item(
            intern!(py, "start_error_m"),
            ray.distance_squared(&start_frames[effector].translation.vector.into())
                .sqrt(),
        )?;
        d.set_item(intern!(py, "work_j"), work.work_j)?;
        d.set_item(intern!(py, "net_potential_j"), work.net_potential_j)?;
        d.set_item(intern!(py, "iterations"), outcome.iterations)?;
        d.set_item(intern!(py, "converged"), outcome.converged)?;
        d.set_item(intern!(py, "time_us"), times[times.len() / 2])?;
        d.set_item(
            intern!(py, "local_rotations"),
            rotations_array(py, outcome.local_rotations.iter().copied()),
        )?;
        if let Some(errors) = errors {
            d.set_item(intern!(py, "trace_m"), errors)?;
        }
        Ok(d)
    })
}

/// Each joint's local rotation `(n, 4)` projected onto its limit (`JointLimit::project`):
/// random poses made feasible, for the benchmarks.
#[pyfunction]
pub(crate) fn project_limits<'py>(
    py: Python<'py>,
    skeleton: &PySkeleton,
    local_rotations: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    guard("project_limits", || {
        let s = &skeleton.inner;
        let projected: Vec<_> = every_joint_rotation(s, &local_rotations)?
            .into_iter()
            .enumerate()
            .map(|(i, q)| {
                let joint = s.joint(i);
                let delta = joint.rest_rotation.inverse() * q;
                joint.rest_rotation * joint.limit.project(&delta, s.bone(i))
            })
            .collect();
        Ok(rotations_array(py, projected.into_iter()))
    })
}

/// `local_rotations` `(n, 4)` `[x, y, z, w]` rows, one per joint of `s`, as rotations.
fn every_joint_rotation(
    s: &core::Skeleton,
    local_rotations: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<UnitQuaternion<f64>>> {
    let locals = local_rotations.as_array();
    if locals.shape() != [s.len(), 4] {
        return Err(input_error(
            "local_rotations",
            format!("must have shape ({}, 4), got {:?}", s.len(), locals.shape()),
        ));
    }
    rotation_rows(locals)
}
