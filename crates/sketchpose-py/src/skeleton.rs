//! `Skeleton`: the core skeleton behind a thin, NumPy-friendly class.

use crate::errors::{invalid_skeleton, PyCoreError};
use crate::panics::guard;
use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use numpy::ndarray::{Array2, Array3, ArrayView2};
use numpy::{PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sketchpose_core as core;

#[pyclass(module = "sketchpose._native", name = "Skeleton", frozen)]
pub(crate) struct PySkeleton {
    pub(crate) inner: core::Skeleton,
}

pub(crate) fn vector3(v: Vec<f64>, what: &str) -> PyResult<Vector3<f64>> {
    <[f64; 3]>::try_from(v)
        .map(Vector3::from)
        .map_err(|_| invalid_skeleton(format!("{what} must have 3 numbers")))
}

/// A unit quaternion from `[x, y, z, w]`; must be finite and non-zero (it is normalised).
pub(crate) fn quaternion(v: &[f64], what: &str) -> PyResult<UnitQuaternion<f64>> {
    let xyzw = <[f64; 4]>::try_from(v)
        .map_err(|_| invalid_skeleton(format!("{what} must be [x, y, z, w]")))?;
    unit_quaternion(xyzw)
        .ok_or_else(|| invalid_skeleton(format!("{what} must be a finite, non-zero quaternion")))
}

/// `[x, y, z, w]` normalised, or `None` when not finite or zero.
fn unit_quaternion([x, y, z, w]: [f64; 4]) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(w, x, y, z);
    (q.coords.iter().all(|c| c.is_finite()) && q.norm() >= 1e-9)
        .then(|| UnitQuaternion::from_quaternion(q))
}

/// Rows `(m, 4)` of `local_rotations`, `[x, y, z, w]`, as rotations (the caller checks the
/// shape). A bad row's field is formatted only for its error: this runs on every call.
pub(crate) fn rotation_rows(locals: ArrayView2<'_, f64>) -> PyResult<Vec<UnitQuaternion<f64>>> {
    locals
        .outer_iter()
        .enumerate()
        .map(|(i, r)| {
            unit_quaternion([r[0], r[1], r[2], r[3]]).ok_or_else(|| {
                invalid_skeleton(format!(
                    "local_rotations[{i}] must be a finite, non-zero quaternion"
                ))
            })
        })
        .collect()
}

pub(crate) fn xyzw(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

pub(crate) fn unit(v: Vec<f64>, what: &str) -> PyResult<Unit<Vector3<f64>>> {
    Unit::try_new(vector3(v, what)?, 1e-12)
        .ok_or_else(|| invalid_skeleton(format!("{what} must be non-zero")))
}

fn pair(v: Vec<f64>, what: &str) -> PyResult<[f64; 2]> {
    <[f64; 2]>::try_from(v).map_err(|_| invalid_skeleton(format!("{what} must have 2 numbers")))
}

pub(crate) fn limit(d: &Bound<'_, PyDict>, name: &str) -> PyResult<core::JointLimit> {
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| invalid_skeleton(format!("{name}: limit needs '{key}'")))
    };
    let kind: String = get("type")?.extract()?;
    Ok(match kind.as_str() {
        "free" => core::JointLimit::Free,
        "fixed" => core::JointLimit::Fixed,
        "hinge" => core::JointLimit::Hinge(core::HingeLimit {
            axis: unit(get("axis")?.extract()?, &format!("{name}: hinge axis"))?,
            range: pair(get("range")?.extract()?, &format!("{name}: hinge range"))?,
        }),
        "ball" => core::JointLimit::Ball(core::BallLimit {
            axis: unit(get("axis")?.extract()?, &format!("{name}: cone axis"))?,
            reference: unit(get("ref")?.extract()?, &format!("{name}: cone ref"))?,
            swing: pair(get("swing")?.extract()?, &format!("{name}: swing"))?,
            twist: pair(get("twist")?.extract()?, &format!("{name}: twist"))?,
        }),
        other => {
            return Err(invalid_skeleton(format!(
                "{name}: unknown limit type '{other}'; expected free, fixed, ball or hinge"
            )))
        }
    })
}

