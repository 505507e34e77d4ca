// Reading a picture (a file, the demo's, a session's) and starting a session on it.
import type { Reference } from "../reference";
import type { Choices, Picture } from "../session";
import type { Mark } from "../types";
import { changed } from "./autosave";
import { history, snapshot } from "./history";
import { nextUnmarked } from "./selection";
import { solve } from "./solve";
import { picture, state } from "./state";
import { view } from "./view";

export function readAs(file: Blob, how: "text" | "dataURL"): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result));
    reader.onerror = () => reject(new Error("the file could not be read"));
    if (how === "text") reader.readAsText(file);
    else reader.readAsDataURL(file);
  });
}

export function decode(url: string, name: string): Promise<HTMLImageElement> {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`picture: '${name}' could not be decoded as an image`));
    img.src = url;
  });
}

/** Replaces the picture, its marks and choices (and the reference, when `reference` is
 * given: a session's). `undoable`: the user's doing, recorded so
 * that Undo brings back the picture and marks it replaced; otherwise (the page's start)
 * the undo history starts afresh. */
export async function usePicture(
  p: Picture,
  img: HTMLImageElement,
  marks: Mark[],
  choices: Choices,
  undoable: boolean,
  reference?: Reference | null,
): Promise<void> {
  const before = state.session;
  if (undoable) history.push(snapshot());
  else history.clear();
  const n = before.marks.length;
  view.showNotice(
    undoable && n > 0 && before.picture !== p
      ? `'${p.name}' replaced '${before.picture.name}' and its ${n} mark${n === 1 ? "" : "s"}: Undo brings them back`
      : null,
  );
  picture.image = img;
  state.session = { ...state.session, picture: p, marks, choices, ...(reference === undefined ? {} : { reference }) };
  if (undoable) changed();
  state.selected = nextUnmarked(null);
  view.reframe();
  await solve();
  view.render();
}
