// The wire formats: request/response v1 (docs/request-v1.md), generated from the pydantic
// models into wire.gen.ts, and the server's actor JSON, written here by hand because it
// has no pydantic model yet. Quaternions are [x, y, z, w]; positions metres; pixels with
// y down.

import type { Mark, Quaternion, Target, Vec3 } from "./wire.gen";

export type * from "./wire.gen";

export interface ActorJointJson {
  name: string;
  parent: string | null;
  offset: Vec3;
  rest_position: Vec3;
  rest_rotation: Quaternion;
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
  /** An actor read from a glTF file: the file's node for each joint, and its axes and unit. */
  gltf?: { nodes: number[]; model_from_file: Quaternion; unit_m: number };
}

/** A rig's joints for mapping its roles by hand (POST /api/rigs/joints). */
export interface RigJoints {
  names: string[];
  parents: (number | null)[];
  /** Rest positions in the file's own axes and unit. */
  positions: Vec3[];
  /** Joint -> role, as the server's rules find them. */
  roles: Record<string, string>;
  /** The roles an actor needs that the rules do not find. */
  missing: string[];
  /** The turn from the file's axes to the actor's (+Y up), or null when the roles do not say. */
  model_from_file: Quaternion | null;
}

export interface DemoJson {
  request: { image: { width: number; height: number }; orient: Mark[]; targets: Target[] };
  image: string;
}
