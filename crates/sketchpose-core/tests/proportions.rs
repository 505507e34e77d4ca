//! Drawn proportions on the default actor: a figure drawn standing in the picture plane
//! with short legs and long forearms is posed standing in that plane with its bones scaled
//! by the drawn ratios, the actor's proportions keep every bone length exactly, and stretched
//! ones only lengthen the bones drawn longer.

mod support;

use nalgebra::{Isometry3, Point3, Vector2};
use sketchpose_core::{
    solve, CameraModel, Mark, Proportions, Request, Skeleton, Target, MAX_BONE_SCALE,
};
use support::{default_actor, index};

const TORSO: [&str; 6] = [
    "Hips",
    "Neck",
    "LeftArm",
    "RightArm",
    "LeftUpLeg",
    "RightUpLeg",
];
const PX_PER_M: f64 = 200.0;
/// How the limbs are drawn: each bone's drawn length over the actor's.
const LEG: f64 = 0.75;
const FOREARM: f64 = 1.2;

fn pixel(p: &Point3<f64>) -> Vector2<f64> {
    Vector2::new(400.0 + PX_PER_M * p.x, 500.0 - PX_PER_M * p.y)
}

/// The rest pose seen from the front, the torso marked where it is, each limb's marks
/// drawn along its rest bones at the drawn lengths (legs `LEG`, forearms `FOREARM`).
fn drawn_request(s: &Skeleton, proportions: Proportions) -> Request {
    let rest = s.positions(&s.rest_pose(Isometry3::identity()));
    let at = |name: &str| rest[index(s, name)];
    let orient = TORSO
        .iter()
        .map(|j| Mark {
            joint: index(s, j),
            pixel: pixel(&at(j)),
        })
        .collect();
    let limb = |root: &str, via: &str, end: &str, upper: f64, lower: f64| {
        let knee = at(root) + (at(via) - at(root)) * upper;
        let foot = knee + (at(end) - at(via)) * lower;
        Target {
            joint: index(s, end),
            pixel: pixel(&foot),
            via: vec![Mark {
                joint: index(s, via),
                pixel: pixel(&knee),
            }],
            pole: None,
        }
    };
    let targets = vec![
        limb("LeftUpLeg", "LeftLeg", "LeftFoot", LEG, LEG),
        limb("RightUpLeg", "RightLeg", "RightFoot", LEG, LEG),
        limb("LeftArm", "LeftForeArm", "LeftHand", 1.0, FOREARM),
        limb("RightArm", "RightForeArm", "RightHand", 1.0, FOREARM),
    ];
    Request {
        proportions,
        ..Request::new(
            [800.0, 800.0],
            CameraModel::WeakPerspective,
            orient,
            targets,
        )
    }
}

/// Every bone's length in `positions` over its rest length.
fn length_ratios(s: &Skeleton, positions: &[Point3<f64>]) -> Vec<f64> {
    (1..s.len())
        .map(|j| {
            let p = s.joint(j).parent.unwrap();
            (positions[j] - positions[p]).norm() / s.joint(j).offset.norm().max(1e-300)
        })
        .collect()
}

