// The pointer on the picture: a click marks the selected joint, a drag moves a mark. While
// a mark moves only the picture is redrawn; the rest follows each re-solve. A click beside
// the picture places nothing (a mark dragged past its edge stops at the edge), unless the
// margin around it is shown (O, or a mark there): then up to the margin's edge.
import { changed } from "../app/autosave";
import { drag } from "../app/drag";
import { edit, history, snapshot } from "../app/history";
import { nextUnmarked } from "../app/selection";
import { solve } from "../app/solve";
import { state } from "../app/state";
import { clampToImage, insideImage, setMark } from "../session";
import type { XY } from "../types";
import { marginShown } from "./display";
import { toImage } from "./overlay";
import type { Page } from "./page";

export function listenPointer(page: Page): void {
  const canvas = page.overlay.canvas;
  const canvasPoint = (e: PointerEvent): XY => {
    const r = canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  };
  const imagePoint = (e: PointerEvent): XY =>
    clampToImage(toImage(page.overlay.fit, canvasPoint(e)), state.session.picture, marginShown());

  canvas.addEventListener("pointerdown", (e) => {
    if (e.button !== 0) return;
    const hit = page.overlay.hit(state.session.marks, canvasPoint(e));
    const xy = toImage(page.overlay.fit, canvasPoint(e));
    if (hit) {
      drag.start = snapshot(); // recorded for undo only if the mark moves
      state.selected = hit;
      drag.joint = hit;
    } else if (state.selected && insideImage(xy, state.session.picture, marginShown())) {
      const joint = state.selected;
      drag.advanceAfter = state.session.marks.some((m) => m.joint === joint) ? null : joint;
      edit(() => (state.session.marks = setMark(state.session.marks, joint, xy)));
      drag.joint = joint;
    } else return;
    canvas.setPointerCapture(e.pointerId);
    page.render();
  });

  canvas.addEventListener("pointermove", (e) => {
    if (!drag.joint) return;
    if (drag.start) history.push(drag.start);
    drag.start = null;
    drag.moved = true;
    state.session.marks = setMark(state.session.marks, drag.joint, imagePoint(e));
    changed();
    page.drawPicture(); // the rest follows the re-solve
    void solve();
  });

  const endDrag = (): void => {
    if (!drag.joint) return;
    // After placing a joint's first mark, move on to the next joint without one.
    if (drag.advanceAfter === drag.joint) state.selected = nextUnmarked(drag.joint);
    const moved = drag.moved;
    drag.joint = null;
    drag.advanceAfter = null;
    drag.start = null;
    drag.moved = false;
    page.render();
    if (moved) void solve(); // all the alternatives again, now that the mark rests
  };
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
}
