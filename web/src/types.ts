// The wire formats: request/response v1 (docs/request-v1.md) and the server's actor JSON.
// Quaternions are [x, y, z, w]; positions metres; pixels with y down.

export type Vec2 = [number, number];
export type Vec3 = [number, number, number];
export type Quat = [number, number, number, number];

export interface MarkJson {
  joint: string;
  xy: Vec2;
}

export interface TargetJson extends MarkJson {
  via: MarkJson[];
}

export interface PoseRequest {
  version: 1;
  actor: string;
  image: { width: number; height: number };
  camera: { model: "weak-perspective" | "perspective"; focal_px?: number };
  orient: MarkJson[];
  targets: TargetJson[];
  solutions: number;
}

export interface OrientationJson {
  camera: { model: string; P: number[][]; principal_px: Vec2; scale_px_per_m?: number; focal_px?: number };
  root: { rotation: Quat; translation: Vec3 };
  residual_px: number;
  residuals_px: number[];
}

export interface Scores {
  rank: number;
  work_j: number;
  net_potential_j: number;
  error_px: number;
  converged: boolean;
  iterations: number;
  time_us: number;
}

export interface JointPose {
  local_rotation: Quat;
  world_rotation: Quat;
  position: Vec3;
}

export interface SolutionJson extends Scores {
  limbs: Record<string, number>;
  joints: Record<string, JointPose>;
}

export interface LimbJson {
  target: string;
  chain: string[];
  solutions: Scores[];
}

export interface PoseResponse {
  version: 1;
  orientation: OrientationJson & { alternatives: OrientationJson[] };
  solutions: SolutionJson[];
  limbs: LimbJson[];
  /** Outside v1, with ?limb_poses=true: [limb][rank - 1][joint] = local rotation. */
  limb_poses?: Record<string, Quat>[][];
}

export interface ActorJointJson {
  name: string;
  parent: string | null;
  offset: Vec3;
  rest_position: Vec3;
  rest_rotation: Quat;
  torso: boolean;
}

export interface ActorJson {
  name: string;
  mass_kg: number;
  joints: ActorJointJson[];
  /** For each joint that can be a target: its chain (root first) and its via joints. */
  chains: Record<string, { chain: string[]; via: string[] }>;
  /** The actor's joint for each default-actor joint (the page's marks), by role. */
  marks_as: Record<string, string>;
}

export interface DemoJson {
  request: { image: { width: number; height: number }; orient: MarkJson[]; targets: TargetJson[] };
  image: string;
}
