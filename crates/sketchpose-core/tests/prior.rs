//! The learned pose prior: what follows from its definition (a mixture's density, a frame
//! read off the torso), and that it decides between alternatives that fit alike.

mod support;

use nalgebra::{Point3, Vector3};
use sketchpose_core::{
    fits_as_well, solve, LimbPrior, PriorComponent, Skeleton, LIMB_FEATURES, PRIOR_J_PER_NAT,
};
use support::{bent_limb, default_actor, index, Rng};

/// An isotropic component with standard deviation `sigma` and log peak `log_peak`.
fn isotropic(mean: [f64; LIMB_FEATURES], sigma: f64, log_peak: f64) -> PriorComponent {
    let mut precision_factor = [[0.0; LIMB_FEATURES]; LIMB_FEATURES];
    (0..LIMB_FEATURES).for_each(|i| precision_factor[i][i] = 1.0 / sigma);
    PriorComponent {
        log_peak,
        mean,
        precision_factor,
    }
}

#[test]
fn a_two_component_mixture_scores_a_point_by_its_log_sum_of_densities() {
    // Two isotropic components of equal peak at +-e0: at x = (t, 0, ...) the density is
    // exp(-(t-1)^2 / 2s^2) + exp(-(t+1)^2 / 2s^2) times the peak; the floor is the density
    // at a mean, 1 + exp(-2 / s^2). Computed here in closed form.
    let s = 0.7;
    let mut e0 = [0.0; LIMB_FEATURES];
    e0[0] = 1.0;
    let minus = e0.map(|v| -v);
    let prior = LimbPrior::new(
        [0, 1, 2],
        [3, 4, 5, 6],
        false,
        vec![isotropic(e0, s, -1.5), isotropic(minus, s, -1.5)],
    )
    .unwrap();
    let density = |t: f64| {
        (-(t - 1.0).powi(2) / (2.0 * s * s)).exp() + (-(t + 1.0).powi(2) / (2.0 * s * s)).exp()
    };
    for t in [1.0, 2.5, -3.0, 6.0] {
        let mut x = [0.0; LIMB_FEATURES];
        x[0] = t;
        let expected = (density(1.0) / density(t)).ln();
        assert!(
            (prior.surprise(&x) - expected).abs() < 1e-9,
            "t = {t}: {} against {expected}",
            prior.surprise(&x)
        );
    }
}

/// Positions of the frame and limb joints, as the prior reads them: 0..3 the limb, 3..7
/// left, right, pelvis and chest.
fn body(rng: &mut Rng) -> Vec<Point3<f64>> {
    (0..7)
        .map(|_| {
            Point3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            )
        })
        .collect()
}

#[test]
fn the_features_are_unit_directions_that_a_rigid_motion_of_the_body_leaves_alone() {
    let one = isotropic([0.0; LIMB_FEATURES], 1.0, 0.0);
    let prior = LimbPrior::new([0, 1, 2], [3, 4, 5, 6], false, vec![one]).unwrap();
    let mut rng = Rng(7);
    for _ in 0..50 {
        let at = body(&mut rng);
        let f = prior.features(|j| at[j]).unwrap();
        assert!((Vector3::new(f[0], f[1], f[2]).norm() - 1.0).abs() < 1e-12);
        assert!((Vector3::new(f[3], f[4], f[5]).norm() - 1.0).abs() < 1e-12);
        let turn = rng.rotation();
        let shift = Vector3::new(rng.uniform(-5.0, 5.0), 0.3, rng.uniform(-5.0, 5.0));
        let moved: Vec<Point3<f64>> = at.iter().map(|p| turn * p + shift).collect();
        let g = prior.features(|j| moved[j]).unwrap();
        for k in 0..LIMB_FEATURES {
            assert!((f[k] - g[k]).abs() < 1e-9, "{f:?} against {g:?}");
        }
    }
}

#[test]
fn a_mirrored_body_gives_its_right_limb_the_left_limbs_features() {
    // Mirror the body through x = 0 and swap the sides: the right limb of the mirror image,
    // read mirrored, is the left limb of the original.
    let one = isotropic([0.0; LIMB_FEATURES], 1.0, 0.0);
    let left = LimbPrior::new([0, 1, 2], [3, 4, 5, 6], false, vec![one.clone()]).unwrap();
    let right = LimbPrior::new([0, 1, 2], [4, 3, 5, 6], true, vec![one]).unwrap();
    let mut rng = Rng(11);
    for _ in 0..50 {
        let at = body(&mut rng);
        let mirror: Vec<Point3<f64>> = at.iter().map(|p| Point3::new(-p.x, p.y, p.z)).collect();
        let f = left.features(|j| at[j]).unwrap();
        let g = right.features(|j| mirror[j]).unwrap();
        for k in 0..LIMB_FEATURES {
            assert!((f[k] - g[k]).abs() < 1e-12, "{f:?} against {g:?}");
        }
    }
}

#[test]
fn a_prior_names_only_the_skeletons_joints() {
    let s = default_actor();
    let one = isotropic([0.0; LIMB_FEATURES], 1.0, 0.0);
    let beyond = LimbPrior::new([0, 1, s.len()], [3, 4, 5, 6], false, vec![one]).unwrap();
    assert!(s.with_priors(vec![beyond]).is_err());
}

/// A limb's prior centred on `mean`, narrow enough to outweigh any work.
fn limb_prior(
    s: &Skeleton,
    limb: [&str; 3],
    sides: [&str; 2],
    mean: [f64; LIMB_FEATURES],
) -> LimbPrior {
    let j = |n: &str| index(s, n);
    LimbPrior::new(
        limb.map(j),
        [j(sides[0]), j(sides[1]), j("Hips"), j("Spine1")],
        false,
        vec![isotropic(mean, 0.05, 0.0)],
    )
    .unwrap()
}

