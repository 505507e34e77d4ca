// Turns the wire's JSON schema (scripts/wire_schema.py writes it from the pydantic models)
// into TypeScript types. Usage: node scripts/wire-types.mjs SCHEMA.json OUT.ts
import { readFile, writeFile } from "node:fs/promises";
import { compile } from "json-schema-to-typescript";

const [input, output] = process.argv.slice(2);
const schema = JSON.parse(await readFile(input, "utf8"));
const ts = await compile(schema, "Wire", {
  bannerComment:
    "// Generated from wire.schema.json (the pydantic models in python/sketchpose/request.py and\n" +
    "// response.py) by json-schema-to-typescript; do not edit: `make types` regenerates it.",
  additionalProperties: false,
  unreachableDefinitions: true,
});
await writeFile(output, ts);
