// The reference pose: a second pose (a saved session, a pose file or a BVH clip's frame)
// read by the server and compared with the one shown, kept in the session (autosaved and
// saved with it); opening or clearing one is undoable. A bad file is one line, and what is
// on the page stays.
import { otherRig } from "../reference";
import { changed } from "./autosave";
import { describe, showError } from "./errors";
import { history, snapshot } from "./history";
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
    history.push(snapshot());
    state.session.reference = ref;
    changed();
    showError(null);
  } catch (e) {
    const message = describe(e);
    showError(message.startsWith("reference") ? message : `reference: ${message}`);
  }
  view.render();
}

export function clearReference(): void {
  if (!state.session.reference) return;
  history.push(snapshot());
  state.session.reference = null;
  changed();
  view.render();
}
