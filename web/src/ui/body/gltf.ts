// An uploaded glTF rig's own mesh, read by three.js's GLTFLoader from the bytes the user
// uploaded (the server says which node plays each actor joint). The file's scene is held in
// its axes and unit turned into the actor's (model_from_file, unit_m), so its joints' world
// frames are the actor's once driven.
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import type { ActorJson } from "../../types";
import type { Character } from "./mannequin";

export async function gltfCharacter(bytes: ArrayBuffer, actor: ActorJson): Promise<Character> {
  const rig = actor.gltf;
  if (!rig) throw new Error(`the actor '${actor.name}' was not read from a glTF file`);
  const gltf = await new GLTFLoader().parseAsync(bytes, "");
  const byNode = new Map<number, THREE.Object3D>();
  gltf.scene.traverse((o) => {
    const node = gltf.parser.associations.get(o)?.nodes;
    if (node !== undefined) byNode.set(node, o);
  });
  const nodes = rig.nodes.map((n, i) => {
    const o = byNode.get(n);
    if (!o) throw new Error(`the file has no node ${n} for the joint '${actor.joints[i].name}'`);
    return o;
  });
  // The server reads a joint's scale within 1e-3 of one as one (exporters leave float noise).
  for (const n of nodes) n.scale.setScalar(1);
  const object = new THREE.Group();
  object.name = "gltf";
  object.quaternion.fromArray(rig.model_from_file);
  object.scale.setScalar(rig.unit_m);
  object.add(gltf.scene);
  // A skinned mesh's bounds are its rest pose's: posed, it may leave them.
  object.traverse((o) => (o.frustumCulled = false));
  return { kind: "gltf", object, nodes, rest: nodes.map((n) => n.position.clone()), follow: () => {} };
}
