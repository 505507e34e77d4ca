import { describe, expect, it } from "vitest";
import { forward, fromAxisAngle, project, rotate, weakRay } from "./conventions";
import type { Quaternion, XY, Vec3 } from "./types";
// The shared vectors the Rust and Python tests read too.
import vectorsJson from "../../testdata/vectors.json";

const vectors = vectorsJson as any;
const tol = vectors.tolerance;

function close(a: number[], b: number[], eps: number) {
  expect(a.length).toBe(b.length);
  a.forEach((v, i) => expect(Math.abs(v - b[i])).toBeLessThanOrEqual(eps));
}

describe("quaternions are [x, y, z, w]", () => {
  it.each(vectors.quaternions as any[])("vector %#", (q) => {
    const mine = fromAxisAngle(q.axis as Vec3, q.angle);
    // q and -q are the same rotation.
    const sign = Math.sign(mine[3]) === Math.sign(q.xyzw[3]) ? 1 : -1;
    close(mine.map((v) => v * sign), q.xyzw, tol.quaternion);
    close(rotate(q.xyzw as Quaternion, q.vector as Vec3), q.rotated, 1e-9);
  });

  it("puts w last: a half turn about Z maps +X to -X", () => {
    close(rotate([0, 0, 1, 0], [1, 0, 0]), [-1, 0, 0], 1e-15);
  });
});

describe("image-to-world mapping", () => {
  it.each(vectors.cameras as any[])("$model camera projects the shared points", (c) => {
    c.points.forEach((p: Vec3, i: number) => close(project(c.P, p), c.pixels[i], tol.pixel));
  });

  it("puts the image origin top-left with y down (world +Y is image up)", () => {
    const c = vectors.cameras.find((c: any) => c.model === "weak-perspective");
    const up = project(c.P, [0, 0.1, 0]);
    const right = project(c.P, [0.1, 0, 0]);
    expect(up[1]).toBeLessThan(c.principal_px[1]);
    expect(right[0]).toBeGreaterThan(c.principal_px[0]);
  });

  it("back-projects a pixel to a ray whose points project onto that pixel", () => {
    const c = vectors.cameras.find((c: any) => c.model === "weak-perspective");
    c.pixels.forEach((px: XY) => {
      const ray = weakRay(c.scale_px_per_m, c.principal_px, px);
      for (const t of [0, 1.5, -3]) {
        const p: Vec3 = [0, 1, 2].map((k) => ray.origin[k] + t * ray.direction[k]) as Vec3;
        close(project(c.P, p), px, tol.pixel);
      }
    });
  });
});

describe("forward kinematics", () => {
  it("matches the shared vector", () => {
    const fk = vectors.forward_kinematics;
    const frames = forward(fk.offsets, fk.parents, fk.local_rotations, fk.root_rotation, fk.root_translation);
    frames.positions.forEach((p, i) => close(p, fk.positions[i], tol.position));
  });
});
