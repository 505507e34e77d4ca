import { describe, expect, it } from "vitest";
import { compose, limbChoices, poseJson } from "./compose";
import { project } from "./conventions";
import actorJson from "./fixtures/default-actor.json";
import responseJson from "./fixtures/demo-response.json";
import type { ActorJson, PoseResponse, Vec3 } from "./types";

const actor = actorJson as unknown as ActorJson;
const response = responseJson as unknown as PoseResponse;

describe("compose", () => {
  it("rebuilds every full-body solution from its limb choices (client FK against the core's positions)", () => {
    response.solutions.forEach((s) => {
      const posed = compose(actor, response, s.limbs);
      posed.names.forEach((n, i) => {
        s.joints[n].position.forEach((v, k) => expect(Math.abs(posed.positions[i][k] - v)).toBeLessThan(1e-9));
      });
      expect(posed.body).not.toBeNull();
      // Body work is the sum of its limbs' work.
      expect(Math.abs(posed.work_j - s.work_j)).toBeLessThan(1e-9);
    });
  });

  it("projects with the response's camera", () => {
    const posed = compose(actor, response, response.solutions[0].limbs);
    const P = response.orientation.camera.P;
    posed.positions.forEach((p, i) => expect(posed.pixels[i]).toEqual(project(P, p as Vec3)));
  });

  it("changes only the chosen limb when a limb's solution is flipped", () => {
    const best = response.solutions[0].limbs;
    const limb = response.limbs.find((l) => l.solutions.length > 1)!;
    const flipped = { ...best, [limb.target]: (best[limb.target] % limb.solutions.length) + 1 };
    const a = compose(actor, response, best);
    const b = compose(actor, response, flipped);
    const moved = a.names.filter((_, i) => a.positions[i].some((v, k) => Math.abs(v - b.positions[i][k]) > 1e-6));
    expect(moved.length).toBeGreaterThan(0);
    const chainRoot = limb.chain[0];
    const inLimb = (n: string): boolean => {
      const j = actor.joints.find((j) => j.name === n)!;
      return j.parent !== null && (j.parent === chainRoot || inLimb(j.parent));
    };
    moved.forEach((n) => expect(inLimb(n)).toBe(true));
  });

  it("shows each limb's first solution unless another one it has is chosen", () => {
    const [a, b] = response.limbs.filter((l) => l.solutions.length > 1).map((l) => l.target);
    const out = limbChoices(response, { [a]: 99, [b]: 2 });
    expect(out[a]).toBe(1);
    expect(out[b]).toBe(2);
    // the first solution of a limb fits at least as well as any other it has
    response.limbs.forEach((l) => l.solutions.forEach((s) => expect(l.solutions[0].error_px).toBeLessThanOrEqual(s.error_px + 1)));
  });
});

describe("poseJson", () => {
  it("writes [x, y, z, w] unit quaternions whose product down the tree gives the world rotations", () => {
    const posed = compose(actor, response, response.solutions[0].limbs);
    const out = poseJson("default", response, posed) as any;
    for (const [name, j] of Object.entries<any>(out.joints)) {
      expect(Math.abs(Math.hypot(...j.world_rotation) - 1)).toBeLessThan(1e-9);
      const expected = response.solutions[0].joints[name];
      // q and -q are the same rotation
      const dot = j.world_rotation.reduce((s: number, v: number, k: number) => s + v * expected.world_rotation[k], 0);
      expect(Math.abs(Math.abs(dot) - 1)).toBeLessThan(1e-9);
      const ldot = j.local_rotation.reduce((s: number, v: number, k: number) => s + v * expected.local_rotation[k], 0);
      expect(Math.abs(Math.abs(ldot) - 1)).toBeLessThan(1e-9);
    }
  });
});
