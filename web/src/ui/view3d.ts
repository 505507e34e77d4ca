// The posed actor in 3D, with orbit controls, and under it two fixed mini-views, from the
// side and from above, where depth shows at a glance. The default view looks along world -Z
// like the picture's camera, so it starts as the picture shows the actor; the side view
// looks along -X (the picture's camera on its left), the top view down -Y (the camera at its
// bottom). The body (the rig's own mesh, or the mannequin) is drawn posed, and the skeleton
// over it, through it, as a thin overlay that can be hidden; cones at the face and the toes
// show which way the figure faces. Clicking a joint in the main view picks it. The main view
// is framed to the body as drawn (a skinned mesh reaches past its joints: the head's top,
// the hands), or to the joints where there is no body; a rig being mapped has its joints
// named beside them.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import type { Posed } from "../compose";
import { CONFIG } from "../config";
import type { Vec3 } from "../types";
import { Body, BODY_LAYER, type BodySource } from "./body/character";
import { referenceLines, setReferenceLines } from "./reference3d";

/** A front cue: a cone at `at`, pointing along `dir` (unit). */
export interface Cue {
  at: Vec3;
  dir: Vec3;
}

export type ViewName = "front" | "side" | "top";

/** The mini-views' share of the canvas height. */
const MINI_SHARE = 0.38;
const DIVIDER = "#d6d6ce";
/** The room around the figure when the view is framed (1: the box touches the edges). */
const FRAME_MARGIN = 1.15;
/** A joint label's estimated size, CSS pixels (11 px text), for keeping labels apart. */
const LABEL_CHAR_PX = 6.2;
const LABEL_HEIGHT_PX = 14;

