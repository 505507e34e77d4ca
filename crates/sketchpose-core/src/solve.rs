//! A whole request: validate, orient, choose the orientation with the whole body, pose
//! every limb with its alternatives, and rank full-body combinations by work and
//! plausibility.

use crate::error::Error;
use crate::face::{face_task, turn_head, FaceTask};
use crate::ik::{Chain, Goal, LimbProblem, Method, SolverOptions};
use crate::metrics::Work;
use crate::orient::{orient, CameraModel, OrientOptions, Orientation};
use crate::plausibility::{LimbView, Plausibility, Scorer};
use crate::proportions::{drawn_bone_scales, Proportions};
use crate::rank_by::RankBy;
use crate::relax::relax_unmarked;
use crate::skeleton::{Pose, Skeleton};
use crate::solutions::{
    best_combinations, enumerate_limb_after, fits_as_well, limb_work, order_by_fit_then_work,
    toward_pole, LimbSolution, OFF_POLE_J,
};
use crate::torso::{start_pose, Torso, TorsoStart};

use nalgebra::{Point3, Vector2, Vector3};
use std::borrow::Cow;
use std::time::Instant;

/// A cost larger than any work, so that combinations fitting worse rank last.
const WORSE_FIT_J: f64 = 1e9;

/// The widest and tallest image a request may have, pixels (a 1,000-megapixel photograph
/// is 40,000 px wide). Beyond it the orientation's squared pixel sums lose their meaning
/// long before they overflow.
pub const MAX_IMAGE_SIDE_PX: f64 = 1e6;

/// How far outside the image a mark may lie, as a share of its width (left and right) and
/// height (above and below): a half-body photograph's hips below its frame, a hand beyond
/// its edge. The camera stays the picture's (its principal point the image's centre).
pub const MARK_MARGIN: f64 = 0.5;

/// The largest focal length and principal-point coordinate, pixels: a hundred times
/// the largest image.
pub const MAX_CAMERA_PX: f64 = 1e8;

/// The most full-body solutions a request may ask for (each costs a limb search).
pub const MAX_SOLUTIONS: usize = 32;

/// Ranked by plausibility, each limb offers at least this many alternatives (the
/// front/back pairs of its two-way choices), however few solutions are asked for.
const PLAUSIBLE_ALTERNATIVES: usize = 4;

/// Ranked by plausibility, the combinations cheapest by their separable terms that are
/// scored in full (the terms between limbs added), at least.
const PLAUSIBLE_COMBINATIONS: usize = 64;

/// A joint marked at a pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    pub joint: usize,
    pub pixel: Vector2<f64>,
}

/// An end effector to pose, with optional intermediate marks on its limb.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub joint: usize,
    pub pixel: Vector2<f64>,
    pub via: Vec<Mark>,
    /// A pixel where the limb's middle joint (the knee, the elbow) points: it sets the
    /// limb's swivel about the line from its root to the effector, as a soft goal that
    /// moves no mark (`docs/algorithms.md`). Only for a limb of two or more rotating joints
    /// and without via marks, which set the swivel themselves.
    pub pole: Option<Vector2<f64>>,
}

/// A posing request (`docs/request-v1.md`), with joints as skeleton indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Image width and height, pixels.
    pub image_size: [f64; 2],
    pub camera: CameraModel,
    /// Defaults to the image centre.
    pub principal: Option<Vector2<f64>>,
    pub orient: Vec<Mark>,
    pub targets: Vec<Target>,
    /// How many full-body solutions to return (and alternatives to search per limb).
    pub solutions: usize,
    pub method: Method,
    pub solver: SolverOptions,
    pub orient_options: OrientOptions,
    /// Whose bone lengths the limbs keep.
    pub proportions: Proportions,
    pub rank_by: RankBy,
    /// Whether the spine bends onto the torso marks before the limbs are posed.
    pub torso: Torso,
    /// Marks of face sites (fixed joints on the head: nose, eyes, ears), which the head
    /// turns to meet after the limbs are posed ([`BodySolution::face_px`]).
    pub face: Vec<Mark>,
}

impl Request {
    /// A request with the default method, solver options and four solutions.
    pub fn new(
        image_size: [f64; 2],
        camera: CameraModel,
        orient: Vec<Mark>,
        targets: Vec<Target>,
    ) -> Self {
        Self {
            image_size,
            camera,
            principal: None,
            orient,
            targets,
            solutions: 4,
            method: Method::PoseChain,
            solver: SolverOptions::default(),
            orient_options: OrientOptions::default(),
            proportions: Proportions::Actor,
            rank_by: RankBy::default(),
            torso: Torso::default(),
            face: Vec::new(),
        }
    }
}

/// One limb's chain and its alternatives, least work first.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbResult {
    pub target: usize,
    pub chain: Chain,
    pub solutions: Vec<LimbSolution>,
}

