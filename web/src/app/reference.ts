// The reference pose: a second pose (a saved session, a pose file or a BVH clip's frame)
// read by the server and compared with the one shown. It changes nothing of the session:
// a bad file is one line, and what is on the page stays.
import { otherRig } from "../reference";
import { describe, showError } from "./errors";
import { api } from "./server";
import { state } from "./state";
import { view } from "./view";

export async function openReference(file: File, frame: number): Promise<void> {
  try {
    const bvh = file.name.toLowerCase().endsWith(".bvh");
    const ref = await api.reference(file, file.name, {
      actor: state.actorId,
      frame: bvh ? frame : undefined,
      rigSha256: state.session.rig?.sha256,
    });
    const names = state.actor?.joints.map((j) => j.name) ?? [];
    const apart = otherRig(names, ref);
    if (apart) throw new Error(`reference: ${apart}`);
    state.reference = ref;
    showError(null);
  } catch (e) {
    const message = describe(e);
    showError(message.startsWith("reference") ? message : `reference: ${message}`);
  }
  view.render();
}

export function clearReference(): void {
  state.reference = null;
  view.render();
}
