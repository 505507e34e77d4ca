import { describe, expect, it } from "vitest";
import { fitImage, toCanvas, toImage } from "./overlay";

describe("picture fit", () => {
  it("shows the whole image, centred, and maps back and forth", () => {
    const f = fitImage(216, 475, 800, 600);
    expect(475 * f.scale).toBeCloseTo(600);
    expect(f.dy).toBeCloseTo(0);
    expect(f.dx).toBeCloseTo((800 - 216 * f.scale) / 2);
    const p: [number, number] = [22, 64];
    const back = toImage(f, toCanvas(f, p));
    expect(back[0]).toBeCloseTo(22, 9);
    expect(back[1]).toBeCloseTo(64, 9);
    // the image's corners land on the box's visible image
    expect(toCanvas(f, [0, 0])).toEqual([f.dx, f.dy]);
  });
});
