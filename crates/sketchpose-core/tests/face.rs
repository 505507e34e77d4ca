//! Face marks turn the head: the sites' distance from their marks never grows, the head
//! mark stays where the neck put it, and a mark on a joint that is no face site is refused.

mod support;

use nalgebra::{Vector2, Vector3};
use sketchpose_core::{solve, Error, Joint, JointLimit, Mark, Segment, Skeleton};
use support::{default_actor, demo_request, index, Rng};

/// The default actor with an end joint continuing its head's bone (so that the head's
/// limit keeps its meaning) and three face sites in front of it.
fn with_sites() -> Skeleton {
    let s = default_actor();
    let head = index(&s, "Head");
    let mut joints: Vec<Joint> = s.joints().to_vec();
    let site = |name: &str, offset: [f64; 3]| Joint {
        name: name.into(),
        parent: Some(head),
        offset: Vector3::from(offset),
        rest_rotation: nalgebra::UnitQuaternion::identity(),
        segment: Segment {
            mass_kg: 0.0,
            com_local: Vector3::zeros(),
        },
        limit: JointLimit::Fixed,
        torso: false,
    };
    let up = s.joint(head).offset.normalize() * 0.1;
    joints.push(site("HeadEnd", [up.x, up.y, up.z]));
    joints.push(site("Nose", [0.0, 0.05, 0.11]));
    joints.push(site("LeftEar", [0.08, 0.06, 0.0]));
    joints.push(site("RightEar", [-0.08, 0.06, 0.0]));
    Skeleton::new(joints).unwrap()
}

#[test]
fn turning_the_head_never_leaves_the_sites_farther_and_keeps_the_head_mark() {
    let s = with_sites();
    let base = demo_request(&s);
    let plain = solve(&s, &base).unwrap();
    let positions = s.positions(&plain.solutions[0].pose);
    let camera = &plain.orientation.camera;
    let head = index(&s, "Head");
    let mut rng = Rng(5);
    for _ in 0..20 {
        // the sites where the untouched head shows them, moved at random by up to 15 px
        let mut request = base.clone();
        request.face = ["Nose", "LeftEar", "RightEar"]
            .iter()
            .map(|n| {
                let j = index(&s, n);
                let shift = Vector2::new(rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0));
                Mark {
                    joint: j,
                    pixel: camera.project(&positions[j]) + shift,
                }
            })
            .collect();
        let before: f64 = (request
            .face
            .iter()
            .map(|m| (camera.project(&positions[m.joint]) - m.pixel).norm_squared())
            .sum::<f64>()
            / 3.0)
            .sqrt();
        let turned = solve(&s, &request).unwrap();
        let top = &turned.solutions[0];
        let px = top.face_px.unwrap();
        assert!(px <= before + 1e-9, "{px} > {before}");
        assert!(px < before, "the head did not turn: {px}");
        let moved = s.positions(&top.pose);
        assert!((moved[head] - positions[head]).norm() < 1e-12);
        assert!(plain.solutions[0].face_px.is_none());
    }
}

#[test]
fn a_face_mark_on_a_joint_that_turns_is_refused_with_its_field() {
    let s = with_sites();
    let mut request = demo_request(&s);
    request.face = vec![Mark {
        joint: index(&s, "LeftHand"),
        pixel: Vector2::new(10.0, 10.0),
    }];
    match solve(&s, &request) {
        Err(Error::BadTarget { field, .. }) => assert_eq!(field, "face[0]"),
        other => panic!("{other:?}"),
    }
}
