//! The head turned to face marks (`docs/algorithms.md`, "Face marks"): the nose, eyes and
//! ears are fixed sites under the head joint, and the head joint's own rotation is fitted
//! so that they project onto their marks, inside its limit. Turning the head moves no
//! joint above it, so the head mark, met by the neck, stays met.

use crate::camera::Camera;
use crate::error::Error;
use crate::limits::JointLimit;
use crate::skeleton::{Pose, Skeleton};
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector2, Vector3};

/// The face marks of a request, read against the skeleton: the joint that turns and each
/// site's joint with its mark.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FaceTask {
    pub(crate) head: usize,
    pub(crate) sites: Vec<(usize, Vector2<f64>)>,
}

/// The face task of `marks`, each a joint and its pixel (`None` when there are none).
/// Each must name a site: a joint with a fixed limit whose nearest ancestor that is not
/// fixed (the head) is the same for all, and not the root.
pub(crate) fn face_task(
    skeleton: &Skeleton,
    marks: &[(usize, Vector2<f64>)],
) -> Result<Option<FaceTask>, Error> {
    let mut head = None;
    for (i, &(site, _)) in marks.iter().enumerate() {
        let bad = |reason: String| Error::BadTarget {
            field: format!("face[{i}]"),
            joint: skeleton.joint(site).name.clone(),
            reason,
        };
        if skeleton.joint(site).limit != JointLimit::Fixed {
            return Err(bad(
                "a face mark names a site fixed on the head (its limit is not fixed)".into(),
            ));
        }
        let mut at = skeleton.joint(site).parent;
        while let Some(j) = at.filter(|&j| skeleton.joint(j).limit == JointLimit::Fixed) {
            at = skeleton.joint(j).parent;
        }
        let turning = at
            .filter(|&j| skeleton.joint(j).parent.is_some())
            .ok_or_else(|| bad("no joint above it turns it".into()))?;
        match head {
            None => head = Some(turning),
            Some(h) if h != turning => {
                return Err(bad(format!(
                    "it turns with {}, the other face marks with {}",
                    skeleton.joint(turning).name,
                    skeleton.joint(h).name
                )))
            }
            Some(_) => {}
        }
    }
    Ok(head.map(|head| FaceTask {
        head,
        sites: marks.to_vec(),
    }))
}

/// Root mean square distance of the sites from their marks in `pose`, pixels.
fn residual_px(skeleton: &Skeleton, pose: &Pose, camera: &Camera, task: &FaceTask) -> f64 {
    let p = skeleton.positions(pose);
    let sum: f64 = task
        .sites
        .iter()
        .map(|(j, xy)| (camera.project(&p[*j]) - xy).norm_squared())
        .sum();
    (sum / task.sites.len() as f64).sqrt()
}

/// `pose` with the head turned so that the face sites meet their marks as well as the
/// head's limit lets them (damped Gauss-Newton on the head's local rotation, each step
/// projected into the limit and kept only when it brings the sites nearer), and the sites'
/// root mean square distance from their marks, pixels. The distance never rises above
/// that of `pose`.
pub(crate) fn turn_head(
    skeleton: &Skeleton,
    pose: &Pose,
    camera: &Camera,
    task: &FaceTask,
) -> (Pose, f64) {
    let joint = skeleton.joint(task.head);
    let bone = skeleton.bone(task.head);
    let within = |q: UnitQuaternion<f64>| {
        joint.rest_rotation
            * joint
                .limit
                .project(&(joint.rest_rotation.inverse() * q), bone)
    };
    let mut best = pose.clone();
    let mut best_px = residual_px(skeleton, &best, camera, task);
    let mut damping: f64 = 1e-3;
    for _ in 0..MAX_STEPS {
        // The residuals and their derivatives by the head's rotation vector (central
        // differences: three parameters, a handful of sites).
        let q = best.local_rotations[task.head];
        let residuals = |w: Vector3<f64>| -> Vec<Vector2<f64>> {
            let mut p = best.clone();
            p.local_rotations[task.head] = q * UnitQuaternion::from_scaled_axis(w);
            let at: Vec<Point3<f64>> = skeleton.positions(&p);
            task.sites
                .iter()
                .map(|(j, xy)| camera.project(&at[*j]) - xy)
                .collect()
        };
        let r0 = residuals(Vector3::zeros());
        let h = 1e-6;
        let columns: Vec<Vec<Vector2<f64>>> = (0..3)
            .map(|k| {
                let e = Vector3::ith(k, h);
                let (plus, minus) = (residuals(e), residuals(-e));
                plus.iter()
                    .zip(&minus)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect()
            })
            .collect();
        let mut jtj = Matrix3::<f64>::zeros();
        let mut jtr = Vector3::zeros();
        for s in 0..r0.len() {
            let row = [columns[0][s], columns[1][s], columns[2][s]];
            for a in 0..3 {
                jtr[a] += row[a].dot(&r0[s]);
                for b in 0..3 {
                    jtj[(a, b)] += row[a].dot(&row[b]);
                }
            }
        }
        let mut improved = false;
        while damping < 1e6 {
            let scale = jtj.diagonal().max().max(1e-12);
            let system = jtj + Matrix3::identity() * (damping * scale);
            let Some(step) = system.lu().solve(&(-jtr)) else {
                break;
            };
            let mut trial = best.clone();
            trial.local_rotations[task.head] = within(q * UnitQuaternion::from_scaled_axis(step));
            let px = residual_px(skeleton, &trial, camera, task);
            if px < best_px - 1e-9 {
                best = trial;
                best_px = px;
                damping = (damping * 0.3).max(1e-9);
                improved = true;
                break;
            }
            damping *= 10.0;
        }
        if !improved || best_px < TOLERANCE_PX {
            break;
        }
    }
    (best, best_px)
}

/// Steps of the head's fit at most.
const MAX_STEPS: usize = 30;

/// The head's fit stops when the sites are this close to their marks, pixels.
const TOLERANCE_PX: f64 = 1e-3;
