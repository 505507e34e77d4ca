import { describe, expect, it } from "vitest";
import type { Posed } from "./compose";
import { fromAxisAngle, multiply } from "./conventions";
import { jointDifferences, otherRig, placedOn, rotationAngleDeg, type Reference } from "./reference";
import type { Quaternion, Vec3 } from "./types";

const deg = (r: number) => (r * 180) / Math.PI;

describe("rotationAngleDeg", () => {
  const q1 = fromAxisAngle([0.3, -1, 0.2], 0.8);
  it.each([0, 1e-7, 0.4, 1.5, 3, Math.PI])("is the angle of the rotation between them (%f rad)", (angle) => {
    const q2 = multiply(q1, fromAxisAngle([1, 2, -3], angle));
    expect(rotationAngleDeg(q1, q2)).toBeCloseTo(deg(angle), 9);
    const minus = q2.map((v) => -v) as Quaternion; // q and -q are one rotation
    expect(rotationAngleDeg(q1, minus)).toBeCloseTo(deg(angle), 9);
  });
  it("takes the shorter way round", () => {
    expect(rotationAngleDeg(fromAxisAngle([0, 1, 0], 0), fromAxisAngle([0, 1, 0], (350 * Math.PI) / 180))).toBeCloseTo(10, 9);
  });
});

// A chain root -> a -> b along +Y; world rotations from the locals written out.
function chain(locals: Quaternion[]): Posed {
  const rotations = [locals[0], multiply(locals[0], locals[1]), multiply(multiply(locals[0], locals[1]), locals[2])];
  const positions: Vec3[] = [[0, 1, 0], [0, 2, 0], [0, 3, 0]];
  return { names: ["root", "a", "b"], parents: [null, 0, 1], positions, rotations, pixels: [], limbs: {}, work_j: 0, body: null };
}

const I: Quaternion = [0, 0, 0, 1];

describe("jointDifferences", () => {
  it("gives each joint its local angle, largest first, and 0 for the same pose", () => {
    const posed = chain([fromAxisAngle([0, 1, 0], 0.2), I, I]);
    const turned: Reference = {
      source: "r.json",
      names: ["b", "root", "a"], // another order: matched by name
      parents: [2, null, 1],
      local_rotations: [fromAxisAngle([1, 0, 0], 0.3), fromAxisAngle([0, 1, 0], 0.2), fromAxisAngle([0, 0, 1], 0.5)],
      positions: [[0, 0, 0], [0, 0, 0], [0, 0, 0]],
    };
    const rows = jointDifferences(posed, turned);
    expect(rows.map((r) => r.joint)).toEqual(["a", "b", "root"]);
    expect(rows[0].angle_deg).toBeCloseTo(deg(0.5), 9);
    expect(rows[1].angle_deg).toBeCloseTo(deg(0.3), 9);
    expect(rows[2].angle_deg).toBeCloseTo(0, 9);
    const same: Reference = { ...turned, names: ["root", "a", "b"], parents: [null, 0, 1], local_rotations: [fromAxisAngle([0, 1, 0], 0.2), I, I] };
    expect(Math.max(...jointDifferences(posed, same).map((r) => r.angle_deg))).toBeLessThan(1e-9);
  });

  it("names the joints of another rig", () => {
    const ref: Reference = { source: "clip.bvh:3", names: ["root", "x"], parents: [null, 0], local_rotations: [I, I], positions: [[0, 0, 0], [0, 1, 0]] };
    expect(otherRig(["root", "a", "b"], ref)).toBe("clip.bvh:3: a pose of another rig: it lacks a, b; it has x, which the actor lacks");
    expect(otherRig(["root", "x"], ref)).toBeNull();
  });

  it("places the reference's root on the pose's", () => {
    const posed = chain([I, I, I]);
    const ref: Reference = { source: "r", names: ["root", "a", "b"], parents: [null, 0, 1], local_rotations: [I, I, I], positions: [[5, 5, 5], [5, 6, 5], [6, 6, 5]] };
    expect(placedOn(posed, ref)).toEqual([[0, 1, 0], [0, 2, 0], [1, 2, 0]]);
  });
});
