//! `solve`: one request through the core, answered as plain dicts and NumPy arrays
//! (the package turns them into the v1 JSON with joint names).

use crate::errors::{input_error, method_named, named, PyCoreError};
use crate::panics::guard;
use crate::skeleton::{positions_array, rotations_array, xyzw, PySkeleton};
use nalgebra::Vector2;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sketchpose_core as core;

type MarkTuple = (usize, f64, f64);
type TargetTuple = (usize, f64, f64, Vec<MarkTuple>, Option<(f64, f64)>);

fn mark((joint, x, y): MarkTuple) -> core::Mark {
    core::Mark {
        joint,
        pixel: Vector2::new(x, y),
    }
}

fn orientation<'py>(py: Python<'py>, o: &core::Orientation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (model, intrinsic) = match o.camera.projection {
        core::Projection::WeakPerspective { scale } => {
            ("weak-perspective", (intern!(py, "scale_px_per_m"), scale))
        }
        core::Projection::Perspective { focal } => {
            ("perspective", (intern!(py, "focal_px"), focal))
        }
    };
    let p = o.camera.matrix();
    let rows = PyArray2::from_owned_array(py, Array2::from_shape_fn((3, 4), |(r, c)| p[(r, c)]));
    d.set_item(intern!(py, "camera_model"), model)?;
    d.set_item(intrinsic.0, intrinsic.1)?;
    d.set_item(
        intern!(py, "principal_px"),
        [o.camera.principal.x, o.camera.principal.y],
    )?;
    d.set_item(intern!(py, "P"), rows)?;
    let rotation = xyzw(&o.world_from_model.rotation);
    d.set_item(intern!(py, "rotation"), PyArray1::from_slice(py, &rotation))?;
    let t = o.world_from_model.translation.vector;
    d.set_item(
        intern!(py, "translation"),
        PyArray1::from_slice(py, t.as_slice()),
    )?;
    d.set_item(intern!(py, "residuals_px"), o.residuals_px.clone())?;
    d.set_item(intern!(py, "residual_px"), o.residual_px)?;
    d.set_item(intern!(py, "iterations"), o.iterations)?;
    d.set_item(intern!(py, "converged"), o.converged)?;
    Ok(d)
}

fn limb_solution<'py>(py: Python<'py>, s: &core::LimbSolution) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "work_j"), s.work.work_j)?;
    d.set_item(intern!(py, "net_potential_j"), s.work.net_potential_j)?;
    d.set_item(intern!(py, "error_px"), s.outcome.error_px)?;
    d.set_item(intern!(py, "error_m"), s.outcome.error_m)?;
    d.set_item(intern!(py, "converged"), s.outcome.converged)?;
    d.set_item(intern!(py, "iterations"), s.outcome.iterations)?;
    d.set_item(intern!(py, "time_us"), s.time_us)?;
    d.set_item(
        intern!(py, "local_rotations"),
        rotations_array(py, s.outcome.local_rotations.iter().copied()),
    )?;
    Ok(d)
}

/// The keyword arguments of [`solve`] (typed in `_native.pyi`), defaults filled in.
struct SolveArgs {
    image_size: (f64, f64),
    orient: Vec<MarkTuple>,
    targets: Vec<TargetTuple>,
    face: Vec<MarkTuple>,
    camera: String,
    focal_px: Option<f64>,
    principal_px: Option<(f64, f64)>,
    solutions: usize,
    method: String,
    rank_by: String,
    torso: String,
    max_iterations: usize,
    tolerance: f64,
    view: usize,
    proportions: String,
}

const SOLVE_KEYWORDS: [&str; 15] = [
    "image_size",
    "orient",
    "targets",
    "face",
    "camera",
    "focal_px",
    "principal_px",
    "solutions",
    "method",
    "rank_by",
    "torso",
    "max_iterations",
    "tolerance",
    "view",
    "proportions",
];

impl SolveArgs {
    /// Reads `kwargs` as Python would bind keyword-only parameters: an unknown or missing
    /// one is a `TypeError`.
    fn from_kwargs(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let Some(kwargs) = kwargs else {
            return Err(PyTypeError::new_err(
                "solve() missing required keyword arguments 'image_size' and 'orient'",
            ));
        };
        for key in kwargs.keys() {
            let key: String = key.extract()?;
            if !SOLVE_KEYWORDS.contains(&key.as_str()) {
                return Err(PyTypeError::new_err(format!(
                    "solve() got an unexpected keyword argument '{key}'"
                )));
            }
        }
        fn get<'py, T: FromPyObject<'py>>(
            kwargs: &Bound<'py, PyDict>,
            key: &str,
            default: Option<T>,
        ) -> PyResult<T> {
            match (kwargs.get_item(key)?, default) {
                (Some(value), _) => value.extract(),
                (None, Some(default)) => Ok(default),
                (None, None) => Err(PyTypeError::new_err(format!(
                    "solve() missing required keyword argument '{key}'"
                ))),
            }
        }
        Ok(Self {
            image_size: get(kwargs, "image_size", None)?,
            orient: get(kwargs, "orient", None)?,
            targets: get(kwargs, "targets", Some(Vec::new()))?,
            face: get(kwargs, "face", Some(Vec::new()))?,
            camera: get(kwargs, "camera", Some("weak-perspective".into()))?,
            focal_px: get(kwargs, "focal_px", Some(None))?,
            principal_px: get(kwargs, "principal_px", Some(None))?,
            solutions: get(kwargs, "solutions", Some(4))?,
            method: get(kwargs, "method", Some("posechain".into()))?,
            rank_by: get(kwargs, "rank_by", Some("plausibility".into()))?,
            torso: get(kwargs, "torso", Some("flexible".into()))?,
            max_iterations: get(kwargs, "max_iterations", Some(100))?,
            tolerance: get(kwargs, "tolerance", Some(1e-3))?,
            view: get(kwargs, "view", Some(0))?,
            proportions: get(kwargs, "proportions", Some("actor".into()))?,
        })
    }
}

