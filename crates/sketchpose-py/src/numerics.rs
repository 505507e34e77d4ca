//! The core's rig numerics for the package's rig import (`sketchpose.rigs`): the joint-limit
//! admission test, the minimal rotation between two directions and forward kinematics of a
//! bare joint tree, so that Python does not redo them.

use crate::errors::PyCoreError;
use crate::panics::guard;
use crate::skeleton::{
    limit as parse_limit, positions_array, quaternion, rotation_rows, rotations_array, unit, xyzw,
};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sketchpose_core as core;

type Array<'py> = Bound<'py, numpy::PyArray2<f64>>;

/// `JointLimit::admits`: whether `limit` (an actor's limit dict) admits `delta`
/// `[x, y, z, w]`, the rotation from the rest rotation, for the rest bone direction `bone`.
#[pyfunction]
pub(crate) fn limit_admits(
    limit: &Bound<'_, PyDict>,
    delta: PyReadonlyArray1<'_, f64>,
    bone: PyReadonlyArray1<'_, f64>,
) -> PyResult<bool> {
    guard("limit_admits", || {
        let limit = parse_limit(limit, "limit")?;
        let delta = quaternion(&delta.as_array().to_vec(), "delta")?;
        let bone = unit(bone.as_array().to_vec(), "bone")?;
        Ok(limit.admits(&delta, &bone))
    })
}

/// `rotation_between`: the minimal rotation `[x, y, z, w]` turning direction `a` onto `b`.
#[pyfunction]
pub(crate) fn rotation_between<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    b: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guard("rotation_between", || {
        let a = unit(a.as_array().to_vec(), "a")?;
        let b = unit(b.as_array().to_vec(), "b")?;
        let q = core::rotation_between(&a, &b);
        Ok(PyArray1::from_slice(py, &xyzw(&q)))
    })
}

/// `forward_tree`: positions `(n, 3)` and world rotations `(n, 4)` of a joint tree given
/// its parents (parents first), offsets `(n, 3)` and local rotations `(n, 4)`.
#[pyfunction]
pub(crate) fn forward_kinematics<'py>(
    py: Python<'py>,
    parents: Vec<Option<usize>>,
    offsets: PyReadonlyArray2<'py, f64>,
    rotations: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    guard("forward_kinematics", || {
        let (offsets, rotations) = (offsets.as_array(), rotations.as_array());
        let n = parents.len();
        if offsets.shape() != [n, 3] || rotations.shape() != [n, 4] {
            return Err(crate::errors::input_error(
                "offsets",
                format!(
                    "offsets {:?} and rotations {:?} must have shapes ({n}, 3) and ({n}, 4)",
                    offsets.shape(),
                    rotations.shape()
                ),
            ));
        }
        let offsets: Vec<_> = offsets
            .outer_iter()
            .map(|r| nalgebra::Vector3::new(r[0], r[1], r[2]))
            .collect();
        let rotations = rotation_rows(rotations)?;
        let frames = core::forward_tree(&parents, &offsets, &rotations).map_err(PyCoreError)?;
        Ok((
            positions_array(py, &frames),
            rotations_array(py, frames.iter().map(|t| t.rotation)),
        ))
    })
}