fn limb_prior(d: &Bound<'_, PyDict>) -> PyResult<core::LimbPrior> {
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| invalid_skeleton(format!("a pose prior needs '{key}'")))
    };
    let components = get("components")?
        .extract::<Vec<Bound<'_, PyDict>>>()?
        .iter()
        .map(|c| -> PyResult<core::PriorComponent> {
            let item = |key: &str| {
                c.get_item(key)?.ok_or_else(|| {
                    invalid_skeleton(format!("a pose prior's component needs '{key}'"))
                })
            };
            let shape = || invalid_skeleton("a pose prior's component has the wrong shape".into());
            let rows: Vec<Vec<f64>> = item("precision_factor")?.extract()?;
            let rows: Vec<[f64; core::LIMB_FEATURES]> = rows
                .into_iter()
                .map(|r| r.try_into().map_err(|_| shape()))
                .collect::<PyResult<_>>()?;
            Ok(core::PriorComponent {
                log_peak: item("log_peak")?.extract()?,
                mean: item("mean")?
                    .extract::<Vec<f64>>()?
                    .try_into()
                    .map_err(|_| shape())?,
                precision_factor: rows.try_into().map_err(|_| shape())?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    core::LimbPrior::new(
        get("joints")?.extract()?,
        get("frame")?.extract()?,
        get("mirrored")?.extract()?,
        components,
    )
    .map_err(|e| PyCoreError(e).into())
}

fn joint(d: &Bound<'_, PyDict>) -> PyResult<core::Joint> {
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| invalid_skeleton(format!("a joint needs '{key}'")))
    };
    let name: String = get("name")?.extract()?;
    let limit = match d.get_item("limit")? {
        Some(l) => limit(l.downcast::<PyDict>()?, &name)?,
        None => core::JointLimit::Free,
    };
    Ok(core::Joint {
        parent: get("parent")?.extract()?,
        offset: vector3(get("offset")?.extract()?, &format!("{name}: offset"))?,
        rest_rotation: quaternion(
            &get("rest_rotation")?.extract::<Vec<f64>>()?,
            &format!("{name}: rest_rotation"),
        )?,
        segment: core::Segment {
            mass_kg: get("mass_kg")?.extract()?,
            com_local: vector3(get("com_local")?.extract()?, &format!("{name}: com_local"))?,
        },
        limit,
        torso: d
            .get_item("torso")?
            .map(|t| t.extract())
            .transpose()?
            .unwrap_or(false),
        name,
    })
}

fn rows<const N: usize>(
    py: Python<'_>,
    data: impl Iterator<Item = [f64; N]>,
) -> Bound<'_, PyArray2<f64>> {
    let flat: Vec<f64> = data.flat_map(|r| r.into_iter()).collect();
    let n = flat.len() / N;
    PyArray2::from_owned_array(py, Array2::from_shape_vec((n, N), flat).expect("rows of N"))
}

pub(crate) fn positions_array<'py>(
    py: Python<'py>,
    frames: &[Isometry3<f64>],
) -> Bound<'py, PyArray2<f64>> {
    rows(py, frames.iter().map(|t| t.translation.vector.into()))
}

pub(crate) fn rotations_array<'py>(
    py: Python<'py>,
    qs: impl Iterator<Item = UnitQuaternion<f64>>,
) -> Bound<'py, PyArray2<f64>> {
    rows(py, qs.map(|q| xyzw(&q)))
}

type Array<'py> = Bound<'py, PyArray2<f64>>;

#[pymethods]
impl PySkeleton {
    /// Builds a skeleton from joint dicts (`name`, `parent`, `offset`, `rest_rotation`,
    /// `mass_kg`, `com_local`, `limit`, `torso`), parents first, and the limbs' learned
    /// priors (`joints`, `frame`, `mirrored`, `components`: see `sketchpose.prior`).
    #[new]
    #[pyo3(signature = (joints, priors = Vec::new()))]
    fn new(joints: Vec<Bound<'_, PyDict>>, priors: Vec<Bound<'_, PyDict>>) -> PyResult<Self> {
        guard("Skeleton.new", || {
            let joints = joints.iter().map(joint).collect::<PyResult<Vec<_>>>()?;
            let priors = priors
                .iter()
                .map(limb_prior)
                .collect::<PyResult<Vec<_>>>()?;
            Ok(Self {
                inner: core::Skeleton::new(joints)
                    .and_then(|s| s.with_priors(priors))
                    .map_err(PyCoreError)?,
            })
        })
    }

    fn __len__(&self) -> PyResult<usize> {
        guard("Skeleton.__len__", || Ok(self.inner.len()))
    }

    #[getter]
    fn names(&self) -> PyResult<Vec<String>> {
        guard("Skeleton.names", || {
            Ok(self.inner.joints().iter().map(|j| j.name.clone()).collect())
        })
    }

    #[getter]
    fn parents(&self) -> PyResult<Vec<Option<usize>>> {
        guard("Skeleton.parents", || {
            Ok(self.inner.joints().iter().map(|j| j.parent).collect())
        })
    }

