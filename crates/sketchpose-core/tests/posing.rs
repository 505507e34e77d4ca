//! Properties of the whole pipeline on the default actor: orientation round trips,
//! limbs landing on their rays inside their limits, ranked distinct alternatives.

mod support;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector2, Vector3};
use sketchpose_core::{
    enumerate_limb, fits_as_well, orient, physical_work, solve, Camera, CameraModel, Chain, Goal,
    LimbProblem, Mark, OrientOptions, Projection, RankBy, Request, Skeleton, SolverOptions, Target,
};
use support::{default_actor, index, random_limb, Rng, TORSO};

fn cameras(rng: &mut Rng) -> [(Camera, CameraModel, f64); 2] {
    let principal = Vector2::new(rng.uniform(300.0, 340.0), rng.uniform(220.0, 260.0));
    let focal = rng.uniform(800.0, 1400.0);
    [
        (
            Camera {
                projection: Projection::WeakPerspective {
                    scale: rng.uniform(150.0, 400.0),
                },
                principal,
            },
            CameraModel::WeakPerspective,
            0.0,
        ),
        (
            Camera {
                projection: Projection::Perspective { focal },
                principal,
            },
            CameraModel::Perspective { focal_px: focal },
            -rng.uniform(3.0, 6.0),
        ),
    ]
}

/// A rigid placement of the rest pose: any rotation, centred in front of the camera.
fn placement(rng: &mut Rng, skeleton: &Skeleton, depth: f64) -> Isometry3<f64> {
    let rotation = rng.rotation();
    let centre =
        skeleton.positions(&skeleton.rest_pose(Isometry3::identity()))[index(skeleton, "Spine1")];
    let t = Vector3::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), depth)
        - rotation * centre.coords;
    Isometry3::from_parts(Translation3::from(t), rotation)
}

/// Image-plane spread of the marks: ratio of the small to the large principal axis.
fn spread(pixels: &[Vector2<f64>]) -> f64 {
    let mean = pixels.iter().sum::<Vector2<f64>>() / pixels.len() as f64;
    let cov: nalgebra::Matrix2<f64> = pixels
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum();
    let e = cov.symmetric_eigenvalues();
    (e.min() / e.max()).sqrt()
}

#[test]
fn orientation_round_trip_recovers_the_rotation() {
    let s = default_actor();
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    let mut rng = Rng(7);
    let (mut tested, mut worst_deg, mut worst_px) = (0, 0.0f64, 0.0f64);
    for trial in 0..400 {
        let n = 5 + trial % 3;
        let joints: Vec<usize> = TORSO[..n].iter().map(|j| index(&s, j)).collect();
        for (camera, model, depth) in cameras(&mut rng) {
            let truth = placement(&mut rng, &s, depth);
            let pixels: Vec<_> = joints
                .iter()
                .map(|&j| camera.project(&(truth * rest[j])))
                .collect();
            // Edge-on views put the torso marks on a line; that is an input error, not a view to recover.
            if spread(&pixels) < 0.1 {
                continue;
            }
            let model_points: Vec<Point3<f64>> = joints.iter().map(|&j| rest[j]).collect();
            let found = orient(
                &model_points,
                &pixels,
                model,
                camera.principal,
                &OrientOptions::default(),
            )
            .unwrap();
            let error_deg = found
                .iter()
                .map(|o| {
                    o.world_from_model
                        .rotation
                        .angle_to(&truth.rotation)
                        .to_degrees()
                })
                .fold(f64::INFINITY, f64::min);
            worst_deg = worst_deg.max(error_deg);
            worst_px = worst_px.max(found[0].residuals_px.iter().copied().fold(0.0, f64::max));
            tested += 1;
        }
    }
    assert!(tested > 600, "only {tested} views tested");
    assert!(worst_deg < 0.5, "worst rotation error {worst_deg} deg");
    assert!(worst_px < 0.5, "worst torso reprojection {worst_px} px");
}

