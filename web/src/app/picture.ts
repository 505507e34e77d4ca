// Reading a picture (a file, the demo's, a session's) and starting a session on it.
import type { Choices, Picture } from "../session";
import type { Mark } from "../types";
import { history } from "./history";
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

/** Replaces the session: a new picture, its marks and choices, and no undo history. */
export async function usePicture(p: Picture, img: HTMLImageElement, marks: Mark[], choices: Choices): Promise<void> {
  picture.image = img;
  state.session = { picture: p, marks, choices };
  history.clear();
  state.selected = nextUnmarked(null);
  view.reframe();
  await solve();
  view.render();
}
