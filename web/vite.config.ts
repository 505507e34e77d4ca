import { defineConfig } from "vitest/config";

// The build lands inside the Python package, which serves it (`sketchpose serve`).
export default defineConfig({
  base: "./",
  // The web tests read the bundled GLB rig (testdata/rigs) as an asset.
  assetsInclude: ["**/*.glb"],
  build: {
    outDir: "../python/sketchpose/webapp",
    emptyOutDir: true,
    chunkSizeWarningLimit: 1000,
  },
  server: { proxy: { "/api": "http://127.0.0.1:8000" } },
  test: { include: ["src/**/*.test.ts"] },
});
