//! A pose prior learned from motion capture (`docs/algorithms.md`, "Pose prior"): how
//! surprising a limb's two bone directions are, read in the torso's frame, under a
//! Gaussian mixture fitted to real people's limbs. It breaks the ties that the marks
//! leave: an elbow mark and a hand mark are met by a forearm pointing towards the camera
//! or away from it, and people hold one of the two far more often.
//!
//! The features of a limb with joints `root`, `middle`, `end` are the unit directions
//! `root -> middle` and `middle -> end` in the frame whose x runs from the `frame[1]`
//! joint to the `frame[0]` joint (right to left), whose y is the direction from
//! `frame[2]` to `frame[3]` (pelvis to chest) made perpendicular to x, and whose z is
//! `x × y` (forward). A right limb is mirrored (x negated) so that left and right share
//! one mixture.

use nalgebra::{Matrix3, Point3, SMatrix, SVector, Unit, Vector3};

/// The number of features of a limb: two directions of three coordinates.
pub const LIMB_FEATURES: usize = 6;

type Features = SVector<f64, LIMB_FEATURES>;

/// One Gaussian of a limb's mixture.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorComponent {
    /// The component's log weight plus its log density at its mean:
    /// `ln w - (d/2) ln 2π - ln |Σ|^(1/2)`.
    pub log_peak: f64,
    pub mean: [f64; LIMB_FEATURES],
    /// `U` (row-major) with `Σ⁻¹ = Uᵀ U`: the log density is `log_peak - |U (v - mean)|² / 2`.
    pub precision_factor: [[f64; LIMB_FEATURES]; LIMB_FEATURES],
}

/// The prior of one limb: which joints it reads and the mixture it scores them with.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbPrior {
    /// The limb's root, middle and end joints (shoulder, elbow, wrist).
    pub joints: [usize; 3],
    /// The joints that span the frame: left, right, low (pelvis), high (chest).
    pub frame: [usize; 4],
    /// A right limb: x is negated before scoring.
    pub mirrored: bool,
    mixture: Vec<(f64, Features, SMatrix<f64, LIMB_FEATURES, LIMB_FEATURES>)>,
    /// The negative log density at the best component's mean: surprise is measured from it.
    floor: f64,
}

impl LimbPrior {
    /// Checks that the mixture has components and finite numbers.
    ///
    /// ```
    /// use sketchpose_core::{LimbPrior, PriorComponent};
    /// let one = PriorComponent { log_peak: 0.0, mean: [0.0; 6], precision_factor: [[0.0; 6]; 6] };
    /// assert!(LimbPrior::new([1, 2, 3], [4, 5, 0, 6], false, vec![one]).is_ok());
    /// assert!(LimbPrior::new([1, 2, 3], [4, 5, 0, 6], false, vec![]).is_err());
    /// ```
    pub fn new(
        joints: [usize; 3],
        frame: [usize; 4],
        mirrored: bool,
        components: Vec<PriorComponent>,
    ) -> Result<Self, crate::Error> {
        let bad = |reason: &str| crate::Error::InvalidSkeleton {
            reason: format!("pose prior of joint {}: {reason}", joints[2]),
        };
        if components.is_empty() {
            return Err(bad("its mixture has no components"));
        }
        let finite = components.iter().all(|c| {
            c.log_peak.is_finite()
                && c.mean.iter().all(|v| v.is_finite())
                && c.precision_factor.iter().flatten().all(|v| v.is_finite())
        });
        if !finite {
            return Err(bad("its mixture has a non-finite number"));
        }
        let mixture = components
            .into_iter()
            .map(|c| {
                let u = SMatrix::<f64, LIMB_FEATURES, LIMB_FEATURES>::from_fn(|r, k| {
                    c.precision_factor[r][k]
                });
                (c.log_peak, Features::from(c.mean), u)
            })
            .collect();
        let mut prior = LimbPrior {
            joints,
            frame,
            mirrored,
            mixture,
            floor: 0.0,
        };
        prior.floor = prior
            .mixture
            .iter()
            .map(|(_, mean, _)| prior.negative_log_density(mean))
            .fold(f64::INFINITY, f64::min);
        Ok(prior)
    }

    /// The limb's features as the module describes them, from the joints' positions;
    /// `None` when a bone or the frame has no length.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use sketchpose_core::{LimbPrior, PriorComponent};
    /// let one = PriorComponent { log_peak: 0.0, mean: [0.0; 6], precision_factor: [[0.0; 6]; 6] };
    /// // joints 0..3 an arm straight down, 3..7 the frame: left, right, pelvis, chest
    /// let at = [[0.2, 1.4, 0.0], [0.2, 1.1, 0.0], [0.2, 0.8, 0.0],
    ///           [0.2, 1.4, 0.0], [-0.2, 1.4, 0.0], [0.0, 1.0, 0.0], [0.0, 1.3, 0.0]];
    /// let prior = LimbPrior::new([0, 1, 2], [3, 4, 5, 6], false, vec![one])?;
    /// let f = prior.features(|j| Point3::from(at[j])).unwrap();
    /// assert_eq!(f, [0.0, -1.0, 0.0, 0.0, -1.0, 0.0]);
    /// # Ok::<(), sketchpose_core::Error>(())
    /// ```
    pub fn features(&self, at: impl Fn(usize) -> Point3<f64>) -> Option<[f64; LIMB_FEATURES]> {
        // The frame is orthonormal: its transpose reads world directions in it.
        let torso_from_world = self.world_from_torso(&at)?.transpose();
        let [a, b, c] = self.joints.map(&at);
        let dir = |v: Vector3<f64>| Unit::try_new(torso_from_world * v, 1e-9);
        let (d1, d2) = (dir(b - a)?, dir(c - b)?);
        Some([d1.x, d1.y, d1.z, d2.x, d2.y, d2.z])
    }