export class View3D {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  private readonly side = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.01, 100);
  private readonly top = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.01, 100);
  private readonly controls: OrbitControls;
  private readonly group = new THREE.Group();
  /** The skeleton's joints, bones and front cues, drawn over the body. */
  private readonly skeleton = new THREE.Group();
  private readonly joints: THREE.Mesh[] = [];
  private readonly cues: THREE.Mesh[] = [];
  private readonly bones = new THREE.LineSegments(
    new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: CONFIG.colors.skeleton, depthTest: false, transparent: true, opacity: 0.9 }),
  );
  /** The reference pose compared with, dashed in its own colour. */
  private readonly reference = referenceLines();
  private readonly holder = new THREE.Group();
  readonly body: Body;
  private readonly ray = new THREE.Raycaster();
  private framed = false;
  /** How far the body reached past the joints' box when framed (per axis, below and above),
   * so that the mini-views, framed at every pose from the joints, keep it in view too. */
  private reach = { below: new THREE.Vector3(), above: new THREE.Vector3() };
  private selected: string | null = null;
  /** Joint names shown beside the joints (a rig being mapped), and the one pointed at. */
  private readonly labels = document.createElement("div");
  private labelled = false;
  private coloured = new Set<string>();
  private hovered: string | null = null;

  constructor(
    private readonly host: HTMLElement,
    onPick: (joint: string) => void,
    /** Called when the body shown changes by itself (a rig's mesh, once read). */
    onBody: () => void,
  ) {
    this.body = new Body(this.holder, () => {
      // A rig's mesh has replaced the mannequin: frame it, as it is larger than its joints.
      this.framed = false;
      this.render();
      onBody();
    });
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setScissorTest(true);
    host.appendChild(this.renderer.domElement);
    for (const [name, text] of [
      ["side", "side (camera on the left)"],
      ["top", "top (camera below)"],
    ]) {
      const label = document.createElement("span");
      label.className = `mini-label ${name}`;
      label.textContent = text;
      host.appendChild(label);
    }
    this.labels.className = "joint-labels";
    host.appendChild(this.labels);
    this.scene.background = new THREE.Color("#f4f4f1");
    // The lights shine on the body over the picture too (its own layer).
    const sky = new THREE.HemisphereLight("#ffffff", "#888888", 2.2);
    const sun = new THREE.DirectionalLight("#ffffff", 1.6);
    sun.position.set(1, 2, 3);
    for (const light of [sky, sun]) light.layers.enable(BODY_LAYER);
    this.scene.add(sky, sun);
    const grid = new THREE.GridHelper(4, 16, "#c8c8c0", "#e0e0d8");
    grid.name = "floor";
    this.scene.add(grid, this.group);
    this.skeleton.add(this.bones);
    this.bones.renderOrder = 1;
    this.group.add(this.holder, this.skeleton, this.reference);
    this.camera.position.set(0, 0, 5);
    this.top.up.set(0, 0, -1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.render());
    let down: [number, number] | null = null;
    this.renderer.domElement.addEventListener("pointerdown", (e) => (down = [e.clientX, e.clientY]));
    this.renderer.domElement.addEventListener("pointerup", (e) => {
      // A click, not the end of an orbit drag.
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) {
        const joint = this.pick(e);
        if (joint) onPick(joint);
      }
      down = null;
    });
    this.renderer.domElement.addEventListener("pointermove", (e) => {
      if (!this.labelled) return;
      const joint = this.pick(e);
      if (joint === this.hovered) return;
      this.hovered = joint;
      this.placeLabels();
    });
    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
  }

  /** Looks at the actor again from the picture's camera. */
  reframe(): void {
    this.framed = false;
  }

  /** The scene, whose body layer the picture's overlay draws. */
  get sceneOfBody(): THREE.Scene {
    return this.scene;
  }

  /** Shows or hides the skeleton over the body (from the next redraw). */
  set skeletonShown(on: boolean) {
    this.skeleton.visible = on;
  }

  /** Draws the reference's bones (`parents` as the pose's), or hides them for null; the
   * next `show` renders it. */
  showReference(positions: Vec3[] | null, parents: (number | null)[]): void {
    setReferenceLines(this.reference, positions, parents);
  }

  /** `colours`: each joint's own colour (a rig being mapped: those with a role), drawn
   * larger and named, for clicking. */
  show(
    posed: Posed | null,
    selected: string | null,
    cues: Cue[] = [],
    body: BodySource | null = null,
    scales: Record<string, number> = {},
    colours: Record<string, string> | null = null,
  ): void {
    this.selected = selected;
    this.labelled = colours !== null;
    this.coloured = new Set(Object.keys(colours ?? {}));
    if (!this.labelled) this.hovered = null;
    this.body.show(body, posed, scales);
    if (!posed) {
      this.group.visible = false;
      this.render();
      return;
    }
    this.group.visible = true;
    while (this.joints.length < posed.names.length) {
      // Drawn through the body (the skeleton is an overlay), and picked by the pointer.
      const mesh = new THREE.Mesh(
        new THREE.SphereGeometry(0.02, 12, 8),
        new THREE.MeshBasicMaterial({ color: CONFIG.colors.joint3d, depthTest: false, transparent: true }),
      );
      mesh.renderOrder = 2;
      this.joints.push(mesh);
      this.skeleton.add(mesh);
    }
    posed.positions.forEach((p, i) => {
      const mesh = this.joints[i];
      mesh.position.set(...p);
      mesh.name = posed.names[i];
      mesh.visible = true;
      const on = posed.names[i] === this.selected;
      const own = colours?.[posed.names[i]] ?? CONFIG.colors.joint3d;
      (mesh.material as THREE.MeshBasicMaterial).color.set(on ? CONFIG.colors.selected : own);
      mesh.scale.setScalar((on ? 1.6 : 1) * (colours ? 1.5 : 1));
    });
    this.joints.slice(posed.names.length).forEach((m) => (m.visible = false));
    this.showCues(cues);
    const segments: number[] = [];
    posed.parents.forEach((p, i) => {
      if (p !== null) segments.push(...posed.positions[p], ...posed.positions[i]);
    });
    this.bones.geometry.setAttribute("position", new THREE.Float32BufferAttribute(segments, 3));
    this.bones.geometry.computeBoundingSphere();
    if (!this.framed) this.frame(posed);
    this.frameMinis(posed);
    this.render();
  }

  private showCues(cues: Cue[]): void {
    while (this.cues.length < cues.length) {
      const cone = new THREE.Mesh(new THREE.ConeGeometry(0.03, 0.1, 12), new THREE.MeshStandardMaterial({ color: CONFIG.colors.front3d }));
      this.cues.push(cone);
      this.skeleton.add(cone);
    }
    const up = new THREE.Vector3(0, 1, 0);
    cues.forEach((c, i) => {
      const dir = new THREE.Vector3(...c.dir);
      const cone = this.cues[i];
      cone.quaternion.setFromUnitVectors(up, dir);
      cone.position.set(...c.at).addScaledVector(dir, 0.06);
      cone.visible = true;
    });
    this.cues.slice(cues.length).forEach((m) => (m.visible = false));
  }

  /** The box the main view frames: the joints', grown to the body's as drawn (a skinned
   * mesh's vertices as posed) when a body is shown. */
  private extent(posed: Posed): { joints: THREE.Box3; all: THREE.Box3 } {
    const joints = new THREE.Box3().setFromPoints(posed.positions.map((p) => new THREE.Vector3(...p)));
    const all = joints.clone();
    if (this.holder.visible) {
      this.holder.updateMatrixWorld(true);
      const body = new THREE.Box3().setFromObject(this.holder, true);
      if (!body.isEmpty()) all.union(body);
    }
    return { joints, all };
  }

  /** Looks along -Z at the figure from as far as its box, with a margin, needs to fit the
   * view's height and width. */
  private frame(posed: Posed): void {
    const { joints, all } = this.extent(posed);
    this.reach = { below: joints.min.clone().sub(all.min), above: all.max.clone().sub(joints.max) };
    const centre = all.getCenter(new THREE.Vector3());
    const size = all.getSize(new THREE.Vector3());
    const tanV = Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2);
    const tanH = tanV * this.camera.aspect;
    const fit = Math.max(size.y / 2 / tanV, size.x / 2 / tanH, 0.05) * FRAME_MARGIN;
    this.controls.target.copy(centre);
    this.camera.position.set(centre.x, centre.y, centre.z + size.z / 2 + fit);
    this.camera.far = Math.max(100, fit * 10);
    this.camera.updateProjectionMatrix();
    this.scene.getObjectByName("floor")!.position.y = all.min.y;
    this.controls.update();
    this.framed = true;
  }

  /** The fixed views follow the figure at every pose, so a limb's depth always shows. */
  private frameMinis(posed: Posed): void {
    const box = new THREE.Box3().setFromPoints(posed.positions.map((p) => new THREE.Vector3(...p)));
    box.min.sub(this.reach.below);
    box.max.add(this.reach.above);
    const centre = box.getCenter(new THREE.Vector3());
    const half = Math.max(box.getSize(new THREE.Vector3()).length() * 0.55, 0.1);
    this.side.position.set(centre.x + 10, centre.y, centre.z);
    this.top.position.set(centre.x, centre.y + 10, centre.z);
    for (const cam of [this.side, this.top]) {
      cam.lookAt(centre);
      cam.userData.half = half;
    }
  }

  /** The joints' names beside them in the main view: the one pointed at, the selected one
   * and those with a role first, each at the first spot around its joint (right, left,
   * above, below) that covers no other label and no joint; a joint without a role whose
   * label fits nowhere (a 100-joint rig's fingers) is named when pointed at. */
  private placeLabels(): void {
    if (!this.labelled || !this.group.visible) {
      this.labels.replaceChildren();
      return;
    }
    const r = this.rects().front;
    const rank = (n: string) => (n === this.hovered ? 0 : n === this.selected ? 1 : this.coloured.has(n) ? 2 : 3);
    type Box = { x: number; y: number; w: number; h: number };
    const at = new Map<THREE.Mesh, [number, number]>();
    for (const mesh of this.joints) {
      const ndc = mesh.position.clone().project(this.camera);
      const inside = Math.abs(ndc.x) <= 1 && Math.abs(ndc.y) <= 1 && ndc.z <= 1;
      if (mesh.visible && inside) at.set(mesh, [r.x + ((ndc.x + 1) / 2) * r.w, r.y + ((1 - ndc.y) / 2) * r.h]);
    }
    // The joints' dots are obstacles too: a label must not hide a joint to click.
    const taken: Box[] = [...at.values()].map(([x, y]) => ({ x: x - 4, y: y - 4, w: 8, h: 8 }));
    const free = (b: Box) => !taken.some((p) => b.x < p.x + p.w && p.x < b.x + b.w && b.y < p.y + p.h && p.y < b.y + b.h);
    const spans: HTMLElement[] = [];
    for (const [mesh, [jx, jy]] of [...at].sort(([a], [b]) => rank(a.name) - rank(b.name))) {
      const [w, h] = [mesh.name.length * LABEL_CHAR_PX + 6, LABEL_HEIGHT_PX];
      const spots: Box[] = [
        [jx + 6, jy - h / 2],
        [jx - 6 - w, jy - h / 2],
        [jx + 2, jy - 5 - h],
        [jx + 2, jy + 5],
        [jx - 2 - w, jy - 5 - h],
        [jx - 2 - w, jy + 5],
      ].map(([x, y]) => ({ x, y, w, h }));
      const spot = spots.find(free) ?? (rank(mesh.name) < 2 ? spots[0] : null);
      if (!spot) continue;
      taken.push(spot);
      const span = document.createElement("span");
      span.className = `joint-label${rank(mesh.name) < 2 ? " on" : ""}`;
      span.dataset.joint = mesh.name;
      span.textContent = mesh.name;
      span.style.left = `${spot.x}px`;
      span.style.top = `${spot.y}px`;
      spans.push(span);
    }
    this.labels.replaceChildren(...spans);
  }

  /** Each view's rectangle in CSS pixels, from the canvas's top-left. */
  private rects(): Record<ViewName, { x: number; y: number; w: number; h: number }> {
    const W = Math.max(this.host.clientWidth, 1);
    const H = Math.max(this.host.clientHeight, 1);
    const mini = Math.round(H * MINI_SHARE);
    const half = Math.floor(W / 2);
    return {
      front: { x: 0, y: 0, w: W, h: H - mini },
      side: { x: 0, y: H - mini + 1, w: half - 1, h: mini - 1 },
      top: { x: half + 1, y: H - mini + 1, w: W - half - 1, h: mini - 1 },
    };
  }

  private cameraOf(name: ViewName): THREE.Camera {
    return name === "front" ? this.camera : name === "side" ? this.side : this.top;
  }

  /** Where the orbiting camera is (the browser tests check that choices keep it). */
  cameraPosition(): [number, number, number] {
    return this.camera.position.toArray();
  }

  /** Page coordinates of a shown joint in one of the views. */
  screenOf(joint: string, name: ViewName = "front"): [number, number] | null {
    const mesh = this.joints.find((j) => j.visible && j.name === joint);
    if (!mesh || !this.group.visible) return null;
    const ndc = mesh.position.clone().project(this.cameraOf(name));
    const c = this.renderer.domElement.getBoundingClientRect();
    const r = this.rects()[name];
    return [c.left + r.x + ((ndc.x + 1) / 2) * r.w, c.top + r.y + ((1 - ndc.y) / 2) * r.h];
  }

  private pick(e: PointerEvent): string | null {
    const c = this.renderer.domElement.getBoundingClientRect();
    const r = this.rects().front;
    const ndc = new THREE.Vector2(((e.clientX - c.left - r.x) / r.w) * 2 - 1, -((e.clientY - c.top - r.y) / r.h) * 2 + 1);
    if (Math.abs(ndc.x) > 1 || Math.abs(ndc.y) > 1) return null;
    this.ray.setFromCamera(ndc, this.camera);
    const hit = this.ray.intersectObjects(this.joints.filter((j) => j.visible))[0];
    return hit ? hit.object.name : null;
  }

  private resize(): void {
    const w = Math.max(this.host.clientWidth, 1);
    const h = Math.max(this.host.clientHeight, 1);
    this.renderer.setSize(w, h, false);
    const r = this.rects();
    // OrbitControls reads the element's size; the front view is its top part only.
    this.camera.aspect = r.front.w / r.front.h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render(): void {
    const H = Math.max(this.host.clientHeight, 1);
    // The gaps between the views: cleared to a divider colour (the views clear their own).
    this.renderer.setScissorTest(false);
    this.renderer.setClearColor(DIVIDER);
    this.renderer.clear();
    this.renderer.setScissorTest(true);
    for (const [name, r] of Object.entries(this.rects()) as [ViewName, { x: number; y: number; w: number; h: number }][]) {
      const cam = this.cameraOf(name);
      if (cam instanceof THREE.OrthographicCamera) {
        const half = (cam.userData.half as number | undefined) ?? 1;
        const aspect = r.w / Math.max(r.h, 1);
        [cam.left, cam.right, cam.top, cam.bottom] = [-half * aspect, half * aspect, half, -half];
        cam.updateProjectionMatrix();
      }
      // WebGL's viewport origin is the bottom-left.
      this.renderer.setViewport(r.x, H - r.y - r.h, r.w, r.h);
      this.renderer.setScissor(r.x, H - r.y - r.h, r.w, r.h);
      this.renderer.render(this.scene, cam);
    }
    this.placeLabels();
  }
}
