// Detect marks: the server's detector (POST /api/detect) marks the picture shown. The
// marks it finds replace the page's as one undoable edit, and each keeps its confidence
// while it stays where the detector put it (a mark the user moves is the user's).
import { blobOfDataUrl, detectionOf, type DetectKind } from "../detect";
import type { Mark } from "../types";
import { describe, showError } from "./errors";
import { edit } from "./history";
import { nextUnmarked } from "./selection";
import { api } from "./server";
import { state } from "./state";
import { view } from "./view";

/** What the detector reads the picture as: what the session's camera choice says it is. */
export const detectKind = (): DetectKind => (state.session.choices.camera.model === "perspective" ? "photo" : "drawing");

/** Asks the detector for the picture's marks and places them; a failure is one line and
 * changes nothing (the 501 of a server without the photo extra names its install command). */
export async function detectMarks(kind: DetectKind = detectKind()): Promise<void> {
  const picture = state.session.picture;
  try {
    const answer = await api.detect(blobOfDataUrl(picture.url), picture.name, kind);
    // Another picture was opened while the detector ran: these marks are not its.
    if (state.session.picture !== picture) return;
    const found = detectionOf(answer, picture);
    if (found.marks.length === 0) throw new Error(`detect: no joint was found on '${picture.name}' (${kind})`);
    const replaced = state.session.marks.length;
    edit(() => {
      state.session.marks = found.marks;
      state.detected = { ...found, picture };
    });
    state.selected = nextUnmarked(null);
    showError(null);
    const n = found.marks.length;
    view.showNotice(
      `Detected ${n} mark${n === 1 ? "" : "s"} on '${picture.name}' (${kind})` +
        (replaced > 0 ? `; they replaced its ${replaced} mark${replaced === 1 ? "" : "s"}: Undo brings them back` : "") +
        (answer.notes.length > 0 ? ` · ${answer.notes.join("; ")}` : ""),
    );
  } catch (e) {
    showError(describe(e));
  }
  view.render();
}

/** The detector's confidence in `mark`, or null when the detector did not put it there. */
export function confidenceOf(mark: Mark): number | null {
  const d = state.detected;
  if (!d || d.picture !== state.session.picture) return null;
  const placed = d.marks.find((m) => m.joint === mark.joint);
  return placed && placed.xy[0] === mark.xy[0] && placed.xy[1] === mark.xy[1] ? d.confidence[mark.joint] : null;
}
