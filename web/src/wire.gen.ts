// Generated from wire.schema.json (the pydantic models in python/sketchpose/request.py and
// response.py) by json-schema-to-typescript; do not edit: `make types` regenerates it.

/**
 * Every message on the wire: a request (v1) or its response (v1).
 */
export type Wire = PoseRequest | PoseResponse;
/**
 * @minItems 2
 * @maxItems 2
 */
export type XY = [number, number];
/**
 * @minItems 4
 * @maxItems 4
 */
export type Quaternion = [number, number, number, number];
/**
 * @minItems 3
 * @maxItems 3
 */
export type Vec3 = [number, number, number];

/**
 * A request to orient and pose an actor to match a picture (version 1).
 *
 * Fields: ``version`` (must be 1), ``actor`` (``"default"`` or the path of a ``.bvh``,
 * ``.glb`` or ``.gltf`` rig; the CLI reads it relative to the request file), ``image``
 * (:class:`Image`), ``camera`` (:class:`Camera`), ``orient`` (at least five :class:`Mark`
 * on rigid torso joints, distinct), ``targets`` (:class:`Target` list, distinct joints,
 * each with optional via marks or a pole hint), ``solutions`` (1..32, how many
 * alternatives to return), ``method`` (``"posechain"``, or a baseline of ``METHODS``, see
 * ``docs/methods.md``) and ``proportions`` (``"actor"``: the actor's bone lengths;
 * ``"drawing"``: limb bones rescaled to the drawn lengths; ``"stretch"``: limb bones only
 * lengthened, up to 1.4x, to reach marks beyond the actor's reach; unset: ``"drawing"`` under a
 * weak-perspective camera, ``"actor"`` under a perspective one, see
 * :meth:`proportions_used`) and ``rank_by`` (``"plausibility"``, the default: work plus
 * balance, self-intersection and joint comfort; or ``"work"``, the paper's ranking) and
 * ``torso`` (``"flexible"``, the default: the spine and clavicles bend onto the torso
 * marks within their limits, in the picture plane with drawn proportions; ``"rigid"``: the
 * rest-pose torso, the paper's) and ``face`` (:class:`Mark` list, distinct: the nose,
 * eyes and ears, ``Nose``, ``LeftEye``, ``RightEye``, ``LeftEar``, ``RightEar``, which
 * the head turns to face after the limbs are posed; an actor with a head role gets the
 * sites when it lacks them, ``docs/algorithms.md``, "Face marks").
 * Every mark, pole hints included, must lie inside the image or within ``MARK_MARGIN``
 * (half the image's width and height) outside it.
 * Instances are immutable; use ``model_copy(update=...)`` to derive a variant.
 */
export interface PoseRequest {
  version: 1;
  actor?: string;
  image: Image;
  camera?: RequestCamera;
  orient: Mark[];
  targets?: Target[];
  solutions?: number;
  method?: "posechain" | "jacobian" | "closest-point" | "closest-point-jacobian" | "ccd" | "fabrik";
  proportions?: "actor" | "drawing" | "stretch";
  rank_by?: "plausibility" | "work";
  torso?: "flexible" | "rigid";
  face?: Mark[];
}
/**
 * The picture the marks were made on.
 *
 * ``width`` and ``height`` (pixels, integers from 1 to ``MAX_IMAGE_SIDE_PX``, a million)
 * define the mark coordinate frame: the origin is the top-left corner, x grows to the
 * right and y downwards, and a mark must lie in ``[0, width] x [0, height]``. ``path``
 * optionally names the picture file (relative paths are relative to the request file);
 * it is only used for overlays.
 */
export interface Image {
  width: number;
  height: number;
  path?: string;
}
/**
 * How the picture was taken.
 *
 * ``"weak-perspective"`` (the default; for sketches): ``u = cx + s*X``,
 * ``v = cy - s*Y`` with one unknown scale ``s``. ``"perspective"`` (photographs): a
 * pinhole camera at the world origin looking along -Z with image-up = world +Y,
 * ``u = cx + f*X/(-Z)``, ``v = cy - f*Y/(-Z)``, where ``focal_px`` (``f``, pixels) is
 * required. ``principal_px`` (``[cx, cy]``, pixels) defaults to the image centre.
 */
export interface RequestCamera {
  model?: "weak-perspective" | "perspective";
  focal_px?: number;
  principal_px?: XY;
}
/**
 * One click: the pixel ``xy`` (``[x, y]``, image pixels) where ``joint`` (a joint
 * name of the actor, e.g. ``"LeftArm"``) appears in the picture.
 */
export interface Mark {
  joint: string;
  xy: XY;
}
/**
 * A limb target: the end effector ``joint`` should project onto ``xy``.
 *
 * ``via`` lists optional intermediate marks on the same limb (an elbow for a hand, a
 * knee for a foot), ordered from the chain root outwards; the upper part of the chain
 * is posed onto them first. ``pole`` (:class:`Pole`) optionally says where the limb's
 * middle joint points instead; a limb takes a pole or via marks, not both.
 */
