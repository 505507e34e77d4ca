//! The baselines of paper §5 (Jacobian, closest point, CCD, FABRIK) on the default actor:
//! on reachable targets each lowers the posing error and never raises it, keeps every
//! joint inside its limits and every bone its length, and reports its error truthfully.

mod support;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use sketchpose_core::{
    Camera, Chain, Goal, LimbOutcome, LimbProblem, Method, Pose, Projection, Skeleton,
    SolverOptions,
};
use support::{default_actor, random_limb, Rng};

const BASELINES: [Method; 5] = [
    Method::Jacobian,
    Method::ClosestPoint,
    Method::ClosestPointJacobian,
    Method::Ccd,
    Method::Fabrik,
];

/// Chains from the default actor: arm, leg, and the spine with the arm (3 to 6 joints with
/// the effector).
fn chains(s: &Skeleton) -> Vec<Chain> {
    let chain = |names: &[&str], effector: &str| Chain {
        joints: names.iter().map(|n| s.find(n).unwrap()).collect(),
        effector: s.find(effector).unwrap(),
    };
    vec![
        chain(&["LeftArm", "LeftForeArm"], "LeftHand"),
        chain(&["RightShoulder", "RightArm", "RightForeArm"], "RightHand"),
        chain(&["LeftUpLeg", "LeftLeg", "LeftFoot"], "LeftToeBase"),
        chain(
            &["Spine", "Spine1", "LeftShoulder", "LeftArm", "LeftForeArm"],
            "LeftHand",
        ),
    ]
}

struct Case {
    chain: Chain,
    start: Pose,
    camera: Camera,
    goal: Goal,
}

impl Case {
    fn problem<'a>(
        &'a self,
        skeleton: &'a Skeleton,
        goals: &'a [Goal],
        options: &'a SolverOptions,
    ) -> LimbProblem<'a> {
        LimbProblem {
            skeleton,
            start: &self.start,
            chain: &self.chain,
            goals,
            camera: &self.camera,
            options,
        }
    }

    /// The case posed by `method`: its outcome and the full pose it gives.
    fn solve(&self, s: &Skeleton, method: Method, options: &SolverOptions) -> (LimbOutcome, Pose) {
        let out = method.pose_limb(&self.problem(s, &[self.goal], options));
        let pose = self
            .start
            .with_rotations(&self.chain.joints, &out.local_rotations);
        (out, pose)
    }
}

/// A random start within the limits and a target pixel that a random feasible pose of the
/// same chain reaches, seen by a weak-perspective or a perspective camera.
fn cases(s: &Skeleton, count: usize) -> Vec<Case> {
    let mut rng = Rng(2024);
    let placed = s.rest_pose(Isometry3::from_parts(
        Translation3::new(0.0, -1.0, -4.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3),
    ));
    let mut out = Vec::new();
    for i in 0..count {
        for chain in chains(s) {
            let start = random_limb(&mut rng, s, &chain, &placed);
            let truth = random_limb(&mut rng, s, &chain, &placed);
            let projection = if i % 2 == 0 {
                Projection::WeakPerspective { scale: 300.0 }
            } else {
                Projection::Perspective { focal: 1000.0 }
            };
            let camera = Camera {
                projection,
                principal: Vector2::new(320.0, 240.0),
            };
            let pixel = camera.project(&s.positions(&truth)[chain.effector]);
            let goal = Goal {
                joint: chain.effector,
                pixel,
            };
            out.push(Case {
                chain,
                start,
                camera,
                goal,
            });
        }
    }
    out
}

/// The chain's rest length, root to effector.
fn length(s: &Skeleton, chain: &Chain) -> f64 {
    chain.joints[1..]
        .iter()
        .chain(std::iter::once(&chain.effector))
        .map(|&j| s.joint(j).offset.norm())
        .sum()
}

fn effector_error(s: &Skeleton, case: &Case, pose: &Pose) -> f64 {
    let ray = case.camera.ray(&case.goal.pixel);
    ray.distance_squared(&s.positions(pose)[case.chain.effector])
        .sqrt()
}

