// The mannequin: a body made in code for an actor without a mesh of its own (the default
// actor, a BVH rig). An artist's wooden mannequin: an ellipsoid along each bone, a ball at
// each limb joint, a head with a nose and feet with toes in the accent colour, so the way it
// faces is plain. Each part hangs rigidly from its joint's node; the ellipsoids follow their
// bones' lengths when a drawing scales them.
import * as THREE from "three";
import { CONFIG } from "../../config";
import { conjugate, forward, rotate } from "../../conventions";
import type { ActorJson, Quaternion, Vec3 } from "../../types";
import type { Rigged } from "./drive";

/** The default actor's stature, for which the sizes below are given (metres). */
const STATURE_M = 1.75;

/** Half-widths of the ellipsoid from a joint (by its default-actor name) to its child:
 * across the body's left-right axis, and across the other; limbs are round. */
const SEGMENT: Record<string, [number, number]> = {
  "Hips>Spine": [0.15, 0.11],
  "Hips>LeftUpLeg": [0.085, 0.085],
  "Spine>Spine1": [0.145, 0.1],
  "Spine1>Neck": [0.165, 0.105],
  "Spine1>LeftShoulder": [0.06, 0.06],
  "Neck>Head": [0.05, 0.05],
  "LeftShoulder>LeftArm": [0.055, 0.055],
  "LeftArm>LeftForeArm": [0.05, 0.05],
  "LeftForeArm>LeftHand": [0.04, 0.04],
  "LeftUpLeg>LeftLeg": [0.075, 0.075],
  "LeftLeg>LeftFoot": [0.055, 0.055],
  "LeftFoot>LeftToeBase": [0.045, 0.035],
};
const TORSO: [number, number] = [0.15, 0.1];

/** A character: a rig to drive, and what follows the driven nodes. */
export interface Character extends Rigged {
  kind: "mannequin" | "gltf";
  /** Called after each drive (the mannequin's bones take their scaled lengths). */
  follow(): void;
}

interface Segment {
  mesh: THREE.Mesh;
  child: number;
  stretch: number;
}

const sphere = new THREE.SphereGeometry(1, 24, 16);
const nose = new THREE.ConeGeometry(0.03, 0.08, 12);

/** The default actor's name for a joint (`marks_as`'s inverse), the left side's for a right one. */
function defaultNames(actor: ActorJson): string[] {
  const byJoint = new Map(Object.entries(actor.marks_as).map(([bone, joint]) => [joint, bone]));
  return actor.joints.map((j) => (byJoint.get(j.name) ?? j.name).replace(/^Right/, "Left"));
}

/** A rotation whose columns are `x`, `y` (unit, orthogonal) and x × y. */
function basis(x: THREE.Vector3, y: THREE.Vector3): THREE.Quaternion {
  const z = new THREE.Vector3().crossVectors(x, y);
  return new THREE.Quaternion().setFromRotationMatrix(new THREE.Matrix4().makeBasis(x, y, z));
}

/** An across direction for a part along `along`: the body's left, else its front. */
function across(along: THREE.Vector3, left: THREE.Vector3, front: THREE.Vector3): THREE.Vector3 {
  for (const d of [left, front]) {
    const x = d.clone().addScaledVector(along, -d.dot(along));
    if (x.length() > 0.3) return x.normalize();
  }
  return new THREE.Vector3(1, 0, 0);
}

