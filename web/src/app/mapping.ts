// The mapping step: a rig whose roles the server does not all find (or one the user asks to
// map again) has its joints assigned to roles by clicking them in the 3D view; Done uploads
// the rig again with the map. Until Done succeeds the actor posed, the picture and the
// marks stay as they were. Maps are remembered in the browser by the rig's SHA-256, so the
// same file opened again is mapped at once.
import { parseRoleMap, RoleMapping, upright, type RoleMap } from "../mapping";
import type { RigJoints, Vec3 } from "../types";
import { describe, showError } from "./errors";
import { download } from "./export";
import { keepRig } from "./rigfiles";
import { useActor } from "./rig";
import { api } from "./server";
import { rigSource, state } from "./state";
import { view } from "./view";

export interface MappingStep {
  file: File;
  sha256: string;
  rig: RigJoints;
  /** The rig's rest positions stood upright for the 3D view. */
  rest: Vec3[];
  map: RoleMapping;
  /** Why the step opened (the server's line about the roles it did not find), or null. */
  why: string | null;
}

/** The step under way, or null (outside `state`: the mapping is a class, not plain data). */
export const mapping: { step: MappingStep | null } = { step: null };

const MAPS_KEY = "sketchpose.roles.";

export function rememberedMap(sha256: string): RoleMap | null {
  try {
    const text = typeof localStorage === "undefined" ? null : localStorage.getItem(MAPS_KEY + sha256);
    return text ? parseRoleMap(text) : null;
  } catch {
    return null; // a convenience only: without it the step asks again
  }
}

function rememberMap(sha256: string, map: RoleMap): void {
  try {
    localStorage.setItem(MAPS_KEY + sha256, JSON.stringify(map));
  } catch {
    // The session still carries the map.
  }
}

/** Opens the step for `file`, starting from `initial` (else the roles the rules found). */
export async function startMapping(file: File, sha256: string, why: string | null, initial: RoleMap | null = null): Promise<void> {
  try {
    const rig = await api.rigJoints(file, file.name);
    const root = Math.max(rig.parents.indexOf(null), 0);
    mapping.step = { file, sha256, rig, rest: upright(rig.positions, root, rig.model_from_file), map: new RoleMapping(rig.names, initial ?? rig.roles), why };
    view.reframe();
    view.render();
  } catch (e) {
    showError(describe(e));
  }
}

/** Maps the uploaded rig posed now again, from the map it was posed with. */
export async function mapCurrentRig(): Promise<void> {
  const rig = state.session.rig;
  if (!rig || !rigSource.bytes) return;
  await startMapping(new File([rigSource.bytes], rig.name), rig.sha256, null, rig.roles ?? null);
}

function edit(change: (m: RoleMapping) => unknown): void {
  if (!mapping.step) return;
  change(mapping.step.map);
  view.render();
}

/** A joint clicked in the 3D view takes the selected role. */
export const assignJoint = (joint: string): void => edit((m) => m.assign(joint));
export const selectRole = (role: string): void => edit((m) => m.select(role));
export const undoMapping = (): void => edit((m) => m.undo());
export const clearMapping = (): void => edit((m) => m.clear());

export function cancelMapping(): void {
  mapping.step = null;
  view.reframe();
  view.render();
}

/** Uploads the rig with `map` (the one assigned, by default) and poses it; on a refusal
 * (a joint the rig lacks, an unknown role) the line is shown and the step stays open. */
export async function finishMapping(map: RoleMap | null = null): Promise<void> {
  const step = mapping.step;
  if (!step) return;
  const roles = map ?? step.map.toJson();
  try {
    const { id, actor } = await api.uploadActor(step.file, step.file.name, roles);
    const bytes = await step.file.arrayBuffer();
    showError(null);
    rememberMap(step.sha256, roles);
    mapping.step = null;
    await useActor(actor, id, { name: step.file.name, sha256: step.sha256, roles }, bytes);
    void keepRig(step.sha256, step.file.name, step.file);
  } catch (e) {
    showError(describe(e));
  }
}

/** A map file (as `--roles` reads) used for the rig being mapped. */
export async function loadMapFile(file: File): Promise<void> {
  try {
    await finishMapping(parseRoleMap(await file.text()));
  } catch (e) {
    showError(describe(e));
  }
}

/** The map assigned so far, as a file for `sketchpose ... --actor RIG --roles FILE`. */
export function downloadMap(): void {
  const step = mapping.step;
  const map = step ? step.map.toJson() : state.session.rig?.roles;
  const name = step?.file.name ?? state.session.rig?.name ?? "rig";
  if (map) download(`${name.replace(/\.[^.]*$/, "")}.roles.json`, JSON.stringify(map, null, 1) + "\n");
}
