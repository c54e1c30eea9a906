#!/usr/bin/env bash
# Copies the staged add-on (build/stage/addons/marionette) into Blender's user
# add-ons folder, the one `blender --addons marionette` looks in.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
blender=${BLENDER:-blender}
stage="$build/stage/addons/marionette"
[ -d "$stage" ] || { echo "marionette: nothing staged at $stage; run make first" >&2; exit 1; }
dir=$("$blender" -b --factory-startup --python-exit-code 1 --python "$here/scripts/addon-dir.py" 2>/dev/null \
      | sed -n 's/^MARIONETTE_ADDON_DIR=//p')
[ -n "$dir" ] || { echo "marionette: could not ask $blender for its add-ons folder" >&2; exit 1; }
mkdir -p "$dir"
rm -rf "$dir/marionette.new"
cp -r "$stage" "$dir/marionette.new"
find "$dir/marionette.new" -name __pycache__ -prune -exec rm -rf {} +
rm -rf "$dir/marionette"
mv "$dir/marionette.new" "$dir/marionette"
echo "marionette: installed into $dir/marionette"