    #[getter]
    fn mass_kg(&self) -> PyResult<f64> {
        guard("Skeleton.mass_kg", || Ok(self.inner.mass_kg()))
    }

    /// The index of joint `name`, or None.
    fn find(&self, name: &str) -> PyResult<Option<usize>> {
        guard("Skeleton.find", || Ok(self.inner.find(name)))
    }

    /// The rotating joints of the limb that moves `effector`, root first.
    fn chain(&self, effector: usize) -> PyResult<Vec<usize>> {
        guard("Skeleton.chain", || {
            if effector >= self.inner.len() {
                return Err(invalid_skeleton(format!(
                    "joint index {effector} does not exist"
                )));
            }
            Ok(core::Chain::for_effector(&self.inner, effector, "joint")
                .map_err(PyCoreError)?
                .joints)
        })
    }

    /// Rest bone direction of each joint in its own frame, shape (n, 3).
    fn bones<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard("Skeleton.bones", || {
            Ok(rows(
                py,
                (0..self.inner.len()).map(|i| self.inner.bone(i).into_inner().into()),
            ))
        })
    }

    /// Forward kinematics: `(positions (n, 3), world_rotations (n, 4))` for local
    /// rotations `(n, 4)` `[x, y, z, w]` and the model placement `W' = R W + t`.
    #[pyo3(signature = (local_rotations, root_rotation = None, root_translation = None))]
    fn forward<'py>(
        &self,
        py: Python<'py>,
        local_rotations: PyReadonlyArray2<'py, f64>,
        root_rotation: Option<PyReadonlyArray1<'py, f64>>,
        root_translation: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        guard("Skeleton.forward", || {
            let locals = local_rotations.as_array();
            if locals.shape() != [self.inner.len(), 4] {
                return Err(invalid_skeleton(format!(
                    "local_rotations must have shape ({}, 4), got {:?}",
                    self.inner.len(),
                    locals.shape()
                )));
            }
            let local_rotations = rotation_rows(locals)?;
            let rotation = match root_rotation {
                Some(r) => quaternion(&r.as_array().to_vec(), "root_rotation")?,
                None => UnitQuaternion::identity(),
            };
            let translation = match root_translation {
                Some(t) => vector3(t.as_array().to_vec(), "root_translation")?,
                None => Vector3::zeros(),
            };
            let pose = core::Pose {
                world_from_model: Isometry3::from_parts(Translation3::from(translation), rotation),
                local_rotations,
            };
            let frames = self.inner.forward(&pose);
            Ok((
                positions_array(py, &frames),
                rotations_array(py, frames.iter().map(|t| t.rotation)),
            ))
        })
    }

    /// [`Self::forward`]'s positions for many poses at once: local rotations
    /// `(frames, n, 4)`, each placed by its row of `root_rotations` `(frames, 4)` and
    /// `root_translations` `(frames, 3)`; positions `(frames, n, 3)`.
    fn forward_positions<'py>(
        &self,
        py: Python<'py>,
        local_rotations: PyReadonlyArray3<'py, f64>,
        root_rotations: PyReadonlyArray2<'py, f64>,
        root_translations: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        guard("Skeleton.forward_positions", || {
            let (locals, rotations, translations) = (
                local_rotations.as_array(),
                root_rotations.as_array(),
                root_translations.as_array(),
            );
            let (frames, n) = (locals.shape()[0], self.inner.len());
            if locals.shape()[1..] != [n, 4]
                || rotations.shape() != [frames, 4]
                || translations.shape() != [frames, 3]
            {
                return Err(invalid_skeleton(format!(
                    "local_rotations {:?}, root_rotations {:?} and root_translations {:?} must have shapes (frames, {n}, 4), (frames, 4) and (frames, 3)",
                    locals.shape(),
                    rotations.shape(),
                    translations.shape()
                )));
            }
            let mut out = Array3::<f64>::zeros((frames, n, 3));
            for f in 0..frames {
                let local_rotations = rotation_rows(locals.index_axis(numpy::ndarray::Axis(0), f))?;
                let r = rotations.row(f);
                let t = translations.row(f);
                let pose = core::Pose {
                    world_from_model: Isometry3::from_parts(
                        Translation3::new(t[0], t[1], t[2]),
                        quaternion(&[r[0], r[1], r[2], r[3]], "root_rotations")?,
                    ),
                    local_rotations,
                };
                for (j, frame) in self.inner.forward(&pose).iter().enumerate() {
                    let v = frame.translation.vector;
                    for c in 0..3 {
                        out[(f, j, c)] = v[c];
                    }
                }
            }
            Ok(PyArray3::from_owned_array(py, out))
        })
    }
}