/// A full-body pose: one alternative per limb.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySolution {
    /// For each limb, the index of its alternative in [`LimbResult::solutions`].
    pub limbs: Vec<usize>,
    pub pose: Pose,
    pub work: Work,
    /// The plausibility terms (whatever the ranking), which rank it with `work` when the
    /// request ranks by plausibility.
    pub plausibility: Plausibility,
    /// The largest reprojection distance over all target and via marks, pixels.
    pub error_px: f64,
    /// Every end effector reached its ray.
    pub converged: bool,
    pub iterations: usize,
    pub time_us: f64,
    /// With face marks, the root mean square distance of the face sites from them after
    /// the head was turned, pixels (not part of `error_px`).
    pub face_px: Option<f64>,
}

/// Why the orientation a response poses in was chosen.
///
/// ```
/// use sketchpose_core::ViewChoice;
/// assert_ne!(ViewChoice::FitsBest, ViewChoice::LimbsFitBetter);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewChoice {
    /// It meets the torso marks best of all hypotheses.
    FitsBest,
    /// Another fits the torso marks better, but in this one the limbs reach their marks
    /// with less squared pixel error (torso and limb marks together).
    LimbsFitBetter,
    /// It fits all marks as well as the best-fitting one, with less physical work.
    LessWork,
    /// It fits as well and costs as much work, and stands more upright.
    MoreUpright,
    /// The request asked for this view.
    Requested,
}

/// The answer to a [`Request`].
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    pub orientation: Orientation,
    /// Why `orientation` was chosen, where another hypothesis meets the torso marks better.
    pub choice: ViewChoice,
    /// Per joint, the factor its offset (the bone from its parent) was scaled by: all 1 in
    /// [`Proportions::Actor`]; in [`Proportions::Drawing`] the limbs' bones drawn longer
    /// or shorter, in [`Proportions::Stretch`] only longer (see
    /// [`Skeleton::with_bone_scales`]). The poses are of that skeleton.
    pub bone_scales: Vec<f64>,
    /// The other orientation hypotheses (the depth-mirrored one first when it exists).
    pub alternatives: Vec<Orientation>,
    pub limbs: Vec<LimbResult>,
    /// Full-body solutions: least work (plus plausibility terms, by [`Request::rank_by`])
    /// first among those that fit the marks as well as the best (see [`fits_as_well`]),
    /// then the rest.
    pub solutions: Vec<BodySolution>,
    /// The start pose the limbs were posed from, in `orientation`'s view.
    pub torso: TorsoStart,
}

/// Runs `request` on `skeleton`.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector2, Vector3};
/// use sketchpose_core::*;
///
/// // A torso of six joints and a right arm (a free shoulder, a fixed hand 0.5 m out).
/// let joint = |name: &str, parent, offset: [f64; 3], limit, torso| Joint {
///     name: name.into(),
///     parent,
///     offset: Vector3::from(offset),
///     rest_rotation: UnitQuaternion::identity(),
///     segment: Segment { mass_kg: 2.0, com_local: Vector3::zeros() },
///     limit,
///     torso,
/// };
/// let free = || JointLimit::Free;
/// let skeleton = Skeleton::new(vec![
///     joint("hips", None, [0.0, 0.0, 0.0], free(), true),
///     joint("chest", Some(0), [0.0, 0.5, 0.0], free(), true),
///     joint("head", Some(1), [0.0, 0.3, 0.05], free(), true),
///     joint("l_shoulder", Some(1), [0.2, 0.2, 0.0], free(), true),
///     joint("r_shoulder", Some(1), [-0.2, 0.2, 0.0], free(), true),
///     joint("l_hip", Some(0), [0.1, -0.1, 0.05], free(), true),
///     joint("r_arm", Some(4), [-0.05, 0.0, 0.0], free(), false),
///     joint("r_hand", Some(6), [-0.5, 0.0, 0.0], JointLimit::Fixed, false),
/// ])?;
/// // The torso's marks where a camera of 200 px per metre at the image centre sees its
/// // rest pose, and the hand's mark with the arm hanging down.
/// let pixel = |x: f64, y: f64| Vector2::new(320.0 + 200.0 * x, 240.0 - 200.0 * y);
/// let orient_marks = [(0, 0.0, 0.0), (1, 0.0, 0.5), (2, 0.0, 0.8), (3, 0.2, 0.7), (4, -0.2, 0.7), (5, 0.1, -0.1)]
///     .map(|(joint, x, y)| Mark { joint, pixel: pixel(x, y) });
/// let hand = Target { joint: 7, pixel: pixel(-0.25, 0.2), via: vec![], pole: None };
/// let request = Request::new([640.0, 480.0], CameraModel::WeakPerspective, orient_marks.to_vec(), vec![hand]);
/// let response = solve(&skeleton, &request)?;
/// assert!(response.orientation.residual_px < 1e-6);
/// let best = &response.solutions[0];
/// assert!(best.converged && best.error_px < 0.5);
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn solve(skeleton: &Skeleton, request: &Request) -> Result<Response, Error> {
    solve_in_view(skeleton, request, 0)
}

