// The reference pose in the 3D view: its bones as dashed lines in the reference colour,
// drawn through the body like the skeleton.
import * as THREE from "three";
import { CONFIG } from "../config";
import type { Vec3 } from "../types";

export function referenceLines(): THREE.LineSegments {
  const lines = new THREE.LineSegments(
    new THREE.BufferGeometry(),
    new THREE.LineDashedMaterial({ color: CONFIG.colors.reference, dashSize: 0.04, gapSize: 0.025, depthTest: false, transparent: true }),
  );
  lines.renderOrder = 1;
  lines.visible = false;
  return lines;
}

export function setReferenceLines(lines: THREE.LineSegments, positions: Vec3[] | null, parents: (number | null)[]): void {
  lines.visible = positions !== null;
  if (!positions) return;
  const segments: number[] = [];
  parents.forEach((p, i) => {
    if (p !== null) segments.push(...positions[p], ...positions[i]);
  });
  lines.geometry.setAttribute("position", new THREE.Float32BufferAttribute(segments, 3));
  lines.computeLineDistances(); // the dashes are measured along each line
  lines.geometry.computeBoundingSphere();
}