/// The core's request from [`solve`]'s keywords, and the view asked for.
fn core_request(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<(core::Request, usize)> {
    let SolveArgs {
        image_size,
        orient,
        targets,
        face,
        camera,
        focal_px,
        principal_px,
        solutions,
        method,
        rank_by,
        torso,
        max_iterations,
        tolerance,
        view,
        proportions,
    } = SolveArgs::from_kwargs(kwargs)?;
    let proportions = named(
        "proportions",
        "proportions",
        &proportions,
        &core::Proportions::ALL,
        core::Proportions::name,
    )?;
    let camera = match (camera.as_str(), focal_px) {
        ("weak-perspective", _) => core::CameraModel::WeakPerspective,
        ("perspective", Some(focal_px)) => core::CameraModel::Perspective { focal_px },
        ("perspective", None) => {
            return Err(input_error(
                "camera.focal_px",
                "a perspective camera needs focal_px".into(),
            ))
        }
        (other, _) => {
            return Err(input_error(
                "camera.model",
                format!(
                    "unknown camera model '{other}'; expected 'weak-perspective' or 'perspective'"
                ),
            ))
        }
    };
    let method = method_named(&method)?;
    let rank_by = named(
        "rank_by",
        "ranking",
        &rank_by,
        &core::RankBy::ALL,
        core::RankBy::name,
    )?;
    let torso = named(
        "torso",
        "torso mode",
        &torso,
        &core::Torso::ALL,
        core::Torso::name,
    )?;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(input_error(
            "tolerance",
            format!("must be a positive number, got {tolerance}"),
        ));
    }
    let request = core::Request {
        face: face.into_iter().map(mark).collect(),
        principal: principal_px.map(|(x, y)| Vector2::new(x, y)),
        solutions,
        method,
        proportions,
        rank_by,
        torso,
        solver: core::SolverOptions {
            max_iterations,
            tolerance,
            ..Default::default()
        },
        ..core::Request::new(
            [image_size.0, image_size.1],
            camera,
            orient.into_iter().map(mark).collect(),
            targets
                .into_iter()
                .map(|(joint, x, y, via, pole)| core::Target {
                    joint,
                    pixel: Vector2::new(x, y),
                    via: via.into_iter().map(mark).collect(),
                    pole: pole.map(|(x, y)| Vector2::new(x, y)),
                })
                .collect(),
        )
    };
    Ok((request, view))
}

