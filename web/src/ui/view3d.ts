// The posed actor in 3D, with orbit controls, and under it two fixed mini-views, from the
// side and from above, where depth shows at a glance. The default view looks along world -Z
// like the picture's camera, so it starts as the picture shows the actor; the side view
// looks along -X (the picture's camera on its left), the top view down -Y (the camera at its
// bottom). The body (the rig's own mesh, or the mannequin) is drawn posed, and the skeleton
// over it, through it, as a thin overlay that can be hidden; cones at the face and the toes
// show which way the figure faces. Clicking a joint in the main view picks it.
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
  private selected: string | null = null;

  constructor(
    private readonly host: HTMLElement,
    onPick: (joint: string) => void,
    /** Called when the body shown changes by itself (a rig's mesh, once read). */
    onBody: () => void,
  ) {
    this.body = new Body(this.holder, () => {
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
   * larger, for clicking. */
  show(
    posed: Posed | null,
    selected: string | null,
    cues: Cue[] = [],
    body: BodySource | null = null,
    scales: Record<string, number> = {},
    colours: Record<string, string> | null = null,
  ): void {
    this.selected = selected;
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

  private frame(posed: Posed): void {
    const box = new THREE.Box3().setFromPoints(posed.positions.map((p) => new THREE.Vector3(...p)));
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    this.controls.target.copy(centre);
    this.camera.position.set(centre.x, centre.y, centre.z + size * 1.9);
    this.scene.getObjectByName("floor")!.position.y = box.min.y;
    this.controls.update();
    this.framed = true;
  }

  /** The fixed views follow the figure at every pose, so a limb's depth always shows. */
  private frameMinis(posed: Posed): void {
    const box = new THREE.Box3().setFromPoints(posed.positions.map((p) => new THREE.Vector3(...p)));
    const centre = box.getCenter(new THREE.Vector3());
    const half = Math.max(box.getSize(new THREE.Vector3()).length() * 0.55, 0.1);
    this.side.position.set(centre.x + 10, centre.y, centre.z);
    this.top.position.set(centre.x, centre.y + 10, centre.z);
    for (const cam of [this.side, this.top]) {
      cam.lookAt(centre);
      cam.userData.half = half;
    }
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
  }
}
