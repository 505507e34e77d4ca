// The actor posed: the default one or an uploaded rig (rigopen.ts opens one), which the
// session names by its file's name and SHA-256, with the map of its roles when they were
// assigned by hand (mapping.ts).
import type { RigRef } from "../session";
import type { ActorJson } from "../types";
import { changed } from "./autosave";
import { showError } from "./errors";
import { solve } from "./solve";
import { rigSource, state } from "./state";
import { view } from "./view";

export async function sha256Hex(bytes: ArrayBuffer): Promise<string> {
  const digest = new Uint8Array(await crypto.subtle.digest("SHA-256", bytes));
  return Array.from(digest, (b) => b.toString(16).padStart(2, "0")).join("");
}

/** Poses `actor` from now on (`rig` null: the default actor, `bytes` the rig file's), framed
 * anew in the 3D view. */
export async function useActor(actor: ActorJson, id: string, rig: RigRef | null, bytes: ArrayBuffer | null = null): Promise<void> {
  state.actor = actor;
  // The last answer names the other actor's joints: nothing of it is drawn on this one.
  state.response = null;
  state.posed = null;
  rigSource.bytes = bytes;
  state.actorId = id;
  state.session.rig = rig;
  if (state.wantedRig && rig?.sha256 === state.wantedRig.sha256) {
    state.wantedRig = null;
    showError(null);
  }
  changed();
  view.reframe();
  await solve();
  view.render();
}

export async function useDefaultActor(): Promise<void> {
  if (state.defaultActor && state.actorId !== "default") await useActor(state.defaultActor, "default", null);
}
