// What the page draws, apart from the session: the body over the picture (B) and the
// skeleton over the body in the 3D view (K). Settings of the view, not of the work, so they
// are neither undone nor saved.
import { view } from "../app/view";

export const display = { bodyOnPicture: false, skeleton: true };

export function toggleBodyOnPicture(): void {
  display.bodyOnPicture = !display.bodyOnPicture;
  view.render();
}

export function toggleSkeleton(): void {
  display.skeleton = !display.skeleton;
  view.render();
}
