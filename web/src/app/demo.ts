// The bundled drawing and its marks (GET /api/demo), and the page's start: the default
// actor on the drawing, unmarked.
import { isBone } from "../bones";
import type { Mark } from "../types";
import { describe, showError } from "./errors";
import { edit } from "./history";
import { decode, readAs, usePicture } from "./picture";
import { nextUnmarked } from "./selection";
import { api } from "./server";
import { state } from "./state";

async function loadDemoPicture(url: string, width: number, height: number): Promise<void> {
  const blob = await (await fetch(url)).blob();
  const dataUrl = await readAs(blob, "dataURL");
  const img = await decode(dataUrl, "texture.png");
  await usePicture({ name: "char4.png", width, height, url: dataUrl }, img, [], { view: 0, limbs: {} });
}

/** Places the demo's marks, on the demo's picture (loaded again if another is shown). */
export async function demoMarks(): Promise<void> {
  try {
    const demo = await api.demo();
    const req = demo.request;
    if (state.session.picture.width !== req.image.width || state.session.picture.height !== req.image.height) {
      await loadDemoPicture(demo.image, req.image.width, req.image.height);
    }
    const marks: Mark[] = [...req.orient, ...req.targets.flatMap((t) => [{ joint: t.joint, xy: t.xy }, ...(t.via ?? [])])].filter(
      (m) => isBone(m.joint),
    );
    edit(() => (state.session.marks = marks));
    state.selected = nextUnmarked(null);
  } catch (e) {
    showError(describe(e));
  }
}

export async function loadDefaults(): Promise<void> {
  try {
    state.actor = await api.defaultActor();
    const demo = await api.demo();
    await loadDemoPicture(demo.image, demo.request.image.width, demo.request.image.height);
  } catch (e) {
    showError(describe(e));
  }
}
