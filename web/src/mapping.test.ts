// The mapping step's state: assigning, reassigning, undo, completeness and the map as
// `--roles` reads it; a map file's text; a rig's rest pose stood upright for the 3D view.
import { describe, expect, it } from "vitest";
import { MAP_ROLES, parseRoleMap, REQUIRED_ROLES, RoleMapping, upright } from "./mapping";
import { fromAxisAngle } from "./conventions";
import type { Vec3 } from "./types";

const joints = Array.from({ length: 20 }, (_, i) => `node${i}`);

describe("RoleMapping", () => {
  it("a click assigns the selected role and selects the next one to assign", () => {
    const m = new RoleMapping(joints);
    expect(m.selected).toBe("pelvis");
    expect(m.assign("node3")).toBe(true);
    expect(m.jointOf("pelvis")).toBe("node3");
    expect(m.roleOf("node3")).toBe("pelvis");
    expect(m.selected).toBe("chest");
    m.select("l_knee");
    m.assign("node9");
    // The next after the knee still to assign, not the first of the list.
    expect(m.selected).toBe("l_ankle");
    expect(m.toAssign).not.toContain("l_knee");
    expect(m.assign("not-a-joint")).toBe(false);
  });

  it("a joint has one role: giving it another takes the first away", () => {
    const m = new RoleMapping(joints);
    m.assign("node1"); // pelvis
    m.select("chest");
    m.assign("node1");
    expect([m.jointOf("pelvis"), m.jointOf("chest")]).toEqual([undefined, "node1"]);
    expect(m.toAssign[0]).toBe("pelvis");
  });

  it("undo takes back each assignment in turn and selects its role again", () => {
    const m = new RoleMapping(joints);
    m.assign("node1");
    m.assign("node2");
    m.select("pelvis");
    m.assign("node5"); // moves the pelvis
    expect(m.undo()).toBe(true);
    expect([m.jointOf("pelvis"), m.selected]).toEqual(["node1", "pelvis"]);
    m.undo();
    expect([m.jointOf("chest"), m.selected]).toEqual([undefined, "chest"]);
    m.undo();
    expect(m.toJson()).toEqual({});
    expect([m.undo(), m.canUndo]).toEqual([false, false]);
    m.assign("node4");
    m.clear();
    expect(m.toJson()).toEqual({});
    m.undo();
    expect(m.jointOf("pelvis")).toBe("node4");
  });

  it("is complete when every required role has a joint, and serialises as joint -> role", () => {
    const m = new RoleMapping(joints);
    REQUIRED_ROLES.forEach((role, i) => {
      expect(m.complete).toBe(false);
      expect(m.selected).toBe(role);
      m.assign(joints[i]);
    });
    expect([m.complete, m.selected, m.toAssign]).toEqual([true, null, []]);
    m.select("neck");
    m.assign("node19");
    const map = m.toJson();
    expect(Object.keys(map)).toHaveLength(REQUIRED_ROLES.length + 1);
    expect(new Set(Object.values(map)).size).toBe(Object.keys(map).length);
    expect(map.node0).toBe("pelvis");
    expect(map.node19).toBe("neck");
    // The same map, read back (a session's, a remembered one), gives the same assignments.
    expect(new RoleMapping(joints, JSON.parse(JSON.stringify(map))).toJson()).toEqual(map);
  });

  it("starts from a map, leaving out joints the rig lacks and roles the page does not know", () => {
    const m = new RoleMapping(joints, { node1: "pelvis", ghost: "chest", node2: "tail", node3: "head" });
    expect(m.toJson()).toEqual({ node1: "pelvis", node3: "head" });
    expect(m.selected).toBe("chest");
    expect(m.toAssign).toHaveLength(REQUIRED_ROLES.length - 2);
    expect(MAP_ROLES).toEqual(expect.arrayContaining([...REQUIRED_ROLES]));
  });
});

describe("parseRoleMap", () => {
  it("reads a JSON object of names to roles, and names the field otherwise", () => {
    expect(parseRoleMap('{"Hips": "pelvis"}')).toEqual({ Hips: "pelvis" });
    for (const bad of ["{", "[]", '{"Hips": 3}', "null", '"pelvis"']) {
      expect(() => parseRoleMap(bad)).toThrow(/^roles: /);
    }
  });
});

describe("upright", () => {
  // A figure standing along +Y, 1.8 units tall, side-on: its arms along Z; root at (5, 1, 5).
  const sideOn: Vec3[] = [
    [5, 1, 5], // root (pelvis)
    [5, 1.8, 5], // head top
    [5, 1.5, 4.2], // a hand
    [5, 1.5, 5.8], // the other
    [5.1, 0, 5.2], // a foot
  ];
  const d = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

  it("turns the arms across the view, 1.7 tall, rooted at the origin on the floor", () => {
    const p = upright(sideOn);
    const ys = p.map((q) => q[1]);
    expect(Math.min(...ys)).toBeCloseTo(0);
    expect(Math.max(...ys)).toBeCloseTo(1.7);
    expect(p[1][1]).toBeGreaterThan(p[4][1]); // the head above the foot
    expect([p[0][0], p[0][2]]).toEqual([0, 0]);
    expect(Math.abs(p[2][0] - p[3][0])).toBeCloseTo((1.6 * 1.7) / 1.8);
    expect(Math.abs(p[2][2] - p[3][2])).toBeCloseTo(0);
  });

  it("is a rotation and a uniform scale: distances keep their ratios, handedness kept", () => {
    const p = upright(sideOn);
    const ratio = 1.7 / 1.8;
    for (const [i, j] of [[0, 1], [0, 2], [2, 3], [3, 4], [0, 4]]) expect(d(p[i], p[j]) / d(sideOn[i], sideOn[j])).toBeCloseTo(ratio);
    // The signed volume of three edges from the root keeps its sign under a rotation.
    const vol = (q: Vec3[]) => {
      const [a, b, c] = [1, 2, 4].map((k) => q[k].map((v, x) => v - q[0][x]));
      return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    };
    expect(Math.sign(vol(p))).toBe(Math.sign(vol(sideOn)));
  });

  it("keeps +Y up when the arm span is wider than the figure is tall", () => {
    const wide: Vec3[] = [[0, 1, 0], [0, 1.6, 0], [-1, 1.4, 0], [1, 1.4, 0], [0, 0.9, 0.8]];
    const p = upright(wide);
    expect(p[1][1]).toBeCloseTo(1.7);
    expect(p[2][0]).toBeCloseTo((-1 * 1.7) / 0.7);
  });

  it("stands a Z-up rig up by the server's turn, which would otherwise lie on its back", () => {
    // The side-on figure with Z up: (x, y, z) -> (x, -z, y), and its turn back, -90° about X.
    const zUp = sideOn.map(([x, y, z]): Vec3 => [x, -z, y]);
    const p = upright(zUp, 0, fromAxisAngle([1, 0, 0], -Math.PI / 2));
    expect(p[1][1]).toBeCloseTo(1.7); // the head on top
    expect(p[4][1]).toBeCloseTo(0); // the foot on the floor
    // Lying: without the turn its height is the figure's depth.
    expect(upright(zUp)[1][1]).toBeLessThan(1.7 * 0.6);
  });
});
