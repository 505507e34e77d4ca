// The app's actions on the page's state, with the browser's pieces stood in for: nothing
// the user did is lost (Undo brings back a replaced picture and its marks, the session is
// autosaved), and Mirror keeps the limb choices and the 3D view's orbit.
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import responseJson from "../fixtures/demo-response.json";
import type { PoseResponse } from "../types";
import { AUTOSAVE_KEY, autosaved, changed, flush, useStore, type Store } from "./autosave";
import { toggleMirror } from "./choices";
import { demoMarks, loadDefaults } from "./demo";
import { history, redo, undo } from "./history";
import { usePicture } from "./picture";
import { useDefaultActor } from "./rig";
import { openRig } from "./rigopen";
import { assignJoint, finishMapping, mapping } from "./mapping";
import { ApiError } from "../api";
import { REQUIRED_ROLES } from "../mapping";
import { freshChoices, parseSessionFile, toSessionFile } from "../session";
import { api } from "./server";
import { picture, state } from "./state";
import { attachView } from "./view";

const response = responseJson as unknown as PoseResponse;
const own = { name: "mine.png", width: 300, height: 400, url: "data:image/png;base64,MINE" };
const ownImage = { naturalWidth: 300 } as HTMLImageElement;
const ownMarks = [
  { joint: "Hips", xy: [150, 200] as [number, number] },
  { joint: "LeftHand", xy: [250, 120] as [number, number] },
];

const calls = { reframe: 0, render: 0, notice: null as string | null };

/** The browser's fetch, FileReader and Image, stood in for: every picture decodes unless
 * its URL says "BROKEN". */
function stubBrowser(): void {
  vi.stubGlobal("fetch", async () => new Response(new Blob(["png"])));
  vi.stubGlobal(
    "FileReader",
    class {
      result: string | null = null;
      onload: (() => void) | null = null;
      readAsDataURL() {
        this.result = "data:image/png;base64,DEMO";
        queueMicrotask(() => this.onload?.());
      }
    },
  );
  vi.stubGlobal(
    "Image",
    class {
      onload: (() => void) | null = null;
      onerror: (() => void) | null = null;
      set src(url: string) {
        queueMicrotask(() => (url.includes("BROKEN") ? this.onerror?.() : this.onload?.()));
      }
    },
  );
}

class MemoryStore implements Store {
  items = new Map<string, string>();
  getItem = (k: string) => this.items.get(k) ?? null;
  setItem = (k: string, v: string) => void this.items.set(k, v);
  removeItem = (k: string) => void this.items.delete(k);
}

beforeEach(async () => {
  attachView({
    render: () => calls.render++,
    drawPicture: () => {},
    showError: () => {},
    showNotice: (m) => (calls.notice = m),
    reframe: () => calls.reframe++,
  });
  useStore(null);
  state.error = null;
  // The user's own picture with two marks (too few to solve: no server is asked).
  await usePicture(own, ownImage, structuredClone(ownMarks), freshChoices(), false);
  calls.reframe = calls.render = 0;
});

afterEach(() => {
  vi.unstubAllGlobals();
  vi.restoreAllMocks();
  vi.useRealTimers();
});

describe("nothing lost", () => {
  it("opening another picture over marks is undone by Undo, picture and marks together", async () => {
    const other = { name: "other.png", width: 10, height: 20, url: "data:image/png;base64,OTHER" };
    await usePicture(other, {} as HTMLImageElement, [], freshChoices(), true);
    expect(state.session.marks).toEqual([]);
    expect(calls.notice).toBe("'other.png' replaced 'mine.png' and its 2 marks: Undo brings them back");
    undo();
    expect(calls.notice).toBeNull();
    expect(state.session.picture).toBe(own);
    expect(picture.image).toBe(ownImage);
    expect(state.session.marks).toEqual(ownMarks);
    redo();
    expect(state.session.picture).toBe(other);
    expect(state.session.marks).toEqual([]);
  });

  it("Demo marks on your own picture: one Undo brings your picture and marks back", async () => {
    const demoRequest = { image: { width: 216, height: 475 }, orient: [{ joint: "Hips", xy: [92, 250] }], targets: [] };
    vi.spyOn(api, "demo").mockResolvedValue({ request: demoRequest, image: "/api/demo/texture.png" } as never);
    stubBrowser();
    await demoMarks();
    expect(state.session.picture.width).toBe(216);
    expect(state.session.marks.map((m) => m.joint)).toEqual(["Hips"]);
    undo();
    expect(state.session.picture).toBe(own);
    expect(state.session.marks).toEqual(ownMarks);
  });

  it("autosaves the session after a change, and reads it back", () => {
    vi.useFakeTimers();
    const store = new MemoryStore();
    useStore(store);
    state.session.rig = { name: "robot.glb", sha256: "cd".repeat(32) };
    changed();
    expect(state.unsaved).toBe(true);
    expect(store.items.has(AUTOSAVE_KEY)).toBe(false); // written once the changes settle
    vi.runAllTimers();
    expect(autosaved()).toEqual(state.session);
    state.session.rig = null;
  });

  it("says in one line why an autosave from a newer version is not restored", () => {
    const store = new MemoryStore();
    useStore(store);
    flush();
    store.items.set(AUTOSAVE_KEY, store.items.get(AUTOSAVE_KEY)!.replace('"version": 1', '"version": 7'));
    expect(autosaved()).toBeNull();
    expect(state.error).toMatch(/^autosave: .*session\.version: 7 is newer[^\n]*$/);
  });

  it("starts on the demo when the autosaved picture does not decode, saying why", async () => {
    const demoRequest = { image: { width: 216, height: 475 }, orient: [], targets: [] };
    vi.spyOn(api, "demo").mockResolvedValue({ request: demoRequest, image: "/api/demo/texture.png" } as never);
    vi.spyOn(api, "defaultActor").mockResolvedValue({ name: "default", joints: [], chains: {}, marks_as: {} } as never);
    stubBrowser();
    const store = new MemoryStore();
    useStore(store);
    state.session.picture = { ...own, url: "data:image/png;base64,BROKEN" };
    flush();
    await loadDefaults();
    expect(state.session.picture.width).toBe(216);
    expect(state.error).toMatch(/^autosave: the saved session was not restored: picture: 'mine.png' could not be decoded/);
    state.actor = state.defaultActor = null;
  });

  it("clears the undo history only when the page starts afresh", async () => {
    await usePicture(own, ownImage, [], freshChoices(), true);
    expect(history.canUndo).toBe(true);
    await usePicture(own, ownImage, [], freshChoices(), false);
    expect(history.canUndo).toBe(false);
  });
});