/// Runs `request` on `skeleton` in another view: `view` 0 is the orientation [`solve`]
/// chooses and `k > 0` its `k`-th alternative as [`solve`] lists them (the depth-mirrored
/// one first), so a user can pose in the view they see. A view past the last is the last.
/// The other views are `alternatives`, in the same order as the full list without it.
///
/// A flexible torso is bent onto its own marks alone, which can put a limb's marks out of
/// reach (a skier's left elbow: 44 px off, against 8 px from the rest-pose torso). When a
/// limb misses by more than [`RIGID_RETRY_PX`], the rest-pose torso is tried too, and the
/// one that meets all the marks better (torso and limbs, squared pixels) is kept; the
/// response's `torso.note` says when that was the rigid one.
pub fn solve_in_view(
    skeleton: &Skeleton,
    request: &Request,
    view: usize,
) -> Result<Response, Error> {
    let bent = oriented(skeleton, request)?;
    let mut rigid = None;
    in_view(skeleton, request, &bent, &mut rigid, view)
}

/// [`solve_in_view`] for the views `0..views` (fewer where the marks give fewer), the
/// orientation hypotheses found and chosen among once: each response is the one
/// [`solve_in_view`] gives for its view, times apart. A sequence poses every frame in
/// its chosen view and the depth mirror, and this costs about one solve less per frame.
/// ```
/// use nalgebra::{UnitQuaternion, Vector2, Vector3};
/// use sketchpose_core::*;
///
/// // A torso of six joints and a right arm (a free shoulder, a fixed hand 0.5 m out).
/// let joint = |name: &str, parent, offset: [f64; 3], limit, torso| Joint {
///     name: name.into(),
///     parent,
///     offset: Vector3::from(offset),
///     rest_rotation: UnitQuaternion::identity(),
///     segment: Segment { mass_kg: 2.0, com_local: Vector3::zeros() },
///     limit,
///     torso,
/// };
/// let free = || JointLimit::Free;
/// let skeleton = Skeleton::new(vec![
///     joint("hips", None, [0.0, 0.0, 0.0], free(), true),
///     joint("chest", Some(0), [0.0, 0.5, 0.0], free(), true),
///     joint("head", Some(1), [0.0, 0.3, 0.05], free(), true),
///     joint("l_shoulder", Some(1), [0.2, 0.2, 0.0], free(), true),
///     joint("r_shoulder", Some(1), [-0.2, 0.2, 0.0], free(), true),
///     joint("l_hip", Some(0), [0.1, -0.1, 0.05], free(), true),
///     joint("r_arm", Some(4), [-0.05, 0.0, 0.0], free(), false),
///     joint("r_hand", Some(6), [-0.5, 0.0, 0.0], JointLimit::Fixed, false),
/// ])?;
/// // The torso's marks where a camera of 200 px per metre at the image centre sees its
/// // rest pose, and the hand's mark with the arm hanging down.
/// let pixel = |x: f64, y: f64| Vector2::new(320.0 + 200.0 * x, 240.0 - 200.0 * y);
/// let orient_marks = [(0, 0.0, 0.0), (1, 0.0, 0.5), (2, 0.0, 0.8), (3, 0.2, 0.7), (4, -0.2, 0.7), (5, 0.1, -0.1)]
///     .map(|(joint, x, y)| Mark { joint, pixel: pixel(x, y) });
/// let hand = Target { joint: 7, pixel: pixel(-0.25, 0.2), via: vec![], pole: None };
/// let request = Request::new([640.0, 480.0], CameraModel::WeakPerspective, orient_marks.to_vec(), vec![hand]);
/// let both = solve_views(&skeleton, &request, 2)?;
/// assert_eq!(both.len(), 1 + solve(&skeleton, &request)?.alternatives.len().min(1));
/// for (view, response) in both.iter().enumerate() {
///     let alone = solve_in_view(&skeleton, &request, view)?;
///     assert_eq!(response.orientation, alone.orientation);
///     assert_eq!(response.solutions[0].pose, alone.solutions[0].pose);
/// }
/// # Ok::<(), sketchpose_core::Error>(())
/// ```
pub fn solve_views(
    skeleton: &Skeleton,
    request: &Request,
    views: usize,
) -> Result<Vec<Response>, Error> {
    let bent = oriented(skeleton, request)?;
    let mut rigid = None;
    let count = views.min(bent.candidates.len()).max(1);
    (0..count)
        .map(|view| in_view(skeleton, request, &bent, &mut rigid, view))
        .collect()
}

