// The page's views, each drawn from the state: what the app redraws through (app/view.ts).
import { marksAs, torsoJoints } from "../app/actor";
import { mapping } from "../app/mapping";
import { restPose } from "../mapping";
import { picture, rigSource, state } from "../app/state";
import { behindBody, facing } from "../depth";
import type { View } from "../app/view";
import { renderBodies } from "./bodies";
import { renderControls } from "./controls";
import { renderJoints } from "./joints";
import { renderLimbs } from "./limbs";
import { MAPPED_COLOR, renderMapping } from "./mapping";
import { referencePixels, referencePositions, renderReference } from "./reference";
import type { BodyOnPicture } from "./body/onpicture";
import { drawConfidence } from "./detect";
import { display, marginShown } from "./display";
import type { Overlay } from "./overlay";
import { renderStatus, showErrorBanner, showNoticeBanner } from "./status";
import type { Cue, View3D } from "./view3d";

function behind(): boolean[] {
  const torso = torsoJoints();
  if (!torso || !state.posed || !state.response) return [];
  return behindBody(state.posed, [torso.hips, torso.left, torso.right], state.response.orientation.camera.P);
}

/** A cone at the face and at each foot, pointing the way the figure faces. */
function frontCues(): Cue[] {
  const torso = torsoJoints();
  const posed = state.posed;
  if (!torso || !posed || !state.actor) return [];
  return ["Head", "LeftFoot", "RightFoot"].flatMap((bone) => {
    const joint = marksAs(bone);
    const i = joint === undefined ? -1 : posed.names.indexOf(joint);
    const dir = i < 0 ? null : facing(state.actor!, posed, joint!, torso);
    return dir ? [{ at: posed.positions[i], dir }] : [];
  });
}

export class Page implements View {
  constructor(
    readonly overlay: Overlay,
    /** null where the browser has no WebGL. */
    readonly view3d: View3D | null,
    /** The body drawn over the picture; null without WebGL. */
    readonly bodyOnPicture: BodyOnPicture | null,
  ) {}

  drawPicture(): void {
    const s = state.session;
    this.overlay.draw({
      image: picture.image,
      imageSize: [s.picture.width, s.picture.height],
      marks: s.marks,
      selected: state.selected,
      posed: state.posed,
      behind: behind(),
      reference: referencePixels(),
      margin: marginShown(),
    });
    drawConfidence(this.overlay);
    const on = display.bodyOnPicture && this.view3d && this.bodyOnPicture && state.posed && state.response;
    if (on) {
      const body = this.view3d!.body;
      this.bodyOnPicture!.draw(this.view3d!.sceneOfBody, body.revision, state.posed!, state.response!.orientation.camera.P, this.overlay.fit);
    } else {
      this.bodyOnPicture?.hide();
    }
  }

  render(): void {
    // The 3D view first: it poses the body that the picture's overlay draws too.
    const step = mapping.step;
    if (this.view3d && step) {
      // The rig being mapped, at rest: no body, its joints with a role coloured.
      this.view3d.skeletonShown = true;
      this.view3d.showReference(null, []);
      const colours = Object.fromEntries(Object.keys(step.map.toJson()).map((j) => [j, MAPPED_COLOR]));
      const selected = step.map.selected === null ? null : (step.map.jointOf(step.map.selected) ?? null);
      this.view3d.show(restPose(step.rig.names, step.rig.parents, step.rest), selected, [], null, {}, colours);
    } else if (this.view3d) {
      this.view3d.skeletonShown = display.skeleton;
      const body = state.actor && { actor: state.actor, id: state.actorId, bytes: rigSource.bytes };
      this.view3d.showReference(state.posed && referencePositions(), state.posed?.parents ?? []);
      this.view3d.show(state.posed, state.selected, frontCues(), body, state.response?.proportions.bone_scales ?? {});
    }
    this.drawPicture();
    renderJoints();
    renderControls();
    renderStatus();
    renderLimbs();
    renderBodies();
    renderReference();
    renderMapping();
  }

  showError(message: string | null): void {
    showErrorBanner(message);
  }

  showNotice(message: string | null): void {
    showNoticeBanner(message);
  }

  reframe(): void {
    this.view3d?.reframe();
  }
}
