#!/usr/bin/env bash
# Runs the "Use" block of README.md line by line, in order, in a fresh folder, as a new user
# would: every line must exit 0 (`imhap serve` excepted: it does not return).
#
#   readme_use.sh IMHAP SOURCE_DIR [MARKDOWN]
#
# MARKDOWN (default SOURCE_DIR/README.md) is the file whose "## Use" section's first ```sh block
# is run. The folder gets a copy of examples/ (with examples/characters/), the character files
# of examples/characters/ beside it, and any other file of the source tree a line names.
set -u
set -f  # (the words of a line are scanned, not expanded)
imhap=$1
source_dir=$2
markdown=${3:-$source_dir/README.md}

folder=$(mktemp -d "${TMPDIR:-/tmp}/imhap_readme_use.XXXXXX")
trap 'rm -rf "$folder"' EXIT
bin=$(mktemp -d "$folder/.bin.XXXXXX")
ln -s "$(cd "$(dirname "$imhap")" && pwd)/$(basename "$imhap")" "$bin/imhap"

# the block: from the "## Use" heading, the lines between its first ```sh and the next ```
block=$(awk '/^## Use[[:space:]]*$/ { in_use = 1; next }
             in_use && /^## / { exit }
             in_use && !in_code && /^```sh/ { in_code = 1; next }
             in_code && /^```/ { exit }
             in_code { print }' "$markdown")
if [ -z "$block" ]; then
  echo "readme_use: no \"## Use\" block with a \`\`\`sh fence in $markdown"
  exit 1
fi

cp -R "$source_dir/examples" "$folder/examples"
if [ -d "$source_dir/examples/characters" ]; then
  cp -R "$source_dir/examples/characters/." "$folder/"
fi

failures=0
count=0
while IFS= read -r line; do
  command=${line%%  #*}   # (a comment after two spaces)
  command=${command%"${command##*[![:space:]]}"}
  [ -z "$command" ] && continue
  case "$command" in
    \#*) continue ;;
    "imhap serve"*) echo "skip: $command"; continue ;;
  esac
  # files of the source tree the line names (other than examples/, already copied)
  for word in $command; do
    case "$word" in
      */*) if [ -f "$source_dir/$word" ] && [ ! -e "$folder/$word" ]; then
             mkdir -p "$folder/$(dirname "$word")" && cp "$source_dir/$word" "$folder/$word"
           fi ;;
    esac
  done
  count=$((count + 1))
  output=$(cd "$folder" && PATH="$bin:$PATH" bash -c "$command" 2>&1 < /dev/null)
  code=$?
  if [ $code -eq 0 ]; then
    echo "ok: $command"
  else
    failures=$((failures + 1))
    echo "FAILED (exit $code): $command"
    printf '%s\n' "$output" | tail -n 5 | sed 's/^/    /'
  fi
done <<< "$block"

echo "readme_use: $count lines run, $failures failed"
[ $failures -eq 0 ] && [ $count -gt 0 ]
