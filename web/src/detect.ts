// The answer of POST /api/detect (Marks.document in python/sketchpose/detect/marks.py) read
// into the page's marks, each with the detector's confidence.
import { isBone } from "./bones";
import type { Picture } from "./session";
import type { Mark, Target } from "./types";

/** What the page asks the detector to read the picture as (the server's DETECT_KINDS). */
export type DetectKind = "drawing" | "photo" | "auto";

export interface DetectAnswer {
  request: { image: { width: number; height: number }; orient: Mark[]; targets: Target[]; face?: Mark[] };
  /** Per marked joint (and face site): 0..1. */
  confidence: Record<string, number>;
  person: number;
  people: number;
  face_sites: boolean;
  notes: string[];
}

/** The marks the page places, and each one's confidence by joint. */
export interface Detection {
  marks: Mark[];
  confidence: Record<string, number>;
}

/** The answer's marks on `picture`. The page's marks are the default actor's joints: face
 * sites (and any other name) have no place in its list and are left out. Throws when the
 * server read the picture at another size (an EXIF rotation the browser applied, say): its
 * pixels would not be the page's. */
export function detectionOf(answer: DetectAnswer, picture: Picture): Detection {
  const { width, height } = answer.request.image;
  if (width !== picture.width || height !== picture.height) {
    throw new Error(
      `detect: the server read '${picture.name}' as ${width} x ${height} pixels, the page shows ${picture.width} x ${picture.height}; no marks were placed`,
    );
  }
  const found = [...answer.request.orient, ...answer.request.targets.flatMap((t) => [{ joint: t.joint, xy: t.xy }, ...(t.via ?? [])])];
  const marks = found.filter((m) => isBone(m.joint)).map((m) => ({ joint: m.joint, xy: [m.xy[0], m.xy[1]] as [number, number] }));
  const confidence = Object.fromEntries(marks.map((m) => [m.joint, answer.confidence[m.joint] ?? 0]));
  return { marks, confidence };
}

/** The bytes of a data: URL (the session's picture), for an upload: the page's
 * Content-Security-Policy does not let it fetch a data: URL. */
export function blobOfDataUrl(url: string): Blob {
  const m = /^data:([^;,]*)(?:;[^;,]*)*;base64,(.*)$/s.exec(url);
  if (!m) throw new Error("picture: not a base64 data: URL (the page reads pictures as one)");
  return new Blob([Uint8Array.from(atob(m[2]), (c) => c.charCodeAt(0))], { type: m[1] });
}
