use thiserror::Error as ThisError;

/// Everything that can make a request invalid or its geometry degenerate.
///
/// Not converging is not an error: solvers report it in their results.
/// `field` names the request field in the `orient[2].xy` style of `docs/request-v1.md`.
/// Deliberately not `#[non_exhaustive]`: the bindings map every variant explicitly, and
/// the compiler must tell them when one is added.
#[derive(Debug, Clone, PartialEq, ThisError)]
pub enum Error {
    #[error("{field}: at least {required} marks are needed, got {actual}")]
    TooFewCorrespondences {
        field: String,
        required: usize,
        actual: usize,
    },
    #[error("{field}: {value} is not a finite number")]
    NonFinite { field: String, value: f64 },
    #[error("{field}: ({x}, {y}) is outside the {width}x{height} image and its margin (half its width and height on each side)")]
    MarkOutsideImage {
        field: String,
        x: f64,
        y: f64,
        width: f64,
        height: f64,
    },
    #[error("{field}: joint index {index} does not exist (the actor has {count} joints)")]
    UnknownJoint {
        field: String,
        index: usize,
        count: usize,
    },
    #[error("{field}: {joint} is marked twice")]
    DuplicateJoint { field: String, joint: String },
    #[error("{field}: {joint} does not move rigidly with the torso ({moved_by} moves it); orient with torso joints only")]
    NotRigid {
        field: String,
        joint: String,
        moved_by: String,
    },
    #[error("{field}: the marks are {what}; mark points spread over the torso")]
    DegenerateMarks { field: String, what: &'static str },
    #[error("{field}: {joint} cannot be posed as a target: {reason}")]
    BadTarget {
        field: String,
        joint: String,
        reason: String,
    },
    #[error("{field}: {reason}")]
    BadPole { field: String, reason: String },
    #[error("{field}: must be > 0, got {value}")]
    NotPositive { field: String, value: f64 },
    #[error("{field}: {value:e} is larger than the largest supported, {max:e}")]
    TooLarge { field: String, value: f64, max: f64 },
    #[error("skeleton: {reason}")]
    InvalidSkeleton { reason: String },
}

impl Error {
    /// The request field the error is about (`"skeleton"` for an invalid skeleton).
    pub fn field(&self) -> &str {
        match self {
            Error::TooFewCorrespondences { field, .. }
            | Error::NonFinite { field, .. }
            | Error::MarkOutsideImage { field, .. }
            | Error::UnknownJoint { field, .. }
            | Error::DuplicateJoint { field, .. }
            | Error::NotRigid { field, .. }
            | Error::DegenerateMarks { field, .. }
            | Error::BadTarget { field, .. }
            | Error::BadPole { field, .. }
            | Error::NotPositive { field, .. }
            | Error::TooLarge { field, .. } => field,
            Error::InvalidSkeleton { .. } => "skeleton",
        }
    }
}
