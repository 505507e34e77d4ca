// The actor posed: the default one or an uploaded rig, which the session names by its
// file's name and SHA-256 so that a reopened session finds it again (kept in the browser)
// or says which rig is missing.
import type { RigRef } from "../session";
import type { ActorJson } from "../types";
import { changed } from "./autosave";
import { describe, showError } from "./errors";
import { keepRig, keptRig } from "./rigfiles";
import { api } from "./server";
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

/** Uploads a rig file and poses it; its file is kept in the browser for a later reload. */
export async function openRig(file: File): Promise<void> {
  try {
    const [{ id, actor }, bytes] = await Promise.all([api.uploadActor(file, file.name), file.arrayBuffer()]);
    const sha256 = await sha256Hex(bytes);
    showError(null);
    await useActor(actor, id, { name: file.name, sha256 }, bytes);
    void keepRig(sha256, file.name, file);
  } catch (e) {
    showError(describe(e));
  }
}

export async function useDefaultActor(): Promise<void> {
  if (state.defaultActor && state.actorId !== "default") await useActor(state.defaultActor, "default", null);
}

/** After opening a session posed on `rig`: the default actor if it names none, the rig
 * itself if this browser kept its file, or else a line saying which rig to open. */
export async function expectRig(rig: RigRef | null): Promise<void> {
  state.wantedRig = null;
  if (rig === null) return useDefaultActor();
  if (state.session.rig?.sha256 === rig.sha256) return;
  const kept = await keptRig(rig.sha256);
  if (kept) await openRig(kept);
  if (state.session.rig?.sha256 === rig.sha256) return;
  state.wantedRig = rig;
  const shown = state.session.rig ? `the rig '${state.session.rig.name}'` : "the default actor";
  showError(
    `session.rig: posed on the rig '${rig.name}' (SHA-256 ${rig.sha256.slice(0, 12)}…), which is not loaded; ` +
      `open that file with Rig… (until then the marks pose ${shown})`,
  );
}
