// The page's views, each drawn from the state: what the app redraws through (app/view.ts).
import { picture, state } from "../app/state";
import type { View } from "../app/view";
import { renderBodies } from "./bodies";
import { renderControls } from "./controls";
import { renderJoints } from "./joints";
import { renderLimbs } from "./limbs";
import type { Overlay } from "./overlay";
import { renderStatus, showErrorBanner } from "./status";
import type { View3D } from "./view3d";

export class Page implements View {
  constructor(
    readonly overlay: Overlay,
    /** null where the browser has no WebGL. */
    readonly view3d: View3D | null,
  ) {}

  drawPicture(): void {
    const s = state.session;
    this.overlay.draw({
      image: picture.image,
      imageSize: [s.picture.width, s.picture.height],
      marks: s.marks,
      selected: state.selected,
      posed: state.posed,
    });
  }

  render(): void {
    this.drawPicture();
    this.view3d?.show(state.posed, state.selected);
    renderJoints();
    renderControls();
    renderStatus();
    renderLimbs();
    renderBodies();
  }

  showError(message: string | null): void {
    showErrorBanner(message);
  }

  reframe(): void {
    this.view3d?.reframe();
  }
}