#[test]
fn orientation_degrades_gracefully_with_mark_noise() {
    let s = default_actor();
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    let joints: Vec<usize> = TORSO.iter().map(|j| index(&s, j)).collect();
    let model_points: Vec<Point3<f64>> = joints.iter().map(|&j| rest[j]).collect();
    let mut rng = Rng(11);
    let mut curve = Vec::new();
    for noise in [0.0, 0.5, 1.0, 2.0, 4.0] {
        let mut errors = Vec::new();
        for _ in 0..200 {
            let (camera, model, depth) = cameras(&mut rng)[0];
            let truth = placement(&mut rng, &s, depth);
            let pixels: Vec<_> = joints
                .iter()
                .map(|&j| {
                    camera.project(&(truth * rest[j]))
                        + Vector2::new(rng.gaussian(), rng.gaussian()) * noise
                })
                .collect();
            if spread(&pixels) < 0.1 {
                continue;
            }
            if let Ok(found) = orient(
                &model_points,
                &pixels,
                model,
                camera.principal,
                &OrientOptions::default(),
            ) {
                // The best of the hypotheses returned (the caller chooses among them with the limbs).
                errors.push(
                    found
                        .iter()
                        .map(|o| {
                            o.world_from_model
                                .rotation
                                .angle_to(&truth.rotation)
                                .to_degrees()
                        })
                        .fold(f64::INFINITY, f64::min),
                );
            }
        }
        errors.sort_by(f64::total_cmp);
        let median = errors[errors.len() / 2];
        println!(
            "noise {noise:.1} px: median rotation error {median:.2} deg over {} views",
            errors.len()
        );
        curve.push(median);
    }
    // No noise, no error; then errors grow with the noise without jumping (at 300 px/m,
    // 2 px on marks 0.2-0.5 m apart is about a degree of tilt).
    assert!(curve[0] < 1e-6);
    assert!(curve[3] < 5.0, "median error at 2 px: {} deg", curve[3]);
    assert!(
        curve.windows(2).all(|w| w[1] >= w[0] * 0.8),
        "curve {curve:?}"
    );
}

fn limb_cases() -> Vec<(&'static str, Option<&'static str>)> {
    vec![
        ("LeftHand", None),
        ("RightHand", None),
        ("LeftFoot", None),
        ("RightFoot", None),
        ("LeftHand", Some("LeftForeArm")),
        ("RightFoot", Some("RightLeg")),
    ]
}

#[test]
fn limbs_land_on_their_rays_inside_their_limits() {
    let s = default_actor();
    let mut rng = Rng(3);
    let options = SolverOptions::default();
    let (mut total, mut landed) = (0, 0);
    for trial in 0..300 {
        for (camera, _, depth) in cameras(&mut rng) {
            let world_from_model = placement(&mut rng, &s, depth);
            let start = s.rest_pose(world_from_model);
            let (target, via) = limb_cases()[trial % limb_cases().len()];
            let effector = index(&s, target);
            let chain = Chain::for_effector(&s, effector, "t").unwrap();
            let truth = random_limb(&mut rng, &s, &chain, &start);
            let truth_positions = s.positions(&truth);
            let mut goals = vec![Goal {
                joint: effector,
                pixel: camera.project(&truth_positions[effector]),
            }];
            if let Some(v) = via {
                let v = index(&s, v);
                goals.push(Goal {
                    joint: v,
                    pixel: camera.project(&truth_positions[v]),
                });
            }
            // What a user gets: the first of the ranked alternatives.
            let problem = LimbProblem {
                skeleton: &s,
                start: &start,
                chain: &chain,
                goals: &goals,
                camera: &camera,
                options: &options,
            };
            let outcome = enumerate_limb(&problem, 4).remove(0).outcome;
            let mut posed = start.clone();
            for (&j, q) in chain.joints.iter().zip(&outcome.local_rotations) {
                posed.local_rotations[j] = *q;
                // Every joint limit holds.
                let delta = s.joint(j).rest_rotation.inverse() * q;
                assert!(
                    s.joint(j).limit.contains(&delta, s.bone(j), 1e-9),
                    "{} outside its limit",
                    s.joint(j).name
                );
            }
            // Bone lengths are preserved.
            let p = s.positions(&posed);
            for j in 1..s.len() {
                let parent = s.joint(j).parent.unwrap();
                let length = s.joint(j).offset.norm();
                if length > 0.0 {
                    assert!(((p[j] - p[parent]).norm() - length).abs() <= 1e-9 * length);
                }
            }
            let reprojection = (camera.project(&p[effector]) - goals[0].pixel).norm();
            assert!(reprojection.is_finite());
            total += 1;
            if reprojection < 0.5 {
                landed += 1;
            }
            // Converged means on the ray.
            if outcome.converged {
                assert!(outcome.error_m <= options.tolerance * 2.0);
            }
        }
    }
    let rate = landed as f64 / total as f64;
    println!(
        "{landed}/{total} reachable targets landed within 0.5 px ({:.1} %)",
        100.0 * rate
    );
    assert!(rate >= 0.95, "only {:.1} % landed", 100.0 * rate);
}

