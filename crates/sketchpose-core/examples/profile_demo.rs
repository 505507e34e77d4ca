#[path = "../tests/support/mod.rs"]
mod support;
use nalgebra::Vector2;
use sketchpose_core::{solve, CameraModel, Mark, Request, Target};
use support::default_actor;
fn main() {
    let s = default_actor();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../python/sketchpose/data/char4/request.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mark = |m: &serde_json::Value| Mark {
        joint: s.find(m["joint"].as_str().unwrap()).unwrap(),
        pixel: Vector2::new(m["xy"][0].as_f64().unwrap(), m["xy"][1].as_f64().unwrap()),
    };
    let request = Request::new(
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
                }
            })
            .collect(),
    );
    dump(&s, &solve(&s, &request).unwrap());
    let n: usize = std::env::args().nth(1).map_or(200, |a| a.parse().unwrap());
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(solve(&s, &request).unwrap());
    }
    println!(
        "{:.1} us per request",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
#[allow(dead_code)]
fn dump(s: &sketchpose_core::Skeleton, r: &sketchpose_core::Response) {
    for l in &r.limbs {
        println!(
            "limb {}: {} solutions",
            s.joint(l.target).name,
            l.solutions.len()
        );
        for x in &l.solutions {
            println!(
                "   it {} conv {} err_px {:.3} work {:.2} t {:.1}us",
                x.outcome.iterations,
                x.outcome.converged,
                x.outcome.error_px,
                x.work.work_j,
                x.time_us
            );
        }
    }
}
