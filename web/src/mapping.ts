// A rig's joints mapped to body roles by hand, as Mixamo's markers or Cascadeur's rig slots
// do it: the roles still to assign, one selected, a joint clicked takes it, undo. The map is
// the JSON `sketchpose --roles MAP.json` reads: {"joint name": "role", ...}, and the server's
// rules (python/sketchpose/rigs/roles.py) fill in the roles it leaves out.
import type { Posed } from "./compose";
import { rotate } from "./conventions";
import type { Quaternion, Vec3 } from "./types";

/** The roles the page asks for: the torso and four whole limbs. */
export const REQUIRED_ROLES = [
  "pelvis",
  "chest",
  "head",
  ...["l", "r"].flatMap((s) => ["shoulder", "elbow", "wrist"].map((p) => `${s}_${p}`)),
  ...["l", "r"].flatMap((s) => ["hip", "knee", "ankle"].map((p) => `${s}_${p}`)),
] as const;
/** Roles the rules find from the others when they are left out. */
export const OPTIONAL_ROLES = ["neck", "l_clavicle", "r_clavicle", "l_toe", "r_toe"] as const;
export const MAP_ROLES: readonly string[] = [...REQUIRED_ROLES, ...OPTIONAL_ROLES];
/** Every role the server knows (a map may name any of them). */
export const ALL_ROLES: readonly string[] = [...MAP_ROLES, "spine"];

const PARTS: Record<string, string> = {
  clavicle: "clavicle",
  shoulder: "shoulder (upper arm)",
  elbow: "elbow",
  wrist: "wrist (hand)",
  hip: "hip (thigh)",
  knee: "knee",
  ankle: "ankle (foot)",
  toe: "toes",
};

/** "left elbow", "pelvis"; left is the character's own. */
export function roleLabel(role: string): string {
  const m = /^([lr])_(.+)$/.exec(role);
  return m ? `${m[1] === "l" ? "left" : "right"} ${PARTS[m[2]] ?? m[2]}` : role;
}

export type RoleMap = Record<string, string>;

/** The assignments of one rig's joints, with their undo. */
export class RoleMapping {
  /** Role -> joint. */
  private assigned = new Map<string, string>();
  private past: Map<string, string>[] = [];
  /** The role the next clicked joint takes. */
  selected: string | null;

  /** `joints`: the rig's joint names; `initial`: a map to start from (what the rules found,
   * or one saved earlier); its joints and roles the page does not know are dropped. */
  constructor(
    readonly joints: readonly string[],
    initial: RoleMap = {},
  ) {
    for (const [joint, role] of Object.entries(initial)) {
      if (joints.includes(joint) && MAP_ROLES.includes(role) && !this.assigned.has(role)) this.assigned.set(role, joint);
    }
    this.selected = this.toAssign[0] ?? null;
  }

  jointOf(role: string): string | undefined {
    return this.assigned.get(role);
  }

  roleOf(joint: string): string | undefined {
    for (const [role, j] of this.assigned) if (j === joint) return role;
    return undefined;
  }

  /** The required roles without a joint, in the list's order. */
  get toAssign(): string[] {
    return REQUIRED_ROLES.filter((r) => !this.assigned.has(r));
  }

  get complete(): boolean {
    return this.toAssign.length === 0;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  select(role: string): void {
    if (MAP_ROLES.includes(role)) this.selected = role;
  }

  /** The selected role goes to `joint` (which gives up any role it had); the next role to
   * assign is selected. False when no role is selected or the joint is not the rig's. */
  assign(joint: string): boolean {
    const role = this.selected;
    if (role === null || !this.joints.includes(joint)) return false;
    this.remember();
    const had = this.roleOf(joint);
    if (had !== undefined) this.assigned.delete(had);
    this.assigned.set(role, joint);
    this.selected = this.nextAfter(role);
    return true;
  }

  clear(): void {
    if (this.assigned.size === 0) return;
    this.remember();
    this.assigned.clear();
    this.selected = REQUIRED_ROLES[0];
  }

  /** Undoes the last assignment (or clearing); the role it changed is selected again. */
  undo(): boolean {
    const before = this.past.pop();
    if (!before) return false;
    const changed = MAP_ROLES.find((r) => before.get(r) !== this.assigned.get(r));
    this.assigned = before;
    this.selected = changed ?? this.selected;
    return true;
  }

  /** The map as `--roles` reads it: joint -> role, in the list's order of roles. */
  toJson(): RoleMap {
    const out: RoleMap = {};
    for (const role of MAP_ROLES) {
      const joint = this.assigned.get(role);
      if (joint !== undefined) out[joint] = role;
    }
    return out;
  }

  private remember(): void {
    this.past.push(new Map(this.assigned));
  }

  /** The first required role without a joint after `role` (wrapping), or null. */
  private nextAfter(role: string): string | null {
    const order = REQUIRED_ROLES as readonly string[];
    const start = Math.max(order.indexOf(role), -1) + 1;
    for (let k = 0; k < order.length; k++) {
      const r = order[(start + k) % order.length];
      if (!this.assigned.has(r)) return r;
    }
    return null;
  }
}

/** A role map file's text: a JSON object of joint name -> role, or an Error naming the
 * field. Whether its joints are the rig's and its roles known, the server says. */
export function parseRoleMap(text: string): RoleMap {
  let d: unknown;
  try {
    d = JSON.parse(text);
  } catch {
    throw new Error("roles: the role map is not JSON");
  }
  if (typeof d !== "object" || d === null || Array.isArray(d) || !Object.values(d).every((v) => typeof v === "string")) {
    throw new Error('roles: the role map must be a JSON object of joint name -> role, as {"Hips": "pelvis"}');
  }
  return { ...(d as RoleMap) };
}

/** A rig's rest positions, in its file's axes and unit, shown for clicking: turned by
 * `modelFromFile` (the server's turn to +Y up, left +X, facing +Z, as the actor would have
 * it) when its roles say; else +Y up (glTF's axes, and BVH's by custom; an arm span may
 * exceed the height, so the longest extent says nothing), turned about Y so that the wider
 * of X and Z lies across the view (the arms of a figure side-on to the camera), its front
 * not known. Then 1.7 tall, the root over the origin and the lowest joint on the floor. */
export function upright(positions: readonly Vec3[], root = 0, modelFromFile: Quaternion | null = null): Vec3[] {
  if (positions.length === 0) return [];
  const extent = (a: number) => Math.max(...positions.map((p) => p[a])) - Math.min(...positions.map((p) => p[a]));
  // A quarter turn about +Y, right-handed: x' = z, z' = -x.
  const turned = modelFromFile
    ? positions.map((p) => rotate(modelFromFile, p))
    : extent(2) > extent(0)
      ? positions.map((p): Vec3 => [p[2], p[1], -p[0]])
      : positions.map((p): Vec3 => [...p]);
  const ys = turned.map((p) => p[1]);
  const height = Math.max(...ys) - Math.min(...ys);
  const scale = height > 0 ? 1.7 / height : 1;
  const floor = Math.min(...ys);
  const [rx, , rz] = turned[root];
  return turned.map(([x, y, z]) => [(x - rx) * scale, (y - floor) * scale, (z - rz) * scale]);
}

/** A rig at rest as the 3D view draws a pose (nothing is posed: no pixels, no limbs). */
export function restPose(names: string[], parents: (number | null)[], positions: Vec3[]): Posed {
  return { names, parents, positions, rotations: names.map(() => [0, 0, 0, 1]), pixels: [], limbs: {}, work_j: 0, body: null };
}
