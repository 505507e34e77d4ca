// The picture with its marks and the posed skeleton projected over it, on a 2D canvas.
// Image pixels (origin top-left, y down) map to canvas pixels by one scale and offset.
import { roleOf } from "../bones";
import type { Posed } from "../compose";
import { CONFIG } from "../config";
import type { Mark, XY } from "../types";

export interface Fit {
  scale: number;
  dx: number;
  dy: number;
}

/** The largest scale that shows the whole image centred in a `w` x `h` box. */
export function fitImage(imageW: number, imageH: number, w: number, h: number): Fit {
  const scale = Math.min(w / imageW, h / imageH);
  return { scale, dx: (w - imageW * scale) / 2, dy: (h - imageH * scale) / 2 };
}

export const toCanvas = (f: Fit, [x, y]: XY): XY => [f.dx + x * f.scale, f.dy + y * f.scale];
export const toImage = (f: Fit, [x, y]: XY): XY => [(x - f.dx) / f.scale, (y - f.dy) / f.scale];

export interface OverlayScene {
  image: HTMLImageElement | null;
  imageSize: XY;
  marks: Mark[];
  selected: string | null;
  posed: Posed | null;
  /** Per posed joint: behind the torso's plane (its bone is drawn dashed). */
  behind: boolean[];
  /** The reference pose's joints in picture pixels (the posed joints' order), or null. */
  reference?: XY[] | null;
  /** The margin around the picture shown, where marks may go (a share of its size; 0: none). */
  margin?: number;
}

export class Overlay {
  fit: Fit = { scale: 1, dx: 0, dy: 0 };
  private readonly ctx: CanvasRenderingContext2D;

  constructor(readonly canvas: HTMLCanvasElement) {
    this.ctx = canvas.getContext("2d")!;
  }

  /** The joint whose mark is under a canvas point, if any. */
  hit(marks: Mark[], at: XY): string | null {
    let best: string | null = null;
    let bestD: number = CONFIG.hitRadiusPx;
    for (const m of marks) {
      const [x, y] = toCanvas(this.fit, m.xy);
      const d = Math.hypot(x - at[0], y - at[1]);
      if (d <= bestD) [best, bestD] = [m.joint, d];
    }
    return best;
  }

  draw(scene: OverlayScene): void {
    const { canvas, ctx } = this;
    const ratio = window.devicePixelRatio || 1;
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
      canvas.width = Math.round(w * ratio);
      canvas.height = Math.round(h * ratio);
    }
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, w, h);
    const m = CONFIG.pictureMarginPx;
    const [iw, ih] = scene.imageSize;
    const share = scene.margin ?? 0;
    // The picture and its margin fitted as one, so that the margin can be clicked.
    const inner = fitImage(iw * (1 + 2 * share), ih * (1 + 2 * share), w - 2 * m.side, h - m.top - m.bottom);
    this.fit = { ...inner, dx: inner.dx + m.side + share * iw * inner.scale, dy: inner.dy + m.top + share * ih * inner.scale };
    const f = this.fit;
    if (share > 0) {
      const [x0, y0] = toCanvas(f, [-share * iw, -share * ih]);
      const [bw, bh] = [iw * (1 + 2 * share) * f.scale, ih * (1 + 2 * share) * f.scale];
      ctx.fillStyle = "#ebebe5";
      ctx.fillRect(x0, y0, bw, bh);
      ctx.strokeStyle = "#b8b8ae";
      ctx.lineWidth = 1;
      ctx.setLineDash([4, 4]);
      ctx.strokeRect(x0 + 0.5, y0 + 0.5, bw - 1, bh - 1);
      ctx.setLineDash([]);
    }
    ctx.fillStyle = "#fff";
    ctx.fillRect(f.dx, f.dy, scene.imageSize[0] * f.scale, scene.imageSize[1] * f.scale);
    if (scene.image) ctx.drawImage(scene.image, f.dx, f.dy, scene.imageSize[0] * f.scale, scene.imageSize[1] * f.scale);

    if (scene.posed && scene.reference) {
      const px = scene.reference.map((p) => toCanvas(f, p));
      ctx.strokeStyle = CONFIG.colors.reference;
      ctx.lineWidth = 3;
      ctx.lineCap = "round";
      ctx.setLineDash([7, 5]);
      scene.posed.parents.forEach((p, i) => {
        if (p === null) return;
        ctx.beginPath();
        ctx.moveTo(...px[p]);
        ctx.lineTo(...px[i]);
        ctx.stroke();
      });
      ctx.setLineDash([]);
    }

    if (scene.posed) {
      const px = scene.posed.pixels.map((p) => toCanvas(f, p));
      ctx.strokeStyle = CONFIG.colors.skeleton;
      ctx.lineWidth = 3;
      ctx.lineCap = "round";
      ctx.globalAlpha = 0.85;
      scene.posed.parents.forEach((p, i) => {
        if (p === null) return;
        ctx.setLineDash(scene.behind[i] ? [5, 5] : []);
        ctx.beginPath();
        ctx.moveTo(...px[p]);
        ctx.lineTo(...px[i]);
        ctx.stroke();
      });
      ctx.setLineDash([]);
      ctx.fillStyle = CONFIG.colors.skeleton;
      px.forEach(([x, y]) => {
        ctx.beginPath();
        ctx.arc(x, y, 2.5, 0, 2 * Math.PI);
        ctx.fill();
      });
      ctx.globalAlpha = 1;
    }

    ctx.font = "12px system-ui, sans-serif";
    for (const m of scene.marks) {
      const [x, y] = toCanvas(f, m.xy);
      const role = roleOf(m.joint) ?? "orient";
      ctx.beginPath();
      ctx.arc(x, y, CONFIG.markRadiusPx, 0, 2 * Math.PI);
      ctx.fillStyle = CONFIG.colors[role];
      ctx.fill();
      ctx.lineWidth = m.joint === scene.selected ? 3 : 1.5;
      ctx.strokeStyle = m.joint === scene.selected ? CONFIG.colors.selected : "#fff";
      ctx.stroke();
    }
  }
}
