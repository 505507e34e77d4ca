// The state and a few coordinates for the browser tests and the console, as
// window.__sketchpose.
import { assignJoint, mapping } from "../app/mapping";
import { isIdle } from "../app/solve";
import { state } from "../app/state";
import type { XY } from "../types";
import { toCanvas } from "./overlay";
import type { Page } from "./page";
import type { ViewName } from "./view3d";

declare global {
  interface Window {
    __sketchpose: unknown;
  }
}

export function exposeForTests(page: Page): void {
  window.__sketchpose = {
    state,
    /** Page (client) coordinates of an image pixel, as a pointer event would carry them. */
    imageToClient(xy: XY): XY {
      const r = page.overlay.canvas.getBoundingClientRect();
      const [x, y] = toCanvas(page.overlay.fit, xy);
      return [r.left + x, r.top + y];
    },
    /** Page coordinates of a joint in one of the 3D views, or null when it is not shown. */
    jointInView(joint: string, view: ViewName = "front"): XY | null {
      return page.view3d?.screenOf(joint, view) ?? null;
    },
    /** The 3D view's orbiting camera position, or null without WebGL. */
    cameraPosition(): number[] | null {
      return page.view3d?.cameraPosition() ?? null;
    },
    /** The body the 3D view shows ("mannequin", "gltf") and a joint's node in the world. */
    bodyKind(): string | null {
      return page.view3d?.body.kind ?? null;
    },
    bodyJoint(joint: string): number[] | null {
      return page.view3d?.body.jointWorld(joint) ?? null;
    },
    /** The mapping step under way: its map (joint -> role), the selected role, the
     * required roles still to assign; null when none is. */
    mapping(): { map: Record<string, string>; selected: string | null; toAssign: string[]; why: string | null } | null {
      const step = mapping.step;
      return step && { map: step.map.toJson(), selected: step.map.selected, toAssign: step.map.toAssign, why: step.why };
    },
    /** Assigns the selected role to a rig joint, as a click on its sphere does. */
    assignJoint,
    get idle(): boolean {
      return isIdle();
    },
  };
}
