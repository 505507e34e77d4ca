// Saving the session and exporting the pose shown, as downloads.
import type { ExportFormat } from "../api";
import { poseJson } from "../compose";
import { toSessionFile } from "../session";
import { describe, showError } from "./errors";
import { api } from "./server";
import { state } from "./state";

export function download(name: string, content: string | Blob): void {
  const blob = typeof content === "string" ? new Blob([content], { type: "application/json" }) : content;
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export function saveSession(): void {
  const base = state.session.picture.name.replace(/\.[^.]*$/, "") || "session";
  download(`${base}.sketchpose.json`, toSessionFile(state.session));
  state.unsaved = false;
}

function shownPose(): object | undefined {
  if (!state.response || !state.posed) {
    showError(`export: nothing is posed yet (${state.missing ?? "waiting for the server"})`);
    return undefined;
  }
  return poseJson(state.actorId, state.response, state.posed);
}

export function exportPose(): void {
  const pose = shownPose();
  if (pose) download("pose.json", JSON.stringify(pose, null, 1));
}

/** The pose shown, limb choices included, as a file the actor's tools read (the server
 * writes it in the rig's own hierarchy and units). */
export async function exportFile(format: ExportFormat): Promise<void> {
  const pose = shownPose();
  if (!pose) return;
  try {
    download(`pose.${format}`, await api.exportPose(pose, format));
  } catch (e) {
    showError(describe(e));
  }
}
