// The limbs of the answer: the solution shown with its scores, and a button for the next.
import { boneOf } from "../app/actor";
import { limbOf, nextSolution } from "../app/choices";
import { state } from "../app/state";
import { labelOf } from "../session";
import { $ } from "./dom";

export function renderLimbs(): void {
  $("limbs").replaceChildren(
    ...(state.response?.limbs ?? []).map((l) => {
      const rank = state.posed!.limbs[l.target];
      const sol = l.solutions[rank - 1];
      const li = document.createElement("li");
      li.dataset.target = l.target;
      li.className = limbOf(state.selected) === l.target ? "selected" : "";
      li.innerHTML = `<span class="name"></span><span class="score"></span><button>Next</button>`;
      li.querySelector(".name")!.textContent = labelOf(boneOf(l.target));
      li.querySelector(".score")!.textContent =
        `${rank}/${l.solutions.length} · ${sol.work_j.toFixed(1)} J · ${sol.error_px.toFixed(1)} px${sol.converged ? "" : " (short)"}`;
      const next = li.querySelector("button")!;
      next.disabled = l.solutions.length < 2;
      next.title = `Next solution of the ${labelOf(boneOf(l.target))} (more work)`;
      next.onclick = () => nextSolution(l.target);
      return li;
    }),
  );
}
