//! One exhaustive mapping of core errors onto Python exceptions (polars' pattern).
//! Every input error is a `ValueError` subclass under `InputError` and carries the
//! request field it is about as `.field`.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sketchpose_core::Error;

create_exception!(
    sketchpose._native,
    InputError,
    PyValueError,
    "A request or actor that cannot be posed; `.field` names the field."
);
create_exception!(
    sketchpose._native,
    TooFewMarksError,
    InputError,
    "Fewer marks than the step needs."
);
create_exception!(
    sketchpose._native,
    InvalidNumberError,
    InputError,
    "A number that is not finite or not positive."
);
create_exception!(
    sketchpose._native,
    MarkOutsideImageError,
    InputError,
    "A mark outside the image."
);
create_exception!(
    sketchpose._native,
    UnknownJointError,
    InputError,
    "A joint the actor does not have."
);
create_exception!(
    sketchpose._native,
    DuplicateJointError,
    InputError,
    "A joint marked twice."
);
create_exception!(
    sketchpose._native,
    NotRigidError,
    InputError,
    "An orientation mark on a joint that does not move with the torso."
);
create_exception!(
    sketchpose._native,
    DegenerateMarksError,
    InputError,
    "Marks that coincide or lie on one line."
);
create_exception!(
    sketchpose._native,
    BadTargetError,
    InputError,
    "A target or via mark that cannot be posed."
);
create_exception!(
    sketchpose._native,
    InvalidSkeletonError,
    InputError,
    "An actor definition that is not a valid skeleton."
);

/// An `InputError` for `field` (set as its `.field`), the message prefixed by the field.
pub(crate) fn input_error(field: &str, message: String) -> PyErr {
    let err = InputError::new_err(format!("{field}: {message}"));
    Python::with_gil(|py| {
        let _ = err.value(py).setattr("field", field);
    });
    err
}

/// The posing method called `name`, or an `InputError` for `method` listing them.
pub(crate) fn method_named(name: &str) -> PyResult<sketchpose_core::Method> {
    sketchpose_core::Method::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = sketchpose_core::Method::ALL
            .iter()
            .map(|m| m.name())
            .collect();
        input_error(
            "method",
            format!(
                "unknown method '{name}'; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// Wraps a core error so it can become a `PyErr` (the orphan rule forbids a direct impl).
pub(crate) struct PyCoreError(pub(crate) Error);

impl From<Error> for PyCoreError {
    fn from(e: Error) -> Self {
        Self(e)
    }
}

impl From<PyCoreError> for PyErr {
    fn from(PyCoreError(e): PyCoreError) -> PyErr {
        let message = e.to_string();
        let err = match &e {
            Error::TooFewCorrespondences { .. } => TooFewMarksError::new_err(message),
            Error::NonFinite { .. } | Error::NotPositive { .. } => {
                InvalidNumberError::new_err(message)
            }
            Error::MarkOutsideImage { .. } => MarkOutsideImageError::new_err(message),
            Error::UnknownJoint { .. } => UnknownJointError::new_err(message),
            Error::DuplicateJoint { .. } => DuplicateJointError::new_err(message),
            Error::NotRigid { .. } => NotRigidError::new_err(message),
            Error::DegenerateMarks { .. } => DegenerateMarksError::new_err(message),
            Error::BadTarget { .. } => BadTargetError::new_err(message),
            Error::InvalidSkeleton { .. } => InvalidSkeletonError::new_err(message),
        };
        Python::with_gil(|py| {
            // Setting an attribute on a fresh exception instance cannot fail in practice;
            // if it did, the message still names the field.
            let _ = err.value(py).setattr("field", e.field());
        });
        err
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("TooFewMarksError", py.get_type::<TooFewMarksError>())?;
    m.add("InvalidNumberError", py.get_type::<InvalidNumberError>())?;
    m.add(
        "MarkOutsideImageError",
        py.get_type::<MarkOutsideImageError>(),
    )?;
    m.add("UnknownJointError", py.get_type::<UnknownJointError>())?;
    m.add("DuplicateJointError", py.get_type::<DuplicateJointError>())?;
    m.add("NotRigidError", py.get_type::<NotRigidError>())?;
    m.add(
        "DegenerateMarksError",
        py.get_type::<DegenerateMarksError>(),
    )?;
    m.add("BadTargetError", py.get_type::<BadTargetError>())?;
    m.add(
        "InvalidSkeletonError",
        py.get_type::<InvalidSkeletonError>(),
    )?;
    Ok(())
}
