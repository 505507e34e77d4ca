// The table of full-body solutions: the one shown is marked; click shows another.
import { chooseBody } from "../app/choices";
import { state } from "../app/state";
import { $ } from "./dom";

export function renderBodies(): void {
  const tbody = $("bodies").querySelector("tbody")!;
  tbody.replaceChildren(
    ...(state.response?.solutions ?? []).map((b, k) => {
      const tr = document.createElement("tr");
      tr.className = state.posed?.body === k ? "current" : "";
      tr.innerHTML = `<td>${b.rank}</td><td>${b.work_j.toFixed(1)}</td><td>${b.error_px.toFixed(1)}</td>`;
      tr.onclick = () => chooseBody(k);
      return tr;
    }),
  );
}