    /// The frame the features are read in, from the joints' positions: its columns are x
    /// (negated for a mirrored limb), y and z in the world. `None` when the frame has no
    /// length.
    pub fn world_from_torso(&self, at: impl Fn(usize) -> Point3<f64>) -> Option<Matrix3<f64>> {
        let [left, right, low, high] = self.frame.map(&at);
        let x = Unit::try_new(left - right, 1e-9)?;
        let up = high - low;
        let y = Unit::try_new(up - x.into_inner() * x.dot(&up), 1e-9)?;
        let sign = if self.mirrored { -1.0 } else { 1.0 };
        Some(Matrix3::from_columns(&[
            x.into_inner() * sign,
            *y,
            x.cross(&y),
        ]))
    }

    /// How surprising `features` are, nats: the negative log density above the mixture's
    /// at its best component's mean, 0 at the least (where components overlap, a point
    /// between them may be denser still: it counts 0 too).
    ///
    /// ```
    /// use sketchpose_core::{LimbPrior, PriorComponent};
    /// // a unit Gaussian at 0: surprise is half the squared distance
    /// let mut u = [[0.0; 6]; 6];
    /// (0..6).for_each(|i| u[i][i] = 1.0);
    /// let one = PriorComponent { log_peak: -3.0, mean: [0.0; 6], precision_factor: u };
    /// let prior = LimbPrior::new([0, 1, 2], [3, 4, 5, 6], false, vec![one])?;
    /// assert!((prior.surprise(&[2.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 2.0).abs() < 1e-12);
    /// # Ok::<(), sketchpose_core::Error>(())
    /// ```
    pub fn surprise(&self, features: &[f64; LIMB_FEATURES]) -> f64 {
        (self.negative_log_density(&Features::from(*features)) - self.floor).max(0.0)
    }

    /// The two bone directions (in the torso's frame, mirrored as the features are) of
    /// the mixture's heaviest component: the way people hold the limb most often. Its
    /// weight is `exp(log_peak) (2π)^(d/2) / |det U|`.
    ///
    /// ```
    /// use sketchpose_core::{LimbPrior, PriorComponent};
    /// let mut narrow = [[0.0; 6]; 6];
    /// let mut wide = [[0.0; 6]; 6];
    /// (0..6).for_each(|i| { narrow[i][i] = 10.0; wide[i][i] = 1.0 });
    /// let at = |mean: [f64; 6], log_peak, u| PriorComponent { log_peak, mean, precision_factor: u };
    /// // The narrow one peaks higher, the wide one weighs more (e^-1 against e^-5).
    /// let prior = LimbPrior::new([0, 1, 2], [3, 4, 5, 6], false, vec![
    ///     at([1.0, 0.0, 0.0, 1.0, 0.0, 0.0], 6.0 * 10f64.ln() - 5.0, narrow),
    ///     at([0.0, -2.0, 0.0, 0.0, 0.0, 3.0], -1.0, wide),
    /// ])?;
    /// let [upper, lower] = prior.likeliest();
    /// assert_eq!((upper.y, lower.z), (-1.0, 1.0));
    /// # Ok::<(), sketchpose_core::Error>(())
    /// ```
    pub fn likeliest(&self) -> [Vector3<f64>; 2] {
        let log_weight =
            |(peak, _, u): &(f64, Features, SMatrix<f64, LIMB_FEATURES, LIMB_FEATURES>)| {
                peak - u.determinant().abs().ln()
            };
        let (_, mean, _) = self
            .mixture
            .iter()
            .max_by(|a, b| log_weight(a).total_cmp(&log_weight(b)))
            .expect("a prior has components");
        let unit =
            |v: Vector3<f64>| Unit::try_new(v, 1e-12).map_or(-Vector3::y(), |u| u.into_inner());
        [
            unit(Vector3::new(mean[0], mean[1], mean[2])),
            unit(Vector3::new(mean[3], mean[4], mean[5])),
        ]
    }

    fn negative_log_density(&self, v: &Features) -> f64 {
        let logs = self
            .mixture
            .iter()
            .map(|(peak, mean, u)| peak - 0.5 * (u * (v - mean)).norm_squared());
        let top = logs.clone().fold(f64::NEG_INFINITY, f64::max);
        -(top + logs.map(|l| (l - top).exp()).sum::<f64>().ln())
    }
}
