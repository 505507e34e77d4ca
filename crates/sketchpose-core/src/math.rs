//! Small rotation helpers on top of nalgebra.
//!
//! | quantity | representation |
//! |---|---|
//! | rotation | `UnitQuaternion<f64>`; `[x, y, z, w]` at every boundary |
//! | direction | `Unit<Vector3<f64>>` |
//! | angle | radians, wrapped to (-pi, pi] where a sign matters |

use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The minimal rotation taking direction `from` to direction `to`.
///
/// Preconditions: both vectors non-zero (they need not be unit). When they are opposite,
/// the half turn is about an arbitrary axis perpendicular to `from`.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// use sketchpose_core::rotation_between;
/// // X onto Y: a quarter turn about Z, whatever the lengths.
/// let q = rotation_between(&Vector3::new(2.0, 0.0, 0.0), &Vector3::new(0.0, 3.0, 0.0));
/// let quarter = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
/// assert!(q.angle_to(&quarter) < 1e-12);
/// // Opposite directions: a half turn that still maps one onto the other.
/// let half = rotation_between(&Vector3::z(), &-Vector3::z());
/// assert!((half * Vector3::z() + Vector3::z()).norm() < 1e-12);
/// ```
pub fn rotation_between(from: &Vector3<f64>, to: &Vector3<f64>) -> UnitQuaternion<f64> {
    debug_assert!(from.norm() > 0.0 && to.norm() > 0.0);
    // The quaternion (|a||b| + a.b, a x b) turns a onto b by twice its angle's half: no
    // trigonometry (nalgebra's rotation_between takes an arc cosine and a sine-cosine).
    let lengths = (from.norm_squared() * to.norm_squared()).sqrt();
    let w = lengths + from.dot(to);
    if w <= 1e-12 * lengths {
        let axis = Unit::new_normalize(any_perpendicular(from));
        return UnitQuaternion::from_axis_angle(&axis, PI);
    }
    UnitQuaternion::new_normalize(Quaternion::from_parts(w, from.cross(to)))
}

/// A non-zero vector perpendicular to `v` (precondition: `v` non-zero).
pub(crate) fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let pick = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&pick)
}

/// Splits `q` into `swing * twist`, where `twist` is a rotation about `axis` and
/// `swing` has its rotation axis perpendicular to `axis` (Dobrowolski 2015).
///
/// When `q` is a half turn about an axis perpendicular to `axis`, the twist is the identity.
pub fn swing_twist(
    q: &UnitQuaternion<f64>,
    axis: &Unit<Vector3<f64>>,
) -> (UnitQuaternion<f64>, UnitQuaternion<f64>) {
    let twist = twist_about(q, axis);
    (q * twist.inverse(), twist)
}

/// The twist part of `q` about `axis`: the rotation about `axis` closest to `q`.
pub(crate) fn twist_about(
    q: &UnitQuaternion<f64>,
    axis: &Unit<Vector3<f64>>,
) -> UnitQuaternion<f64> {
    let along = q.imag().dot(axis);
    let twist = nalgebra::Quaternion::from_parts(q.w, axis.into_inner() * along);
    UnitQuaternion::try_new(twist, 1e-30).unwrap_or_else(UnitQuaternion::identity)
}

/// Whether two rotations differ by more than about 1e-7 rad.
pub(crate) fn differ(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> bool {
    1.0 - a.coords.dot(&b.coords).abs() > 1e-15
}

/// The signed angle (right-hand rule, in (-pi, pi]) of the twist of `q` about `axis`.
pub(crate) fn twist_angle(q: &UnitQuaternion<f64>, axis: &Unit<Vector3<f64>>) -> f64 {
    let along = q.imag().dot(axis);
    if along.abs() < 1e-15 && q.w.abs() < 1e-15 {
        return 0.0;
    }
    // q and -q are the same rotation: with w >= 0 the angle is already in [-pi, pi].
    let (along, w) = if q.w < 0.0 {
        (-along, -q.w)
    } else {
        (along, q.w)
    };
    wrap_angle(2.0 * along.atan2(w))
}

/// Wraps an angle to (-pi, pi].
pub(crate) fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r - 2.0 * PI
    } else {
        r
    }
}

/// The skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
pub(crate) fn skew(v: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit(v: [f64; 3]) -> Option<Unit<Vector3<f64>>> {
        let v = Vector3::from(v);
        (v.norm() > 1e-3).then(|| Unit::new_normalize(v))
    }

    proptest! {
        #[test]
        fn swing_twist_recomposes_and_separates(
            axis in prop::array::uniform3(-1.0f64..1.0),
            rot in prop::array::uniform3(-3.0f64..3.0),
        ) {
            let Some(axis) = unit(axis) else { return Ok(()) };
            let q = UnitQuaternion::from_scaled_axis(Vector3::from(rot));
            let (swing, twist) = swing_twist(&q, &axis);
            prop_assert!((swing * twist).angle_to(&q) < 1e-9);
            // The twist keeps the axis fixed; the swing's own axis is perpendicular to it.
            prop_assert!((twist * axis.into_inner() - axis.into_inner()).norm() < 1e-9);
            if let Some(swing_axis) = swing.axis() {
                prop_assert!(swing_axis.dot(&axis).abs() < 1e-7);
            }
        }

        #[test]
        fn rotation_between_maps_from_to_to(
            a in prop::array::uniform3(-1.0f64..1.0),
            b in prop::array::uniform3(-1.0f64..1.0),
        ) {
            let (Some(a), Some(b)) = (unit(a), unit(b)) else { return Ok(()) };
            let q = rotation_between(&a, &b);
            prop_assert!((q * a.into_inner() - b.into_inner()).norm() < 1e-9);
            // Minimal: the angle equals the angle between the directions.
            prop_assert!((q.angle() - a.dot(&b).clamp(-1.0, 1.0).acos()).abs() < 1e-7);
        }
    }

    #[test]
    fn opposite_directions_give_a_half_turn() {
        let q = rotation_between(&Vector3::x(), &(-Vector3::x()));
        assert!((q * Vector3::x() + Vector3::x()).norm() < 1e-12);
        assert!((q.angle() - PI).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
    }
}
