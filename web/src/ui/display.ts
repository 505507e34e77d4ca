// What the page draws, apart from the session: the body over the picture (B), the skeleton
// over the body in the 3D view (K), and the room around the picture where marks may go
// beyond its frame (O). Settings of the view, not of the work, so they are neither undone
// nor saved.
import { state } from "../app/state";
import { view } from "../app/view";
import { insideImage, MARK_MARGIN } from "../session";

export const display = { bodyOnPicture: false, skeleton: true, beyondFrame: false };

/** The margin around the picture shown and open to marks (a share of its size): the
 * request's whole bound when asked for, or while a mark lies there; else none. */
export function marginShown(): number {
  const p = state.session.picture;
  return display.beyondFrame || state.session.marks.some((m) => !insideImage(m.xy, p)) ? MARK_MARGIN : 0;
}

export function toggleBeyondFrame(): void {
  display.beyondFrame = !display.beyondFrame;
  view.render();
}

export function toggleBodyOnPicture(): void {
  display.bodyOnPicture = !display.bodyOnPicture;
  view.render();
}

export function toggleSkeleton(): void {
  display.skeleton = !display.skeleton;
  view.render();
}
