#!/usr/bin/env bash
# Generates a walk onto a character made by Blender and checks every output in Blender's own
# importers (tests/blender/check_character.py).
# usage: run_character.sh IMHAP BLENDER WORKDIR RIG FORMAT:VERTICES...
#   VERTICES: the vertex count of the character's mesh Blender should find in that output (0: none)
set -euo pipefail
imhap=$1 blender=$2 work=$3 rig=$4
shift 4
mkdir -p "$work"
stem=$(basename "$rig")
stem=${stem//./_}
"$imhap" inspect "$rig" --json > "$work/$stem.inspect.json"
outputs=() args=()
for spec in "$@"; do
  outputs+=("$work/$stem.walk.$spec")
  args+=(-o "$work/$stem.walk.${spec%%:*}")
done
"$imhap" generate walk --character "$rig" "${args[@]}" -o "$work/$stem.walk.json" > /dev/null
# Blender must use Debian's Python: drop any pyenv Python from PATH
PATH=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v pyenv | paste -sd: -)
unset PYTHONHOME PYTHONPATH
exec env PATH="$PATH" "$blender" --background --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/check_character.py" -- "$work/$stem.inspect.json" "$work/$stem.walk.json" \
  "${outputs[@]}"
