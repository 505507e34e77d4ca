// The default actor's joints (docs/conventions.md) and the role each plays when marked:
// orient marks fix the view, targets pose a limb, via marks (elbows, knees) shape it.

export type Role = "orient" | "target" | "via";

export const BONES = {
  Hips: { label: "hips (centre)", role: "orient", key: "h" },
  Spine1: { label: "chest", role: "orient", key: "c" },
  Neck: { label: "neck", role: "orient", key: "n" },
  RightArm: { label: "right shoulder", role: "orient", key: "1" },
  LeftArm: { label: "left shoulder", role: "orient", key: "2" },
  RightUpLeg: { label: "right hip", role: "orient", key: "3" },
  LeftUpLeg: { label: "left hip", role: "orient", key: "4" },
  Head: { label: "head", role: "target", key: "t" },
  RightForeArm: { label: "right elbow", role: "via", key: "q" },
  RightHand: { label: "right hand", role: "target", key: "a" },
  LeftForeArm: { label: "left elbow", role: "via", key: "w" },
  LeftHand: { label: "left hand", role: "target", key: "s" },
  RightLeg: { label: "right knee", role: "via", key: "e" },
  RightFoot: { label: "right foot", role: "target", key: "d" },
  LeftLeg: { label: "left knee", role: "via", key: "r" },
  LeftFoot: { label: "left foot", role: "target", key: "f" },
} as const satisfies Record<string, { label: string; role: Role; key: string }>;

export type BoneName = keyof typeof BONES;

export const BONE_NAMES = Object.keys(BONES) as BoneName[];

export function isBone(name: string): name is BoneName {
  return Object.hasOwn(BONES, name);
}

export function roleOf(name: string): Role | undefined {
  return isBone(name) ? BONES[name].role : undefined;
}