#[test]
fn baselines_lower_the_error_on_reachable_targets_and_never_raise_it() {
    let s = default_actor();
    let options = SolverOptions::default();
    let cases = cases(&s, 40);
    for method in BASELINES {
        let (mut lowered, mut converged, mut tried) = (0, 0, 0);
        for case in &cases {
            let before = effector_error(&s, case, &case.start);
            let threshold = options.tolerance * length(&s, &case.chain);
            if before < threshold {
                continue;
            }
            tried += 1;
            let (out, pose) = case.solve(&s, method, &options);
            let after = effector_error(&s, case, &pose);
            // The reported error is the effector's distance from its ray, recomputed here
            // by the skeleton's own forward kinematics.
            assert!(
                (after - out.error_m).abs() < 1e-9,
                "{method:?}: reported {} vs {after}",
                out.error_m
            );
            assert_eq!(
                out.converged,
                after < threshold,
                "{method:?}: converged flag"
            );
            assert!(out.iterations <= options.max_iterations);
            assert!(
                after <= before + 1e-12,
                "{method:?}: error rose from {before} to {after}"
            );
            if after < 0.5 * before {
                lowered += 1;
            }
            converged += usize::from(out.converged);
        }
        // Every target is reachable, so each method should at least halve the error in most cases.
        assert!(tried > 100, "{method:?}: only {tried} cases");
        assert!(
            lowered * 10 >= tried * 8,
            "{method:?}: error halved in only {lowered} of {tried} cases"
        );
        assert!(converged > 0, "{method:?}: never converged");
    }
}

#[test]
fn baselines_respect_the_limits_and_keep_bone_lengths() {
    let s = default_actor();
    let options = SolverOptions::default();
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    for case in cases(&s, 10) {
        for method in BASELINES {
            let (_, pose) = case.solve(&s, method, &options);
            for &j in &case.chain.joints {
                let joint = s.joint(j);
                let delta = joint.rest_rotation.inverse() * pose.local_rotations[j];
                assert!(
                    joint.limit.contains(&delta, s.bone(j), 1e-6),
                    "{method:?}: {} outside its limit",
                    joint.name
                );
            }
            let positions = s.positions(&pose);
            let mut links: Vec<usize> = case.chain.joints.clone();
            links.push(case.chain.effector);
            for pair in links.windows(2) {
                let posed = (positions[pair[1]] - positions[pair[0]]).norm();
                let at_rest = (rest[pair[1]] - rest[pair[0]]).norm();
                assert!(
                    (posed - at_rest).abs() < 1e-9,
                    "{method:?}: bone length {posed} vs {at_rest}"
                );
            }
        }
    }
}

#[test]
fn point_methods_approach_the_rays_point_nearest_the_start() {
    // Closest point and FABRIK aim at that point, not at the ray: they never end farther
    // from it than they started, and usually much nearer.
    let s = default_actor();
    let options = SolverOptions::default();
    for method in [
        Method::ClosestPoint,
        Method::ClosestPointJacobian,
        Method::Fabrik,
    ] {
        let (mut nearer, mut total) = (0, 0);
        for case in cases(&s, 20) {
            let ray = case.camera.ray(&case.goal.pixel);
            let from = s.positions(&case.start)[case.chain.effector];
            let aim = ray.closest_point(&from);
            let (_, pose) = case.solve(&s, method, &options);
            let to = s.positions(&pose)[case.chain.effector];
            let (before, after) = ((from - aim).norm(), (to - aim).norm());
            assert!(after <= before + 1e-12, "{method:?}: {before} -> {after}");
            total += 1;
            nearer += usize::from(after < 0.5 * before);
        }
        assert!(
            nearer * 10 >= total * 8,
            "{method:?}: halved in {nearer} of {total}"
        );
    }
}

#[test]
fn methods_round_trip_their_names() {
    for m in Method::ALL {
        assert_eq!(Method::from_name(m.name()), Some(m));
    }
    assert_eq!(Method::from_name("magic"), None);
}

#[test]
fn error_traces_never_rise_and_end_at_the_solve() {
    // Every method keeps the best configuration it visited by its own objective and stops on
    // its own rule, so for the methods aiming at the ray, capping at k + 1 iterations can only
    // lower the error reached at k. The point methods aim at a point: their distance to the
    // ray may rise on the way (the closest-point drift of the paper's Table 1).
    let s = default_actor();
    let options = SolverOptions::default();
    for case in cases(&s, 5) {
        for method in Method::ALL {
            let goals = [case.goal];
            let problem = case.problem(&s, &goals, &options);
            let trace = method.error_trace(&problem);
            let full = method.pose_limb(&problem);
            assert!(!trace.is_empty() || full.iterations == 0);
            if matches!(method, Method::PoseChain | Method::Jacobian | Method::Ccd) {
                for w in trace.windows(2) {
                    assert!(
                        w[1] <= w[0] + 1e-12,
                        "{method:?}: trace rose {} -> {}",
                        w[0],
                        w[1]
                    );
                }
            }
            if let Some(last) = trace.last() {
                assert!(
                    (last - full.error_m).abs() < 1e-12,
                    "{method:?}: trace ends at {last}, solve at {}",
                    full.error_m
                );
            }
        }
    }
}