/// The response in `view` from the bent torso's hypotheses `bent`, or from the rigid
/// torso's where a limb misses (see [`solve_in_view`]); `rigid` keeps those hypotheses
/// once found, for the other views.
fn in_view(
    skeleton: &Skeleton,
    request: &Request,
    bent: &Oriented,
    rigid: &mut Option<(Request, Oriented)>,
    view: usize,
) -> Result<Response, Error> {
    let bent = posed_in(skeleton, request, bent, view);
    let misses = bent
        .solutions
        .first()
        .is_some_and(|s| s.error_px > RIGID_RETRY_PX);
    if bent.torso.torso == Torso::Rigid || !misses {
        return Ok(bent);
    }
    if rigid.is_none() {
        let rigid_request = Request {
            torso: Torso::Rigid,
            ..request.clone()
        };
        let found = oriented(skeleton, &rigid_request)?;
        *rigid = Some((rigid_request, found));
    }
    let (rigid_request, found) = rigid.as_ref().expect("just found");
    let rigid = posed_in(skeleton, rigid_request, found, view);
    let n = request.orient.len() as f64;
    let fit2 = |r: &Response| {
        let limbs: f64 = r
            .limbs
            .iter()
            .map(|l| {
                l.solutions
                    .iter()
                    .map(|s| s.outcome.error_px)
                    .fold(f64::INFINITY, f64::min)
                    .powi(2)
            })
            .sum();
        r.torso.residual_px.powi(2) * n + limbs
    };
    let (bent_px, rigid_px) = (fit2(&bent), fit2(&rigid));
    if rigid_px >= bent_px {
        return Ok(bent);
    }
    let marks = n + rigid.limbs.len() as f64;
    let note = format!(
        "bent onto its own marks, the torso left the marks {:.1} px off (root mean square over the torso and the limbs) against {:.1} px unbent, so it is posed rigid",
        (bent_px / marks).sqrt(),
        (rigid_px / marks).sqrt()
    );
    let mut rigid = rigid;
    rigid.torso.note = Some(note);
    Ok(rigid)
}

/// A limb that misses its marks by more than this many pixels with a bent torso has the
/// rest-pose torso tried too ([`solve_in_view`]): below it, the bend is kept without the
/// second solve.
/// ```
/// assert!(sketchpose_core::RIGID_RETRY_PX > 0.0);
/// ```
pub const RIGID_RETRY_PX: f64 = 5.0;

/// A hypothesis's start pose and its limbs' first solves from it.
type Started = (TorsoStart, Vec<LimbSolution>);

/// A request checked, its orientation hypotheses (the chosen one first, with why) and
/// the limbs' first solves from each hypothesis that the choice scored.
struct Oriented {
    limbs: Vec<LimbTask>,
    /// The face marks' head and sites, when there are any.
    face: Option<FaceTask>,
    candidates: Vec<Orientation>,
    choice: ViewChoice,
    /// Per candidate, its start and first solves where the choice scored it.
    started: Vec<Option<Started>>,
}

/// Checks `request` and finds and chooses among its orientations, the request's torso as
/// asked.
fn oriented(skeleton: &Skeleton, request: &Request) -> Result<Oriented, Error> {
    let principal = validate_camera(request)?;
    validate_marks(skeleton, request)?;
    if request.solutions > MAX_SOLUTIONS {
        return Err(Error::TooLarge {
            field: "solutions".into(),
            value: request.solutions as f64,
            max: MAX_SOLUTIONS as f64,
        });
    }
    let orient_joints: Vec<usize> = request.orient.iter().map(|m| m.joint).collect();
    check_rigid(skeleton, &orient_joints)?;
    let limbs = limb_chains(skeleton, &request.targets)?;
    let face_marks: Vec<(usize, Vector2<f64>)> =
        request.face.iter().map(|m| (m.joint, m.pixel)).collect();
    let face = face_task(skeleton, &face_marks)?;

    let rest = skeleton.positions(&skeleton.rest_pose(nalgebra::Isometry3::identity()));
    let model: Vec<Point3<f64>> = orient_joints.iter().map(|&j| rest[j]).collect();
    let pixels: Vec<Vector2<f64>> = request.orient.iter().map(|m| m.pixel).collect();
    let orient_options = request.proportions.orient_options(request.orient_options);
    let mut candidates = orient(&model, &pixels, request.camera, principal, &orient_options)?;

    let (chosen, choice, scored) = choose_orientation(skeleton, request, &limbs, &candidates);
    let mut started: Vec<Option<Started>> = vec![None; candidates.len()];
    for (i, s) in scored {
        started[i] = Some(s);
    }
    let first = candidates.remove(chosen);
    candidates.insert(0, first);
    let first = started.remove(chosen);
    started.insert(0, first);
    Ok(Oriented {
        limbs,
        face,
        candidates,
        choice,
        started,
    })
}