describe("rigs", () => {
  it("an upload is named by its SHA-256 and re-framed; Default actor returns to the default", async () => {
    const bytes = new TextEncoder().encode("abc");
    const robot = { name: "robot", joints: [], chains: {}, marks_as: {} } as never;
    const defaultActor = { name: "default", joints: [], chains: {}, marks_as: {} } as never;
    state.defaultActor = state.actor = defaultActor;
    vi.spyOn(api, "uploadActor").mockResolvedValue({ id: "upload-1", actor: robot });
    await openRig(new File([bytes], "robot.bvh"));
    expect(state.actor).toBe(robot);
    expect(state.actorId).toBe("upload-1");
    // FIPS 180-2's test vector: SHA-256("abc").
    expect(state.session.rig).toEqual({ name: "robot.bvh", sha256: "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad" });
    expect(calls.reframe).toBe(1);
    await useDefaultActor();
    expect([state.actor, state.actorId, state.session.rig]).toEqual([defaultActor, "default", null]);
    expect(calls.reframe).toBe(2);
    state.actor = state.defaultActor = null;
  });
});

describe("a rig mapped by hand", () => {
  const names = "abcdefghijklmnop".split("");
  const rigJoints = {
    names,
    parents: [null, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14],
    positions: Array.from({ length: 16 }, (_, i) => [0, i, 0]),
    roles: { a: "pelvis" },
    missing: ["chest"],
  } as never;

  it("roles not found open the mapping step; a refused map keeps it and the actor; Done poses the rig with the map", async () => {
    const defaultActor = { name: "default", joints: [], chains: {}, marks_as: {} } as never;
    const mapped = { name: "rig", joints: [], chains: {}, marks_as: {} } as never;
    state.defaultActor = state.actor = defaultActor;
    const upload = vi
      .spyOn(api, "uploadActor")
      .mockRejectedValueOnce(new ApiError(400, "RigError", "roles: no joint for the roles chest", "roles"))
      .mockRejectedValueOnce(new ApiError(400, "RigError", "roles: unknown joint 'zz'", "roles"))
      .mockResolvedValueOnce({ id: "upload-2", actor: mapped });
    vi.spyOn(api, "rigJoints").mockResolvedValue(rigJoints);
    const file = new File([new TextEncoder().encode("rig")], "odd.glb");
    await openRig(file);
    expect(upload).toHaveBeenLastCalledWith(file, "odd.glb", null);
    const step = mapping.step!;
    expect(step.why).toBe("roles: no joint for the roles chest");
    // Started from the roles the server found.
    expect(step.map.toJson()).toEqual({ a: "pelvis" });
    expect(state.actor).toBe(defaultActor);
    REQUIRED_ROLES.slice(1).forEach((_, i) => assignJoint(names[i + 1]));
    expect(step.map.complete).toBe(true);
    const map = step.map.toJson();
    await finishMapping({ zz: "pelvis" });
    expect(state.error).toBe("roles: unknown joint 'zz'");
    expect([mapping.step, state.actor, state.session.marks]).toEqual([step, defaultActor, ownMarks]);
    await finishMapping();
    expect(upload).toHaveBeenLastCalledWith(file, "odd.glb", map);
    expect(mapping.step).toBeNull();
    expect([state.actor, state.actorId, state.error]).toEqual([mapped, "upload-2", null]);
    expect(state.session.rig?.roles).toEqual(map);
    expect(state.session.marks).toEqual(ownMarks);
    // The session file carries the map.
    expect(parseSessionFile(toSessionFile(state.session)).rig?.roles).toEqual(map);
    state.actor = state.defaultActor = null;
    state.session.rig = null;
  });
});

describe("choices", () => {
  it("Mirror keeps the other limbs' choices and the 3D view's orbit", () => {
    vi.spyOn(api, "pose").mockReturnValue(new Promise(() => {})); // the answer never matters here
    state.response = response;
    state.posed = { limbs: { RightHand: 1, LeftHand: 1, RightFoot: 3, LeftFoot: 2 } } as never;
    state.session.choices = { ...freshChoices("actor"), limbs: { RightFoot: 3, LeftFoot: 2 } };
    toggleMirror();
    expect(state.session.choices.view).toBe(1);
    expect(state.session.choices.limbs).toMatchObject({ RightFoot: 3, LeftFoot: 2 });
    expect(calls.reframe).toBe(0);
    undo();
    expect(calls.reframe).toBe(0);
    state.response = null;
    state.posed = null;
  });
});
