// The error shown to the user, and where it came from: a re-solve clears its own errors
// when it succeeds, but not those of opening a file.
import { ApiError } from "../api";
import { state } from "./state";
import { view } from "./view";

let errorFromSolve = false;

export function showError(message: string | null, fromSolve = false): void {
  state.error = message;
  errorFromSolve = fromSolve;
  view.showError(message);
}

export function clearSolveError(): void {
  if (errorFromSolve) showError(null);
}

export function describe(e: unknown): string {
  if (e instanceof ApiError || e instanceof Error) return e.message;
  return String(e);
}
