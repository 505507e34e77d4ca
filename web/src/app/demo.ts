// The bundled drawing and its marks (GET /api/demo), and the page's start: the session
// autosaved last time, or the default actor on the drawing, unmarked.
import { isBone } from "../bones";
import { freshChoices } from "../session";
import type { Mark } from "../types";
import { autosaved } from "./autosave";
import { describe, showError } from "./errors";
import { edit } from "./history";
import { decode, readAs, usePicture } from "./picture";
import { expectRig } from "./rigopen";
import { nextUnmarked } from "./selection";
import { api } from "./server";
import { state } from "./state";

async function demoPicture(url: string, width: number, height: number) {
  const blob = await (await fetch(url)).blob();
  const dataUrl = await readAs(blob, "dataURL");
  const img = await decode(dataUrl, "texture.png");
  return { picture: { name: "char4.png", width, height, url: dataUrl }, img };
}

/** Places the demo's marks, on the demo's picture (loaded again, undoably, if another is
 * shown). */
export async function demoMarks(): Promise<void> {
  try {
    const demo = await api.demo();
    const req = demo.request;
    const marks: Mark[] = [...req.orient, ...req.targets.flatMap((t) => [{ joint: t.joint, xy: t.xy }, ...(t.via ?? [])])].filter(
      (m) => isBone(m.joint),
    );
    if (state.session.picture.width !== req.image.width || state.session.picture.height !== req.image.height) {
      const { picture, img } = await demoPicture(demo.image, req.image.width, req.image.height);
      await usePicture(picture, img, marks, freshChoices(state.session.choices.proportions), true);
    } else edit(() => (state.session.marks = marks));
    state.selected = nextUnmarked(null);
  } catch (e) {
    showError(describe(e));
  }
}

/** The session autosaved last time, restored; false if there is none or it fails. */
async function restoreAutosaved(): Promise<boolean> {
  const saved = autosaved();
  if (!saved) return false;
  try {
    const img = await decode(saved.picture.url, saved.picture.name);
    await usePicture(saved.picture, img, saved.marks, saved.choices, false, saved.reference);
  } catch (e) {
    showError(`autosave: the saved session was not restored: ${describe(e)}`);
    return false;
  }
  state.unsaved = saved.marks.length > 0;
  await expectRig(saved.rig);
  return true;
}

export async function loadDefaults(): Promise<void> {
  try {
    state.actor = state.defaultActor = await api.defaultActor();
    if (await restoreAutosaved()) return;
    const demo = await api.demo();
    const { picture, img } = await demoPicture(demo.image, demo.request.image.width, demo.request.image.height);
    await usePicture(picture, img, [], freshChoices(), false);
  } catch (e) {
    showError(describe(e));
  }
}
