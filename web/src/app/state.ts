// The page's state: the session (plain data), the actor and the last answer. The browser
// tests and the console read it as window.__sketchpose.state.
import { BONE_NAMES } from "../bones";
import type { Posed } from "../compose";
import type { Detection } from "../detect";
import type { Reference } from "../reference";
import { freshChoices, type Choices, type Picture, type RigRef, type Session } from "../session";
import type { ActorJson, Mark, PoseResponse } from "../types";

export interface State {
  session: Session;
  actor: ActorJson | null;
  actorId: string;
  /** The default actor, kept to return to after an upload. */
  defaultActor: ActorJson | null;
  /** The rig an opened session was posed on, while it is not the one loaded. */
  wantedRig: RigRef | null;
  /** Edits since the session was last opened or saved to a file. */
  unsaved: boolean;
  selected: string | null;
  response: PoseResponse | null;
  posed: Posed | null;
  missing: string | null;
  error: string | null;
  /** The marks *Detect marks* placed last, on `picture`, with their confidences (app/detect.ts). */
  detected: (Detection & { picture: Picture }) | null;
  /** Completed solves; for each success, the time from sending it to the redrawn views (ms),
   * split into the API round trip and the compose + redraw of both views. */
  solves: number;
  timings: { total_ms: number; request_ms: number; draw_ms: number; dragging: boolean }[];
}

/** What undo and redo restore: the picture (shared, never copied: it may be large), its
 * decoded image, copies of the marks and choices, and the reference (never changed in
 * place, so shared). */
export type Snapshot = { picture: Picture; image: HTMLImageElement | null; marks: Mark[]; choices: Choices; reference: Reference | null };

export const state: State = {
  session: { picture: { name: "", width: 1, height: 1, url: "" }, marks: [], choices: freshChoices(), rig: null, reference: null },
  actor: null,
  actorId: "default",
  defaultActor: null,
  wantedRig: null,
  unsaved: false,
  selected: BONE_NAMES[0],
  response: null,
  posed: null,
  missing: null,
  error: null,
  detected: null,
  solves: 0,
  timings: [],
};

/** The session's picture decoded for drawing (outside `state`, which stays plain data). */
export const picture: { image: HTMLImageElement | null } = { image: null };

/** The uploaded rig file's bytes while it is the actor posed (the 3D view shows its mesh). */
export const rigSource: { bytes: ArrayBuffer | null } = { bytes: null };
