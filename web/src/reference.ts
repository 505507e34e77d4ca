// A second pose to compare with the one shown (POST /api/reference): the angle of each
// joint's rotation between the two, largest first, and the reference placed on the pose.
import type { Posed } from "./compose";
import { conjugate, multiply } from "./conventions";
import type { Quaternion, Vec3 } from "./types";

export interface Reference {
  /** The file it came from ("clip.bvh:12" for a clip's frame). */
  source: string;
  names: string[];
  parents: (number | null)[];
  /** Relative to the parent; the root's in the world (as a pose file has it). */
  local_rotations: Quaternion[];
  positions: Vec3[];
}

export interface JointDifference {
  joint: string;
  /** The angle of the rotation between the joint's two local rotations, 0 to 180. */
  angle_deg: number;
}

/** 2 acos(|<a, b>|) in degrees, as 2 atan2(|v|, |w|) of a* b, which stays precise near 0. */
export function rotationAngleDeg(a: Quaternion, b: Quaternion): number {
  const n = (q: Quaternion) => Math.hypot(...q);
  const r = multiply(conjugate(a), b);
  const s = n(a) * n(b);
  return (2 * Math.atan2(Math.hypot(r[0], r[1], r[2]) / s, Math.abs(r[3]) / s) * 180) / Math.PI;
}

/** The pose's joints the reference lacks, and the reference's that the pose lacks. */
export function jointsApart(names: readonly string[], ref: Reference): { missing: string[]; extra: string[] } {
  const mine = new Set(names);
  const theirs = new Set(ref.names);
  return { missing: names.filter((n) => !theirs.has(n)), extra: ref.names.filter((n) => !mine.has(n)) };
}

/** Why the reference cannot be compared with a pose of these joints, or null when it can. */
export function otherRig(names: readonly string[], ref: Reference): string | null {
  const { missing, extra } = jointsApart(names, ref);
  if (!missing.length && !extra.length) return null;
  const list = (l: string[]) => l.slice(0, 6).join(", ") + (l.length > 6 ? ` and ${l.length - 6} more` : "");
  const parts = [missing.length ? `lacks ${list(missing)}` : "", extra.length ? `has ${list(extra)}, which the actor lacks` : ""];
  return `${ref.source}: a pose of another rig: it ${parts.filter(Boolean).join("; it ")}`;
}

function localRotations(posed: Posed): Quaternion[] {
  return posed.rotations.map((q, i) => {
    const p = posed.parents[i];
    return p === null ? q : multiply(conjugate(posed.rotations[p]), q);
  });
}

/** Each joint of the pose against the reference, the largest angle first (then by name). */
export function jointDifferences(posed: Posed, ref: Reference): JointDifference[] {
  const at = new Map(ref.names.map((n, i) => [n, i]));
  const local = localRotations(posed);
  return posed.names
    .flatMap((joint, i) => {
      const j = at.get(joint);
      return j === undefined ? [] : [{ joint, angle_deg: rotationAngleDeg(local[i], ref.local_rotations[j]) }];
    })
    .sort((a, b) => b.angle_deg - a.angle_deg || (a.joint < b.joint ? -1 : a.joint > b.joint ? 1 : 0));
}

/** The reference's positions in the pose's joint order, its root moved onto the pose's:
 * drawn over the pose wherever each stood in its own world. */
export function placedOn(posed: Posed, ref: Reference): Vec3[] {
  const at = new Map(ref.names.map((n, i) => [n, i]));
  const r0 = ref.positions[0];
  const p0 = posed.positions[0];
  return posed.names.map((n) => {
    const p = ref.positions[at.get(n) ?? 0];
    return [p[0] - r0[0] + p0[0], p[1] - r0[1] + p0[1], p[2] - r0[2] + p0[2]];
  });
}
