import { describe, expect, it } from "vitest";
import { buildRequest, clampToImage, freshChoices, History, insideImage, MARK_MARGIN, parseSessionFile, removeMark, setMark, toSessionFile, type Session } from "./session";

const picture = { name: "p.png", width: 100, height: 200, url: "data:image/png;base64,AAAA" };
const via = (t: string) => ({ LeftHand: ["LeftForeArm"], LeftFoot: ["LeftLeg"] })[t] ?? [];

function session(marks: Session["marks"]): Session {
  return { picture, marks, choices: freshChoices(), rig: null, reference: null };
}

const torso: Session["marks"] = [
  { joint: "Hips", xy: [50, 120] },
  { joint: "Neck", xy: [50, 50] },
  { joint: "LeftArm", xy: [60, 55] },
  { joint: "RightArm", xy: [40, 55] },
  { joint: "LeftUpLeg", xy: [58, 122] },
];

describe("buildRequest", () => {
  it("waits for five orient marks", () => {
    const out = buildRequest(session(torso.slice(0, 4)), via);
    expect(out).toEqual({ missing: expect.stringContaining("4 of 5") });
  });

  it("puts torso marks in orient and attaches via marks to their target", () => {
    const marks = [...torso, { joint: "LeftForeArm", xy: [70, 80] }, { joint: "LeftHand", xy: [80, 100] }] as Session["marks"];
    const out = buildRequest(session(marks), via);
    if (!("request" in out)) throw new Error("no request");
    expect(out.request.orient.map((m) => m.joint)).toEqual(torso.map((m) => m.joint));
    expect(out.request.targets).toEqual([{ joint: "LeftHand", xy: [80, 100], via: [{ joint: "LeftForeArm", xy: [70, 80] }] }]);
    expect(out.request.image).toEqual({ width: 100, height: 200 });
    expect(out.request.proportions).toBe("drawing"); // a new session's default
    const actor = buildRequest({ ...session(marks), choices: freshChoices("actor") }, via);
    expect("request" in actor && actor.request.proportions).toBe("actor");
  });

  it("names each mark by the actor's joint, and leaves out those the actor has not", () => {
    const rig: Record<string, string> = { Hips: "pelvis", Neck: "neck_base", LeftArm: "l_up", RightArm: "r_up", LeftUpLeg: "l_thigh" };
    rig.LeftHand = "l_wrist";
    rig.LeftForeArm = "l_elbow";
    const rigVia = (t: string) => (t === "l_wrist" ? ["l_elbow"] : []);
    const marks = [
      ...torso,
      { joint: "LeftForeArm", xy: [70, 80] },
      { joint: "LeftHand", xy: [80, 100] },
      { joint: "LeftFoot", xy: [60, 190] }, // no counterpart in this rig
    ] as Session["marks"];
    const out = buildRequest(session(marks), rigVia, "upload-1", (j) => rig[j]);
    if (!("request" in out)) throw new Error("no request");
    expect(out.request.actor).toBe("upload-1");
    expect(out.request.orient.map((m) => m.joint)).toEqual(["pelvis", "neck_base", "l_up", "r_up", "l_thigh"]);
    expect(out.request.targets).toEqual([{ joint: "l_wrist", xy: [80, 100], via: [{ joint: "l_elbow", xy: [70, 80] }] }]);
  });

  it("counts only the orient marks the actor has", () => {
    const out = buildRequest(session(torso), via, "upload-1", (j) => (j === "Neck" ? undefined : j));
    expect(out).toEqual({ missing: expect.stringContaining("4 of 5") });
  });

  it("leaves out a via mark whose target is not marked yet", () => {
    const out = buildRequest(session([...torso, { joint: "LeftLeg", xy: [55, 160] }]), via);
    if (!("request" in out)) throw new Error("no request");
    expect(out.request.targets).toEqual([]);
  });
});

describe("marks", () => {
  it("keeps one mark per joint and removes by joint", () => {
    let m = setMark([], "Hips", [1, 2]);
    m = setMark(m, "Hips", [3, 4]);
    expect(m).toEqual([{ joint: "Hips", xy: [3, 4] }]);
    expect(removeMark(m, "Hips")).toEqual([]);
  });

  it("moves a mark in its place, so the targets (and the limbs shown) keep their order while it is dragged", () => {
    const m = [...torso, { joint: "LeftHand", xy: [80, 100] }, { joint: "RightHand", xy: [20, 100] }] as Session["marks"];
    const moved = setMark(m, "LeftHand", [85, 104]);
    expect(moved.map((x) => x.joint)).toEqual(m.map((x) => x.joint));
    const targets = (marks: Session["marks"]) => {
      const out = buildRequest(session(marks), via);
      if (!("request" in out)) throw new Error("no request");
      return (out.request.targets ?? []).map((t) => t.joint);
    };
    expect(targets(moved)).toEqual(targets(m));
  });

  it("tells a point on the picture from one beside it", () => {
    expect(insideImage([0, 0], picture)).toBe(true);
    expect(insideImage([100, 200], picture)).toBe(true);
    expect(insideImage([-0.5, 50], picture)).toBe(false);
    expect(insideImage([50, 200.5], picture)).toBe(false);
  });

  it("admits the margin around the picture when it is shown, half its size, and no more", () => {
    // The 100 x 200 picture's margin: 50 px left and right, 100 px above and below.
    expect(insideImage([-50, 50], picture, MARK_MARGIN)).toBe(true);
    expect(insideImage([150, 300], picture, MARK_MARGIN)).toBe(true);
    expect(insideImage([-50.5, 50], picture, MARK_MARGIN)).toBe(false);
    expect(insideImage([50, 300.5], picture, MARK_MARGIN)).toBe(false);
    expect(clampToImage([-80, 900], picture, MARK_MARGIN)).toEqual([-50, 300]);
    expect(clampToImage([-80, 900], picture)).toEqual([0, 200]);
  });
});

