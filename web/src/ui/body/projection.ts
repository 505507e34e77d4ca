// The picture's camera as a three.js projection: clip = M [X, Y, Z, 1] lands each world
// point on the canvas pixel where the 2D overlay draws its image pixel P [X, Y, Z, 1]
// (docs/conventions.md), for weak perspective (w = 1) and perspective (w = -Z) alike. The
// camera sits at the world's origin looking along -Z, so the view matrix is the identity.
import * as THREE from "three";
import type { Fit } from "../overlay";

/**
 * `P` the response's 3x4 camera, `fit` the image-to-canvas map, `w` x `h` the canvas (CSS
 * pixels), `zRange` [nearest, farthest] world Z to keep (nearest the larger, the camera
 * looking along -Z).
 */
export function pictureProjection(P: number[][], fit: Fit, w: number, h: number, zRange: [number, number]): THREE.Matrix4 {
  const [P0, P1, P2] = P;
  const row0 = P0.map((v, k) => ((2 * fit.scale) / w) * v + ((2 * fit.dx) / w - 1) * P2[k]);
  const row1 = P1.map((v, k) => ((-2 * fit.scale) / h) * v + (1 - (2 * fit.dy) / h) * P2[k]);
  const [near, far] = zRange;
  let row2: number[];
  if (P2[2] === 0) {
    // Affine: depth is Z itself, the nearest to -1 and the farthest to +1.
    row2 = [0, 0, -2 / (near - far), (near + far) / (near - far)];
  } else {
    // w = -Z: OpenGL's perspective depth between the distances -near and -far.
    const n = Math.max(-near, 1e-3);
    const f = Math.max(-far, n * 1.001);
    row2 = [0, 0, -(f + n) / (f - n), (-2 * f * n) / (f - n)];
  }
  const m = new THREE.Matrix4();
  return m.fromArray([0, 1, 2, 3].flatMap((c) => [row0[c], row1[c], row2[c], P2[c]])); // column-major
}
