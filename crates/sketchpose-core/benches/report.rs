//! Per-case timing distribution (median and p95 over cases), which criterion's per-closure
//! mean hides: each case is timed over many repetitions, then the cases are ranked; the demo
//! request is timed call by call.
//! Run with `cargo bench -p sketchpose-core --bench report`.

#[path = "../tests/support/mod.rs"]
mod support;

use nalgebra::{Isometry3, Point3, Translation3, Vector2, Vector3};
use sketchpose_core::{
    orient, pose_limb, solve, Camera, CameraModel, Chain, Goal, LimbProblem, OrientOptions,
    Projection, SolverOptions,
};
use std::hint::black_box;
use std::time::Instant;
use support::{default_actor, random_limb, Rng};

fn time_us(repeats: usize, mut f: impl FnMut()) -> f64 {
    let clock = Instant::now();
    for _ in 0..repeats {
        f();
    }
    clock.elapsed().as_secs_f64() * 1e6 / repeats as f64
}

fn summary(name: &str, mut times: Vec<f64>) {
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    println!(
        "{name}: median {:.2} us, p95 {:.2} us, mean {:.2} us over {} cases",
        at(0.5),
        at(0.95),
        times.iter().sum::<f64>() / times.len() as f64,
        times.len()
    );
}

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
    let mut iterations = Vec::new();
    let arm: Vec<f64> = (0..200)
        .map(|_| {
            let truth = random_limb(&mut rng, &s, &chain, &start);
            let goal = [Goal {
                joint: hand,
                pixel: camera.project(&s.positions(&truth)[hand]),
            }];
            let problem = LimbProblem {
                skeleton: &s,
                start: &start,
                chain: &chain,
                goals: &goal,
                camera: &camera,
                options: &options,
            };
            iterations.push(pose_limb(&problem).iterations as f64);
            time_us(2000, || {
                black_box(pose_limb(&problem));
            })
        })
        .collect();
    summary("arm onto a ray (reachable, random feasible targets)", arm);
    iterations.sort_by(f64::total_cmp);
    println!(
        "  iterations: median {}, p95 {}",
        iterations[100], iterations[190]
    );

    let rest = s.positions(&start);
    let joints: Vec<usize> = ["Hips", "Neck", "LeftArm", "RightArm", "LeftUpLeg"]
        .iter()
        .map(|n| s.find(n).unwrap())
        .collect();
    let model: Vec<Point3<f64>> = joints.iter().map(|&j| rest[j]).collect();
    let views: Vec<f64> = (0..100)
        .filter_map(|_| {
            let truth = Isometry3::from_parts(
                Translation3::from(Vector3::new(0.0, -1.2, 0.0)),
                rng.rotation(),
            );
            let pixels: Vec<Vector2<f64>> = model
                .iter()
                .map(|p| {
                    camera.project(&(truth * p)) + Vector2::new(rng.gaussian(), rng.gaussian())
                })
                .collect();
            orient(
                &model,
                &pixels,
                CameraModel::WeakPerspective,
                camera.principal,
                &OrientOptions::default(),
            )
            .ok()?;
            Some(time_us(500, || {
                black_box(
                    orient(
                        &model,
                        &pixels,
                        CameraModel::WeakPerspective,
                        camera.principal,
                        &OrientOptions::default(),
                    )
                    .ok(),
                );
            }))
        })
        .collect();
    summary("orientation from 5 marks (1 px noise, random views)", views);

    let request = support::demo_request(&s);
    let requests: Vec<f64> = (0..2000)
        .map(|_| time_us(1, || drop(black_box(solve(&s, &request).unwrap()))))
        .collect();
    summary(
        "the demo request end to end (solve, char4), per request",
        requests,
    );
}
