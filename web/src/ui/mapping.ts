// The rig's roles in the side panel: the rig posed and whether its roles were mapped by
// hand, and the mapping step (app/mapping.ts): each role with the joint it has, the
// selected one highlighted, the roles still to assign marked, and its buttons.
import { cancelMapping, clearMapping, downloadMap, finishMapping, loadMapFile, mapCurrentRig, mapping, selectRole, undoMapping } from "../app/mapping";
import { state } from "../app/state";
import { MAP_ROLES, REQUIRED_ROLES, roleLabel } from "../mapping";
import { $ } from "./dom";

/** The 3D colour of a joint that has a role while the rig is mapped. */
export const MAPPED_COLOR = "#2f7dd1";

export function listenMapping(): void {
  $("map-joints").onclick = () => void mapCurrentRig();
  $("download-map").onclick = downloadMap;
  $("mapping-undo").onclick = undoMapping;
  $("mapping-clear").onclick = clearMapping;
  $("mapping-download").onclick = downloadMap;
  $("mapping-cancel").onclick = cancelMapping;
  $("mapping-done").onclick = () => void finishMapping();
  $("mapping-load").onclick = () => $("map-file").click();
  const input = $<HTMLInputElement>("map-file");
  input.onchange = () => {
    const f = input.files?.[0];
    input.value = "";
    if (f) void loadMapFile(f);
  };
}

export function renderMapping(): void {
  const step = mapping.step;
  const rig = state.session.rig;
  $("rig-roles").hidden = !step && !rig;
  $("rig-name").textContent = step?.file.name ?? rig?.name ?? "";
  $("rig-roles-note").textContent = step
    ? ""
    : rig?.roles
      ? `Its joints were mapped by hand (${Object.keys(rig.roles).length} roles).`
      : "Its joints' roles were found from their names or the skeleton's shape.";
  $("mapping-start").hidden = !!step;
  $<HTMLButtonElement>("download-map").hidden = !rig?.roles;
  $("mapping").hidden = !step;
  if (!step) return;
  const m = step.map;
  $("mapping-why").textContent = step.why ? `Not every role was recognised: ${step.why}` : "";
  $("mapping-left").textContent = m.complete ? "Every role needed is assigned: press Done." : `${m.toAssign.length} to assign.`;
  const required = REQUIRED_ROLES as readonly string[];
  $("mapping-roles").replaceChildren(
    ...MAP_ROLES.map((role) => {
      const li = document.createElement("li");
      li.dataset.role = role;
      const joint = m.jointOf(role);
      const needed = required.includes(role);
      li.className = [m.selected === role ? "selected" : "", joint === undefined && needed ? "todo" : "", needed ? "" : "optional"].join(" ");
      li.innerHTML = `<span class="role-name"></span><span class="joint"></span>`;
      li.querySelector(".role-name")!.textContent = roleLabel(role) + (needed ? "" : " (optional)");
      li.querySelector(".joint")!.textContent = joint ?? (needed ? "to assign" : "—");
      li.title = joint === undefined ? `Click to pick ${roleLabel(role)}, then click its joint in the 3D view` : `${roleLabel(role)}: the rig's ${joint}`;
      li.onclick = () => selectRole(role);
      return li;
    }),
  );
  $<HTMLButtonElement>("mapping-undo").disabled = !m.canUndo;
  $<HTMLButtonElement>("mapping-done").disabled = !m.complete;
}
