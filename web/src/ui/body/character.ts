// The body shown for the actor posed: the mannequin at once, and for a glTF rig its own mesh
// once three.js has read the uploaded file (the mannequin stays where it cannot be read).
import * as THREE from "three";
import type { Posed } from "../../compose";
import type { ActorJson } from "../../types";
import { drive } from "./drive";
import { gltfCharacter } from "./gltf";
import { mannequin, type Character } from "./mannequin";

/** The layer the body is drawn on, alone, over the picture. */
export const BODY_LAYER = 1;

/** The actor to show a body for: its id, and the uploaded file's bytes for a rig. */
export interface BodySource {
  actor: ActorJson;
  id: string;
  bytes: ArrayBuffer | null;
}

export class Body {
  private character: Character | null = null;
  private id: string | null = null;
  private last: { posed: Posed; scales: Record<string, number> } | null = null;
  /** How many bodies it has shown. */
  revision = 0;

  constructor(
    private readonly holder: THREE.Object3D,
    /** Called when a rig's mesh has replaced the mannequin. */
    private readonly changed: () => void,
  ) {}

  get kind(): Character["kind"] | null {
    return this.character?.kind ?? null;
  }

  /** The world position of the node that plays `joint`, as drawn. */
  jointWorld(joint: string): [number, number, number] | null {
    const i = this.last?.posed.names.indexOf(joint) ?? -1;
    return this.character && i >= 0 ? this.character.nodes[i].getWorldPosition(new THREE.Vector3()).toArray() : null;
  }

  show(source: BodySource | null, posed: Posed | null, scales: Record<string, number>): void {
    if (!source || !posed) {
      this.holder.visible = false;
      return;
    }
    if (source.id !== this.id) this.use(source);
    this.holder.visible = true;
    this.last = { posed, scales };
    this.pose();
  }

  private pose(): void {
    if (!this.character || !this.last) return;
    drive(this.character, this.last.posed, this.last.scales);
    this.character.follow();
    this.character.object.updateMatrixWorld(true);
  }

  private use(source: BodySource): void {
    this.id = source.id;
    this.swap(mannequin(source.actor));
    if (!source.actor.gltf || !source.bytes) return;
    gltfCharacter(source.bytes, source.actor).then(
      (c) => {
        if (this.id !== source.id) return; // another actor meanwhile
        this.swap(c);
        this.pose();
        this.changed();
      },
      (e) => console.warn(`sketchpose: the rig's mesh cannot be shown, the mannequin stands in (${String(e)})`),
    );
  }

  private swap(c: Character): void {
    if (this.character) this.holder.remove(this.character.object);
    c.object.traverse((o) => o.layers.enable(BODY_LAYER));
    this.holder.add(c.object);
    this.character = c;
    this.revision += 1;
  }
}
