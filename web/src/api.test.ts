import { describe, expect, it } from "vitest";
import { ApiClient, ApiError } from "./api";
import type { PoseRequest } from "./types";

function fakeFetch(status: number, body: string, seen: { url?: string; init?: RequestInit } = {}): typeof fetch {
  return async (url, init) => {
    seen.url = String(url);
    seen.init = init;
    return new Response(body, { status, headers: { "Content-Type": "application/json" } });
  };
}

const request: PoseRequest = {
  version: 1,
  actor: "default",
  image: { width: 10, height: 10 },
  camera: { model: "weak-perspective" },
  orient: [],
  targets: [],
  solutions: 4,
};

describe("ApiClient", () => {
  it("posts the request as JSON with the view and limb-pose options in the query", async () => {
    const seen: { url?: string; init?: RequestInit } = {};
    const client = new ApiClient("http://x", fakeFetch(200, '{"version": 1}', seen));
    const response = await client.pose(request, { view: 1, limbPoses: true });
    expect(response.version).toBe(1);
    expect(seen.url).toBe("http://x/api/pose?view=1&limb_poses=true");
    expect(seen.init?.method).toBe("POST");
    expect(new Headers(seen.init?.headers).get("Content-Type")).toBe("application/json");
    expect(JSON.parse(String(seen.init?.body))).toEqual(request);
  });

  it("leaves the default view out of the query", async () => {
    const seen: { url?: string } = {};
    await new ApiClient("", fakeFetch(200, "{}", seen)).pose(request);
    expect(seen.url).toBe("/api/pose");
  });

  it("turns the server's error body into an ApiError with its type, message and field", async () => {
    const body = '{"error": {"type": "TooFewMarksError", "message": "orient: at least 5", "field": "orient"}}';
    const client = new ApiClient("", fakeFetch(400, body));
    const err = await client.pose(request).catch((e) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect(err).toMatchObject({ status: 400, type: "TooFewMarksError", message: "orient: at least 5", field: "orient" });
  });

  it("says so when the server is unreachable or answers with something that is not JSON", async () => {
    const down = new ApiClient("", async () => {
      throw new TypeError("Failed to fetch");
    });
    await expect(down.health()).rejects.toMatchObject({ type: "NetworkError" });
    const html = new ApiClient("", async () => new Response("<html>", { status: 502 }));
    await expect(html.health()).rejects.toMatchObject({ type: "BadResponse", status: 502 });
  });

  it("exports a pose as a file: the document posted as JSON, the format in the query", async () => {
    const seen: { url?: string; init?: RequestInit } = {};
    const fetcher: typeof fetch = async (url, init) => {
      seen.url = String(url);
      seen.init = init;
      return new Response("HIERARCHY\nROOT Hips", { status: 200, headers: { "Content-Type": "text/plain" } });
    };
    const pose = { format: "sketchpose-pose", version: 1, actor: "default", joints: {} };
    const file = await new ApiClient("", fetcher).exportPose(pose, "bvh");
    expect(await file.text()).toBe("HIERARCHY\nROOT Hips");
    expect(seen.url).toBe("/api/export?format=bvh");
    expect(seen.init?.method).toBe("POST");
    expect(JSON.parse(String(seen.init?.body))).toEqual(pose);
  });

  it("turns a refused export into an ApiError naming the field", async () => {
    const body = '{"error": {"type": "InvalidPose", "message": "joints.LeftArm: missing", "field": "joints.LeftArm"}}';
    const err = await new ApiClient("", fakeFetch(400, body)).exportPose({}, "glb").catch((e) => e);
    expect(err).toMatchObject({ status: 400, type: "InvalidPose", field: "joints.LeftArm" });
  });

  it("uploads a rig as multipart form data under 'file'", async () => {
    const seen: { init?: RequestInit } = {};
    const client = new ApiClient("", fakeFetch(201, '{"id": "upload-1", "actor": {}}', seen));
    const out = await client.uploadActor(new Blob(["HIERARCHY"]), "rig.bvh");
    expect(out.id).toBe("upload-1");
    const form = seen.init?.body as FormData;
    expect((form.get("file") as File).name).toBe("rig.bvh");
  });
});
