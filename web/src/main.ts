// The page: wires the session (plain data), the solver (the server's API) and the two views.
import { ApiClient, ApiError, type ExportFormat } from "./api";
import { BONES, BONE_NAMES, isBone, roleOf, type BoneName } from "./bones";
import { compose, limbChoices, poseJson, type Posed } from "./compose";
import { CONFIG } from "./config";
import { Overlay, toCanvas, toImage } from "./overlay";
import {
  buildRequest,
  clampToImage,
  History,
  labelOf,
  parseSessionFile,
  removeMark,
  setMark,
  toSessionFile,
  type Choices,
  type Picture,
  type Session,
} from "./session";
import "./style.css";
import type { ActorJson, MarkJson, PoseResponse, Vec2 } from "./types";
import { View3D } from "./view3d";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

interface State {
  session: Session;
  actor: ActorJson | null;
  actorId: string;
  selected: string | null;
  response: PoseResponse | null;
  posed: Posed | null;
  missing: string | null;
  error: string | null;
  /** Completed solves; for each success, the time from sending it to the redrawn views (ms),
   * split into the API round trip and the compose + redraw of both views. */
  solves: number;
  timings: { total_ms: number; request_ms: number; draw_ms: number; dragging: boolean }[];
}

type Snapshot = { marks: MarkJson[]; choices: Choices };

const api = new ApiClient();
const history = new History<Snapshot>();
const overlay = new Overlay($<HTMLCanvasElement>("overlay"));
let view3d: View3D | null = null;
let image: HTMLImageElement | null = null;
let dragging: string | null = null;
let advanceAfter: string | null = null;
let dragStart: Snapshot | null = null;
let dragMoved = false;
let inFlight = false;
let pending = false;

const state: State = {
  session: { picture: { name: "", width: 1, height: 1, url: "" }, marks: [], choices: { view: 0, limbs: {} } },
  actor: null,
  actorId: "default",
  selected: BONE_NAMES[0],
  response: null,
  posed: null,
  missing: null,
  error: null,
  solves: 0,
  timings: [],
};

// ------------------------------------------------------------------ errors and status

/** Where the error shown came from: a re-solve clears its own errors when it succeeds. */
let errorFromSolve = false;

function showError(message: string | null, fromSolve = false): void {
  state.error = message;
  errorFromSolve = fromSolve;
  $("error").hidden = message === null;
  $("error-text").textContent = message ?? "";
}

function describe(e: unknown): string {
  if (e instanceof ApiError || e instanceof Error) return e.message;
  return String(e);
}

// ------------------------------------------------------------------ solving

const viaOf = (target: string): readonly string[] => state.actor?.chains[target]?.via ?? [];
/** The actor's joint for a mark on the default actor's joint (a rig's, by role). */
const marksAs = (bone: string): string | undefined => (state.actor ? state.actor.marks_as[bone] : bone);
/** The default actor's joint (the page's name) for an actor joint, or the joint itself. */
function boneOf(joint: string): string {
  const found = state.actor && Object.entries(state.actor.marks_as).find(([, j]) => j === joint);
  return found ? found[0] : joint;
}

/** Re-poses for the current marks; calls made while one is running coalesce into one more. */
async function solve(): Promise<void> {
  if (inFlight) {
    pending = true;
    return;
  }
  const built = buildRequest(state.session, viaOf, state.actorId, marksAs);
  if ("missing" in built) {
    state.response = null;
    state.posed = null;
    state.missing = built.missing;
    if (errorFromSolve) showError(null);
    render();
    return;
  }
  inFlight = true;
  const t0 = performance.now();
  try {
    // While a mark is dragged, ask for fewer alternatives: the answer comes back sooner.
    const request = dragging ? { ...built.request, solutions: CONFIG.dragSolutions } : built.request;
    const response = await api.pose(request, { view: state.session.choices.view, limbPoses: true });
    const t1 = performance.now();
    state.response = response;
    state.missing = null;
    recompose();
    render();
    const t2 = performance.now();
    state.timings.push({ total_ms: t2 - t0, request_ms: t1 - t0, draw_ms: t2 - t1, dragging: dragging !== null });
    if (errorFromSolve) showError(null);
  } catch (e) {
    if (e instanceof ApiError && e.field === "view") {
      state.session.choices.view = 0; // these marks have no mirrored view
      pending = true;
    }
    showError(describe(e), true);
    render();
  } finally {
    inFlight = false;
    state.solves += 1;
    if (pending) {
      pending = false;
      void solve();
    }
  }
}

