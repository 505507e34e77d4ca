// The user's choices among the answers: each limb's solution, a full-body solution, the
// mirrored view. None of them moves the 3D view's orbit.
import { marksAs } from "./actor";
import { FOCAL_MM_RANGE, freshChoices, type CameraChoice } from "../session";
import { edit } from "./history";
import { state } from "./state";

/** The target whose limb `joint` belongs to (itself, or the target of a via joint). */
export function limbOf(joint: string | null): string | null {
  if (!joint || !state.response) return null;
  // chain: the rotating joints, then the target; all but the first may carry marks
  const own = marksAs(joint);
  const limb = state.response.limbs.find((l) => own !== undefined && l.chain.slice(1).includes(own));
  return limb?.target ?? null;
}

export function nextSolution(target: string): void {
  const limb = state.response?.limbs.find((l) => l.target === target);
  if (!limb || !state.posed) return;
  const current = state.posed.limbs[target];
  edit(() => (state.session.choices.limbs = { ...state.posed!.limbs, [target]: (current % limb.solutions.length) + 1 }), false);
}

export function chooseBody(k: number): void {
  const s = state.response?.solutions[k];
  if (s) edit(() => (state.session.choices.limbs = { ...s.limbs }), false);
}

/** Drawn proportions or the actor's; the limbs' solutions start again from the first. */
export function toggleProportions(): void {
  edit(() => {
    const c = state.session.choices;
    state.session.choices = freshChoices(c.proportions === "drawing" ? "actor" : "drawing", c.camera);
  });
}

/** A drawing or a photo: the limbs start again from the first solutions, with the
 * proportions the server takes for that camera by default (drawn for a drawing, the
 * actor's for a photo; the button changes them after). */
export function chooseCameraModel(model: CameraChoice["model"]): void {
  const c = state.session.choices;
  if (c.camera.model === model) return;
  edit(() => (state.session.choices = freshChoices(model === "perspective" ? "actor" : "drawing", { ...c.camera, model })));
}

/** The photo's focal length (35 mm equivalent, mm), within the range offered. */
export function chooseFocal(mm: number): void {
  const [lo, hi] = FOCAL_MM_RANGE;
  const c = state.session.choices;
  if (!Number.isFinite(mm) || mm === c.camera.focal_mm) return;
  edit(() => (state.session.choices = freshChoices(c.proportions, { ...c.camera, focal_mm: Math.min(Math.max(mm, lo), hi) })));
}

/** The depth-mirrored view; each limb keeps the rank chosen (where the other view's limb
 * has that many solutions). */
export function toggleMirror(): void {
  if (!state.response || state.response.orientation.alternatives.length === 0) return;
  edit(() => {
    state.session.choices.view = 1 - state.session.choices.view;
    if (state.posed) state.session.choices.limbs = { ...state.posed.limbs };
  });
}
