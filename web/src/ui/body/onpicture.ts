// The body over the picture: the 3D view's scene, its body layer alone, drawn through the
// picture's recovered camera into a transparent canvas laid over the 2D one (the page's CSS
// makes it see-through and lets clicks through to the marks).
import * as THREE from "three";
import type { Posed } from "../../compose";
import type { Fit } from "../overlay";
import { BODY_LAYER } from "./character";
import { pictureProjection } from "./projection";

export class BodyOnPicture {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly camera = new THREE.Camera();
  /** What the canvas shows, so that redrawing the marks (a drag) does not redraw the body. */
  private drawn = "";

  constructor(readonly canvas: HTMLCanvasElement) {
    this.renderer = new THREE.WebGLRenderer({ canvas, alpha: true, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setClearColor(0x000000, 0);
    this.camera.layers.set(BODY_LAYER);
  }

  hide(): void {
    this.canvas.hidden = true;
    this.drawn = "";
  }

  /** `revision` counts the bodies the scene has held (a rig's mesh replacing the mannequin). */
  draw(scene: THREE.Scene, revision: number, posed: Posed, P: number[][], fit: Fit): void {
    this.canvas.hidden = false;
    const w = Math.max(this.canvas.clientWidth, 1);
    const h = Math.max(this.canvas.clientHeight, 1);
    const ratio = window.devicePixelRatio || 1;
    const key = JSON.stringify([revision, posed.positions, posed.rotations, P, fit, w, h, ratio]);
    if (key === this.drawn) return;
    this.drawn = key;
    this.renderer.setPixelRatio(ratio);
    this.renderer.setSize(w, h, false);
    // Depth kept: the figure's own extent and as much again around it (limbs, hands, the head).
    const zs = posed.positions.map((p) => p[2]);
    const ys = posed.positions.map((p) => p[1]);
    const margin = Math.max(...ys) - Math.min(...ys) + Math.max(...zs) - Math.min(...zs) + 0.5;
    this.camera.projectionMatrix.copy(pictureProjection(P, fit, w, h, [Math.max(...zs) + margin, Math.min(...zs) - margin]));
    this.camera.projectionMatrixInverse.copy(this.camera.projectionMatrix).invert();
    const background = scene.background;
    scene.background = null;
    this.renderer.render(scene, this.camera);
    scene.background = background;
  }
}
