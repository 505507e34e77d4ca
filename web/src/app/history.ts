// Edits of the marks and choices, each recorded for undo; undo and redo restore them.
import { History } from "../session";
import { recompose, solve } from "./solve";
import { state, type Snapshot } from "./state";
import { view } from "./view";

export const history = new History<Snapshot>();

export function snapshot(): Snapshot {
  return structuredClone({ marks: state.session.marks, choices: state.session.choices });
}

/** Records the marks and choices, applies `change`, and re-solves (or, for a choice among
 * the solutions already there, only recomposes). */
export function edit(change: () => void, resolve = true): void {
  history.push(snapshot());
  change();
  if (resolve) void solve();
  else {
    recompose();
    view.render();
  }
}

function restore(s: Snapshot | undefined): void {
  if (!s) return;
  const viewChanged = s.choices.view !== state.session.choices.view;
  state.session.marks = s.marks;
  state.session.choices = s.choices;
  if (viewChanged) view.reframe();
  void solve();
}

export const undo = (): void => restore(history.undo(snapshot()));
export const redo = (): void => restore(history.redo(snapshot()));