function recompose(): void {
  if (!state.response || !state.actor) {
    state.posed = null;
    return;
  }
  state.posed = compose(state.actor, state.response, limbChoices(state.response, state.session.choices.limbs));
}

// ------------------------------------------------------------------ editing

function snapshot(): Snapshot {
  return structuredClone({ marks: state.session.marks, choices: state.session.choices });
}

function edit(change: () => void, resolve = true): void {
  history.push(snapshot());
  change();
  if (resolve) void solve();
  else {
    recompose();
    render();
  }
}

function restore(s: Snapshot | undefined): void {
  if (!s) return;
  const viewChanged = s.choices.view !== state.session.choices.view;
  state.session.marks = s.marks;
  state.session.choices = s.choices;
  if (viewChanged) view3d?.reframe();
  void solve();
}

function nextUnmarked(after: string | null): string | null {
  const marked = new Set(state.session.marks.map((m) => m.joint));
  const start = after && isBone(after) ? BONE_NAMES.indexOf(after) + 1 : 0;
  for (let k = 0; k < BONE_NAMES.length; k++) {
    const name = BONE_NAMES[(start + k) % BONE_NAMES.length];
    if (!marked.has(name)) return name;
  }
  return null;
}

function select(joint: string | null): void {
  state.selected = joint;
  render();
}

/** The target whose limb `joint` belongs to (itself, or the target of a via joint). */
function limbOf(joint: string | null): string | null {
  if (!joint || !state.response) return null;
  // chain: the rotating joints, then the target; all but the first may carry marks
  const own = marksAs(joint);
  const limb = state.response.limbs.find((l) => own !== undefined && l.chain.slice(1).includes(own));
  return limb?.target ?? null;
}

function nextSolution(target: string): void {
  const limb = state.response?.limbs.find((l) => l.target === target);
  if (!limb || !state.posed) return;
  const current = state.posed.limbs[target];
  edit(() => (state.session.choices.limbs = { ...state.posed!.limbs, [target]: (current % limb.solutions.length) + 1 }), false);
}

function chooseBody(k: number): void {
  const s = state.response?.solutions[k];
  if (s) edit(() => (state.session.choices.limbs = { ...s.limbs }), false);
}

function toggleMirror(): void {
  if (!state.response || state.response.orientation.alternatives.length === 0) return;
  edit(() => {
    state.session.choices.view = 1 - state.session.choices.view;
    state.session.choices.limbs = {};
  });
  view3d?.reframe();
}

// ------------------------------------------------------------------ picture pointer

