// The comparison panel: each joint's angle to the reference, largest first, the largest
// highlighted; and where the reference is drawn (its pixels over the picture).
import { state } from "../app/state";
import { labelOf } from "../session";
import { project } from "../conventions";
import { jointDifferences, otherRig, placedOn } from "../reference";
import type { Vec3, XY } from "../types";
import { $ } from "./dom";

/** The reference on the pose shown: world positions, or null when there is none to draw. */
export function referencePositions(): Vec3[] | null {
  const { posed } = state;
  const ref = state.session.reference;
  return ref && posed && otherRig(posed.names, ref) === null ? placedOn(posed, ref) : null;
}

/** The reference's joints in picture pixels, through the pose's camera. */
export function referencePixels(): XY[] | null {
  const at = referencePositions();
  const P = state.response?.orientation.camera.P;
  return at && P ? at.map((p) => project(P, p)) : null;
}

export function renderReference(): void {
  const ref = state.session.reference;
  $("compare").hidden = ref === null;
  $("reference-source").textContent = ref ? `against ${ref.source}` : "";
  const body = $("compare-rows");
  body.replaceChildren();
  if (!ref || !state.posed) return;
  const apart = otherRig(state.posed.names, ref); // the actor changed since it was read
  if (apart) {
    $("reference-source").textContent = apart;
    return;
  }
  jointDifferences(state.posed, ref).forEach((d, k) => {
    const row = document.createElement("tr");
    row.dataset.joint = d.joint;
    if (k === 0) row.className = "largest";
    const name = document.createElement("td");
    name.textContent = labelOf(d.joint);
    name.title = d.joint;
    const angle = document.createElement("td");
    angle.textContent = d.angle_deg.toFixed(1);
    row.append(name, angle);
    body.append(row);
  });
}
