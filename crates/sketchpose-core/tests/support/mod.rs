//! Shared helpers for the integration tests: the default actor from `testdata/`, random
//! rotations, and an approximate-equality macro.
#![allow(dead_code, unreachable_pub)]

use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector2, Vector3};
use serde_json::Value;
use sketchpose_core::{
    BallLimit, CameraModel, Chain, HingeLimit, Joint, JointLimit, Mark, Pose, Request, Segment,
    Skeleton, Target,
};
use std::path::PathBuf;

pub fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(name)
}

pub fn read_json(name: &str) -> Value {
    let text = std::fs::read_to_string(testdata(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn pair(v: &Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

fn limit(v: &Value) -> JointLimit {
    match v["type"].as_str().unwrap() {
        "free" => JointLimit::Free,
        "fixed" => JointLimit::Fixed,
        "hinge" => JointLimit::Hinge(HingeLimit {
            axis: Unit::new_normalize(v3(&v["axis"])),
            range: pair(&v["range"]),
        }),
        "ball" => JointLimit::Ball(BallLimit {
            axis: Unit::new_normalize(v3(&v["axis"])),
            reference: Unit::new_normalize(v3(&v["ref"])),
            swing: pair(&v["swing"]),
            twist: pair(&v["twist"]),
        }),
        other => panic!("unknown limit {other}"),
    }
}

/// The default actor's torso joints the tests mark to orient it.
pub const TORSO: [&str; 7] = [
    "Hips",
    "Spine1",
    "Neck",
    "LeftArm",
    "RightArm",
    "LeftUpLeg",
    "RightUpLeg",
];

/// The index of the joint `name` of `s`; panics naming it when there is none.
pub fn index(s: &Skeleton, name: &str) -> usize {
    s.find(name).unwrap_or_else(|| panic!("no joint {name}"))
}

/// The default actor (1.75 m, 73 kg) as `testdata/default_actor.json` holds it.
pub fn default_actor() -> Skeleton {
    let data = read_json("default_actor.json");
    let joints = data["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| {
            let r = &j["rest_rotation"];
            Joint {
                name: j["name"].as_str().unwrap().into(),
                parent: j["parent"].as_u64().map(|p| p as usize),
                offset: v3(&j["offset"]),
                rest_rotation: UnitQuaternion::from_quaternion(Quaternion::new(
                    r[3].as_f64().unwrap(),
                    r[0].as_f64().unwrap(),
                    r[1].as_f64().unwrap(),
                    r[2].as_f64().unwrap(),
                )),
                segment: Segment {
                    mass_kg: j["mass_kg"].as_f64().unwrap(),
                    com_local: v3(&j["com_local"]),
                },
                limit: limit(&j["limit"]),
                torso: j["torso"].as_bool().unwrap(),
            }
        })
        .collect();
    Skeleton::new(joints).unwrap()
}

/// A deterministic generator (SplitMix64), so failures reproduce without a seed file.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A uniformly distributed rotation (Shoemake).
    pub fn rotation(&mut self) -> UnitQuaternion<f64> {
        let (u1, u2, u3) = (self.next_f64(), self.next_f64(), self.next_f64());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        UnitQuaternion::from_quaternion(Quaternion::new(
            b * (tau * u3).cos(),
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
        ))
    }

    pub fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.next_f64().max(1e-300), self.next_f64());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// A random feasible configuration of the chain: random rotations projected onto the limits.
pub fn random_limb(rng: &mut Rng, s: &Skeleton, chain: &Chain, start: &Pose) -> Pose {
    let mut pose = start.clone();
    for &j in &chain.joints {
        let joint = s.joint(j);
        pose.local_rotations[j] =
            joint.rest_rotation * joint.limit.project(&rng.rotation(), s.bone(j));
    }
    pose
}

/// The demo request (`python/sketchpose/data/char4/request.json`, AnimatedDrawings char4)
/// for `s`.
pub fn demo_request(s: &Skeleton) -> Request {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../python/sketchpose/data/char4/request.json");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mark = |m: &Value| Mark {
        joint: s.find(m["joint"].as_str().unwrap()).unwrap(),
        pixel: Vector2::new(m["xy"][0].as_f64().unwrap(), m["xy"][1].as_f64().unwrap()),
    };
    Request::new(
        [
            json["image"]["width"].as_f64().unwrap(),
            json["image"]["height"].as_f64().unwrap(),
        ],
        CameraModel::WeakPerspective,
        json["orient"]
            .as_array()
            .unwrap()
            .iter()
            .map(mark)
            .collect(),
        json["targets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                let m = mark(t);
                Target {
                    joint: m.joint,
                    pixel: m.pixel,
                    via: t["via"].as_array().unwrap().iter().map(mark).collect(),
                    pole: None,
                }
            })
            .collect(),
    )
}

/// The demo's torso marks and one target, `end`, without via marks, drawn 80 % of the
/// way from the limb root's mark: a bent limb whose swivel and depth the marks leave free.
pub fn bent_limb(s: &Skeleton, end: &str) -> Request {
    let mut request = demo_request(s);
    let joint = index(s, end);
    let mut target = request
        .targets
        .iter()
        .find(|t| t.joint == joint)
        .unwrap()
        .clone();
    let root = Chain::for_effector(s, joint, "t").unwrap().joints[0];
    let at = request
        .orient
        .iter()
        .find(|m| m.joint == root)
        .unwrap()
        .pixel;
    target.pixel = at + (target.pixel - at) * 0.8;
    target.via.clear();
    request.targets = vec![target];
    request
}