#[test]
fn among_limb_alternatives_that_fit_alike_the_one_the_prior_expects_comes_first() {
    let s = default_actor();
    let limbs = [
        (
            ["LeftArm", "LeftForeArm", "LeftHand"],
            ["LeftArm", "RightArm"],
        ),
        (
            ["RightArm", "RightForeArm", "RightHand"],
            ["LeftArm", "RightArm"],
        ),
        (
            ["LeftUpLeg", "LeftLeg", "LeftFoot"],
            ["LeftUpLeg", "RightUpLeg"],
        ),
        (
            ["RightUpLeg", "RightLeg", "RightFoot"],
            ["LeftUpLeg", "RightUpLeg"],
        ),
    ];
    let mut tried = 0;
    for (names, sides) in limbs {
        let mut request = bent_limb(&s, names[2]);
        let first = solve(&s, &request).unwrap();
        let l = 0;
        let limb = &first.limbs[l];
        let best = limb
            .solutions
            .iter()
            .map(|x| x.outcome.error_px)
            .fold(f64::INFINITY, f64::min);
        let alike: Vec<usize> = (0..limb.solutions.len())
            .filter(|&k| fits_as_well(limb.solutions[k].outcome.error_px, best))
            .collect();
        if alike.len() < 2 {
            continue;
        }
        let unprimed = limb_prior(&s, names, sides, [0.0; LIMB_FEATURES]);
        // The limb's features in the start pose the solver scores it from.
        let features = |k: usize| {
            let pose = first.torso.pose.with_rotations(
                &limb.chain.joints,
                &limb.solutions[k].outcome.local_rotations,
            );
            let frames = s.forward(&pose);
            unprimed
                .features(|j| frames[j].translation.vector.into())
                .unwrap()
        };
        // Alternatives that differ in where the limb's joints go (not only in a twist).
        let distinct: Vec<usize> = alike
            .iter()
            .copied()
            .filter(|&k| {
                alike.iter().all(|&o| {
                    o == k
                        || (0..LIMB_FEATURES).any(|i| (features(o)[i] - features(k)[i]).abs() > 0.1)
                })
            })
            .collect();
        if distinct.len() < 2 {
            continue;
        }
        request.solutions = 1;
        for &k in &distinct {
            let primed = s
                .clone()
                .with_priors(vec![limb_prior(&s, names, sides, features(k))])
                .unwrap();
            let answer = solve(&primed, &request).unwrap();
            let top = &answer.solutions[0];
            assert_eq!(
                top.limbs[l], k,
                "{}: the prior on alternative {k} chose {}",
                names[2], top.limbs[l]
            );
            // at its own mean the prior adds nothing
            assert!(
                top.plausibility.prior_j.abs() < 1e-9 * PRIOR_J_PER_NAT,
                "{:?}",
                top.plausibility
            );
        }
        tried += 1;
    }
    assert!(
        tried > 0,
        "no limb of the demo has two alternatives that fit alike"
    );
}

#[test]
fn an_unmarked_arm_hangs_as_its_prior_holds_it_and_work_ranking_keeps_the_rest_pose() {
    // The left arm's prior: upper arm straight down, forearm forward (an elbow bent 90°).
    let s = default_actor();
    let mean = [0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
    let primed = s
        .clone()
        .with_priors(vec![limb_prior(
            &s,
            ["LeftArm", "LeftForeArm", "LeftHand"],
            ["LeftArm", "RightArm"],
            mean,
        )])
        .unwrap();
    // Only the right hand is marked: the left arm is free.
    let mut request = bent_limb(&s, "RightHand");
    request.solutions = 1;
    let frame = |pose: &sketchpose_core::Pose| {
        let p = s.positions(pose);
        let (l, r, hips, chest) = (
            p[index(&s, "LeftArm")],
            p[index(&s, "RightArm")],
            p[index(&s, "Hips")],
            p[index(&s, "Spine1")],
        );
        let x = (l - r).normalize();
        let up = chest - hips;
        let y = (up - x * x.dot(&up)).normalize();
        let dir = |a: &str, b: &str| (p[index(&s, b)] - p[index(&s, a)]).normalize();
        let d1 = dir("LeftArm", "LeftForeArm");
        let d2 = dir("LeftForeArm", "LeftHand");
        let z = x.cross(&y);
        (
            Vector3::new(d1.dot(&x), d1.dot(&y), d1.dot(&z)),
            Vector3::new(d2.dot(&x), d2.dot(&y), d2.dot(&z)),
        )
    };
    let relaxed = solve(&primed, &request).unwrap();
    let (upper, lower) = frame(&relaxed.solutions[0].pose);
    let angle = |a: Vector3<f64>, b: [f64; 3]| a.angle(&Vector3::from(b)).to_degrees();
    assert!(angle(upper, [0.0, -1.0, 0.0]) < 5.0, "upper arm {upper:?}");
    assert!(angle(lower, [0.0, 0.0, 1.0]) < 5.0, "forearm {lower:?}");
    // Ranked by work (the paper's set-up), the free arm stays as the start pose holds it.
    request.rank_by = sketchpose_core::RankBy::Work;
    let rest = solve(&primed, &request).unwrap();
    let (upper, _) = frame(&rest.solutions[0].pose);
    let (start, _) = frame(&rest.torso.pose);
    assert!(
        upper.angle(&start) < 1e-9,
        "upper arm {upper:?} against {start:?}"
    );
    assert!(angle(upper, [0.0, -1.0, 0.0]) > 45.0);
}