export function mannequin(actor: ActorJson): Character {
  const object = new THREE.Group();
  object.name = "mannequin";
  const wood = new THREE.MeshStandardMaterial({ color: "#d3c4aa", roughness: 0.75 });
  const ball = new THREE.MeshStandardMaterial({ color: "#b9a68a", roughness: 0.75 });
  const accent = new THREE.MeshStandardMaterial({ color: CONFIG.colors.front3d, roughness: 0.6 });
  const names = defaultNames(actor);
  const index = new Map(actor.joints.map((j, i) => [j.name, i]));
  const parents = actor.joints.map((j) => (j.parent === null ? null : index.get(j.parent)!));
  const restWorld = forward(
    actor.joints.map((j) => j.offset),
    parents,
    actor.joints.map((j) => j.rest_rotation),
  ).rotations;
  const heights = actor.joints.map((j) => j.rest_position[1]);
  const k = Math.max(Math.max(...heights) - Math.min(...heights), 0.1) / (STATURE_M * 0.88);
  const nodes: THREE.Object3D[] = [];
  const rest: THREE.Vector3[] = [];
  const segments: Segment[] = [];
  const thinnest = new Map<number, number>();
  const thin = (i: number, r: number) => thinnest.set(i, Math.min(thinnest.get(i) ?? Infinity, r));

  /** An ellipsoid (a scaled sphere, or `shape`) in joint `i`'s frame. */
  const part = (i: number, material: THREE.Material, centre: THREE.Vector3, turn: THREE.Quaternion, size: Vec3, shape: THREE.BufferGeometry = sphere) => {
    const mesh = new THREE.Mesh(shape, material);
    mesh.position.copy(centre);
    mesh.quaternion.copy(turn);
    mesh.scale.set(...size);
    nodes[i].add(mesh);
    return mesh;
  };

  actor.joints.forEach((j, i) => {
    const node = new THREE.Object3D();
    node.name = j.name;
    node.position.fromArray(j.offset);
    node.quaternion.fromArray(j.rest_rotation);
    (parents[i] === null ? object : nodes[parents[i]!]).add(node);
    nodes.push(node);
    rest.push(new THREE.Vector3(...j.offset));
  });

  actor.joints.forEach((j, i) => {
    // The body's left and front in this joint's rest frame.
    const inv: Quaternion = conjugate(restWorld[i]);
    const left = new THREE.Vector3(...rotate(inv, [1, 0, 0]));
    const front = new THREE.Vector3(...rotate(inv, [0, 0, 1]));
    const children = parents.flatMap((p, ci) => (p === i ? [ci] : []));
    for (const c of children) {
      const offset = rest[c];
      const length = offset.length();
      if (length < 1e-6) continue;
      const along = offset.clone().normalize();
      const key = `${names[i]}>${names[c]}`;
      const torso = j.torso && actor.joints[c].torso;
      const [a, b] = (SEGMENT[key] ?? (torso ? TORSO : [Math.min(Math.max(0.11 * length, 0.02), 0.07), 0])).map((r) => r * k);
      const r2 = b || a;
      // The torso's parts overlap into one trunk; a limb's meet at its ball joints.
      const stretch = torso ? 1.3 : 1.06;
      const mesh = part(i, wood, offset.clone().multiplyScalar(0.5), basis(across(along, left, front), along), [a, (length / 2) * stretch, r2]);
      segments.push({ mesh, child: c, stretch });
      thin(i, Math.min(a, r2));
      thin(c, Math.min(a, r2));
    }
    if (children.length > 0) return;
    // A leaf continues its bone (docs/conventions.md) as a head, a hand, toes or a knob.
    const dir = rest[i].length() > 1e-6 ? rest[i].clone().normalize() : new THREE.Vector3(0, 1, 0);
    const turn = basis(across(dir, left, front), dir);
    const at = (d: number) => dir.clone().multiplyScalar(d * k);
    if (names[i] === "Head") {
      part(i, wood, at(0.09), turn, [0.085 * k, 0.115 * k, 0.1 * k]);
      const ahead = new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), front);
      part(i, accent, at(0.08).addScaledVector(front, 0.11 * k), ahead, [k, k, k], nose);
    } else if (names[i] === "LeftHand") {
      part(i, wood, at(0.08), turn, [0.045 * k, 0.085 * k, 0.02 * k]);
    } else if (names[i] === "LeftToeBase") {
      part(i, accent, at(0.035), turn, [0.042 * k, 0.05 * k, 0.025 * k]);
    } else {
      part(i, ball, new THREE.Vector3(), new THREE.Quaternion(), [0.03 * k, 0.03 * k, 0.03 * k]);
    }
  });
  for (const [i, r] of thinnest) {
    if (!actor.joints[i].torso || names[i] === "Neck") part(i, ball, new THREE.Vector3(), new THREE.Quaternion(), [r, r, r].map((v) => v * 1.05) as Vec3);
  }
  object.traverse((o) => (o.frustumCulled = false));
  return {
    kind: "mannequin",
    object,
    nodes,
    rest,
    follow() {
      for (const s of segments) {
        const offset = nodes[s.child].position;
        s.mesh.position.copy(offset).multiplyScalar(0.5);
        s.mesh.scale.y = (offset.length() / 2) * s.stretch;
      }
    },
  };
}
