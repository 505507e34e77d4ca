// The session: the picture, its marks, the user's choices and the reference pose compared
// with, as plain data; undo/redo; the request built from it; and the session file.
import { BONES, isBone, roleOf } from "./bones";
import { CONFIG } from "./config";
import type { Reference } from "./reference";
import type { Mark, PoseRequest, XY } from "./types";

export interface Picture {
  name: string;
  width: number;
  height: number;
  /** A data: URL, so a session file carries its picture. */
  url: string;
}

export type Proportions = "drawing" | "actor";

/** How the picture was taken: a drawing (weak perspective, the server's default) or a photo
 * (a pinhole camera) of `focal_mm`, its focal length as on a 35 mm camera (kept for a
 * drawing too, so switching back and forth keeps it). */
export interface CameraChoice {
  model: "weak-perspective" | "perspective";
  focal_mm: number;
}

export const DRAWING_CAMERA: CameraChoice = { model: "weak-perspective", focal_mm: 50 };
/** The diagonal of a 35 mm frame (36 x 24 mm), which "35 mm equivalent" focal lengths refer to. */
const FULL_FRAME_DIAGONAL_MM = Math.hypot(36, 24);
/** The focal lengths the page offers, mm (35 mm equivalent): a fisheye to a long telephoto. */
export const FOCAL_MM_RANGE = [8, 800] as const;

/** A 35 mm-equivalent focal length in the picture's pixels: the same angle of view across
 * its diagonal as across a 35 mm frame's. */
export function focalPx(focalMm: number, p: Pick<Picture, "width" | "height">): number {
  return (focalMm * Math.hypot(p.width, p.height)) / FULL_FRAME_DIAGONAL_MM;
}

export interface Choices {
  /** 0: the chosen orientation, 1: the depth-mirrored alternative. */
  view: number;
  /** Per target joint: the 1-based rank of the limb solution shown. */
  limbs: Record<string, number>;
  /** "drawing" (the server's default for a picture): limb bones scaled to the drawn lengths,
   * so a drawn figure stands as drawn, its limbs in the picture plane, one solution each;
   * "actor": the actor's own bones, whose limbs may point into depth, with alternatives. */
  proportions: Proportions;
  camera: CameraChoice;
}

/** A new picture's choices: the first solutions in the chosen view, `proportions` and the
 * camera kept. */
export function freshChoices(proportions: Proportions = "drawing", camera: CameraChoice = DRAWING_CAMERA): Choices {
  return { view: 0, limbs: {}, proportions, camera: { ...camera } };
}

/** An uploaded rig, by its file's name and SHA-256: a session names the rig it was posed
 * on, so reopening it can say when that rig is not the one loaded. */
export interface RigRef {
  name: string;
  sha256: string;
  /** The rig's joints mapped to roles by hand (the JSON `--roles` reads), if they were. */
  roles?: Record<string, string>;
}

export interface Session {
  picture: Picture;
  marks: Mark[];
  choices: Choices;
  /** null: the default actor. */
  rig: RigRef | null;
  /** The pose compared with (app/reference.ts), or null. */
  reference: Reference | null;
}

export const SESSION_FORMAT = "sketchpose-session";

/** The request for the current marks, or a reason why none can be made yet. Marks are
 * made on the default actor's joints; `marksAs` names the actor's joint for each (a rig's
 * by role; `undefined` when it has none, and that mark is left out). */