function canvasPoint(e: PointerEvent): Vec2 {
  const r = overlay.canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

overlay.canvas.addEventListener("pointerdown", (e) => {
  if (e.button !== 0) return;
  const at = canvasPoint(e);
  const hit = overlay.hit(state.session.marks, at);
  const xy = clampToImage(toImage(overlay.fit, at), state.session.picture);
  if (hit) {
    dragStart = snapshot(); // recorded for undo only if the mark moves
    state.selected = hit;
    dragging = hit;
  } else if (state.selected) {
    const joint = state.selected;
    advanceAfter = state.session.marks.some((m) => m.joint === joint) ? null : joint;
    edit(() => (state.session.marks = setMark(state.session.marks, joint, xy)));
    dragging = joint;
  } else return;
  overlay.canvas.setPointerCapture(e.pointerId);
  render();
});

overlay.canvas.addEventListener("pointermove", (e) => {
  if (!dragging) return;
  if (dragStart) history.push(dragStart);
  dragStart = null;
  dragMoved = true;
  const xy = clampToImage(toImage(overlay.fit, canvasPoint(e)), state.session.picture);
  state.session.marks = setMark(state.session.marks, dragging, xy);
  drawPicture(); // the rest follows the re-solve
  void solve();
});

function endDrag(): void {
  if (!dragging) return;
  // After placing a joint's first mark, move on to the next joint without one.
  if (advanceAfter === dragging) state.selected = nextUnmarked(dragging);
  const moved = dragMoved;
  dragging = null;
  advanceAfter = null;
  dragStart = null;
  dragMoved = false;
  render();
  if (moved) void solve(); // all the alternatives again, now that the mark rests
}
overlay.canvas.addEventListener("pointerup", endDrag);
overlay.canvas.addEventListener("pointercancel", endDrag);

// ------------------------------------------------------------------ files

function download(name: string, content: string | Blob): void {
  const blob = typeof content === "string" ? new Blob([content], { type: "application/json" }) : content;
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

function readAs(file: Blob, how: "text" | "dataURL"): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result));
    reader.onerror = () => reject(new Error("the file could not be read"));
    if (how === "text") reader.readAsText(file);
    else reader.readAsDataURL(file);
  });
}

function decode(url: string, name: string): Promise<HTMLImageElement> {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`picture: '${name}' could not be decoded as an image`));
    img.src = url;
  });
}

async function usePicture(picture: Picture, img: HTMLImageElement, marks: MarkJson[], choices: Choices): Promise<void> {
  image = img;
  state.session = { picture, marks, choices };
  history.clear();
  state.selected = nextUnmarked(null);
  view3d?.reframe();
  await solve();
  render();
}

async function openPicture(file: File): Promise<void> {
  try {
    if (!file.type.startsWith("image/")) {
      throw new Error(`picture: '${file.name}' is not an image (${file.type || "unknown type"}); open a PNG, JPEG or WebP`);
    }
    const url = await readAs(file, "dataURL");
    const img = await decode(url, file.name);
    const picture = { name: file.name, width: img.naturalWidth, height: img.naturalHeight, url };
    await usePicture(picture, img, [], { view: 0, limbs: {} });
    showError(null);
  } catch (e) {
    showError(describe(e));
  }
}

async function openSession(file: File): Promise<void> {
  try {
    const s = parseSessionFile(await readAs(file, "text"));
    const img = await decode(s.picture.url, s.picture.name);
    await usePicture(s.picture, img, s.marks, s.choices);
    showError(null);
  } catch (e) {
    showError(describe(e));
  }
}

async function openRig(file: File): Promise<void> {
  try {
    const { id, actor } = await api.uploadActor(file, file.name);
    state.actor = actor;
    state.actorId = id;
    showError(null);
    await solve();
  } catch (e) {
    showError(describe(e));
  }
}

function saveSession(): void {
  const base = state.session.picture.name.replace(/\.[^.]*$/, "") || "session";
  download(`${base}.sketchpose.json`, toSessionFile(state.session));
}

function shownPose(): object | undefined {
  if (!state.response || !state.posed) {
    showError(`export: nothing is posed yet (${state.missing ?? "waiting for the server"})`);
    return undefined;
  }
  return poseJson(state.actorId, state.response, state.posed);
}

function exportPose(): void {
  const pose = shownPose();
  if (pose) download("pose.json", JSON.stringify(pose, null, 1));
}

/** The pose shown, limb choices included, as a file the actor's tools read (the server
 * writes it in the rig's own hierarchy and units). */
async function exportFile(format: ExportFormat): Promise<void> {
  const pose = shownPose();
  if (!pose) return;
  try {
    download(`pose.${format}`, await api.exportPose(pose, format));
  } catch (e) {
    showError(describe(e));
  }
}

function onFile(input: HTMLInputElement, use: (f: File) => Promise<void>): void {
  input.onchange = () => {
    const f = input.files?.[0];
    input.value = "";
    if (f) void use(f);
  };
}

