#[path = "../tests/support/mod.rs"]
mod support;
use nalgebra::{Isometry3, Vector2};
use sketchpose_core::{physical_work, pose_limb, Camera, Chain, Goal, Projection, SolverOptions};
use support::{default_actor, random_limb, Rng};
fn main() {
    let s = default_actor();
    let camera = Camera {
        projection: Projection::WeakPerspective { scale: 300.0 },
        principal: Vector2::new(320.0, 240.0),
    };
    let start = s.rest_pose(Isometry3::identity());
    let options = SolverOptions::default();
    let mut rng = Rng(1);
    let hand = s.find("LeftHand").unwrap();
    let chain = Chain::for_effector(&s, hand, "bench").unwrap();
    for i in 0..200 {
        let truth = random_limb(&mut rng, &s, &chain, &start);
        let goal = [Goal {
            joint: hand,
            pixel: camera.project(&s.positions(&truth)[hand]),
        }];
        let o = pose_limb(&s, &start, &chain, &goal, &camera, &options);
        let end = start.with_rotations(&chain.joints, &o.local_rotations);
        let carried = s.subtree(chain.joints[0]);
        let w = physical_work(&s, &s.forward(&start), &s.forward(&end), &carried);
        println!(
            "{i} it {} conv {} err {:.3e} work {:.4}",
            o.iterations, o.converged, o.error_px, w.work_j
        );
    }
}
