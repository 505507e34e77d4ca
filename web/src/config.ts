// Plain-data settings of the page.
export const CONFIG = {
  solutions: 8,
  dragSolutions: 2,
  minOrientMarks: 5,
  markRadiusPx: 6,
  /** Space kept free around the picture (the hint sits in the bottom one). */
  pictureMarginPx: { side: 12, top: 12, bottom: 34 },
  hitRadiusPx: 12,
  historyLimit: 200,
  /** A limb whose end lands farther than this from its mark is flagged with the distance. */
  missesPx: 3,
  colors: {
    orient: "#2f7dd1",
    target: "#d1432f",
    via: "#e59a1f",
    selected: "#111111",
    skeleton: "#1aa86b",
    skeletonAlt: "#7b4fd1",
    joint3d: "#1aa86b",
    front3d: "#d1432f",
    /** The reference pose compared with (render.py's REFERENCE_COLOR). */
    reference: "#8e44ad",
  },
  demoName: "AnimatedDrawings char4 (MIT)",
} as const;
