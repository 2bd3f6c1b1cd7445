#!/usr/bin/env bash
# Generates a clip with imhap and checks it in Blender's BVH importer (tests/blender/import_bvh.py).
# usage: run_bvh_import.sh IMHAP BLENDER WORKDIR MOTION SCALE [imhap generate options]
#   MOTION is a motion name, or a sequence file (.json)
#   SCALE is the importer's scale: 0.01 for centimetre files (the default), 1 for --bvh-units m
set -euo pipefail
imhap=$1 blender=$2 work=$3 motion=$4 scale=$5
shift 5
mkdir -p "$work"
if [[ "$motion" == *.json ]]; then
  what=(--sequence "$motion")
  motion=$(basename "$motion" .json)
else
  what=("$motion")
fi
"$imhap" generate "${what[@]}" "$@" -o "$work/$motion.bvh" > /dev/null
"$imhap" generate "${what[@]}" "$@" -o "$work/$motion.json" > /dev/null
# Blender must use Debian's Python: drop any pyenv Python from PATH
PATH=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v pyenv | paste -sd: -)
unset PYTHONHOME PYTHONPATH
exec env PATH="$PATH" "$blender" --background --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/import_bvh.py" -- "$work/$motion.bvh" "$work/$motion.json" "$scale"
