// Edits of the picture, marks and choices, each recorded for undo; undo and redo restore
// them. Every edit is also autosaved.
import { History } from "../session";
import { changed } from "./autosave";
import { recompose, solve } from "./solve";
import { picture, state, type Snapshot } from "./state";
import { view } from "./view";

export const history = new History<Snapshot>();

export function snapshot(): Snapshot {
  return {
    picture: state.session.picture,
    image: picture.image,
    marks: structuredClone(state.session.marks),
    choices: structuredClone(state.session.choices),
    reference: state.session.reference,
  };
}

/** Records the marks and choices, applies `change`, and re-solves (or, for a choice among
 * the solutions already there, only recomposes). */
export function edit(change: () => void, resolve = true): void {
  history.push(snapshot());
  change();
  changed();
  view.showNotice(null);
  if (resolve) void solve();
  else {
    recompose();
    view.render();
  }
}

function restore(s: Snapshot | undefined): void {
  if (!s) return;
  if (s.picture !== state.session.picture) view.reframe();
  state.session.picture = s.picture;
  picture.image = s.image;
  state.session.marks = s.marks;
  state.session.choices = s.choices;
  state.session.reference = s.reference;
  changed();
  view.showNotice(null);
  void solve();
}

export const undo = (): void => restore(history.undo(snapshot()));
export const redo = (): void => restore(history.redo(snapshot()));
