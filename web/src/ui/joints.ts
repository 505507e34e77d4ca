// The list of markable joints: marked or not, selected, absent from the rig; click selects.
import { BONES, BONE_NAMES } from "../bones";
import { CONFIG } from "../config";
import { marksAs } from "../app/actor";
import { select } from "../app/selection";
import { state } from "../app/state";
import { $ } from "./dom";

export function renderJoints(): void {
  const marked = new Map(state.session.marks.map((m) => [m.joint, m]));
  $("joints").replaceChildren(
    ...BONE_NAMES.map((name) => {
      const li = document.createElement("li");
      li.dataset.joint = name;
      const absent = marksAs(name) === undefined;
      li.className = [marked.has(name) ? "marked" : "", state.selected === name ? "selected" : "", absent ? "absent" : ""].join(" ");
      li.title = absent
        ? `${name}: this rig has no such joint, so its mark is not used`
        : `${name} (${BONES[name].role})${marksAs(name) === name ? "" : ` → the rig's ${marksAs(name)}`}`;
      li.innerHTML = `<span class="dot"></span><span class="name"></span><span class="key"></span>`;
      (li.querySelector(".dot") as HTMLElement).style.background = CONFIG.colors[BONES[name].role];
      li.querySelector(".name")!.textContent = BONES[name].label;
      li.querySelector(".key")!.textContent = BONES[name].key;
      li.onclick = () => select(name);
      return li;
    }),
  );
}
