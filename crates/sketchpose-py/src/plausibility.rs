//! `plausibility`: the core's plausibility terms of a pose the caller made (a sequence's
//! smoothed frame), so that its response scores it as `solve` scores its own.

use crate::errors::{input_error, PyCoreError};
use crate::panics::guard;
use crate::skeleton::{quaternion, rotation_rows, vector3, PySkeleton};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use sketchpose_core as core;

/// `(balance_j, intersection_j, comfort_j, prior_j)` of `local_rotations` `(n, 4)` whose limbs, those
/// of the joints `targets`, were posed from `start_rotations` `(n, 4)`; both placed by
/// `root_rotation` `[x, y, z, w]` and `root_translation` (metres).
#[pyfunction]
pub(crate) fn plausibility(
    skeleton: &PySkeleton,
    start_rotations: PyReadonlyArray2<'_, f64>,
    local_rotations: PyReadonlyArray2<'_, f64>,
    root_rotation: PyReadonlyArray1<'_, f64>,
    root_translation: PyReadonlyArray1<'_, f64>,
    targets: Vec<usize>,
) -> PyResult<(f64, f64, f64, f64)> {
    guard("plausibility", || {
        let s = &skeleton.inner;
        let rows =
            |a: &PyReadonlyArray2<'_, f64>, what: &str| -> PyResult<Vec<UnitQuaternion<f64>>> {
                let a = a.as_array();
                if a.shape() != [s.len(), 4] {
                    return Err(input_error(
                        what,
                        format!("must have shape ({}, 4), got {:?}", s.len(), a.shape()),
                    ));
                }
                rotation_rows(a)
            };
        if let Some(&t) = targets.iter().find(|&&t| t >= s.len()) {
            return Err(input_error(
                "targets",
                format!("joint {t} is not one of the skeleton's {} joints", s.len()),
            ));
        }
        let world_from_model = Isometry3::from_parts(
            Translation3::from(vector3(
                root_translation.as_array().to_vec(),
                "root_translation",
            )?),
            quaternion(&root_rotation.as_array().to_vec(), "root_rotation")?,
        );
        let pose = |local_rotations| core::Pose {
            world_from_model,
            local_rotations,
        };
        let start = pose(rows(&start_rotations, "start_rotations")?);
        let posed = pose(rows(&local_rotations, "local_rotations")?);
        let terms = core::plausibility(s, &start, &posed, &targets).map_err(PyCoreError)?;
        Ok((
            terms.balance_j,
            terms.intersection_j,
            terms.comfort_j,
            terms.prior_j,
        ))
    })
}