#[test]
fn a_drawing_stands_in_the_picture_plane_with_its_bones_scaled_exactly() {
    let s = default_actor();
    const { assert!(FOREARM < MAX_BONE_SCALE) };
    let response = solve(&s, &drawn_request(&s, Proportions::Drawing)).unwrap();
    let scales = &response.bone_scales;
    for (joint, drawn) in [
        ("LeftLeg", LEG),
        ("LeftFoot", LEG),
        ("RightLeg", LEG),
        ("RightFoot", LEG),
        ("LeftHand", FOREARM),
        ("RightHand", FOREARM),
        ("LeftForeArm", 1.0),
        ("Hips", 1.0),
        ("Spine1", 1.0),
    ] {
        let f = scales[index(&s, joint)];
        assert!(
            (f - drawn).abs() < 1e-6,
            "{joint}: scaled {f}, drawn {drawn}"
        );
    }
    let best = &response.solutions[0];
    assert!(best.error_px < 0.5, "{}", best.error_px);
    let scaled = s.with_bone_scales(scales);
    let posed = scaled.positions(&best.pose);
    for (j, ratio) in (1..s.len()).zip(length_ratios(&s, &posed)) {
        if s.joint(j).offset.norm() > 1e-9 {
            assert!(
                (ratio - scales[j]).abs() < 1e-9,
                "{}: {ratio} against {}",
                s.joint(j).name,
                scales[j]
            );
        }
    }
    // The limbs lie in the picture plane: no depth away from their roots.
    for (root, end) in [("LeftUpLeg", "LeftFoot"), ("RightArm", "RightHand")] {
        let dz = posed[index(&s, end)].z - posed[index(&s, root)].z;
        assert!(dz.abs() < 0.01, "{end} is {dz} m off its root's plane");
    }
    for (j, q) in best.pose.local_rotations.iter().enumerate() {
        let joint = s.joint(j);
        let delta = joint.rest_rotation.inverse() * q;
        assert!(
            j == 0 || joint.limit.admits(&delta, s.bone(j)),
            "{}",
            joint.name
        );
    }
}

#[test]
fn the_actors_proportions_keep_every_bone_and_turn_short_legs_in_depth() {
    let s = default_actor();
    let response = solve(&s, &drawn_request(&s, Proportions::Actor)).unwrap();
    assert!(response.bone_scales.iter().all(|&f| f == 1.0));
    let best = &response.solutions[0];
    let posed = s.positions(&best.pose);
    for (j, ratio) in (1..s.len()).zip(length_ratios(&s, &posed)) {
        if s.joint(j).offset.norm() > 1e-9 {
            assert!((ratio - 1.0).abs() < 1e-9, "{}: {ratio}", s.joint(j).name);
        }
    }
    // A leg drawn at 0.75 of its length can only meet its marks by turning out of the
    // picture plane: each bone sin(acos(0.75)) = 0.66 of its length in depth, towards or
    // away from the camera (four depth orders meet the marks).
    assert_bones_turned_in_depth(&posed, &s);
}

/// The left thigh and shin each turned 0.66 of their length into depth.
fn assert_bones_turned_in_depth(posed: &[Point3<f64>], s: &Skeleton) {
    let expected = (1.0 - LEG * LEG).sqrt();
    for (a, b) in [("LeftUpLeg", "LeftLeg"), ("LeftLeg", "LeftFoot")] {
        let bone = posed[index(s, b)] - posed[index(s, a)];
        let share = bone.z.abs() / bone.norm();
        assert!(
            (share - expected).abs() < 0.02,
            "{a} -> {b}: {share} of its length in depth"
        );
    }
}

#[test]
fn stretched_proportions_lengthen_the_long_forearms_and_keep_the_short_legs() {
    let s = default_actor();
    let response = solve(&s, &drawn_request(&s, Proportions::Stretch)).unwrap();
    let scales = &response.bone_scales;
    // A forearm drawn 1.2 times its length is out of the actor's reach: it lengthens by
    // exactly that; a leg drawn at 0.75 is within reach, so it keeps its length.
    for (joint, factor) in [
        ("LeftHand", FOREARM),
        ("RightHand", FOREARM),
        ("LeftLeg", 1.0),
        ("LeftFoot", 1.0),
        ("RightLeg", 1.0),
        ("RightFoot", 1.0),
    ] {
        let f = scales[index(&s, joint)];
        assert!(
            (f - factor).abs() < 1e-6,
            "{joint}: scaled {f}, expected {factor}"
        );
    }
    assert!(scales.iter().all(|&f| f >= 1.0));
    let best = &response.solutions[0];
    assert!(best.error_px < 0.5, "{}", best.error_px);
    // The legs reach their marks by turning in depth, as with the actor's proportions.
    let posed = s.with_bone_scales(scales).positions(&best.pose);
    assert_bones_turned_in_depth(&posed, &s);
}
