// The header's buttons and file inputs, the mirror button, and the picture as a drop
// target for any file the page opens.
import { flush } from "../app/autosave";
import { chooseCameraModel, chooseFocal, toggleMirror, toggleProportions } from "../app/choices";
import { demoMarks } from "../app/demo";
import { showError } from "../app/errors";
import { exportFile, exportPose, saveSession } from "../app/export";
import { history, redo, undo } from "../app/history";
import { openAny, openPicture, openSession } from "../app/open";
import { clearReference, openReference } from "../app/reference";
import { useDefaultActor } from "../app/rig";
import { openRig } from "../app/rigopen";
import { state } from "../app/state";
import { focalPx } from "../session";
import { display, marginShown, toggleBeyondFrame, toggleBodyOnPicture, toggleSkeleton } from "./display";
import { $ } from "./dom";

function onFile(input: HTMLInputElement, use: (f: File) => Promise<void>): void {
  input.onchange = () => {
    const f = input.files?.[0];
    input.value = "";
    if (f) void use(f);
  };
}

export function listenControls(): void {
  onFile($<HTMLInputElement>("picture-file"), openPicture);
  onFile($<HTMLInputElement>("rig-file"), openRig);
  onFile($<HTMLInputElement>("session-file"), openSession);
  onFile($<HTMLInputElement>("reference-file"), (f) => openReference(f, Number($<HTMLInputElement>("reference-frame").value) || 0));
  $("open-reference").onclick = () => $("reference-file").click();
  $("clear-reference").onclick = clearReference;
  $("open-picture").onclick = () => $("picture-file").click();
  $("open-rig").onclick = () => $("rig-file").click();
  $("open-session").onclick = () => $("session-file").click();
  $("save-session").onclick = saveSession;
  $("export-pose").onclick = exportPose;
  $("export-bvh").onclick = () => void exportFile("bvh");
  $("export-glb").onclick = () => void exportFile("glb");
  $("demo-marks").onclick = () => void demoMarks();
  $("default-actor").onclick = () => void useDefaultActor();
  $("toggle-panel").onclick = () => {
    const open = document.body.classList.toggle("panel-open");
    $("toggle-panel").setAttribute("aria-expanded", String(open));
  };
  // The session is autosaved, but a file is what survives the browser's storage.
  window.addEventListener("beforeunload", (e) => {
    flush();
    if (state.unsaved) {
      e.preventDefault();
      e.returnValue = ""; // older browsers ask only when it is set
    }
  });
  document.addEventListener("visibilitychange", () => document.visibilityState === "hidden" && flush());
  $("undo").onclick = undo;
  $("redo").onclick = redo;
  $("mirror").onclick = toggleMirror;
  $("proportions").onclick = toggleProportions;
  const model = $<HTMLSelectElement>("camera-model");
  model.onchange = () => chooseCameraModel(model.value === "perspective" ? "perspective" : "weak-perspective");
  const focal = $<HTMLInputElement>("focal-mm");
  focal.onchange = () => chooseFocal(Number(focal.value));
  $("body-on-picture").onclick = toggleBodyOnPicture;
  $("skeleton").onclick = toggleSkeleton;
  $("beyond-frame").onclick = toggleBeyondFrame;
  $("error-close").onclick = () => showError(null);
  $("notice-undo").onclick = undo;
  $("notice-close").onclick = () => ($("notice").hidden = true);

  const pictureBox = $("picture");
  pictureBox.addEventListener("dragover", (e) => {
    e.preventDefault();
    pictureBox.classList.add("drop");
  });
  pictureBox.addEventListener("dragleave", () => pictureBox.classList.remove("drop"));
  pictureBox.addEventListener("drop", (e) => {
    e.preventDefault();
    pictureBox.classList.remove("drop");
    const f = e.dataTransfer?.files[0];
    if (f) void openAny(f);
  });
}

/** The buttons whose use depends on the state: the mirror, the default actor, undo and redo. */
export function renderControls(): void {
  const r = state.response;
  const mirror = $<HTMLButtonElement>("mirror");
  mirror.disabled = !r || r.orientation.alternatives.length === 0;
  mirror.classList.toggle("on", state.session.choices.view === 1);
  $("proportions").classList.toggle("on", state.session.choices.proportions === "actor");
  const camera = state.session.choices.camera;
  $<HTMLSelectElement>("camera-model").value = camera.model;
  const focal = $<HTMLInputElement>("focal-mm");
  focal.disabled = camera.model !== "perspective";
  $("focal-row").hidden = focal.disabled;
  if (document.activeElement !== focal) focal.value = String(camera.focal_mm);
  $("focal-px").textContent = camera.model === "perspective" ? `(${Math.round(focalPx(camera.focal_mm, state.session.picture))} px)` : "";
  $("body-on-picture").classList.toggle("on", display.bodyOnPicture);
  $("skeleton").classList.toggle("on", display.skeleton);
  $("beyond-frame").classList.toggle("on", marginShown() > 0);
  $<HTMLButtonElement>("default-actor").disabled = state.actorId === "default";
  $<HTMLButtonElement>("undo").disabled = !history.canUndo;
  $<HTMLButtonElement>("redo").disabled = !history.canRedo;
}
