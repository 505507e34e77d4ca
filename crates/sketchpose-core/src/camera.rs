//! Cameras: weak perspective (sketches) and perspective (photos), their 3x4 matrices and
//! the back-projection of a pixel to a ray.
//!
//! | | weak perspective | perspective |
//! |---|---|---|
//! | camera | looks along world -Z, image-up = world +Y | centre at the world origin, looks along -Z |
//! | pixel of `(X, Y, Z)` | `(cx + s X, cy - s Y)` | `(cx + f X / -Z, cy - f Y / -Z)` |
//! | `C` (null space of `P`) | direction `(0, 0, 1, 0)` | centre `(0, 0, 0, 1)` |
//! | ray of a pixel | a line along Z | a half-line from the origin |
//!
//! The actor is moved, not the camera (paper Fig. 1), so gravity stays along world -Y.

use nalgebra::{Matrix3x4, Point3, Unit, Vector2, Vector3, Vector4};

/// How world points map to the image plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Scaled orthographic: `scale` pixels per metre.
    WeakPerspective { scale: f64 },
    /// Pinhole: focal length in pixels.
    Perspective { focal: f64 },
}

/// A camera fixed in the world frame: its projection and principal point (pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub projection: Projection,
    pub principal: Vector2<f64>,
}

/// A 3D line `origin + lambda * direction` (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Point3<f64>,
    pub direction: Unit<Vector3<f64>>,
}

impl Ray {
    /// The point of the (infinite) line nearest to `p`.
    pub fn closest_point(&self, p: &Point3<f64>) -> Point3<f64> {
        self.origin + self.direction.into_inner() * (p - self.origin).dot(&self.direction)
    }

    /// Squared perpendicular distance from `p` to the line (the paper's posing error).
    pub fn distance_squared(&self, p: &Point3<f64>) -> f64 {
        (p - self.closest_point(p)).norm_squared()
    }
}

impl Camera {
    /// The pixel of a world point. Precondition (perspective): the point is in front of
    /// the camera (`z < 0`).
    ///
    /// ```
    /// use nalgebra::{Point3, Vector2};
    /// use sketchpose_core::{Camera, Projection};
    /// // A pinhole of focal 500 px looking along -Z: (0.2, 0.1, -2) is 50 px right of the
    /// // principal point and 25 px above it (image y points down).
    /// let camera = Camera {
    ///     projection: Projection::Perspective { focal: 500.0 },
    ///     principal: Vector2::new(320.0, 240.0),
    /// };
    /// let pixel = camera.project(&Point3::new(0.2, 0.1, -2.0));
    /// assert!((pixel - Vector2::new(370.0, 215.0)).norm() < 1e-9);
    /// ```
    pub fn project(&self, p: &Point3<f64>) -> Vector2<f64> {
        let (x, y) = match self.projection {
            Projection::WeakPerspective { scale } => (scale * p.x, scale * p.y),
            Projection::Perspective { focal } => (focal * p.x / -p.z, focal * p.y / -p.z),
        };
        Vector2::new(self.principal.x + x, self.principal.y - y)
    }

    /// The world ray of points that project onto `pixel`.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector2};
    /// use sketchpose_core::{Camera, Projection};
    /// let camera = Camera {
    ///     projection: Projection::Perspective { focal: 500.0 },
    ///     principal: Vector2::new(320.0, 240.0),
    /// };
    /// // The ray through a pixel holds every point that projects there.
    /// let ray = camera.ray(&Vector2::new(370.0, 215.0));
    /// assert!(ray.distance_squared(&Point3::new(0.2, 0.1, -2.0)) < 1e-18);
    /// assert!(ray.distance_squared(&Point3::new(0.4, 0.2, -4.0)) < 1e-18);
    /// ```
    pub fn ray(&self, pixel: &Vector2<f64>) -> Ray {
        let (u, v) = (pixel.x - self.principal.x, self.principal.y - pixel.y);
        match self.projection {
            Projection::WeakPerspective { scale } => Ray {
                origin: Point3::new(u / scale, v / scale, 0.0),
                direction: -Vector3::z_axis(),
            },
            Projection::Perspective { focal } => Ray {
                origin: Point3::origin(),
                direction: Unit::new_normalize(Vector3::new(u / focal, v / focal, -1.0)),
            },
        }
    }

    /// `P`, with `pixel = P [X, Y, Z, 1]` up to scale.
    pub fn matrix(&self) -> Matrix3x4<f64> {
        let (cx, cy) = (self.principal.x, self.principal.y);
        match self.projection {
            Projection::WeakPerspective { scale: s } => {
                Matrix3x4::new(s, 0.0, 0.0, cx, 0.0, -s, 0.0, cy, 0.0, 0.0, 0.0, 1.0)
            }
            Projection::Perspective { focal: f } => {
                Matrix3x4::new(f, 0.0, -cx, 0.0, 0.0, -f, -cy, 0.0, 0.0, 0.0, -1.0, 0.0)
            }
        }
    }

    /// `C`, the right null space of `P`: the viewing direction (weak perspective, `w = 0`)
    /// or the camera centre (perspective, `w = 1`).
    pub fn centre(&self) -> Vector4<f64> {
        match self.projection {
            Projection::WeakPerspective { .. } => Vector4::new(0.0, 0.0, 1.0, 0.0),
            Projection::Perspective { .. } => Vector4::new(0.0, 0.0, 0.0, 1.0),
        }
    }

    /// Pixels per metre at depth `z` (world), for turning metric tolerances into pixels.
    pub fn pixels_per_metre(&self, z: f64) -> f64 {
        match self.projection {
            Projection::WeakPerspective { scale } => scale,
            Projection::Perspective { focal } => focal / (-z).max(1e-9),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cameras() -> [Camera; 2] {
        let principal = Vector2::new(320.0, 240.0);
        [
            Camera {
                projection: Projection::WeakPerspective { scale: 250.0 },
                principal,
            },
            Camera {
                projection: Projection::Perspective { focal: 900.0 },
                principal,
            },
        ]
    }

    #[test]
    fn ray_points_project_back_to_the_pixel() {
        for cam in cameras() {
            let pixel = Vector2::new(100.0, 400.0);
            let ray = cam.ray(&pixel);
            for lambda in [0.5, 2.0, 7.0] {
                let p = ray.origin + ray.direction.into_inner() * lambda;
                assert!((cam.project(&p) - pixel).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn matrix_agrees_with_project_and_centre_is_its_null_space() {
        for cam in cameras() {
            let p = Point3::new(0.3, -0.2, -3.0);
            let h = cam.matrix() * Vector4::new(p.x, p.y, p.z, 1.0);
            let pixel = Vector2::new(h.x / h.z, h.y / h.z);
            assert!((cam.project(&p) - pixel).norm() < 1e-9);
            assert!((cam.matrix() * cam.centre()).norm() < 1e-12);
        }
    }
}
