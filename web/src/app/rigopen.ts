// Opening a rig file: uploaded with the map of its roles when one is known (the session's,
// or one remembered for the same file); a rig whose roles the server does not all find
// opens the mapping step instead, and the actor posed stays until it is done.
import { ApiError } from "../api";
import type { RoleMap } from "../mapping";
import type { RigRef } from "../session";
import { describe, showError } from "./errors";
import { rememberedMap, startMapping } from "./mapping";
import { keepRig, keptRig } from "./rigfiles";
import { sha256Hex, useActor, useDefaultActor } from "./rig";
import { api } from "./server";
import { state } from "./state";

/** Uploads a rig file and poses it; its file is kept in the browser for a later reload. */
export async function openRig(file: File, roles: RoleMap | null = null): Promise<void> {
  try {
    const bytes = await file.arrayBuffer();
    const sha256 = await sha256Hex(bytes);
    const map = roles ?? rememberedMap(sha256);
    let upload;
    try {
      upload = await api.uploadActor(file, file.name, map);
    } catch (e) {
      // The roles: not all found, or a map that does not fit this rig. Map them by hand.
      if (e instanceof ApiError && e.field === "roles") {
        showError(map ? describe(e) : null);
        await startMapping(file, sha256, e.message, map);
        return;
      }
      throw e;
    }
    showError(null);
    await useActor(upload.actor, upload.id, { name: file.name, sha256, ...(map ? { roles: map } : {}) }, bytes);
    void keepRig(sha256, file.name, file);
  } catch (e) {
    showError(describe(e));
  }
}

/** After opening a session posed on `rig`: the default actor if it names none, the rig
 * itself (with its map) if this browser kept its file, or else a line saying which rig to
 * open. */
export async function expectRig(rig: RigRef | null): Promise<void> {
  state.wantedRig = null;
  if (rig === null) return useDefaultActor();
  if (state.session.rig?.sha256 === rig.sha256) return;
  const kept = await keptRig(rig.sha256);
  if (kept) await openRig(kept, rig.roles ?? null);
  if (state.session.rig?.sha256 === rig.sha256) return;
  state.wantedRig = rig;
  const shown = state.session.rig ? `the rig '${state.session.rig.name}'` : "the default actor";
  showError(
    `session.rig: posed on the rig '${rig.name}' (SHA-256 ${rig.sha256.slice(0, 12)}…), which is not loaded; ` +
      `open that file with Rig… (until then the marks pose ${shown})`,
  );
}
