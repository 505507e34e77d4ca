//! Criterion benchmarks: one arm posed onto a ray, orientation from five marks, and the
//! demo request (AnimatedDrawings char4) end to end. `docs/performance.md` has numbers.

#[path = "../tests/support/mod.rs"]
mod support;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Point3, Translation3, Vector2, Vector3};
use sketchpose_core::{
    orient, pose_limb, solve, Camera, CameraModel, Chain, Goal, LimbProblem, OrientOptions,
    Projection, SolverOptions,
};
use support::{default_actor, random_limb, Rng};

fn arm(c: &mut Criterion) {
    let s = default_actor();
    let hand = s.find("LeftHand").unwrap();
    let chain = Chain::for_effector(&s, hand, "bench").unwrap();
    let camera = Camera {
        projection: Projection::WeakPerspective { scale: 300.0 },
        principal: Vector2::new(320.0, 240.0),
    };
    let start = s.rest_pose(Isometry3::identity());
    // Reachable targets: hand positions of random feasible arm poses.
    let mut rng = Rng(1);
    let goals: Vec<Goal> = (0..64)
        .map(|_| {
            let truth = random_limb(&mut rng, &s, &chain, &start);
            Goal {
                joint: hand,
                pixel: camera.project(&s.positions(&truth)[hand]),
            }
        })
        .collect();
    let options = SolverOptions::default();
    let mut i = 0;
    c.bench_function("arm onto a ray (pose_limb, shoulder to hand)", |b| {
        b.iter(|| {
            i = (i + 1) % goals.len();
            black_box(pose_limb(&LimbProblem {
                skeleton: &s,
                start: &start,
                chain: &chain,
                goals: &goals[i..=i],
                camera: &camera,
                options: &options,
            }))
        })
    });
}

fn orientation(c: &mut Criterion) {
    let s = default_actor();
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    let joints: Vec<usize> = ["Hips", "Neck", "LeftArm", "RightArm", "LeftUpLeg"]
        .iter()
        .map(|n| s.find(n).unwrap())
        .collect();
    let model: Vec<Point3<f64>> = joints.iter().map(|&j| rest[j]).collect();
    let camera = Camera {
        projection: Projection::WeakPerspective { scale: 300.0 },
        principal: Vector2::new(320.0, 240.0),
    };
    let truth = Isometry3::from_parts(
        Translation3::from(Vector3::new(0.0, -1.2, 0.0)),
        nalgebra::UnitQuaternion::from_euler_angles(0.2, 0.6, -0.1),
    );
    let mut rng = Rng(2);
    let pixels: Vec<Vector2<f64>> = model
        .iter()
        .map(|p| camera.project(&(truth * p)) + Vector2::new(rng.gaussian(), rng.gaussian()))
        .collect();
    let options = OrientOptions::default();
    c.bench_function("orientation from 5 marks (orient)", |b| {
        b.iter(|| {
            black_box(
                orient(
                    &model,
                    &pixels,
                    CameraModel::WeakPerspective,
                    camera.principal,
                    &options,
                )
                .unwrap(),
            )
        })
    });
}

fn demo_request(c: &mut Criterion) {
    let s = default_actor();
    let request = support::demo_request(&s);
    c.bench_function("demo request end to end (solve, char4)", |b| {
        b.iter(|| black_box(solve(&s, &request).unwrap()))
    });
}

criterion_group!(benches, arm, orientation, demo_request);
criterion_main!(benches);
