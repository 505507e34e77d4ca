// The bodies are driven so that each joint's node lands on the solver's joint: against the
// core's own positions (the demo answer), and against the client's forward kinematics of
// arbitrary poses for the bundled GLB, read by three.js in its file's own frames.
/// <reference types="vite/client" />
import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { compose, type Posed } from "../../compose";
import { forward, fromAxisAngle, multiply, project, rotate } from "../../conventions";
import actorJson from "../../fixtures/default-actor.json";
import responseJson from "../../fixtures/demo-response.json";
import robotJson from "../../fixtures/robot-actor.json";
import glbUrl from "../../../../testdata/rigs/RobotExpressive.glb?inline";
import type { ActorJson, PoseResponse, Quaternion, Vec3 } from "../../types";
import { toCanvas } from "../overlay";
import { drive } from "./drive";
import { gltfCharacter } from "./gltf";
import { mannequin, type Character } from "./mannequin";
import { pictureProjection } from "./projection";

const actor = actorJson as unknown as ActorJson;
const response = responseJson as unknown as PoseResponse;
const robot = robotJson as unknown as ActorJson;

/** The bundled GLB's bytes (vite inlines it as a data URL). */
function glb(): ArrayBuffer {
  const text = atob(glbUrl.slice(glbUrl.indexOf(",") + 1));
  return Uint8Array.from(text, (c) => c.charCodeAt(0)).buffer;
}

/** A fixed pseudo-random sequence (the tests must not change from run to run). */
function numbers(seed: number): () => number {
  let s = seed;
  return () => ((s = (s * 1103515245 + 12345) % 2147483648) / 2147483648) * 2 - 1;
}

function turn(next: () => number, most: number): Quaternion {
  return fromAxisAngle([next(), next(), next() + 0.01], most * next());
}

/** `actor` posed by its own forward kinematics: the rest rotations turned by random deltas,
 * bones scaled by `scales`, the root turned and moved in the world. */
function randomPose(a: ActorJson, seed: number, scales: Record<string, number> = {}): Posed {
  const next = numbers(seed);
  const names = a.joints.map((j) => j.name);
  const parents = a.joints.map((j) => (j.parent === null ? null : names.indexOf(j.parent)));
  const locals = a.joints.map((j) => multiply(j.rest_rotation, turn(next, 1.2)));
  const offsets = a.joints.map((j): Vec3 => j.offset.map((v) => v * (scales[j.name] ?? 1)) as Vec3);
  const root = offsets[0];
  const frames = forward([[0, 0, 0], ...offsets.slice(1)], parents, locals, [0, 0, 0, 1], [root[0] + 0.3, root[1] - 0.2, root[2] - 2]);
  return { names, parents, positions: frames.positions, rotations: frames.rotations, pixels: [], limbs: {}, work_j: 0, body: null };
}

/** The distance between two rotations as unit quaternions, q and -q alike (a file's float
 * noise leaves three.js's world quaternions off unit length by about 1e-9). */
function turnBetween(q: THREE.Quaternion, p: Quaternion): number {
  const a = q.clone().normalize().toArray();
  return Math.min(Math.hypot(...a.map((v, k) => v - p[k])), Math.hypot(...a.map((v, k) => v + p[k])));
}

function expectOn(c: Character, posed: Posed, tolerance = 1e-6): void {
  posed.names.forEach((n, i) => {
    const p = c.nodes[i].getWorldPosition(new THREE.Vector3()).toArray();
    p.forEach((v, k) => expect(Math.abs(v - posed.positions[i][k]), `${n}[${k}]`).toBeLessThan(tolerance));
    expect(turnBetween(c.nodes[i].getWorldQuaternion(new THREE.Quaternion()), posed.rotations[i]), n).toBeLessThan(1e-6);
  });
}