export function buildRequest(
  s: Session,
  viaOf: (target: string) => readonly string[],
  actor = "default",
  marksAs: (joint: string) => string | undefined = (j) => j,
): { request: PoseRequest } | { missing: string } {
  const marks = s.marks.flatMap((m) => {
    const joint = marksAs(m.joint);
    return joint === undefined ? [] : [{ role: roleOf(m.joint), mark: { joint, xy: m.xy } }];
  });
  const orient = marks.filter((m) => m.role === "orient").map((m) => m.mark);
  if (orient.length < CONFIG.minOrientMarks) {
    return { missing: `${orient.length} of ${CONFIG.minOrientMarks} orient marks (torso: hips, chest, neck, shoulders, hips)` };
  }
  const byJoint = new Map(marks.map((m) => [m.mark.joint, m.mark]));
  const targets = marks
    .filter((m) => m.role === "target")
    .map(({ mark: t }) => ({
      joint: t.joint,
      xy: t.xy,
      via: viaOf(t.joint).flatMap((v) => (byJoint.has(v) ? [byJoint.get(v)!] : [])),
    }));
  return {
    request: {
      version: 1,
      actor,
      image: { width: s.picture.width, height: s.picture.height },
      camera:
        s.choices.camera.model === "perspective"
          ? { model: "perspective", focal_px: focalPx(s.choices.camera.focal_mm, s.picture) }
          : { model: "weak-perspective" },
      orient,
      targets,
      solutions: CONFIG.solutions,
      proportions: s.choices.proportions,
    },
  };
}

/** Sets (adds or moves) a joint's mark; a joint has at most one. A moved mark keeps its
 * place in the list, so the request's targets (and the limbs shown) keep their order. */
export function setMark(marks: Mark[], joint: string, xy: XY): Mark[] {
  if (!marks.some((m) => m.joint === joint)) return [...marks, { joint, xy }];
  return marks.map((m) => (m.joint === joint ? { joint, xy } : m));
}

export function removeMark(marks: Mark[], joint: string): Mark[] {
  return marks.filter((m) => m.joint !== joint);
}

/** How far outside the picture a mark may lie, as a share of its width (left and right)
 * and height (above and below): the request's bound (docs/request-v1.md, MARK_MARGIN). */
export const MARK_MARGIN = 0.5;

/** Whether a point lies on the picture or within `margin` (a share of its size) around it. */
export const insideImage = ([x, y]: XY, p: Picture, margin = 0): boolean =>
  x >= -margin * p.width && y >= -margin * p.height && x <= (1 + margin) * p.width && y <= (1 + margin) * p.height;

export function clampToImage([x, y]: XY, p: Picture, margin = 0): XY {
  const [mx, my] = [margin * p.width, margin * p.height];
  return [Math.min(Math.max(x, 0 - mx), p.width + mx), Math.min(Math.max(y, 0 - my), p.height + my)];
}

/** Undo and redo over snapshots of the marks and choices. */
export class History<T> {
  private past: T[] = [];
  private future: T[] = [];

  constructor(private readonly limit = CONFIG.historyLimit) {}

  /** Records `before`, the state an edit is about to replace. */
  push(before: T): void {
    this.past.push(before);
    if (this.past.length > this.limit) this.past.shift();
    this.future = [];
  }

  undo(current: T): T | undefined {
    const previous = this.past.pop();
    if (previous !== undefined) this.future.push(current);
    return previous;
  }

  redo(current: T): T | undefined {
    const next = this.future.pop();
    if (next !== undefined) this.past.push(current);
    return next;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.future.length > 0;
  }

  clear(): void {
    this.past = [];
    this.future = [];
  }
}

export const SESSION_VERSION = 1;

export function toSessionFile(s: Session): string {
  return JSON.stringify({ format: SESSION_FORMAT, version: SESSION_VERSION, ...s }, null, 1);
}

