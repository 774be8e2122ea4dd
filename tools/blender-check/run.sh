#!/usr/bin/env bash
# npm run test:blender — does an animation exported by `sketch-express animate` import into Blender
# as an action that plays the same motion? Uses Blender as a Python module (bpy 4.2 from PyPI, for
# Python 3.11; about 1.6 GB, installed once into .cache/bpyenv). Not part of `npm test`.
set -euo pipefail
cd "$(dirname "$0")/../.."
ENV=.cache/bpyenv
if [ ! -x "$ENV/bin/python" ] || ! "$ENV/bin/python" -c "import bpy" 2>/dev/null; then
  python3 -m venv "$ENV"
  "$ENV/bin/pip" install -q bpy==4.2.0
fi
out=$(mktemp -d)
node packages/cli/bin/run-ts.js tools/blender-check/make-animation.ts "$out"
"$ENV/bin/python" tools/blender-check/check_animation.py "$out/anim.glb" "$out/expected.json"
