//! `solve` answers every request, however extreme its numbers, with a response or an
//! `Error` naming a field, never a panic (issue 13: marks of 1e290 px in a 1e300 px image
//! panicked in `choose_orientation`).

mod support;

use nalgebra::{Point3, Vector2};
use proptest::option::weighted;
use proptest::prelude::*;
use sketchpose_core::{
    orient, solve, solve_in_view, CameraModel, Error, Method, OrientOptions, Request,
    MAX_IMAGE_SIDE_PX,
};
use support::{default_actor, demo_request};

/// The demo request with its image and every mark scaled by `scale`.
fn scaled(scale: f64) -> Request {
    let mut request = demo_request(&default_actor());
    request.image_size = request.image_size.map(|v| v * scale);
    for m in &mut request.orient {
        m.pixel *= scale;
    }
    for t in &mut request.targets {
        t.pixel *= scale;
        for v in &mut t.via {
            v.pixel *= scale;
        }
    }
    request
}

#[test]
fn the_reported_request_names_the_image_width() {
    // The probe's request: marks about 1e290 px in a 1e300 px image.
    let err = solve(&default_actor(), &scaled(1e288)).unwrap_err();
    assert!(
        matches!(&err, Error::TooLarge { field, .. } if field == "image.width"),
        "{err}"
    );
}

#[test]
fn the_largest_image_still_poses() {
    let request = scaled(MAX_IMAGE_SIDE_PX / 475.0); // the demo image is 475 px tall
    assert!(request.image_size[1] <= MAX_IMAGE_SIDE_PX);
    let response = solve(&default_actor(), &request).unwrap();
    // The same drawing at any scale is fitted as well, relative to its size.
    assert!(response.orientation.residual_px / request.image_size[1] < 0.05);
}

#[test]
fn orient_refuses_marks_no_finite_orientation_fits() {
    // Squared coordinates of 1e290 overflow: there is no hypothesis, and the caller
    // must not be handed an empty list to index.
    let model = [
        [0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0],
        [0.2, 0.45, 0.05],
        [-0.2, 0.45, 0.05],
        [0.1, -0.1, 0.1],
    ]
    .map(Point3::from);
    let pixels = [(1.0, 3.0), (1.1, 2.0), (2.0, 2.1), (0.2, 2.2), (1.3, 3.4)]
        .map(|(x, y)| Vector2::new(x * 1e290, y * 1e290));
    let found = orient(
        &model,
        &pixels,
        CameraModel::WeakPerspective,
        Vector2::zeros(),
        &OrientOptions::default(),
    );
    match found {
        Err(Error::DegenerateMarks { field, .. }) => assert_eq!(field, "orient"),
        other => panic!("expected DegenerateMarks for orient, got {other:?}"),
    }
}

/// Any f64 at all (NaN, infinities, subnormals), or one of ordinary size, or one of any
/// magnitude from 1e-300 to 1e300 of either sign.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        -1e4..1e4f64,
        (-300i32..300, -10.0..10.0f64).prop_map(|(e, m)| m * 10f64.powi(e)),
    ]
}

/// A magnitude from 1e-300 to 1e300, most of them where a request could still be valid.
fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => (-300i32..5).prop_map(|e| 10f64.powi(e)),
        1 => (-300i32..300).prop_map(|e| 10f64.powi(e)),
    ]
}

/// The demo request at any scale, with a few of its numbers replaced by wild ones, any
/// camera, method and solution count; about a third of them are valid requests.
fn wild_request() -> impl Strategy<Value = (Request, usize)> {
    (
        weighted(0.7, magnitude()),
        prop::collection::vec(weighted(0.02, wild()), 64),
        weighted(0.3, prop_oneof![magnitude().prop_map(|m| 1e3 * m), wild()]),
        weighted(0.2, (wild(), wild())),
        prop_oneof![0usize..=32, any::<usize>()],
        prop::sample::select(Method::ALL.to_vec()),
        prop_oneof![Just(1e-3), wild()],
        0usize..8,
    )
        .prop_map(
            |(scale, values, focal, principal, solutions, method, tolerance, view)| {
                let mut request = scaled(scale.unwrap_or(1.0));
                let mut values = values.into_iter().cycle();
                let mut pick = |v: &mut f64| {
                    if let Some(w) = values.next().flatten() {
                        *v = w;
                    }
                };
                request.image_size.iter_mut().for_each(&mut pick);
                for m in &mut request.orient {
                    m.pixel.iter_mut().for_each(&mut pick);
                }
                for t in &mut request.targets {
                    t.pixel.iter_mut().for_each(&mut pick);
                    for v in &mut t.via {
                        v.pixel.iter_mut().for_each(&mut pick);
                    }
                }
                if let Some(focal_px) = focal {
                    request.camera = CameraModel::Perspective { focal_px };
                }
                request.principal = principal.map(|(x, y)| Vector2::new(x, y));
                request.solutions = solutions;
                request.method = method;
                // The solver's tolerance is checked by the bindings; the core only must
                // not panic on it.
                request.solver.tolerance = tolerance;
                request.solver.max_iterations = 30;
                (request, view)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn solve_never_panics((request, view) in wild_request()) {
        let skeleton = default_actor();
        match solve_in_view(&skeleton, &request, view) {
            Ok(response) => {
                prop_assert!(response.orientation.residual_px.is_finite());
                prop_assert!(!response.solutions.is_empty());
            }
            Err(e) => prop_assert!(!e.field().is_empty()),
        }
    }
}