#[test]
fn alternatives_are_distinct_sorted_by_work_and_their_work_is_recomputable() {
    let s = default_actor();
    let mut rng = Rng(5);
    let options = SolverOptions::default();
    let (mut two_way_cases, mut two_found) = (0, 0);
    for trial in 0..200 {
        let (camera, _, depth) = cameras(&mut rng)[trial % 2];
        let world_from_model = placement(&mut rng, &s, depth);
        let start = s.rest_pose(world_from_model);
        let (target, _) = limb_cases()[trial % 4];
        let effector = index(&s, target);
        let chain = Chain::for_effector(&s, effector, "t").unwrap();
        let truth = random_limb(&mut rng, &s, &chain, &start);
        let tp = s.positions(&truth);
        let goal = Goal {
            joint: effector,
            pixel: camera.project(&tp[effector]),
        };
        let found = enumerate_limb(
            &LimbProblem {
                skeleton: &s,
                start: &start,
                chain: &chain,
                goals: &[goal],
                camera: &camera,
                options: &options,
            },
            4,
        );
        assert!(!found.is_empty());
        let start_frames = s.forward(&start);
        // Least work first among those fitting as well as the best, then the rest.
        let best = found
            .iter()
            .map(|f| f.outcome.error_px)
            .fold(f64::INFINITY, f64::min);
        let key = |f: &sketchpose_core::LimbSolution| {
            (!fits_as_well(f.outcome.error_px, best), f.work.work_j)
        };
        for pair in found.windows(2) {
            let (a, b) = (key(&pair[0]), key(&pair[1]));
            assert!(a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).is_le());
        }
        for (i, a) in found.iter().enumerate() {
            let mut end = start.clone();
            for (&j, q) in chain.joints.iter().zip(&a.outcome.local_rotations) {
                end.local_rotations[j] = *q;
            }
            // Work recomputed independently: over every segment of the body.
            let all: Vec<usize> = (0..s.len()).collect();
            let w = physical_work(&s, &start_frames, &s.forward(&end), &all);
            assert!((w.work_j - a.work.work_j).abs() < 1e-9 * (1.0 + w.work_j));
            for b in &found[..i] {
                let d: f64 = a
                    .outcome
                    .local_rotations
                    .iter()
                    .zip(&b.outcome.local_rotations)
                    .map(|(p, q)| p.angle_to(q).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d > options.distinct);
            }
        }
        // The ray meets the sphere about the chain root through the target twice; when the
        // second crossing is reachable by turning the root alone within its limits, the
        // search must find it too.
        let root = chain.joints[0];
        let ray = camera.ray(&goal.pixel);
        let r = (tp[effector] - tp[root]).norm();
        let foot = ray.closest_point(&tp[root]);
        let h = (foot - tp[root]).norm();
        if h < r * 0.95 {
            let along = ray.direction.into_inner() * (r * r - h * h).sqrt();
            let other =
                if (foot + along - tp[effector]).norm() > (foot - along - tp[effector]).norm() {
                    foot + along
                } else {
                    foot - along
                };
            let turn =
                UnitQuaternion::rotation_between(&(tp[effector] - tp[root]), &(other - tp[root]))
                    .unwrap();
            let frames = s.forward(&truth);
            let parent_rot = frames[s.joint(root).parent.unwrap()].rotation;
            let local = parent_rot.inverse() * turn * frames[root].rotation;
            let delta = s.joint(root).rest_rotation.inverse() * local;
            if s.joint(root).limit.contains(&delta, s.bone(root), 1e-9)
                && (other - tp[effector]).norm() > 0.05
            {
                two_way_cases += 1;
                if found.iter().filter(|f| f.outcome.converged).count() >= 2 {
                    two_found += 1;
                }
            }
        }
    }
    println!("two crossings reachable: {two_way_cases}, at least two solutions found: {two_found}");
    assert!(two_way_cases > 20);
    assert!(
        two_found as f64 >= 0.9 * two_way_cases as f64,
        "{two_found}/{two_way_cases}"
    );
}

