// The selected joint: the one a click on the picture marks.
import { BONE_NAMES, isBone } from "../bones";
import { boneOf } from "./actor";
import { showError } from "./errors";
import { assignJoint, mapping } from "./mapping";
import { state } from "./state";
import { view } from "./view";

export function select(joint: string | null): void {
  state.selected = joint;
  view.render();
}

/** The first joint without a mark after `after` in the list's order, wrapping round. */
export function nextUnmarked(after: string | null): string | null {
  const marked = new Set(state.session.marks.map((m) => m.joint));
  const start = after && isBone(after) ? BONE_NAMES.indexOf(after) + 1 : 0;
  for (let k = 0; k < BONE_NAMES.length; k++) {
    const name = BONE_NAMES[(start + k) % BONE_NAMES.length];
    if (!marked.has(name)) return name;
  }
  return null;
}

/** A joint clicked in the 3D view (the actor's name; the rig's while it is mapped). */
export function pickJoint(joint: string): void {
  if (mapping.step) return assignJoint(joint);
  const bone = boneOf(joint);
  if (isBone(bone)) select(bone);
  else showError(`${joint} cannot carry a mark`);
}