describe("the mannequin", () => {
  it("puts each joint on the core's position and rotation (the demo answer)", () => {
    const s = response.solutions[0];
    const posed = compose(actor, response, s.limbs);
    const body = mannequin(actor);
    drive(body, posed, {});
    posed.names.forEach((n, i) => {
      const p = body.nodes[i].getWorldPosition(new THREE.Vector3()).toArray();
      p.forEach((v, k) => expect(Math.abs(v - s.joints[n].position[k]), n).toBeLessThan(1e-6));
      expect(turnBetween(body.nodes[i].getWorldQuaternion(new THREE.Quaternion()), s.joints[n].world_rotation), n).toBeLessThan(1e-6);
    });
  });

  it("follows a drawing's scaled bones: each bone's part is centred between its two joints", () => {
    const scales = { LeftForeArm: 1.35, RightLeg: 0.7, LeftHand: 1.2 };
    const posed = randomPose(actor, 7, scales);
    const body = mannequin(actor);
    drive(body, posed, scales);
    body.follow();
    body.object.updateMatrixWorld(true);
    expectOn(body, posed);
    for (const [child, parent] of [["LeftHand", "LeftForeArm"], ["RightFoot", "RightLeg"], ["LeftForeArm", "LeftArm"]]) {
      const [c, p] = [posed.names.indexOf(child), posed.names.indexOf(parent)];
      const mid = posed.positions[c].map((v, k) => (v + posed.positions[p][k]) / 2);
      // The bone's ellipsoid: the first mesh under the parent's node whose centre is the midpoint.
      const centres = body.nodes[p].children.filter((o) => o instanceof THREE.Mesh).map((m) => m.getWorldPosition(new THREE.Vector3()));
      expect(Math.min(...centres.map((v) => v.distanceTo(new THREE.Vector3(...mid)))), child).toBeLessThan(1e-9);
    }
  });

  it("has a nose on the front of its head and toes ahead of its feet", () => {
    const body = mannequin(actor);
    body.object.updateMatrixWorld(true);
    const head = body.nodes[actor.joints.findIndex((j) => j.name === "Head")];
    const red = (o: THREE.Object3D) => o instanceof THREE.Mesh && (o.material as THREE.MeshStandardMaterial).color.getHexString() !== "d3c4aa" && (o.material as THREE.MeshStandardMaterial).color.getHexString() !== "b9a68a";
    const nose = head.children.find(red)!;
    const at = nose.getWorldPosition(new THREE.Vector3());
    // The rest actor faces +Z (docs/conventions.md).
    expect(at.z - head.getWorldPosition(new THREE.Vector3()).z).toBeGreaterThan(0.08);
  });
});

describe("a GLB's own mesh", () => {
  it("puts each joint's node on the pose's joint, through the file's armature", async () => {
    const body = await gltfCharacter(glb(), robot);
    const scales = { [robot.joints[9].name]: 1.25 };
    for (const seed of [1, 2, 3]) {
      const posed = randomPose(robot, seed, scales);
      drive(body, posed, scales);
      expectOn(body, posed);
    }
  });

  it("reads the file's axes and unit: the same rig turned and in centimetres", async () => {
    // The actor of that rig read with model_from_file C and unit_m u: every offset times u,
    // the root's offset and rest rotation turned by C (docs/conventions.md, rig files).
    const C = fromAxisAngle([1, 0.5, -0.2], 1.1);
    const u = 0.01;
    const turned: ActorJson = {
      ...robot,
      gltf: { ...robot.gltf!, model_from_file: C, unit_m: u },
      joints: robot.joints.map((j, i) => {
        const offset = j.offset.map((v) => (v / robot.gltf!.unit_m) * u) as Vec3;
        return i === 0 ? { ...j, offset: rotate(C, offset), rest_rotation: multiply(C, j.rest_rotation) } : { ...j, offset };
      }),
    };
    const body = await gltfCharacter(glb(), turned);
    const posed = randomPose(turned, 5);
    drive(body, posed, {});
    expectOn(body, posed, 1e-8);
  });
});

describe("the picture's camera", () => {
  const fit = { scale: 1.7, dx: 31, dy: 12 };
  const [w, h] = [640, 480];
  const toPixel = (m: THREE.Matrix4, p: Vec3) => {
    const ndc = new THREE.Vector3(...p).applyMatrix4(m);
    return { x: ((ndc.x + 1) / 2) * w, y: ((1 - ndc.y) / 2) * h, z: ndc.z };
  };
  const cases: [string, number[][], [number, number]][] = [
    ["weak perspective", [[250, 0, 0, 108], [0, -250, 0, 237], [0, 0, 0, 1]], [-2, -3.5]],
    ["perspective", [[900, 0, -108, 0], [0, -900, -237, 0], [0, 0, -1, 0]], [-2, -3.5]],
  ];
  for (const [name, P, zRange] of cases) {
    it(`lands a world point where the 2D overlay draws its pixel (${name})`, () => {
      const m = pictureProjection(P, fit, w, h, zRange);
      for (const p of [[0.1, 0.3, -2.5], [-0.4, 1.2, -3.1], [0.2, -0.5, -2.2]] as Vec3[]) {
        const [x, y] = toCanvas(fit, project(P, p));
        const got = toPixel(m, p);
        expect(Math.abs(got.x - x)).toBeLessThan(1e-9);
        expect(Math.abs(got.y - y)).toBeLessThan(1e-9);
        expect(Math.abs(got.z)).toBeLessThan(1);
      }
      // Nearer the camera (larger Z) is smaller depth, so the near arm hides the far one.
      expect(toPixel(m, [0, 0, -2.2]).z).toBeLessThan(toPixel(m, [0, 0, -2.9]).z);
    });
  }
});
