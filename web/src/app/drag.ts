// The mark being dragged on the picture. The pointer handlers (ui/pointer.ts) set it; a
// solve made while a mark moves asks for fewer alternatives.
import type { Snapshot } from "./state";

export const drag: {
  joint: string | null;
  /** The joint whose first mark this press placed: on release, the selection moves on. */
  advanceAfter: string | null;
  /** The marks before the press, recorded for undo only if the mark moves. */
  start: Snapshot | null;
  moved: boolean;
} = { joint: null, advanceAfter: null, start: null, moved: false };