/** Reads a session file; throws an Error naming the first bad field. */
export function parseSessionFile(text: string): Session {
  let d: any;
  try {
    d = JSON.parse(text);
  } catch {
    throw new Error("session: the file is not JSON");
  }
  if (d?.format !== SESSION_FORMAT) throw new Error("session: not a sketchpose session file");
  if (typeof d.version === "number" && d.version > SESSION_VERSION) {
    throw new Error(`session.version: ${d.version} is newer than this page reads (${SESSION_VERSION}); update sketchpose to open it`);
  }
  if (d.version !== SESSION_VERSION) throw new Error(`session.version: must be ${SESSION_VERSION}, got ${JSON.stringify(d.version)}`);
  const p = d.picture;
  if (!(p && typeof p.url === "string" && p.url.startsWith("data:image/") && p.width > 0 && p.height > 0)) {
    throw new Error("session.picture: must carry the picture as a data: URL with its width and height");
  }
  if (!Array.isArray(d.marks)) throw new Error("session.marks: must be a list");
  d.marks.forEach((m: any, i: number) => {
    if (!(typeof m?.joint === "string" && isBone(m.joint))) throw new Error(`session.marks[${i}].joint: unknown joint ${JSON.stringify(m?.joint)}`);
    const ok = Array.isArray(m.xy) && m.xy.length === 2 && m.xy.every((v: unknown) => typeof v === "number" && Number.isFinite(v));
    if (!ok) throw new Error(`session.marks[${i}].xy: must be [x, y]`);
  });
  const r = d.rig ?? null;
  if (r !== null && !(typeof r.name === "string" && typeof r.sha256 === "string" && /^[0-9a-f]{64}$/.test(r.sha256))) {
    throw new Error("session.rig: must be null or {name, sha256} with a 64-digit hex SHA-256");
  }
  const roles = r?.roles;
  if (roles !== undefined && !(roles && typeof roles === "object" && !Array.isArray(roles) && Object.values(roles).every((v) => typeof v === "string"))) {
    throw new Error("session.rig.roles: must be a JSON object of joint name -> role");
  }
  const view = d.choices?.view ?? 0;
  const limbs = d.choices?.limbs ?? {};
  return {
    picture: { name: String(p.name ?? "picture"), width: p.width, height: p.height, url: p.url },
    marks: d.marks.map((m: Mark) => ({ joint: m.joint, xy: [m.xy[0], m.xy[1]] })),
    choices: {
      view: view === 1 ? 1 : 0,
      limbs: typeof limbs === "object" ? { ...limbs } : {},
      // Sessions saved before the choice existed were posed with the actor's proportions.
      proportions: (d.choices?.proportions ?? "actor") === "drawing" ? "drawing" : "actor",
      camera: parseCamera(d.choices?.camera),
    },
    rig: r === null ? null : { name: r.name, sha256: r.sha256, ...(roles ? { roles: { ...roles } } : {}) },
    reference: parseReference(d.reference ?? null),
  };
}

/** A saved camera choice (sessions saved before it was offered were drawings). */
function parseCamera(c: any): CameraChoice {
  if (c === undefined) return { ...DRAWING_CAMERA };
  const [lo, hi] = FOCAL_MM_RANGE;
  const ok = (c?.model === "weak-perspective" || c?.model === "perspective") && typeof c.focal_mm === "number" && c.focal_mm >= lo && c.focal_mm <= hi;
  if (!ok) throw new Error(`session.choices.camera: must be {model: "weak-perspective" | "perspective", focal_mm: ${lo} to ${hi}}`);
  return { model: c.model, focal_mm: c.focal_mm };
}

const numbers = (v: unknown, n: number): boolean =>
  Array.isArray(v) && v.length === n && v.every((x) => typeof x === "number" && Number.isFinite(x));

/** A saved reference pose (sessions saved before it was kept have none). */
function parseReference(r: any): Reference | null {
  if (r === null) return null;
  const n = Array.isArray(r?.names) ? r.names.length : -1;
  const ok =
    typeof r.source === "string" &&
    n > 0 &&
    r.names.every((v: unknown) => typeof v === "string") &&
    Array.isArray(r.parents) &&
    r.parents.length === n &&
    r.parents.every((p: unknown) => p === null || (Number.isInteger(p) && (p as number) >= 0 && (p as number) < n)) &&
    Array.isArray(r.local_rotations) &&
    r.local_rotations.length === n &&
    r.local_rotations.every((q: unknown) => numbers(q, 4)) &&
    Array.isArray(r.positions) &&
    r.positions.length === n &&
    r.positions.every((p: unknown) => numbers(p, 3));
  if (!ok) throw new Error("session.reference: must be null or a pose {source, names, parents, local_rotations, positions}, one entry a joint");
  return {
    source: r.source,
    names: [...r.names],
    parents: [...r.parents],
    local_rotations: r.local_rotations.map((q: number[]) => [...q]),
    positions: r.positions.map((p: number[]) => [...p]),
  };
}

export function labelOf(joint: string): string {
  return isBone(joint) ? BONES[joint].label : joint;
}
