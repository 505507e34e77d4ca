// The keyboard: each joint's key selects it (bones.ts); the rest are listed in the page's
// "Keyboard" box. Keys typed into an input are left to it.
import { BONES, BONE_NAMES, type BoneName } from "../bones";
import { limbOf, nextSolution, toggleMirror } from "../app/choices";
import { exportPose, saveSession } from "../app/export";
import { edit, redo, undo } from "../app/history";
import { mapping, undoMapping } from "../app/mapping";
import { select } from "../app/selection";
import { state } from "../app/state";
import { removeMark } from "../session";
import { toggleBeyondFrame, toggleBodyOnPicture, toggleSkeleton } from "./display";
import { $ } from "./dom";

const keyToBone = new Map<string, BoneName>(BONE_NAMES.map((n) => [BONES[n].key, n]));

function removeSelected(): void {
  if (state.selected) edit(() => (state.session.marks = removeMark(state.session.marks, state.selected!)));
}

export function listenKeyboard(): void {
  document.addEventListener("keydown", (e) => {
    if (["INPUT", "SELECT"].includes((e.target as HTMLElement).tagName)) return;
    const ctrl = e.ctrlKey || e.metaKey;
    const key = e.key.toLowerCase();
    const actions: Record<string, () => void> = ctrl
      ? {
          // While a rig is mapped, undo takes back its last assignment.
          z: mapping.step ? undoMapping : e.shiftKey ? redo : undo,
          y: redo,
          s: saveSession,
          e: exportPose,
          o: () => $("picture-file").click(),
        }
      : {
          delete: removeSelected,
          backspace: removeSelected,
          m: toggleMirror,
          b: toggleBodyOnPicture,
          o: toggleBeyondFrame,
          k: toggleSkeleton,
          ".": () => {
            const t = limbOf(state.selected) ?? state.response?.limbs[0]?.target;
            if (t) nextSolution(t);
          },
          escape: () => select(null),
        };
    const action = actions[key] ?? (!ctrl && keyToBone.has(key) ? () => select(keyToBone.get(key)!) : undefined);
    if (action) {
      e.preventDefault();
      action();
    }
  });
}