/// The response in `view` (`oriented`'s candidates' order; a view past the last is the last).
fn posed_in(skeleton: &Skeleton, request: &Request, oriented: &Oriented, view: usize) -> Response {
    let mut candidates = oriented.candidates.clone();
    let view = view.min(candidates.len() - 1);
    let mut orientation = candidates.remove(view);
    let limbs = &oriented.limbs;
    let (skeleton, bone_scales) = proportioned(skeleton, request, limbs, &orientation);
    let skeleton = skeleton.as_ref();
    let choice = if view == 0 {
        oriented.choice
    } else {
        ViewChoice::Requested
    };
    // The choice's starts and first solves were of the unscaled bones.
    let (torso, firsts) = match &oriented.started[view] {
        Some(started) if request.proportions == Proportions::Actor => started.clone(),
        _ => first_solves(skeleton, request, limbs, &orientation),
    };
    // Limbs without marks hang as people hold them, when ranked by plausibility (the
    // paper's set-ups keep the rest pose).
    let start = match request.rank_by {
        RankBy::Plausibility => {
            let moved: Vec<usize> = limbs
                .iter()
                .flat_map(|l| l.carried.iter().copied())
                .collect();
            relax_unmarked(skeleton, torso.pose.clone(), &moved)
        }
        RankBy::Work => torso.pose.clone(),
    };
    let start_frames = skeleton.forward(&start);
    // The solutions are seen by the camera the torso was bent under.
    orientation.camera = torso.camera;

    let count = request.solutions.max(1);
    let per_limb = match request.rank_by {
        RankBy::Work => count,
        RankBy::Plausibility => count.max(PLAUSIBLE_ALTERNATIVES),
    };
    let results: Vec<LimbResult> = limbs
        .iter()
        .zip(firsts)
        .map(|(task, first)| {
            let problem = LimbProblem {
                skeleton,
                start: &start,
                chain: &task.chain,
                goals: &task.goals,
                camera: &orientation.camera,
                options: &request.solver,
            };
            let solutions = if request.method == Method::PoseChain {
                enumerate_limb_after(
                    &problem,
                    &start_frames,
                    &task.carried,
                    per_limb,
                    Some(first),
                )
            } else {
                vec![first]
            };
            let solutions = match &task.pole {
                Some(pole) => toward_pole(&problem, &start_frames, &task.carried, solutions, pole),
                None => solutions,
            };
            LimbResult {
                target: task.target,
                solutions,
                chain: task.chain.clone(),
            }
        })
        .collect();
    let mut solutions = rank(
        &start,
        &start_frames,
        skeleton,
        &results,
        count,
        request.rank_by,
    );
    if let Some(task) = &oriented.face {
        for s in &mut solutions {
            let (pose, px) = turn_head(skeleton, &s.pose, &orientation.camera, task);
            s.pose = pose;
            s.face_px = Some(px);
        }
    }
    Response {
        orientation,
        choice,
        bone_scales,
        alternatives: candidates,
        limbs: results,
        solutions,
        torso,
    }
}

/// The `count` best full-body combinations of `limbs`' solutions, posed from `start`, in
/// the order [`Response::solutions`] documents.
fn rank(
    start: &Pose,
    start_frames: &[nalgebra::Isometry3<f64>],
    skeleton: &Skeleton,
    limbs: &[LimbResult],
    count: usize,
    rank_by: RankBy,
) -> Vec<BodySolution> {
    let views: Vec<LimbView<'_>> = limbs
        .iter()
        .map(|l| LimbView {
            target: l.target,
            chain: &l.chain,
            solutions: &l.solutions,
        })
        .collect();
    let mut scorer = Scorer::new(skeleton, start, start_frames, &views);
    // Combination cost: separable per limb (work, and by plausibility its own terms), with
    // a solution that fits worse than its limb's best counting after every one that fits
    // as well. Each limb's list is sorted by it for the best-first search.
    let costs: Vec<Vec<(f64, usize)>> = limbs
        .iter()
        .enumerate()
        .map(|(l, limb)| {
            let best = limb
                .solutions
                .iter()
                .map(|s| s.outcome.error_px)
                .fold(f64::INFINITY, f64::min);
            let mut cost: Vec<(f64, usize)> = limb
                .solutions
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let terms = match rank_by {
                        RankBy::Work => 0.0,
                        RankBy::Plausibility => scorer.separable(l, k).total_j(),
                    };
                    let worse = if fits_as_well(s.outcome.error_px, best) {
                        0.0
                    } else {
                        WORSE_FIT_J
                    };
                    (s.work.work_j + terms + worse + off_pole_j(s), k)
                })
                .collect();
            cost.sort_by(|a, b| a.0.total_cmp(&b.0));
            cost
        })
        .collect();
    let sorted: Vec<Vec<f64>> = costs
        .iter()
        .map(|c| c.iter().map(|x| x.0).collect())
        .collect();
    let candidates = match rank_by {
        RankBy::Work => count,
        RankBy::Plausibility => count.max(PLAUSIBLE_COMBINATIONS),
    };
    // Scored and ordered as plain picks; only the `count` kept are composed into poses.
    // The work key carries the pole hints' side penalties.
    let mut scored: Vec<(Vec<usize>, Plausibility, f64, f64)> =
        best_combinations(&sorted, candidates)
            .into_iter()
            .map(|order| {
                let picks: Vec<usize> = order.iter().zip(&costs).map(|(&i, c)| c[i].1).collect();
                let plausibility = scorer.score(&picks);
                let (error_px, work_j) =
                    picks
                        .iter()
                        .zip(limbs)
                        .fold((0.0f64, 0.0), |(e, w), (&p, l)| {
                            let s = &l.solutions[p];
                            (e.max(s.outcome.error_px), w + s.work.work_j + off_pole_j(s))
                        });
                (picks, plausibility, error_px, work_j)
            })
            .collect();
    match rank_by {
        RankBy::Work => order_by_fit_then_work(&mut scored, |s| s.2, |s| s.3),
        RankBy::Plausibility => {
            order_by_fit_then_work(&mut scored, |s| s.2, |s| s.3 + s.1.total_j())
        }
    }
    scored.truncate(count);
    scored
        .into_iter()
        .map(|(picks, plausibility, _, _)| BodySolution {
            plausibility,
            ..compose(start, limbs, picks)
        })
        .collect()
}

