import { describe, expect, it } from "vitest";
import { blobOfDataUrl, detectionOf, type DetectAnswer } from "./detect";

const picture = { name: "fig.png", width: 200, height: 300, url: "data:image/png;base64,AA==" };

function answer(width = 200, height = 300): DetectAnswer {
  return {
    request: {
      image: { width, height },
      orient: [
        { joint: "Hips", xy: [100, 150] },
        { joint: "Neck", xy: [100, 80] },
      ],
      targets: [
        { joint: "LeftHand", xy: [160, 120], via: [{ joint: "LeftForeArm", xy: [140, 100] }] },
        { joint: "Head", xy: [100, 40] },
      ],
      face: [{ joint: "nose", xy: [100, 45] }],
    },
    confidence: { Hips: 0.9, Neck: 0.8, LeftHand: 0.3, LeftForeArm: 0.55, Head: 1, nose: 0.7 },
    person: 1,
    people: 1,
    face_sites: true,
    notes: [],
  };
}

describe("detectionOf", () => {
  it("places every orient, target and via mark once, with its own confidence; the face sites are not the page's", () => {
    const d = detectionOf(answer(), picture);
    const byJoint = Object.fromEntries(d.marks.map((m) => [m.joint, m.xy]));
    expect(byJoint).toEqual({ Hips: [100, 150], Neck: [100, 80], LeftHand: [160, 120], LeftForeArm: [140, 100], Head: [100, 40] });
    expect(d.marks).toHaveLength(5);
    expect(d.confidence).toEqual({ Hips: 0.9, Neck: 0.8, LeftHand: 0.3, LeftForeArm: 0.55, Head: 1 });
  });

  it("copies the points: editing a placed mark leaves the answer as it was", () => {
    const a = answer();
    detectionOf(a, picture).marks[0].xy[0] = -1;
    expect(a.request.orient[0].xy).toEqual([100, 150]);
  });

  it("refuses an answer read at another size than the page's picture, saying both", () => {
    expect(() => detectionOf(answer(300, 200), picture)).toThrow(/read 'fig\.png' as 300 x 200 pixels, the page shows 200 x 300/);
  });
});

describe("blobOfDataUrl", () => {
  it("decodes a base64 data: URL into its bytes and type", async () => {
    // "SGVsbG8=" is the base64 of the ASCII bytes of "Hello" (RFC 4648's alphabet).
    const blob = blobOfDataUrl("data:image/png;base64,SGVsbG8=");
    expect(blob.type).toBe("image/png");
    expect(Array.from(new Uint8Array(await blob.arrayBuffer()))).toEqual([72, 101, 108, 108, 111]);
  });

  it("refuses what is not a base64 data: URL", () => {
    expect(() => blobOfDataUrl("https://example.com/x.png")).toThrow(/not a base64 data: URL/);
  });
});