describe("History", () => {
  it("undoes and redoes in order, and an edit clears the redo list", () => {
    const h = new History<number>();
    h.push(0); // 0 -> 1
    h.push(1); // 1 -> 2
    expect(h.undo(2)).toBe(1);
    expect(h.undo(1)).toBe(0);
    expect(h.undo(0)).toBeUndefined();
    expect(h.redo(0)).toBe(1);
    h.push(1); // 1 -> 5
    expect(h.canRedo).toBe(false);
  });
});

describe("session file", () => {
  it("round-trips", () => {
    const s = session(torso);
    s.choices = { ...freshChoices("actor", { model: "perspective", focal_mm: 28 }), view: 1, limbs: { LeftHand: 2 } };
    expect(parseSessionFile(toSessionFile(s))).toEqual(s);
  });

  it("names a photo's camera by its 35 mm-equivalent focal length, in the picture's pixels", () => {
    // A 3000 x 2000 photo has a 35 mm frame's shape: 50 mm on it is 50/36 of its width.
    const photo = { ...session(torso), picture: { ...picture, width: 3000, height: 2000 } };
    photo.choices = freshChoices("actor", { model: "perspective", focal_mm: 50 });
    const r = buildRequest(photo, via);
    expect("request" in r && r.request.camera).toEqual({ model: "perspective", focal_px: expect.closeTo((50 / 36) * 3000, 9) });
    const drawn = buildRequest({ ...photo, choices: freshChoices() }, via);
    expect("request" in drawn && drawn.request.camera).toEqual({ model: "weak-perspective" });
    const bad = JSON.parse(toSessionFile(photo));
    bad.choices.camera.focal_mm = 0;
    expect(() => parseSessionFile(JSON.stringify(bad))).toThrow(/^session\.choices\.camera: /);
  });

  it("carries the reference pose compared with; a session from before it has none; a bad one names the field", () => {
    const reference = {
      source: "clip.bvh:3",
      names: ["Hips", "Spine"],
      parents: [null, 0],
      local_rotations: [[0, 0, 0, 1], [0, 0.6, 0, 0.8]] as [number, number, number, number][],
      positions: [[0, 1, 0], [0, 1.2, 0]] as [number, number, number][],
    };
    const s = { ...session(torso), reference };
    expect(parseSessionFile(toSessionFile(s)).reference).toEqual(reference);
    const old = JSON.parse(toSessionFile(session(torso)));
    delete old.reference;
    expect(parseSessionFile(JSON.stringify(old)).reference).toBeNull();
    const short = JSON.parse(toSessionFile(s));
    short.reference.parents = [null];
    expect(() => parseSessionFile(JSON.stringify(short))).toThrow(/^session\.reference: /);
  });

  it("keeps the proportions chosen; a session from before the choice was posed with the actor's", () => {
    const s = session(torso);
    expect(parseSessionFile(toSessionFile(s)).choices.proportions).toBe("drawing");
    const old = JSON.parse(toSessionFile(s));
    delete old.choices.proportions;
    expect(parseSessionFile(JSON.stringify(old)).choices.proportions).toBe("actor");
  });

  it("names the bad field", () => {
    const bad = JSON.parse(toSessionFile(session(torso)));
    bad.marks[2].joint = "Tail";
    expect(() => parseSessionFile(JSON.stringify(bad))).toThrow("session.marks[2].joint");
    expect(() => parseSessionFile("{")).toThrow("not JSON");
    expect(() => parseSessionFile('{"format": "other"}')).toThrow("not a sketchpose session");
  });

  it("carries the uploaded rig's name and SHA-256", () => {
    const s = { ...session(torso), rig: { name: "robot.glb", sha256: "ab".repeat(32) } };
    expect(parseSessionFile(toSessionFile(s))).toEqual(s);
    const bad = JSON.parse(toSessionFile(s));
    bad.rig.sha256 = "xyz";
    expect(() => parseSessionFile(JSON.stringify(bad))).toThrow("session.rig");
  });

  it("says in one line that a file from a newer version is newer, not that it is no session", () => {
    const newer = { ...JSON.parse(toSessionFile(session(torso))), version: 2 };
    expect(() => parseSessionFile(JSON.stringify(newer))).toThrow(/^session\.version: 2 is newer than this page reads \(1\)[^\n]*$/);
  });
});
