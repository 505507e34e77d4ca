// Detect marks through the page's API client, the server stood in for by a fetch: the
// detected marks replace the page's as one undoable edit, each with its confidence while
// it stays where the detector put it; a 501 (no photo extra) is one line and loses nothing.
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { freshChoices, setMark } from "../session";
import type { Mark } from "../types";
import { confidenceOf, detectMarks } from "./detect";
import { history, redo, undo } from "./history";
import { usePicture } from "./picture";
import { state } from "./state";
import { attachView } from "./view";

const own = { name: "mine.png", width: 300, height: 400, url: "data:image/png;base64,SGVsbG8=" };
const ownMarks: Mark[] = [
  { joint: "Hips", xy: [150, 200] },
  { joint: "LeftHand", xy: [250, 120] },
];
const answer = {
  request: {
    image: { width: 300, height: 400 },
    orient: [
      { joint: "Hips", xy: [140, 210] },
      { joint: "Neck", xy: [150, 90] },
    ],
    targets: [{ joint: "RightFoot", xy: [120, 390], via: [{ joint: "RightLeg", xy: [125, 300] }] }],
  },
  confidence: { Hips: 0.95, Neck: 0.9, RightFoot: 0.4, RightLeg: 0.7 },
  person: 1,
  people: 1,
  face_sites: false,
  notes: ["the left arm was not found"],
};
const missingExtra = {
  error: { type: "MissingExtra", message: "photo: needs the photo extra: pip install 'sketchpose[photo]'", field: "photo" },
};

let notice: string | null = null;
let sent: { url: string; body: FormData }[] = [];

function serve(status: number, body: object): void {
  vi.stubGlobal("fetch", async (url: string, init: RequestInit) => {
    sent.push({ url, body: init.body as FormData });
    return new Response(JSON.stringify(body), { status, headers: { "Content-Type": "application/json" } });
  });
}

beforeEach(async () => {
  attachView({ render: () => {}, drawPicture: () => {}, showError: () => {}, showNotice: (m) => (notice = m), reframe: () => {} });
  sent = [];
  state.error = null;
  state.detected = null;
  // Two marks: too few to solve, so no pose is asked for.
  await usePicture(own, {} as HTMLImageElement, structuredClone(ownMarks), freshChoices(), false);
});

afterEach(() => vi.unstubAllGlobals());

describe("Detect marks", () => {
  it("uploads the picture's bytes, read as a drawing (the page's camera choice), and places the marks found as one undoable edit", async () => {
    serve(200, answer);
    await detectMarks();
    expect(sent).toHaveLength(1);
    expect(sent[0].url).toBe("/api/detect?kind=drawing");
    const file = sent[0].body.get("file") as File;
    expect(file.name).toBe("mine.png");
    expect(new TextDecoder().decode(await file.arrayBuffer())).toBe("Hello");

    const joints = state.session.marks.map((m) => m.joint).sort();
    expect(joints).toEqual(["Hips", "Neck", "RightFoot", "RightLeg"]);
    expect(state.error).toBeNull();
    expect(notice).toContain("Detected 4 marks on 'mine.png' (drawing)");
    expect(notice).toContain("replaced its 2 marks: Undo brings them back");
    expect(notice).toContain("the left arm was not found");
    for (const m of state.session.marks) expect(confidenceOf(m)).toBe(answer.confidence[m.joint as keyof typeof answer.confidence]);

    undo();
    expect(state.session.marks).toEqual(ownMarks);
    expect(history.canUndo).toBe(false); // the detection was one step
    // The user's own Hips mark is not the detector's, though the detector marked a hips too.
    expect(confidenceOf(state.session.marks[0])).toBeNull();
    redo();
    expect(confidenceOf(state.session.marks.find((m) => m.joint === "RightFoot")!)).toBe(0.4);
  });

  it("a detected mark the user moves is the user's: it has no confidence", async () => {
    serve(200, answer);
    await detectMarks("drawing");
    state.session.marks = setMark(state.session.marks, "Neck", [151, 90]);
    expect(confidenceOf(state.session.marks.find((m) => m.joint === "Neck")!)).toBeNull();
    expect(confidenceOf(state.session.marks.find((m) => m.joint === "Hips")!)).toBe(0.95);
  });

  it("a photo (the page's camera choice) without the photo extra: the 501's line naming the install command, and nothing lost", async () => {
    serve(501, missingExtra);
    state.session.choices.camera = { model: "perspective", focal_mm: 50 };
    await detectMarks();
    expect(sent[0].url).toBe("/api/detect?kind=photo");
    expect(state.error).toBe(missingExtra.error.message);
    expect(state.error).not.toContain("\n");
    expect(state.session.marks).toEqual(ownMarks);
    expect(state.session.picture).toBe(own);
    expect(history.canUndo).toBe(false);
    expect(state.detected).toBeNull();
  });

  it("an answer for another picture size is refused in one line, and nothing lost", async () => {
    serve(200, { ...answer, request: { ...answer.request, image: { width: 400, height: 300 } } });
    await detectMarks("drawing");
    expect(state.error).toMatch(/^detect: the server read 'mine\.png' as 400 x 300 pixels/);
    expect(state.session.marks).toEqual(ownMarks);
    expect(history.canUndo).toBe(false);
  });
});