/// What a limb solution off its pole's side adds to its cost ([`OFF_POLE_J`]).
fn off_pole_j(s: &LimbSolution) -> f64 {
    if s.off_pole {
        OFF_POLE_J
    } else {
        0.0
    }
}

/// The start pose in view `o`: its rest pose, with the torso bent onto the orient marks
/// when the request asks for a flexible torso.
fn torso_start(skeleton: &Skeleton, request: &Request, o: &Orientation) -> TorsoStart {
    // The orient marks, and the targets hanging from the torso alone (the head on the
    // neck), whose marks show where the spine's top points.
    let on_torso = |j: usize| {
        std::iter::successors(skeleton.joint(j).parent, |&p| skeleton.joint(p).parent)
            .all(|p| skeleton.joint(p).torso)
    };
    let marks: Vec<(usize, Vector2<f64>)> = request
        .orient
        .iter()
        .map(|m| (m.joint, m.pixel))
        .chain(
            request
                .targets
                .iter()
                .filter(|t| on_torso(t.joint))
                .map(|t| (t.joint, t.pixel)),
        )
        .collect();
    let (joints, pixels): (Vec<usize>, Vec<Vector2<f64>>) = marks.into_iter().unzip();
    start_pose(
        skeleton,
        &joints,
        &pixels,
        o.world_from_model,
        &o.camera,
        request.torso,
        request.proportions == Proportions::Drawing,
    )
}

fn compose(start: &Pose, limbs: &[LimbResult], picks: Vec<usize>) -> BodySolution {
    let mut body = BodySolution {
        limbs: Vec::new(),
        pose: start.clone(),
        work: Work::default(),
        plausibility: Plausibility::default(),
        error_px: 0.0,
        converged: true,
        iterations: 0,
        time_us: 0.0,
        face_px: None,
    };
    for (limb, &pick) in limbs.iter().zip(&picks) {
        let s = &limb.solutions[pick];
        body.pose = body
            .pose
            .with_rotations(&limb.chain.joints, &s.outcome.local_rotations);
        body.work = body.work + s.work;
        body.error_px = body.error_px.max(s.outcome.error_px);
        body.converged &= s.outcome.converged;
        body.iterations += s.outcome.iterations;
        body.time_us += s.time_us;
    }
    body.limbs = picks;
    body
}

/// A target's limb as the request poses it.
struct LimbTask {
    target: usize,
    chain: Chain,
    goals: Vec<Goal>,
    /// The limb's joints and all they carry, whose work it costs.
    carried: Vec<usize>,
    /// Where the middle joint points ([`Target::pole`]).
    pole: Option<Vector2<f64>>,
}

/// Chooses among the orientation hypotheses with the whole body (DESIGN §4.1): among
/// those that fit the torso marks about as well as the best, the one whose limbs reach
/// their marks with the least squared pixel error, then the least work, then the most
/// upright. Returns its index, why it beat the best-fitting one (`candidates[0]`) and,
/// for every candidate it scored, its start pose and, per limb, the first solve (by the
/// request's method) from that start, with its work and time: the search for alternatives
/// starts from it, and it is a baseline method's only solve.
fn choose_orientation(
    skeleton: &Skeleton,
    request: &Request,
    limbs: &[LimbTask],
    candidates: &[Orientation],
) -> (usize, ViewChoice, Vec<(usize, Started)>) {
    let best_rms = candidates[0].residual_px;
    let n = request.orient.len() as f64;
    let score = |o: &Orientation| {
        let (skeleton, _) = proportioned(skeleton, request, limbs, o);
        let (torso, firsts) = first_solves(&skeleton, request, limbs, o);
        let error2 = o.residual_px.powi(2) * n
            + firsts
                .iter()
                .map(|l| l.outcome.error_px.powi(2))
                .sum::<f64>();
        let score = Score {
            error2,
            work: firsts.iter().map(|l| l.work.work_j).sum(),
            upright: (o.world_from_model.rotation * Vector3::y()).y,
        };
        (score, (torso, firsts))
    };
    let plausible: Vec<_> = candidates
        .iter()
        .enumerate()
        .filter(|(_, o)| o.residual_px <= best_rms * 1.5 + 1.0)
        .map(|(i, o)| {
            let (key, firsts) = score(o);
            (i, key, firsts)
        })
        .collect();
    let close = |x: f64, y: f64, rel: f64, abs: f64| (x - y).abs() <= rel * x.max(y) + abs;
    // The order, and the reason that decides it.
    let compare = |a: &Score, b: &Score| {
        if !close(a.error2, b.error2, 0.01, 0.25) {
            (a.error2.total_cmp(&b.error2), ViewChoice::LimbsFitBetter)
        } else if !close(a.work, b.work, 0.01, 1e-6) {
            (a.work.total_cmp(&b.work), ViewChoice::LessWork)
        } else {
            (b.upright.total_cmp(&a.upright), ViewChoice::MoreUpright)
        }
    };
    let best = (0..plausible.len())
        .min_by(|&i, &j| compare(&plausible[i].1, &plausible[j].1).0)
        .expect("the best-fitting candidate is plausible");
    let choice = if plausible[best].0 == 0 {
        ViewChoice::FitsBest
    } else {
        compare(&plausible[best].1, &plausible[0].1).1
    };
    let index = plausible[best].0;
    let scored = plausible.into_iter().map(|(i, _, s)| (i, s)).collect();
    (index, choice, scored)
}

