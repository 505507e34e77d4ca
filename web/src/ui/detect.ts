// Detect marks on the page: the button, and each detected mark's confidence
// shown over the picture (a ring as opaque as the detector is sure, dashed with the
// percentage beside it below LOW) and in the tooltip of the mark under the pointer.
import { roleOf } from "../bones";
import { CONFIG } from "../config";
import { confidenceOf, detectMarks } from "../app/detect";
import { state } from "../app/state";
import { labelOf } from "../session";
import { $ } from "./dom";
import { toCanvas, type Overlay } from "./overlay";

/** Below this a detected mark asks to be checked: its ring is dashed and its share shown. */
const LOW = 0.5;

const percent = (c: number): string => `${Math.round(c * 100)} %`;

export function listenDetect(overlay: Overlay): void {
  const button = $<HTMLButtonElement>("detect-marks");
  button.onclick = async () => {
    // One detection at a time: a second press would race the first's marks.
    button.disabled = true;
    try {
      await detectMarks();
    } finally {
      button.disabled = false;
    }
  };
  overlay.canvas.addEventListener("pointermove", (e) => {
    const r = overlay.canvas.getBoundingClientRect();
    const joint = overlay.hit(state.session.marks, [e.clientX - r.left, e.clientY - r.top]);
    const mark = joint === null ? undefined : state.session.marks.find((m) => m.joint === joint);
    const c = mark ? confidenceOf(mark) : null;
    overlay.canvas.title = c === null ? "" : `${labelOf(mark!.joint)}: detected, confidence ${percent(c)}`;
  });
}

/** Draws the detected marks' confidence over the overlay, just drawn. */
export function drawConfidence(overlay: Overlay): void {
  const ctx = overlay.canvas.getContext("2d")!;
  ctx.save();
  ctx.font = "bold 11px system-ui, sans-serif";
  ctx.lineWidth = 2;
  for (const m of state.session.marks) {
    const c = confidenceOf(m);
    if (c === null) continue;
    const [x, y] = toCanvas(overlay.fit, m.xy);
    const r = CONFIG.markRadiusPx + 4;
    ctx.strokeStyle = ctx.fillStyle = CONFIG.colors[roleOf(m.joint) ?? "orient"];
    ctx.globalAlpha = Math.max(0.35, c);
    ctx.setLineDash(c < LOW ? [3, 3] : []);
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.stroke();
    if (c < LOW) {
      // Dark on a white outline: legible on any picture.
      ctx.globalAlpha = 1;
      ctx.setLineDash([]);
      ctx.lineWidth = 3;
      ctx.strokeStyle = "#fff";
      ctx.fillStyle = "#222";
      ctx.strokeText(percent(c), x + r + 2, y - r);
      ctx.fillText(percent(c), x + r + 2, y - r);
      ctx.lineWidth = 2;
    }
  }
  ctx.restore();
}
