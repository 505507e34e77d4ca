// Opening the user's files: a picture, a saved session or (rig.ts) a rig. A picture or a
// session replaces the one shown as an undoable edit.
import { freshChoices, parseSessionFile } from "../session";
import { describe, showError } from "./errors";
import { decode, readAs, usePicture } from "./picture";
import { expectRig, openRig } from "./rigopen";
import { state } from "./state";

export async function openPicture(file: File): Promise<void> {
  try {
    if (!file.type.startsWith("image/")) {
      throw new Error(`picture: '${file.name}' is not an image (${file.type || "unknown type"}); open a PNG, JPEG or WebP`);
    }
    const url = await readAs(file, "dataURL");
    const img = await decode(url, file.name);
    const picture = { name: file.name, width: img.naturalWidth, height: img.naturalHeight, url };
    showError(null);
    await usePicture(picture, img, [], freshChoices(state.session.choices.proportions, state.session.choices.camera), true);
  } catch (e) {
    showError(describe(e));
  }
}

export async function openSession(file: File): Promise<void> {
  try {
    const s = parseSessionFile(await readAs(file, "text"));
    const img = await decode(s.picture.url, s.picture.name);
    showError(null);
    await usePicture(s.picture, img, s.marks, s.choices, true, s.reference);
    state.unsaved = false;
    await expectRig(s.rig);
  } catch (e) {
    showError(describe(e));
  }
}

/** A dropped file, opened by its name's extension. */
export function openAny(f: File): Promise<void> {
  const name = f.name.toLowerCase();
  if (/\.(bvh|glb|gltf)$/.test(name)) return openRig(f);
  if (name.endsWith(".json")) return openSession(f);
  return openPicture(f);
}
