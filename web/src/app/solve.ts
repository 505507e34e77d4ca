// The solve loop: one request in flight; calls made meanwhile coalesce into one more,
// made with the marks as they are when it starts.
import { ApiError } from "../api";
import { compose, limbChoices } from "../compose";
import { CONFIG } from "../config";
import { buildRequest } from "../session";
import { marksAs, viaOf } from "./actor";
import { drag } from "./drag";
import { clearSolveError, describe, showError } from "./errors";
import { api } from "./server";
import { state } from "./state";
import { view } from "./view";

let inFlight = false;
let pending = false;

/** No solve running or waiting (the browser tests wait for it). */
export const isIdle = (): boolean => !inFlight && !pending;

/** Re-poses for the current marks; calls made while one is running coalesce into one more. */
export async function solve(): Promise<void> {
  if (inFlight) {
    pending = true;
    return;
  }
  const built = buildRequest(state.session, viaOf, state.actorId, marksAs);
  if ("missing" in built) {
    state.response = null;
    state.posed = null;
    state.missing = built.missing;
    clearSolveError();
    view.render();
    return;
  }
  inFlight = true;
  const t0 = performance.now();
  try {
    // While a mark is dragged, ask for fewer alternatives: the answer comes back sooner.
    const request = drag.joint ? { ...built.request, solutions: CONFIG.dragSolutions } : built.request;
    const response = await api.pose(request, { view: state.session.choices.view, limbPoses: true });
    const t1 = performance.now();
    state.response = response;
    state.missing = null;
    recompose();
    view.render();
    const t2 = performance.now();
    state.timings.push({ total_ms: t2 - t0, request_ms: t1 - t0, draw_ms: t2 - t1, dragging: drag.joint !== null });
    clearSolveError();
  } catch (e) {
    if (e instanceof ApiError && e.field === "view") {
      state.session.choices.view = 0; // these marks have no mirrored view
      pending = true;
    }
    showError(describe(e), true);
    view.render();
  } finally {
    inFlight = false;
    state.solves += 1;
    if (pending) {
      pending = false;
      void solve();
    }
  }
}

/** The pose shown, from the last answer and the user's limb choices. */
export function recompose(): void {
  if (!state.response || !state.actor) {
    state.posed = null;
    return;
  }
  state.posed = compose(state.actor, state.response, limbChoices(state.response, state.session.choices.limbs));
}