export interface Target {
  joint: string;
  xy: XY;
  via?: Mark[];
  pole?: Pole;
}
/**
 * A pole hint: the pixel ``xy`` (``[x, y]``) of where a limb's middle joint (the
 * elbow of an arm, the knee of a leg) points. It sets the limb's swivel about the line
 * from its root to its end effector, as a soft goal: the middle joint comes as near the
 * mark as the limits allow, and no mark moves (``docs/algorithms.md``).
 */
export interface Pole {
  xy: XY;
}
/**
 * The answer to a request (version 1). ``limb_poses`` is outside v1: the server adds
 * it when asked (``?limb_poses=true``), so a page can combine limb choices that no
 * full-body solution holds.
 */
export interface PoseResponse {
  version: 1;
  rank_by: "plausibility" | "work";
  orientation: ChosenOrientation;
  proportions: Proportions;
  /**
   * @minItems 1
   */
  solutions: [Solution, ...Solution[]];
  limbs: Limb[];
  torso?: TorsoStart;
  limb_poses?: {
    [k: string]: Quaternion;
  }[][];
}
/**
 * The orientation posed, with the others these marks allow (the depth mirror first),
 * and why it was chosen (``chosen_because``), which matters where an alternative's
 * ``residual_px`` is smaller.
 */
export interface ChosenOrientation {
  camera: ResponseCamera;
  root: Root;
  residual_px: number;
  /**
   * @minItems 1
   */
  residuals_px: [number, ...number[]];
  alternatives: Orientation[];
  chosen_because: "fits-best" | "limbs-fit-better" | "less-work" | "more-upright" | "requested";
}
/**
 * The recovered camera: ``pixel ~ P [X, Y, Z, 1]``. A weak-perspective camera has
 * ``scale_px_per_m``, a perspective one ``focal_px``.
 */
export interface ResponseCamera {
  model: "weak-perspective" | "perspective";
  /**
   * @minItems 3
   * @maxItems 3
   */
  P: [[number, number, number, number], [number, number, number, number], [number, number, number, number]];
  /**
   * @minItems 2
   * @maxItems 2
   */
  principal_px: [number, number];
  focal_px?: number;
  scale_px_per_m?: number;
}
/**
 * The root map ``W' = R W + t`` that places the rest pose (model frame) in the world.
 */
export interface Root {
  rotation: Quaternion;
  translation: Vec3;
}
/**
 * A view of the torso marks: its camera, root map and reprojection residuals (px).
 */
export interface Orientation {
  camera: ResponseCamera;
  root: Root;
  residual_px: number;
  /**
   * @minItems 1
   */
  residuals_px: [number, ...number[]];
}
/**
 * Whose bone lengths the pose has: ``"actor"`` (kept exactly), ``"drawing"`` or
 * ``"stretch"`` (only lengthened), with ``bone_scales`` naming each joint whose bone (from
 * its parent) was scaled, by what factor (0.6 to 1.4, at least 1 when stretched); the
 * joint positions are of the scaled bones.
 */
export interface Proportions {
  mode: "actor" | "drawing" | "stretch";
  bone_scales: {
    [k: string]: number;
  };
}
/**
 * A full-body pose: why it ranks where it does, each target's limb solution (its
 * rank) and every joint.
 */
export interface Solution {
  rank: number;
  work_j: number;
  net_potential_j: number;
  error_px: number;
  converged: boolean;
  iterations: number;
  time_us: number;
  plausibility: Plausibility;
  limbs: {
    [k: string]: number;
  };
  joints: {
    [k: string]: JointPose;
  };
  face_px?: number;
}
/**
 * Why a full-body pose ranks where it does (``docs/algorithms.md``, "Plausibility"),
 * joules: the centre of mass outside the feet's support (``balance_j``), segments
 * overlapping (``intersection_j``), joints away from their neutral (``comfort_j``) and
 * limbs held as people seldom hold them (``prior_j``, the learned pose prior; 0 for an
 * actor without one), each in the units of work; ``score_j`` is their sum with ``work_j``, the key that
 * ranks the solutions when the request ranks by plausibility.
 */
export interface Plausibility {
  balance_j: number;
  intersection_j: number;
  comfort_j: number;
  prior_j?: number;
  score_j: number;
}
/**
 * A joint of a full-body pose: rotation relative to its parent (the root's: the
 * world), world rotation and world position.
 */
export interface JointPose {
  local_rotation: Quaternion;
  world_rotation: Quaternion;
  position: Vec3;
}
/**
 * A target's limb: ``chain`` runs from its first rotating joint down to ``target``.
 */
export interface Limb {
  target: string;
  /**
   * @minItems 1
   */
  chain: [string, ...string[]];
  /**
   * @minItems 1
   */
  solutions: [LimbSolution, ...LimbSolution[]];
}
/**
 * One configuration of one limb.
 */
export interface LimbSolution {
  rank: number;
  work_j: number;
  net_potential_j: number;
  error_px: number;
  converged: boolean;
  iterations: number;
  time_us: number;
}
/**
 * How the torso was posed before the limbs: ``mode`` (``"flexible"``: the spine and
 * clavicles bent onto the torso marks; ``"rigid"``: at rest, as asked or because the
 * rig has nothing to bend, said in ``note``) and the torso marks' RMS reprojection
 * distance in that start pose (px).
 */
export interface TorsoStart {
  mode: "flexible" | "rigid";
  residual_px: number;
  note?: string;
}
