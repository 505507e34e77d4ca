//! A pole hint sets where a limb's middle joint points: checked against the picture's
//! geometry (which side of the limb's line the elbow or knee shows on, and a brute-force
//! scan of the swivels the limits admit), not against the solver's own numbers.

mod support;

use nalgebra::{Point3, UnitQuaternion, Vector2};
use sketchpose_core::{solve, CameraModel, Error, Request, Response, Skeleton, Target};
use support::{bent_limb, default_actor, demo_request};

/// The demo's torso with one target, `end`, and no via mark: its demo mark drawn 80 % of
/// the way from the limb root's orient mark, so that the actor reaches it with a bent limb.
fn one_limb(s: &Skeleton, end: &str, pole: Option<Vector2<f64>>) -> Request {
    let mut request = bent_limb(s, end);
    request.targets[0].pole = pole;
    request
}

/// Signed pixel distance of `p` from the line through `a` and `b` in the picture.
fn side(a: Vector2<f64>, b: Vector2<f64>, p: Vector2<f64>) -> f64 {
    let d = (b - a).normalize();
    d.perp(&(p - a))
}

struct Limb {
    root: usize,
    middle: usize,
    end: usize,
}

fn limb(s: &Skeleton, root: &str, middle: &str, end: &str) -> Limb {
    Limb {
        root: s.find(root).unwrap(),
        middle: s.find(middle).unwrap(),
        end: s.find(end).unwrap(),
    }
}

/// The pixels of the limb's joints in a solution.
fn pixels(s: &Skeleton, r: &Response, k: usize, l: &Limb) -> [Vector2<f64>; 3] {
    let p = s.positions(&r.solutions[k].pose);
    [l.root, l.middle, l.end].map(|j| r.orientation.camera.project(&p[j]))
}

fn within_limits(s: &Skeleton, r: &Response) -> bool {
    r.solutions.iter().all(|b| {
        (1..s.len()).all(|j| {
            let joint = s.joint(j);
            let delta = joint.rest_rotation.inverse() * b.pose.local_rotations[j];
            joint.limit.contains(&delta, s.bone(j), 1e-9)
        })
    })
}

/// The pole marks `offset` px either side of the limb's line (as the plain solve poses
/// it), at its middle: the two requests' responses, with the plain one.
fn both_sides(
    s: &Skeleton,
    end: &str,
    l: &Limb,
    offset: f64,
    camera: CameraModel,
) -> (Response, [(f64, Response); 2]) {
    let request = |pole| Request {
        camera,
        ..one_limb(s, end, pole)
    };
    let plain = solve(s, &request(None)).unwrap();
    let [a, _, b] = pixels(s, &plain, 0, l);
    let normal = {
        let d = (b - a).normalize();
        Vector2::new(-d.y, d.x)
    };
    let sides = [1.0, -1.0].map(|sign| {
        let pole = (a + b) / 2.0 + normal * (sign * offset);
        let r = solve(s, &request(Some(pole))).unwrap();
        (side(a, b, pole), r)
    });
    (plain, sides)
}

#[test]
fn the_middle_joint_shows_on_the_poles_side_and_the_effector_keeps_its_mark() {
    let s = default_actor();
    // A photograph of the drawing's size taken with about a 35 mm-equivalent lens, beside the
    // sketch's camera: the pole's ray then fans out from the eye.
    let cameras = [
        CameraModel::WeakPerspective,
        CameraModel::Perspective { focal_px: 400.0 },
    ];
    for (camera, (root, middle, end)) in cameras.into_iter().flat_map(|c| {
        [
            ("LeftArm", "LeftForeArm", "LeftHand"),
            ("RightArm", "RightForeArm", "RightHand"),
            ("LeftUpLeg", "LeftLeg", "LeftFoot"),
        ]
        .map(|limb| (c, limb))
    }) {
        let l = limb(&s, root, middle, end);
        let (plain, sides) = both_sides(&s, end, &l, 30.0, camera);
        let plain_best = plain.limbs[0]
            .solutions
            .iter()
            .map(|x| x.outcome.error_px)
            .fold(f64::INFINITY, f64::min);
        for (pole_side, r) in &sides {
            let [a, m, b] = pixels(&s, r, 0, &l);
            let got = side(a, b, m);
            assert!(
                got * pole_side > 0.0 && got.abs() > 1.0,
                "{end}: the {middle} is {got:.1} px from the limb's line, the pole {pole_side:.1}"
            );
            // The swivel turns the limb about its root-to-effector line: the effector's
            // fit is that of the plain solve.
            let best = r.limbs[0]
                .solutions
                .iter()
                .map(|x| x.outcome.error_px)
                .fold(f64::INFINITY, f64::min);
            assert!(
                (best - plain_best).abs() < 1e-6,
                "{end}: {best} px against {plain_best} px"
            );
            assert!(
                r.solutions[0].converged && r.solutions[0].error_px <= plain_best + 1.0,
                "{end}: {} px, best {plain_best}",
                r.solutions[0].error_px
            );
            assert!(within_limits(&s, r), "{end}: a limit is broken");
            // The limb's list: among those that fit as well as its best, the ones whose
            // middle joint shows on the pole's side (seen here from their poses) first.
            let limb = &r.limbs[0];
            let on_side: Vec<bool> = limb
                .solutions
                .iter()
                .filter(|x| sketchpose_core::fits_as_well(x.outcome.error_px, best))
                .map(|x| {
                    let pose = r
                        .torso
                        .pose
                        .with_rotations(&limb.chain.joints, &x.outcome.local_rotations);
                    let p = s.positions(&pose);
                    let [a, m, b] =
                        [l.root, l.middle, l.end].map(|j| r.orientation.camera.project(&p[j]));
                    side(a, b, m) * pole_side > -1.0
                })
                .collect();
            assert!(
                on_side.windows(2).all(|w| w[0] || !w[1]),
                "{end}: an alternative on the pole's side ranks after one off it: {on_side:?}"
            );
        }
    }
}

