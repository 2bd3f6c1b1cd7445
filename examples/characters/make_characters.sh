#!/usr/bin/env bash
# Remakes the sample characters (mychar.glb .fbx .dae .bvh .x3d) with Blender: see make_characters.py.
# usage: examples/characters/make_characters.sh [BLENDER] [OUTDIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
blender=${1:-blender}
out=${2:-$here}
# Blender must use Debian's Python: drop any pyenv Python from PATH
PATH=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v pyenv | paste -sd: -)
unset PYTHONHOME PYTHONPATH
exec env PATH="$PATH" "$blender" --background --factory-startup --python-exit-code 1 \
  --python "$here/make_characters.py" -- "$out"
