// The posed actor in 3D, with orbit controls. The default view looks along world -Z like the
// picture's camera, so it starts as the picture shows the actor. Clicking a joint picks it.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import type { Posed } from "../compose";
import { CONFIG } from "../config";

export class View3D {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  private readonly controls: OrbitControls;
  private readonly group = new THREE.Group();
  private readonly joints: THREE.Mesh[] = [];
  private readonly bones = new THREE.LineSegments(
    new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: CONFIG.colors.skeleton }),
  );
  private readonly ray = new THREE.Raycaster();
  private framed = false;
  private selected: string | null = null;

  constructor(
    private readonly host: HTMLElement,
    onPick: (joint: string) => void,
  ) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    host.appendChild(this.renderer.domElement);
    this.scene.background = new THREE.Color("#f4f4f1");
    this.scene.add(new THREE.HemisphereLight("#ffffff", "#888888", 2.5));
    const grid = new THREE.GridHelper(4, 16, "#c8c8c0", "#e0e0d8");
    grid.name = "floor";
    this.scene.add(grid, this.group);
    this.group.add(this.bones);
    this.camera.position.set(0, 0, 5);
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

  show(posed: Posed | null, selected: string | null): void {
    this.selected = selected;
    if (!posed) {
      this.group.visible = false;
      this.render();
      return;
    }
    this.group.visible = true;
    while (this.joints.length < posed.names.length) {
      const mesh = new THREE.Mesh(
        new THREE.SphereGeometry(0.025, 12, 8),
        new THREE.MeshStandardMaterial({ color: CONFIG.colors.joint3d }),
      );
      this.joints.push(mesh);
      this.group.add(mesh);
    }
    posed.positions.forEach((p, i) => {
      const mesh = this.joints[i];
      mesh.position.set(...p);
      mesh.name = posed.names[i];
      mesh.visible = true;
      const on = posed.names[i] === this.selected;
      (mesh.material as THREE.MeshStandardMaterial).color.set(on ? CONFIG.colors.selected : CONFIG.colors.joint3d);
      mesh.scale.setScalar(on ? 1.6 : 1);
    });
    this.joints.slice(posed.names.length).forEach((m) => (m.visible = false));
    const segments: number[] = [];
    posed.parents.forEach((p, i) => {
      if (p !== null) segments.push(...posed.positions[p], ...posed.positions[i]);
    });
    this.bones.geometry.setAttribute("position", new THREE.Float32BufferAttribute(segments, 3));
    this.bones.geometry.computeBoundingSphere();
    if (!this.framed) this.frame(posed);
    this.render();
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

  /** Page coordinates of a shown joint. */
  screenOf(joint: string): [number, number] | null {
    const mesh = this.joints.find((j) => j.visible && j.name === joint);
    if (!mesh || !this.group.visible) return null;
    const ndc = mesh.position.clone().project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return [r.left + ((ndc.x + 1) / 2) * r.width, r.top + ((1 - ndc.y) / 2) * r.height];
  }

  private pick(e: PointerEvent): string | null {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    this.ray.setFromCamera(ndc, this.camera);
    const hit = this.ray.intersectObjects(this.joints.filter((j) => j.visible))[0];
    return hit ? hit.object.name : null;
  }

  private resize(): void {
    const w = Math.max(this.host.clientWidth, 1);
    const h = Math.max(this.host.clientHeight, 1);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }
}