/// The skeleton the limbs are posed on in orientation `o`, and its bone factors
/// ([`Response::bone_scales`]): the actor itself unless the request draws its own
/// proportions.
fn proportioned<'s>(
    skeleton: &'s Skeleton,
    request: &Request,
    limbs: &[LimbTask],
    o: &Orientation,
) -> (Cow<'s, Skeleton>, Vec<f64>) {
    match request.proportions {
        Proportions::Actor => (Cow::Borrowed(skeleton), vec![1.0; skeleton.len()]),
        mode @ (Proportions::Drawing | Proportions::Stretch) => {
            // Measured from the limbs' roots where the torso's bend puts them, under the
            // camera it refines: from the unbent rest pose the scaled limbs missed the
            // demo's marks by 6 to 16 px.
            let torso = torso_start(skeleton, request, o);
            let scales = drawn_bone_scales(
                skeleton,
                limbs.iter().map(|l| (&l.chain, l.goals.as_slice())),
                &torso.pose,
                &torso.camera,
                mode == Proportions::Drawing,
            );
            (Cow::Owned(skeleton.with_bone_scales(&scales)), scales)
        }
    }
}

/// How well an orientation hypothesis lets the limbs reach their marks.
struct Score {
    /// Squared pixel error over the torso marks and the limbs' first solves.
    error2: f64,
    /// The first solves' work, joules.
    work: f64,
    /// The model's up axis along world +Y (1 is upright).
    upright: f64,
}

/// The start pose in view `o` and each limb posed once from it (by the request's method),
/// with its work and time.
fn first_solves(
    skeleton: &Skeleton,
    request: &Request,
    limbs: &[LimbTask],
    o: &Orientation,
) -> (TorsoStart, Vec<LimbSolution>) {
    let torso = torso_start(skeleton, request, o);
    let (start, camera) = (&torso.pose, torso.camera);
    let start_frames = skeleton.forward(start);
    let firsts = limbs
        .iter()
        .map(|task| {
            let clock = Instant::now();
            let limb = request.method.pose_limb(&LimbProblem {
                skeleton,
                start,
                chain: &task.chain,
                goals: &task.goals,
                camera: &camera,
                options: &request.solver,
            });
            let time_us = clock.elapsed().as_secs_f64() * 1e6;
            let work = limb_work(
                skeleton,
                start,
                &start_frames,
                &task.carried,
                &task.chain,
                &limb.local_rotations,
            );
            LimbSolution {
                outcome: limb,
                work,
                time_us,
                off_pole: false,
            }
        })
        .collect();
    (torso, firsts)
}

fn validate_camera(request: &Request) -> Result<Vector2<f64>, Error> {
    for (value, field) in request
        .image_size
        .iter()
        .zip(["image.width", "image.height"])
    {
        check_px(field, *value, true, MAX_IMAGE_SIDE_PX)?;
    }
    if let CameraModel::Perspective { focal_px } = request.camera {
        check_px("camera.focal_px", focal_px, true, MAX_CAMERA_PX)?;
    }
    let principal = request
        .principal
        .unwrap_or(Vector2::new(request.image_size[0], request.image_size[1]) / 2.0);
    for v in principal.iter() {
        check_px("camera.principal_px", *v, false, MAX_CAMERA_PX)?;
    }
    Ok(principal)
}

/// A pixel quantity: finite, positive where `positive`, and at most `max` in magnitude.
fn check_px(field: &str, value: f64, positive: bool, max: f64) -> Result<(), Error> {
    if !value.is_finite() {
        return Err(Error::NonFinite {
            field: field.into(),
            value,
        });
    }
    if positive && value <= 0.0 {
        return Err(Error::NotPositive {
            field: field.into(),
            value,
        });
    }
    if value.abs() > max {
        return Err(Error::TooLarge {
            field: field.into(),
            value,
            max,
        });
    }
    Ok(())
}