#[test]
fn no_swivel_the_limits_admit_brings_the_middle_joint_nearer_the_pole() {
    let s = default_actor();
    let l = limb(&s, "LeftArm", "LeftForeArm", "LeftHand");
    let plain = solve(&s, &one_limb(&s, "LeftHand", None)).unwrap();
    let [a, _, b] = pixels(&s, &plain, 0, &l);
    for pole in [
        Vector2::new(200.0, 150.0),
        Vector2::new(120.0, 80.0),
        (a + b) / 2.0,
    ] {
        let r = solve(&s, &one_limb(&s, "LeftHand", Some(pole))).unwrap();
        let camera = &r.orientation.camera;
        for body in &r.solutions {
            let p = s.positions(&body.pose);
            let (root, middle, end) = (p[l.root], p[l.middle], p[l.end]);
            let chosen = (camera.project(&middle) - pole).norm();
            // Every swivel of this pose about the shoulder-hand line, 0.25 deg apart.
            let axis = nalgebra::Unit::new_normalize(end - root);
            let parent = s
                .world_from_joint(&body.pose, s.joint(l.root).parent.unwrap())
                .rotation;
            let joint = s.joint(l.root);
            let nearest = (0..1440)
                .map(|i| f64::from(i) * std::f64::consts::TAU / 1440.0)
                .filter(|&t| {
                    let turn = UnitQuaternion::from_axis_angle(&axis, t);
                    let local =
                        parent.inverse() * turn * parent * body.pose.local_rotations[l.root];
                    joint
                        .limit
                        .admits(&(joint.rest_rotation.inverse() * local), s.bone(l.root))
                })
                .map(|t| {
                    let turned: Point3<f64> =
                        root + UnitQuaternion::from_axis_angle(&axis, t) * (middle - root);
                    (camera.project(&turned) - pole).norm()
                })
                .fold(f64::INFINITY, f64::min);
            // A scan step moves the elbow by under 0.3 px at this picture's scale.
            assert!(
                chosen <= nearest + 0.5,
                "pole {pole:?}: the elbow is {chosen:.2} px from it, a swivel reaches {nearest:.2}"
            );
        }
    }
}

#[test]
fn a_pole_without_a_middle_joint_or_beside_via_marks_names_its_field() {
    let s = default_actor();
    let mut request = demo_request(&s);
    let head = s.find("Head").unwrap();
    request.targets.push(Target {
        joint: head,
        pixel: Vector2::new(110.0, 150.0),
        via: vec![],
        pole: Some(Vector2::new(120.0, 140.0)),
    });
    let e = solve(&s, &request).unwrap_err();
    assert!(matches!(e, Error::BadPole { .. }), "{e}");
    assert_eq!(e.field(), "targets[4].pole");
    assert!(e.to_string().contains("no middle joint"), "{e}");

    // The demo's hand has a via mark on its elbow, which sets the swivel itself.
    let mut request = demo_request(&s);
    request.targets[1].pole = Some(Vector2::new(150.0, 100.0));
    let e = solve(&s, &request).unwrap_err();
    assert_eq!(e.field(), "targets[1].pole", "{e}");
    assert!(e.to_string().contains("via marks"), "{e}");

    // Beyond the image's margin (half its width right of the 216 px frame: 324 px).
    let mut request = one_limb(&s, "LeftHand", Some(Vector2::new(400.0, 100.0)));
    request.targets[0].pole = Some(Vector2::new(400.0, 100.0));
    let e = solve(&s, &request).unwrap_err();
    assert_eq!(e.field(), "targets[0].pole.xy", "{e}");
    assert!(
        e.to_string()
            .contains("outside the 216x475 image and its margin"),
        "{e}"
    );
    // Within it, a pole is taken as any.
    let request = one_limb(&s, "LeftHand", Some(Vector2::new(300.0, 100.0)));
    assert!(solve(&s, &request).is_ok());
}