function routeFile(f: File): Promise<void> {
  const name = f.name.toLowerCase();
  if (/\.(bvh|glb|gltf)$/.test(name)) return openRig(f);
  if (name.endsWith(".json")) return openSession(f);
  return openPicture(f);
}

async function demoMarks(): Promise<void> {
  try {
    const demo = await api.demo();
    const req = demo.request;
    if (state.session.picture.width !== req.image.width || state.session.picture.height !== req.image.height) {
      await loadDemoPicture(demo.image, req.image.width, req.image.height);
    }
    const marks: MarkJson[] = [...req.orient, ...req.targets.flatMap((t) => [{ joint: t.joint, xy: t.xy }, ...t.via])].filter(
      (m) => isBone(m.joint),
    );
    edit(() => (state.session.marks = marks));
    state.selected = nextUnmarked(null);
  } catch (e) {
    showError(describe(e));
  }
}

async function loadDemoPicture(url: string, width: number, height: number): Promise<void> {
  const blob = await (await fetch(url)).blob();
  const dataUrl = await readAs(blob, "dataURL");
  const img = await decode(dataUrl, "texture.png");
  await usePicture({ name: "char4.png", width, height, url: dataUrl }, img, [], { view: 0, limbs: {} });
}

// ------------------------------------------------------------------ rendering

function drawPicture(): void {
  const s = state.session;
  overlay.draw({ image, imageSize: [s.picture.width, s.picture.height], marks: s.marks, selected: state.selected, posed: state.posed });
}

