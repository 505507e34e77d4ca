// The project's conventions (docs/conventions.md) on the client: quaternions [x, y, z, w],
// `a * b` applies b first; pixel = P [X, Y, Z, 1] with the origin top-left and y down.
import type { Quaternion, XY, Vec3 } from "./types";

export const IDENTITY: Quaternion = [0, 0, 0, 1];

export function fromAxisAngle(axis: Vec3, angle: number): Quaternion {
  const n = Math.hypot(...axis);
  const s = Math.sin(angle / 2) / n;
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(angle / 2)];
}

export function multiply(a: Quaternion, b: Quaternion): Quaternion {
  const [ax, ay, az, aw] = a;
  const [bx, by, bz, bw] = b;
  return [
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
    aw * bw - ax * bx - ay * by - az * bz,
  ];
}

/** The inverse of a unit quaternion. */
export function conjugate(q: Quaternion): Quaternion {
  return [-q[0], -q[1], -q[2], q[3]];
}

export function rotate(q: Quaternion, v: Vec3): Vec3 {
  // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z)
  const [x, y, z, w] = q;
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [
    v[0] + w * tx + (y * tz - z * ty),
    v[1] + w * ty + (z * tx - x * tz),
    v[2] + w * tz + (x * ty - y * tx),
  ];
}

/** The pixel of a world point: [u w, v w, w] = P [X, Y, Z, 1]. */
export function project(P: number[][], p: Vec3): XY {
  const h = P.map((row) => row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + row[3]);
  return [h[0] / h[2], h[1] / h[2]];
}

/** A weak-perspective pixel's ray: origin on Z = 0, direction -Z (conventions.md). */
export function weakRay(scale: number, principal: XY, pixel: XY): { origin: Vec3; direction: Vec3 } {
  return {
    origin: [(pixel[0] - principal[0]) / scale, (principal[1] - pixel[1]) / scale, 0],
    direction: [0, 0, -1],
  };
}

export interface Frames {
  positions: Vec3[];
  rotations: Quaternion[];
}

/**
 * Forward kinematics: world_from_joint[j] = world_from_joint[parent] * T(offset_j) * R(local_j),
 * with world_from_model = (rootRotation, rootTranslation) as the root's parent frame.
 * Parents come before children.
 */
export function forward(
  offsets: Vec3[],
  parents: (number | null)[],
  locals: Quaternion[],
  rootRotation: Quaternion = IDENTITY,
  rootTranslation: Vec3 = [0, 0, 0],
): Frames {
  const positions: Vec3[] = [];
  const rotations: Quaternion[] = [];
  parents.forEach((parent, j) => {
    const [pr, pt] = parent === null ? [rootRotation, rootTranslation] : [rotations[parent], positions[parent]];
    const o = rotate(pr, offsets[j]);
    positions.push([pt[0] + o[0], pt[1] + o[1], pt[2] + o[2]]);
    rotations.push(multiply(pr, locals[j]));
  });
  return { positions, rotations };
}
