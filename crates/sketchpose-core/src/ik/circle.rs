//! Rotating a point about an axis to bring it nearest a line: the PoseChain step for a
//! one-axis joint (a hinge, or the swivel about a placed via mark).

use crate::camera::Ray;
use crate::poly::rising_roots;
use nalgebra::{Point3, Unit, Vector3};
use smallvec::SmallVec;

/// Up to two angles, each with its squared distance, best first.
pub(crate) type Minima = SmallVec<[(f64, f64); 2]>;

/// (cos, sin) at -π, -3π/4, ..., 3π/4: the angle of entry `i` is (i - 4) π/4.
const GRID: [(f64, f64); 8] = {
    const H: f64 = std::f64::consts::FRAC_1_SQRT_2;
    [
        (-1.0, 0.0),
        (-H, -H),
        (0.0, -1.0),
        (H, -H),
        (1.0, 0.0),
        (H, H),
        (0.0, 1.0),
        (-H, H),
    ]
};

/// Angles (radians, right-hand rule about `axis` through `pivot`) at which the rotated `q`
/// is locally nearest to `ray`, best first, each with its squared distance; at most two.
///
/// The squared distance is a trigonometric polynomial of degree two in the angle,
/// `k0 + k1 cos + k2 sin + k3 cos 2 + k4 sin 2`; its stationary points are the real roots
/// of a quartic in the tangent of the half angle, each isolated exactly (none is missed
/// however close two lie).
pub(crate) fn nearest_angles(
    pivot: &Point3<f64>,
    axis: &Unit<Vector3<f64>>,
    q: &Point3<f64>,
    ray: &Ray,
) -> Minima {
    let mut minima = Minima::new();
    let u = axis.into_inner();
    let centre = pivot + u * (q - pivot).dot(&u);
    let radial = q - centre;
    let r = radial.norm();
    if r < 1e-12 {
        return minima;
    }
    let e1 = radial / r;
    let e2 = u.cross(&e1);
    let d = ray.direction.into_inner();
    let big_a = centre - ray.origin;
    let (big_b, big_c) = (e1 * r, e2 * r);
    let (a, b, c) = (big_a.dot(&d), big_b.dot(&d), big_c.dot(&d));
    let k1 = 2.0 * (big_a.dot(&big_b) - a * b);
    let k2 = 2.0 * (big_a.dot(&big_c) - a * c);
    let k3 = -(b * b - c * c) / 2.0;
    let k4 = -b * c;
    let k0 = big_a.norm_squared() + r * r - a * a - (b * b + c * c) / 2.0;
    // The minima are where f' turns from - to +. With z = tan(τ/2), t = t0 + τ, the
    // quartic P(z) = f'(t) (1 + z²)² has the sign of f' and z grows with t; t0 + π, which
    // z never reaches, is the point of a grid where |f'| is largest (so not a root).
    let df = |(co, si): (f64, f64)| {
        -k1 * si + k2 * co - 4.0 * k3 * co * si + 2.0 * k4 * (co * co - si * si)
    };
    let (far, far_slope) = (0..GRID.len())
        .map(|i| (i, df(GRID[i])))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .expect("eight grid points");
    if far_slope == 0.0 {
        return minima;
    }
    let (c0, s0) = (-GRID[far].0, -GRID[far].1);
    let t0 = far as f64 * std::f64::consts::FRAC_PI_4;
    let (c20, s20) = (c0 * c0 - s0 * s0, 2.0 * c0 * s0);
    // f(t0 + τ) = k0 + l1 cos τ + l2 sin τ + l3 cos 2τ + l4 sin 2τ.
    let (l1, l2) = (k1 * c0 + k2 * s0, k2 * c0 - k1 * s0);
    let (l3, l4) = (k3 * c20 + k4 * s20, k4 * c20 - k3 * s20);
    let quartic = [
        l2 + 2.0 * l4,
        -2.0 * l1 - 8.0 * l3,
        -12.0 * l4,
        -2.0 * l1 + 8.0 * l3,
        -l2 + 2.0 * l4,
    ];
    // Cauchy's bound holds every root.
    let bound = 1.0 + quartic[..4].iter().fold(0.0f64, |m, c| m.max(c.abs())) / quartic[4].abs();
    for (z, _) in rising_roots(&quartic, -bound, bound) {
        let w = 1.0 + z * z;
        let (co, si) = ((1.0 - z * z) / w, 2.0 * z / w);
        let value = k0 + l1 * co + l2 * si + l3 * (co * co - si * si) + l4 * 2.0 * co * si;
        let angle = crate::math::wrap_angle(t0 + 2.0 * z.atan());
        minima.push((angle, value.max(0.0)));
    }
    minima.sort_by(|x, y| x.1.total_cmp(&y.1));
    minima.truncate(2);
    minima
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn a_minimum_at_the_half_turn_is_found() {
        // A straight limb folding about y: the point (1, 0, 0) is nearest the line
        // x = -1.5 (parallel to z) when turned by π, at (-1, 0, 0), 0.5 away.
        let ray = Ray {
            origin: Point3::new(-1.5, 0.0, 3.0),
            direction: -Vector3::z_axis(),
        };
        let found = nearest_angles(
            &Point3::origin(),
            &Vector3::y_axis(),
            &Point3::new(1.0, 0.0, 0.0),
            &ray,
        );
        assert_eq!(found.len(), 1);
        assert!((found[0].0.abs() - PI).abs() < 1e-9, "{found:?}");
        assert!((found[0].1 - 0.25).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn the_best_angle_beats_a_fine_scan(
            axis in prop::array::uniform3(-1.0f64..1.0),
            q in prop::array::uniform3(-1.0f64..1.0),
            o in prop::array::uniform3(-1.0f64..1.0),
            d in prop::array::uniform3(-1.0f64..1.0),
        ) {
            let (axis, d) = (Vector3::from(axis), Vector3::from(d));
            prop_assume!(axis.norm() > 0.1 && d.norm() > 0.1);
            let axis = Unit::new_normalize(axis);
            let ray = Ray { origin: Point3::from(o), direction: Unit::new_normalize(d) };
            let pivot = Point3::origin();
            let q = Point3::from(q);
            let found = nearest_angles(&pivot, &axis, &q, &ray);
            prop_assume!(!found.is_empty());
            let at = |t: f64| ray.distance_squared(&(pivot + UnitQuaternion::from_axis_angle(&axis, t) * (q - pivot)));
            // The reported value is the true squared distance at the reported angle...
            prop_assert!((at(found[0].0) - found[0].1).abs() < 1e-9);
            // ...and no angle of a fine scan does better.
            let scan = (0..3600).map(|i| at(-PI + 2.0 * PI * i as f64 / 3600.0)).fold(f64::INFINITY, f64::min);
            prop_assert!(found[0].1 <= scan + 1e-9);
        }
    }
}