fn validate_marks(skeleton: &Skeleton, request: &Request) -> Result<(), Error> {
    let [width, height] = request.image_size;
    // `field` names the mark; it is formatted only for an error.
    let check = |field: &dyn Fn() -> String, joint: usize, pixel: &Vector2<f64>| {
        if joint >= skeleton.len() {
            return Err(Error::UnknownJoint {
                field: format!("{}.joint", field()),
                index: joint,
                count: skeleton.len(),
            });
        }
        if let Some(v) = pixel.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                field: format!("{}.xy", field()),
                value: *v,
            });
        }
        let (mx, my) = (width * MARK_MARGIN, height * MARK_MARGIN);
        if pixel.x < -mx || pixel.y < -my || pixel.x > width + mx || pixel.y > height + my {
            return Err(Error::MarkOutsideImage {
                field: format!("{}.xy", field()),
                x: pixel.x,
                y: pixel.y,
                width,
                height,
            });
        }
        Ok::<(), Error>(())
    };
    for (name, marks) in [("orient", &request.orient), ("face", &request.face)] {
        for (i, m) in marks.iter().enumerate() {
            check(&|| format!("{name}[{i}]"), m.joint, &m.pixel)?;
            if marks[..i].iter().any(|o| o.joint == m.joint) {
                return Err(Error::DuplicateJoint {
                    field: format!("{name}[{i}].joint"),
                    joint: skeleton.joint(m.joint).name.clone(),
                });
            }
        }
    }
    for (i, t) in request.targets.iter().enumerate() {
        check(&|| format!("targets[{i}]"), t.joint, &t.pixel)?;
        for (k, v) in t.via.iter().enumerate() {
            check(&|| format!("targets[{i}].via[{k}]"), v.joint, &v.pixel)?;
        }
        if let Some(pole) = &t.pole {
            check(&|| format!("targets[{i}].pole"), t.joint, pole)?;
        }
    }
    Ok(())
}

/// Every orient joint must be placed by torso joints alone (its strict ancestors).
fn check_rigid(skeleton: &Skeleton, joints: &[usize]) -> Result<(), Error> {
    for (i, &j) in joints.iter().enumerate() {
        let mut up = skeleton.joint(j).parent;
        while let Some(p) = up {
            if !skeleton.joint(p).torso {
                return Err(Error::NotRigid {
                    field: format!("orient[{i}].joint"),
                    joint: skeleton.joint(j).name.clone(),
                    moved_by: skeleton.joint(p).name.clone(),
                });
            }
            up = skeleton.joint(p).parent;
        }
    }
    Ok(())
}

/// The chain and goals of each target; via marks must lie on the target's limb and limbs
/// must not overlap.
fn limb_chains(skeleton: &Skeleton, targets: &[Target]) -> Result<Vec<LimbTask>, Error> {
    let mut out: Vec<LimbTask> = Vec::with_capacity(targets.len());
    for (i, t) in targets.iter().enumerate() {
        let field = format!("targets[{i}].joint");
        let name = |j: usize| skeleton.joint(j).name.clone();
        let chain = Chain::for_effector(skeleton, t.joint, &field)?;
        let mut goals = vec![Goal {
            joint: t.joint,
            pixel: t.pixel,
        }];
        for (k, v) in t.via.iter().enumerate() {
            let on_limb = chain
                .depth_of(v.joint)
                .is_some_and(|d| d < chain.joints.len());
            if !on_limb {
                let limb: Vec<String> = chain.joints[1..].iter().map(|&j| name(j)).collect();
                return Err(Error::BadTarget {
                    field: format!("targets[{i}].via[{k}].joint"),
                    joint: name(v.joint),
                    reason: format!(
                        "it is not an intermediate joint of the limb of {} (those are: {})",
                        name(t.joint),
                        if limb.is_empty() {
                            "none".into()
                        } else {
                            limb.join(", ")
                        }
                    ),
                });
            }
            if goals.iter().any(|g| g.joint == v.joint) {
                return Err(Error::DuplicateJoint {
                    field: format!("targets[{i}].via[{k}].joint"),
                    joint: name(v.joint),
                });
            }
            goals.push(Goal {
                joint: v.joint,
                pixel: v.pixel,
            });
        }
        let carried = skeleton.subtree(chain.joints[0]);
        for other in &out {
            if carried.iter().any(|j| other.carried.contains(j)) {
                return Err(Error::BadTarget {
                    field,
                    joint: name(t.joint),
                    reason: format!("its limb overlaps the limb of {}; mark intermediate joints as via marks instead", name(other.target)),
                });
            }
        }
        if t.pole.is_some() {
            check_pole(skeleton, i, t, &chain)?;
        }
        out.push(LimbTask {
            target: t.joint,
            chain,
            goals,
            carried,
            pole: t.pole,
        });
    }
    Ok(out)
}

/// A pole hint needs a middle joint to point, and no via mark that sets the swivel.
fn check_pole(skeleton: &Skeleton, i: usize, t: &Target, chain: &Chain) -> Result<(), Error> {
    let name = |j: usize| skeleton.joint(j).name.clone();
    let reason = if !crate::ik::has_middle(chain) {
        let limb: Vec<String> = chain.joints.iter().map(|&j| name(j)).collect();
        format!(
            "the limb of {} ({}) has no middle joint to point; a pole says where a knee or elbow points",
            name(t.joint),
            limb.join(", ")
        )
    } else if !t.via.is_empty() {
        "the via marks already set the limb's swivel; give a pole or via marks, not both".into()
    } else {
        return Ok(());
    };
    Err(Error::BadPole {
        field: format!("targets[{i}].pole"),
        reason,
    })
}
