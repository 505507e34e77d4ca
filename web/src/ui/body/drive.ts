// A character's joints driven by the solver's pose: the node that plays each actor joint is
// given the joint's local rotation (rest rotation included, docs/conventions.md) and its rest
// translation times the bone's scale; the root's node is placed so that its world frame is
// the root's world frame, whatever its ancestors in the file (an armature, the file's axes and
// unit) do to it.
import * as THREE from "three";
import type { Posed } from "../../compose";
import { conjugate, multiply } from "../../conventions";

/** A body to pose: `object` holds it at the world's origin; `nodes[i]` plays actor joint
 * `i` (the actor's order, parents first), `rest[i]` is that node's rest translation. */
export interface Rigged {
  object: THREE.Object3D;
  nodes: THREE.Object3D[];
  rest: THREE.Vector3[];
}

const parentWorld = new THREE.Matrix4();
const parentRotation = new THREE.Quaternion();
const unused = new THREE.Vector3();
const q = new THREE.Quaternion();

/** Poses `rig` as `posed`; `scales` are the drawing's bone scales (response.proportions). */
export function drive(rig: Rigged, posed: Posed, scales: Record<string, number>): void {
  posed.parents.forEach((parent, i) => {
    const node = rig.nodes[i];
    const r = posed.rotations[i];
    if (parent !== null) {
      node.quaternion.fromArray(multiply(conjugate(posed.rotations[parent]), r));
      node.position.copy(rig.rest[i]).multiplyScalar(scales[posed.names[i]] ?? 1);
      return;
    }
    // The root: its world frame given, its local one found through its parent's world
    // (rotation and uniform scale; a glTF's are checked uniform when it is read).
    node.parent!.updateWorldMatrix(true, false);
    parentWorld.copy(node.parent!.matrixWorld);
    parentWorld.decompose(unused, parentRotation, unused);
    node.quaternion.copy(parentRotation.invert()).multiply(q.fromArray(r));
    node.position.fromArray(posed.positions[i]).applyMatrix4(parentWorld.invert());
  });
  rig.object.updateMatrixWorld(true);
}