/// A response as [`solve`] answers it.
fn response_dict<'py>(
    py: Python<'py>,
    skeleton: &PySkeleton,
    response: &core::Response,
) -> PyResult<Bound<'py, PyDict>> {
    // The poses are of the skeleton with the response's bone factors.
    let scaled;
    let skeleton = if response.bone_scales.iter().all(|&f| f == 1.0) {
        &skeleton.inner
    } else {
        scaled = skeleton.inner.with_bone_scales(&response.bone_scales);
        &scaled
    };
    let choice = match response.choice {
        core::ViewChoice::FitsBest => "fits-best",
        core::ViewChoice::LimbsFitBetter => "limbs-fit-better",
        core::ViewChoice::LessWork => "less-work",
        core::ViewChoice::MoreUpright => "more-upright",
        core::ViewChoice::Requested => "requested",
    };

    let out = PyDict::new(py);
    out.set_item(
        intern!(py, "orientation"),
        orientation(py, &response.orientation)?,
    )?;
    let alternatives = PyList::empty(py);
    for o in &response.alternatives {
        alternatives.append(orientation(py, o)?)?;
    }
    out.set_item(intern!(py, "alternatives"), alternatives)?;
    out.set_item(intern!(py, "choice"), choice)?;
    out.set_item(
        intern!(py, "bone_scales"),
        PyArray1::from_slice(py, &response.bone_scales),
    )?;
    let limbs = PyList::empty(py);
    for l in &response.limbs {
        let d = PyDict::new(py);
        d.set_item(intern!(py, "target"), l.target)?;
        d.set_item(intern!(py, "chain"), l.chain.joints.clone())?;
        let sols = PyList::empty(py);
        for s in &l.solutions {
            sols.append(limb_solution(py, s)?)?;
        }
        d.set_item(intern!(py, "solutions"), sols)?;
        limbs.append(d)?;
    }
    out.set_item(intern!(py, "limbs"), limbs)?;
    let bodies = PyList::empty(py);
    for b in &response.solutions {
        let frames = skeleton.forward(&b.pose);
        let d = PyDict::new(py);
        d.set_item(intern!(py, "limbs"), b.limbs.clone())?;
        d.set_item(intern!(py, "work_j"), b.work.work_j)?;
        d.set_item(intern!(py, "net_potential_j"), b.work.net_potential_j)?;
        let terms = PyDict::new(py);
        terms.set_item(intern!(py, "balance_j"), b.plausibility.balance_j)?;
        terms.set_item(intern!(py, "intersection_j"), b.plausibility.intersection_j)?;
        terms.set_item(intern!(py, "comfort_j"), b.plausibility.comfort_j)?;
        terms.set_item(intern!(py, "prior_j"), b.plausibility.prior_j)?;
        d.set_item(intern!(py, "plausibility"), terms)?;
        d.set_item(intern!(py, "error_px"), b.error_px)?;
        d.set_item(intern!(py, "face_px"), b.face_px)?;
        d.set_item(intern!(py, "converged"), b.converged)?;
        d.set_item(intern!(py, "iterations"), b.iterations)?;
        d.set_item(intern!(py, "time_us"), b.time_us)?;
        d.set_item(
            intern!(py, "local_rotations"),
            rotations_array(py, b.pose.local_rotations.iter().copied()),
        )?;
        d.set_item(
            intern!(py, "world_rotations"),
            rotations_array(py, frames.iter().map(|t| t.rotation)),
        )?;
        d.set_item(intern!(py, "positions"), positions_array(py, &frames))?;
        bodies.append(d)?;
    }
    out.set_item(intern!(py, "solutions"), bodies)?;
    let torso = PyDict::new(py);
    torso.set_item(intern!(py, "mode"), response.torso.torso.name())?;
    torso.set_item(intern!(py, "residual_px"), response.torso.residual_px)?;
    torso.set_item(intern!(py, "note"), response.torso.note.as_deref())?;
    out.set_item(intern!(py, "torso"), torso)?;
    Ok(out)
}

/// Orients the actor, poses every target's limb and ranks the full-body solutions.
///
/// Marks are `(joint_index, x, y)` in image pixels; targets are
/// `(joint_index, x, y, [via marks], pole)`, the pole `(x, y)` or `None`. `view` picks the orientation (`core::solve_in_view`).
/// The keywords are read by [`SolveArgs`] (one struct rather than thirteen parameters).
#[pyfunction]
#[pyo3(signature = (skeleton, **request))]
pub(crate) fn solve<'py>(
    py: Python<'py>,
    skeleton: &PySkeleton,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard("solve", || {
        let (request, view) = core_request(request)?;
        let response = py
            .allow_threads(|| core::solve_in_view(&skeleton.inner, &request, view))
            .map_err(PyCoreError)?;
        response_dict(py, skeleton, &response)
    })
}

/// Many requests, each a dict of [`solve`]'s keywords (`view` left out), each answered in
/// the views `0..views` (`core::solve_views`; fewer where its marks give fewer), on
/// `workers` threads with the GIL released. A request's error is raised as [`solve`]
/// raises it, the first in order.
#[pyfunction]
#[pyo3(signature = (skeleton, requests, *, views = 1, workers = 1))]
pub(crate) fn solve_frames<'py>(
    py: Python<'py>,
    skeleton: &PySkeleton,
    requests: Vec<Bound<'py, PyDict>>,
    views: usize,
    workers: usize,
) -> PyResult<Vec<Vec<Bound<'py, PyDict>>>> {
    guard("solve_frames", || {
        let requests = requests
            .iter()
            .map(|r| core_request(Some(r)).map(|(request, _)| request))
            .collect::<PyResult<Vec<_>>>()?;
        let workers = workers.clamp(1, requests.len().max(1));
        let inner = &skeleton.inner;
        let answers: Vec<Result<Vec<core::Response>, core::Error>> = py.allow_threads(|| {
            // Frame k goes to worker k % workers: neighbouring frames cost alike.
            let mut answers: Vec<Option<Result<Vec<core::Response>, core::Error>>> =
                (0..requests.len()).map(|_| None).collect();
            std::thread::scope(|scope| {
                let handles: Vec<_> = (0..workers)
                    .map(|w| {
                        let requests = &requests;
                        scope.spawn(move || {
                            (w..requests.len())
                                .step_by(workers)
                                .map(|k| (k, core::solve_views(inner, &requests[k], views)))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                for handle in handles {
                    let done = handle
                        .join()
                        .unwrap_or_else(|p| std::panic::resume_unwind(p));
                    for (k, answer) in done {
                        answers[k] = Some(answer);
                    }
                }
            });
            answers
                .into_iter()
                .map(|a| a.expect("every frame is solved"))
                .collect()
        });
        answers
            .into_iter()
            .map(|answer| {
                let responses = answer.map_err(PyCoreError)?;
                responses
                    .iter()
                    .map(|r| response_dict(py, skeleton, r))
                    .collect()
            })
            .collect()
    })
}
