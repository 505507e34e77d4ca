// The lines that say where things stand: the error banner, the view's residual, the
// status bar and the hint under the picture.
import { roleOf } from "../bones";
import { state } from "../app/state";
import { labelOf } from "../session";
import { $ } from "./dom";

export function showErrorBanner(message: string | null): void {
  $("error").hidden = message === null;
  $("error-text").textContent = message ?? "";
}

export function renderStatus(): void {
  const s = state.session;
  const r = state.response;
  const other = r?.orientation.alternatives[0];
  $("residual").textContent = r
    ? `${s.choices.view === 1 ? "Mirrored view: residual" : "Residual"} ${r.orientation.residual_px.toFixed(1)} px ` +
      `over ${r.orientation.residuals_px.length} orient marks` +
      (other ? ` (${s.choices.view === 1 ? "the chosen view" : "mirrored"}: ${other.residual_px.toFixed(1)} px)` : "")
    : (state.missing ?? "…");
  const last = state.timings.at(-1)?.total_ms;
  $("status").textContent = [
    `${s.marks.length} marks`,
    state.posed ? `work ${state.posed.work_j.toFixed(1)} J` : "",
    last !== undefined ? `re-pose ${last.toFixed(0)} ms` : "",
  ]
    .filter(Boolean)
    .join(" · ");
  $("hint").textContent = state.selected
    ? `Click the picture to place the ${labelOf(state.selected)} (${roleOf(state.selected)} mark)`
    : "Pick a joint from the list, or drag a mark";
}