function render(): void {
  const s = state.session;
  const marked = new Map(s.marks.map((m) => [m.joint, m]));
  drawPicture();
  view3d?.show(state.posed, state.selected);

  const joints = $("joints");
  joints.replaceChildren(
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

  const r = state.response;
  const mirror = $<HTMLButtonElement>("mirror");
  mirror.disabled = !r || r.orientation.alternatives.length === 0;
  mirror.classList.toggle("on", s.choices.view === 1);
  const other = r?.orientation.alternatives[0];
  $("residual").textContent = r
    ? `${s.choices.view === 1 ? "Mirrored view: residual" : "Residual"} ${r.orientation.residual_px.toFixed(1)} px ` +
      `over ${r.orientation.residuals_px.length} orient marks` +
      (other ? ` (${s.choices.view === 1 ? "the chosen view" : "mirrored"}: ${other.residual_px.toFixed(1)} px)` : "")
    : (state.missing ?? "…");

  const limbs = $("limbs");
  limbs.replaceChildren(
    ...(r?.limbs ?? []).map((l) => {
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

  const tbody = $("bodies").querySelector("tbody")!;
  tbody.replaceChildren(
    ...(r?.solutions ?? []).map((b, k) => {
      const tr = document.createElement("tr");
      tr.className = state.posed?.body === k ? "current" : "";
      tr.innerHTML = `<td>${b.rank}</td><td>${b.work_j.toFixed(1)}</td><td>${b.error_px.toFixed(1)}</td>`;
      tr.onclick = () => chooseBody(k);
      return tr;
    }),
  );

  $<HTMLButtonElement>("undo").disabled = !history.canUndo;
  $<HTMLButtonElement>("redo").disabled = !history.canRedo;
  const last = state.timings.at(-1)?.total_ms;
  $("status").textContent = [
    `${s.marks.length} marks`,
    state.posed ? `work ${state.posed.work_j.toFixed(1)} J` : "",
    last !== undefined ? `re-pose ${last.toFixed(0)} ms` : "",
  ]
    .filter(Boolean)
    .join(" · ");
  $("hint").textContent = state.selected
    ? `Click the picture to place the ${labelOf(state.selected)} (${roleOf(state.selected)} mark)`
    : "Pick a joint from the list, or drag a mark";
}

// ------------------------------------------------------------------ controls

onFile($<HTMLInputElement>("picture-file"), openPicture);
onFile($<HTMLInputElement>("rig-file"), openRig);
onFile($<HTMLInputElement>("session-file"), openSession);
$("open-picture").onclick = () => $("picture-file").click();
$("open-rig").onclick = () => $("rig-file").click();
$("open-session").onclick = () => $("session-file").click();
$("save-session").onclick = saveSession;
$("export-pose").onclick = exportPose;
$("export-bvh").onclick = () => void exportFile("bvh");
$("export-glb").onclick = () => void exportFile("glb");
$("demo-marks").onclick = () => void demoMarks();
$("undo").onclick = () => restore(history.undo(snapshot()));
$("redo").onclick = () => restore(history.redo(snapshot()));
$("mirror").onclick = toggleMirror;
$("error-close").onclick = () => showError(null);

const pictureBox = $("picture");
pictureBox.addEventListener("dragover", (e) => {
  e.preventDefault();
  pictureBox.classList.add("drop");
});
pictureBox.addEventListener("dragleave", () => pictureBox.classList.remove("drop"));
pictureBox.addEventListener("drop", (e) => {
  e.preventDefault();
  pictureBox.classList.remove("drop");
  const f = e.dataTransfer?.files[0];
  if (f) void routeFile(f);
});

const keyToBone = new Map<string, BoneName>(BONE_NAMES.map((n) => [BONES[n].key, n]));
document.addEventListener("keydown", (e) => {
  if ((e.target as HTMLElement).tagName === "INPUT") return;
  const ctrl = e.ctrlKey || e.metaKey;
  const key = e.key.toLowerCase();
  const actions: Record<string, () => void> = ctrl
    ? {
        z: () => restore(e.shiftKey ? history.redo(snapshot()) : history.undo(snapshot())),
        y: () => restore(history.redo(snapshot())),
        s: saveSession,
        e: exportPose,
        o: () => $("picture-file").click(),
      }
    : {
        delete: () => state.selected && edit(() => (state.session.marks = removeMark(state.session.marks, state.selected!))),
        backspace: () => state.selected && edit(() => (state.session.marks = removeMark(state.session.marks, state.selected!))),
        m: toggleMirror,
        ".": () => {
          const t = limbOf(state.selected) ?? state.response?.limbs[0]?.target;
          if (t) nextSolution(t);
        },
        escape: () => select(null),
      };
  const action = actions[key] ?? (!ctrl && keyToBone.has(key) ? () => select(keyToBone.get(key)!) : undefined);
  if (action) {
    e.preventDefault();
    action();
  }
});
new ResizeObserver(() => render()).observe(pictureBox);

// ------------------------------------------------------------------ state for tests and the console

declare global {
  interface Window {
    __sketchpose: unknown;
  }
}

window.__sketchpose = {
  state,
  /** Page (client) coordinates of an image pixel, as a pointer event would carry them. */
  imageToClient(xy: Vec2): Vec2 {
    const r = overlay.canvas.getBoundingClientRect();
    const [x, y] = toCanvas(overlay.fit, xy);
    return [r.left + x, r.top + y];
  },
  /** Page coordinates of a joint in the 3D view, or null when it is not shown. */
  jointInView(joint: string): Vec2 | null {
    return view3d?.screenOf(joint) ?? null;
  },
  get idle(): boolean {
    return !inFlight && !pending;
  },
};

// ------------------------------------------------------------------ start

async function start(): Promise<void> {
  try {
    view3d = new View3D($("view3d"), (joint) => {
      const bone = boneOf(joint);
      if (isBone(bone)) select(bone);
      else showError(`${joint} cannot carry a mark`);
    });
  } catch (e) {
    $("view3d").textContent = `The 3D view needs WebGL: ${describe(e)}`;
  }
  try {
    state.actor = await api.defaultActor();
    const demo = await api.demo();
    await loadDemoPicture(demo.image, demo.request.image.width, demo.request.image.height);
  } catch (e) {
    showError(describe(e));
  }
  render();
}

void start();