#[test]
fn a_full_request_poses_every_limb_and_ranks_by_work() {
    let s = default_actor();
    let mut rng = Rng(9);
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    for trial in 0..40 {
        let (camera, model, depth) = cameras(&mut rng)[trial % 2];
        let mut truth = s.rest_pose(placement(&mut rng, &s, depth));
        let targets = ["LeftHand", "RightHand", "LeftFoot", "RightFoot"];
        for t in targets {
            let chain = Chain::for_effector(&s, index(&s, t), "t").unwrap();
            truth = random_limb(&mut rng, &s, &chain, &truth);
        }
        let p = s.positions(&truth);
        let orient_marks: Vec<Mark> = TORSO
            .iter()
            .map(|j| Mark {
                joint: index(&s, j),
                pixel: camera.project(&p[index(&s, j)]),
            })
            .collect();
        let pixels: Vec<_> = orient_marks.iter().map(|m| m.pixel).collect();
        if spread(&pixels) < 0.1 {
            continue;
        }
        // Shift everything into a positive image.
        let all: Vec<Vector2<f64>> = p.iter().map(|q| camera.project(q)).collect();
        let min = all
            .iter()
            .fold(Vector2::repeat(f64::INFINITY), |a, b| a.inf(b));
        let shift = Vector2::repeat(10.0) - min;
        let max = all
            .iter()
            .fold(Vector2::repeat(f64::NEG_INFINITY), |a, b| a.sup(b))
            + shift;
        let mut request = Request::new(
            [max.x + 10.0, max.y + 10.0],
            model,
            orient_marks
                .iter()
                .map(|m| Mark {
                    joint: m.joint,
                    pixel: m.pixel + shift,
                })
                .collect(),
            targets
                .iter()
                .map(|t| Target {
                    joint: index(&s, t),
                    pixel: camera.project(&p[index(&s, t)]) + shift,
                    via: vec![],
                    pole: None,
                })
                .collect(),
        );
        request.principal = Some(camera.principal + shift);
        // The paper's ranking (tests/plausibility.rs checks the default's).
        request.rank_by = RankBy::Work;
        let response = solve(&s, &request).unwrap();
        assert!(response.orientation.residual_px < 0.5);
        assert!(!response.solutions.is_empty());
        let best = response
            .solutions
            .iter()
            .map(|b| b.error_px)
            .fold(f64::INFINITY, f64::min);
        for pair in response.solutions.windows(2) {
            let key = |b: &sketchpose_core::BodySolution| {
                (!fits_as_well(b.error_px, best), b.work.work_j)
            };
            let (a, b) = (key(&pair[0]), key(&pair[1]));
            assert!(a.0.cmp(&b.0).then(a.1.total_cmp(&(b.1 + 1e-12))).is_le());
        }
        let best = &response.solutions[0];
        // The torso was not bent: the orient marks still reproject.
        let posed = s.positions(&best.pose);
        for m in &request.orient {
            assert!((response.orientation.camera.project(&posed[m.joint]) - m.pixel).norm() < 0.5);
        }
        let _ = rest.len();
    }
}

/// With the middle joint marked, a two-bone limb's marks admit four depth orders: each
/// bone towards or away from the camera. A configuration drawn inside the limits is one
/// of them, so the alternatives should offer its order, wherever both bones are clearly
/// out of the image plane (else two orders look alike).
#[test]
fn a_limb_marked_at_its_middle_joint_offers_the_true_depth_order() {
    let s = default_actor();
    let mut rng = Rng(11);
    let options = SolverOptions::default();
    let cases = [
        ("LeftHand", "LeftForeArm"),
        ("RightHand", "RightForeArm"),
        ("LeftFoot", "LeftLeg"),
        ("RightFoot", "RightLeg"),
    ];
    let (mut counted, mut offered) = (0, 0);
    for trial in 0..400 {
        let (camera, _, depth) = cameras(&mut rng)[trial % 2];
        let start = s.rest_pose(placement(&mut rng, &s, depth));
        let (end, middle) = cases[trial % 4];
        let (effector, via) = (index(&s, end), index(&s, middle));
        let chain = Chain::for_effector(&s, effector, "t").unwrap();
        let truth = random_limb(&mut rng, &s, &chain, &start);
        let tp = s.positions(&truth);
        let root = chain.joints[0];
        // Each bone's depth step along its lower end's ray, over its length.
        let steps = |p: &[Point3<f64>]| {
            [(root, via), (via, effector)].map(|(a, b)| {
                let ray = camera.ray(&camera.project(&p[b]));
                ray.direction.dot(&(p[b] - p[a])) / (p[b] - p[a]).norm()
            })
        };
        let true_steps = steps(&tp);
        if true_steps.iter().any(|d| d.abs() < 0.2) {
            continue; // within 12 deg of the image plane: the orders look alike
        }
        let goals = [via, effector].map(|j| Goal {
            joint: j,
            pixel: camera.project(&tp[j]),
        });
        let found = enumerate_limb(
            &LimbProblem {
                skeleton: &s,
                start: &start,
                chain: &chain,
                goals: &goals,
                camera: &camera,
                options: &options,
            },
            4,
        );
        counted += 1;
        offered += found.iter().any(|f| {
            let posed = start.with_rotations(&chain.joints, &f.outcome.local_rotations);
            let got = steps(&s.positions(&posed));
            f.outcome.error_px < 1.0 && (0..2).all(|k| got[k].signum() == true_steps[k].signum())
        }) as usize;
    }
    assert!(counted > 100, "{counted} cases counted");
    let share = offered as f64 / counted as f64;
    assert!(
        share > 0.95,
        "the true depth order offered in {offered} of {counted} cases"
    );
}
