"""Writes the wire's JSON schema, web/src/wire.schema.json, from the pydantic models
(``sketchpose.wire``). The web app's types (web/src/wire.gen.ts) are generated from it by
json-schema-to-typescript (web/scripts/wire-types.mjs); `make types` runs both and
`make lint` fails when either committed file is stale.

Usage: python scripts/wire_schema.py [OUT]   (default web/src/wire.schema.json)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from sketchpose.wire import wire_schema

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "web" / "src" / "wire.schema.json"


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT
    out.write_text(json.dumps(wire_schema(), indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
