// The JSON API client (python/sketchpose/server.py). Every failure is an ApiError with the
// server's {"error": {"type", "message"}} or a description of what went wrong on the way.
import type { DetectAnswer, DetectKind } from "./detect";
import type { Reference } from "./reference";
import type { ActorJson, DemoJson, PoseRequest, PoseResponse, RigJoints } from "./types";

export class ApiError extends Error {
  constructor(
    readonly status: number,
    readonly type: string,
    message: string,
    readonly field?: string,
  ) {
    super(message);
    this.name = "ApiError";
  }
}

type Fetch = typeof fetch;

export interface PoseOptions {
  /** 0: the chosen orientation, 1: its depth-mirrored alternative. */
  view?: number;
  /** Ask for each limb solution's chain rotations (outside v1). */
  limbPoses?: boolean;
  signal?: AbortSignal;
}

export class ApiClient {
  constructor(
    private readonly base = "",
    private readonly fetcher: Fetch = (...args) => fetch(...args),
  ) {}

  health(): Promise<{ status: string; version: string }> {
    return this.call("GET", "/api/health");
  }

  defaultActor(): Promise<ActorJson> {
    return this.call("GET", "/api/actors/default");
  }

  demo(): Promise<DemoJson> {
    return this.call("GET", "/api/demo");
  }

  /** Uploads a rig; `roles` maps its joints to roles (the JSON `--roles` reads). */
  uploadActor(file: Blob, name: string, roles: Record<string, string> | null = null): Promise<{ id: string; actor: ActorJson }> {
    const form = new FormData();
    form.append("file", file, name);
    if (roles) form.append("roles", JSON.stringify(roles));
    return this.call("POST", "/api/actors", { body: form });
  }

  /** A rig file's joints, rest positions and the roles the server's rules find. */
  rigJoints(file: Blob, name: string): Promise<RigJoints> {
    const form = new FormData();
    form.append("file", file, name);
    return this.call("POST", "/api/rigs/joints", { body: form });
  }

  pose(request: PoseRequest, options: PoseOptions = {}): Promise<PoseResponse> {
    const query = new URLSearchParams();
    if (options.view) query.set("view", String(options.view));
    if (options.limbPoses) query.set("limb_poses", "true");
    const q = query.toString();
    return this.call("POST", `/api/pose${q ? `?${q}` : ""}`, {
      body: JSON.stringify(request),
      headers: { "Content-Type": "application/json" },
      signal: options.signal,
    });
  }

  /** A pose to compare with (a session, a pose file, or a BVH clip at `frame`), of the
   * joints of `actor` (a session posed on a rig names it by `rigSha256`). */
  reference(file: Blob, name: string, options: { actor: string; frame?: number; rigSha256?: string }): Promise<Reference> {
    const form = new FormData();
    form.append("file", file, name);
    const query = new URLSearchParams({ actor: options.actor });
    if (options.frame !== undefined) query.set("frame", String(options.frame));
    if (options.rigSha256) query.set("rig_sha256", options.rigSha256);
    return this.call("POST", `/api/reference?${query}`, { body: form });
  }

  /** The marks the server's detector finds on a picture (`kind`: what to read it as). */
  detect(file: Blob, name: string, kind: DetectKind): Promise<DetectAnswer> {
    const form = new FormData();
    form.append("file", file, name);
    return this.call("POST", `/api/detect?kind=${kind}`, { body: form });
  }

  /** The pose the page shows (its "Export pose" document) as a file in the actor's own
   * layout: BVH text, GLB bytes or the JSON pose. */
  async exportPose(pose: object, format: ExportFormat): Promise<Blob> {
    const response = await this.send("POST", `/api/export?format=${format}`, {
      body: JSON.stringify(pose),
      headers: { "Content-Type": "application/json" },
    });
    return response.blob();
  }

  private async call<T>(method: string, path: string, init: RequestInit = {}): Promise<T> {
    const response = await this.send(method, path, init);
    const text = await response.text();
    try {
      return (text ? JSON.parse(text) : undefined) as T;
    } catch {
      throw new ApiError(response.status, "BadResponse", `the server sent something that is not JSON (HTTP ${response.status})`);
    }
  }

  /** The response when it is a success; otherwise an ApiError from the server's error body. */
  private async send(method: string, path: string, init: RequestInit): Promise<Response> {
    let response: Response;
    try {
      response = await this.fetcher(this.base + path, { ...init, method });
    } catch (e) {
      if (e instanceof DOMException && e.name === "AbortError") throw e;
      throw new ApiError(0, "NetworkError", `cannot reach the sketchpose server (${String(e)})`);
    }
    if (response.ok) return response;
    const text = await response.text();
    let body: unknown;
    try {
      body = text ? JSON.parse(text) : undefined;
    } catch {
      throw new ApiError(response.status, "BadResponse", `the server sent something that is not JSON (HTTP ${response.status})`);
    }
    const error = (body as { error?: { type?: string; message?: string; field?: string } } | undefined)?.error;
    throw new ApiError(
      response.status,
      error?.type ?? "HTTPError",
      error?.message ?? `HTTP ${response.status} from ${path}`,
      error?.field,
    );
  }
}

/** The file formats `POST /api/export` writes. */
export type ExportFormat = "bvh" | "glb" | "json";
