#!/usr/bin/env bash
# The README's two commands on a fresh Debian 12 machine: debootstraps a bare bookworm root
# (minbase + git, make, ca-certificates, nothing else), clones this checkout into it and runs
# `make test`, `make test-asan` (the native suites under ASan + UBSan), `make fuzz` (the file
# readers under libFuzzer, 60 s each) and `make demo` there as
# root, then checks the demo picture. Last it runs
# `make package` there and keeps the zip in DIR.logs, for `make package-test` to install (CI).
#
#   scripts/bare-root-check.sh [DIR]      (as root; DIR defaults to /var/tmp/marionette-bare-root)
#
# It tests the checkout's committed HEAD (a git clone), not uncommitted edits. Apt in the root uses
# the Debian mirrors the host's apt uses. Fails loudly on the first failing step; on any exit it
# kills the processes left in the root (by pid) and unmounts everything. The root is removed after
# a pass and kept after a failure (for a look inside), unless MARIONETTE_BARE_KEEP=1 keeps it always.
# The root's handling (and its debootstrap and .deb caches) is scripts/bare-root-lib.sh, shared with
# scripts/package-test.sh.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
tag=bare-root
. "$here/scripts/bare-root-lib.sh"

git -C "$here" rev-parse --verify -q HEAD >/dev/null || fail "$here is not a git checkout"
[ -z "$(git -C "$here" status --porcelain --untracked-files=no)" ] \
  || say "note: $here has uncommitted changes; they are not tested (the root gets a clone of HEAD)"

bare_packages() {
  chrooted apt-get update -qq
  root_apt "$log_dir/apt-bare.log" git make ca-certificates
}

clone() { git clone -q "$here" "$root/root/marionette"; say "testing $(git -C "$root/root/marionette" log -1 --format='%h %s' | cut -c1-100)"; }

# The README's commands, split as `make` runs them so each phase has its own time:
# deps (make's first step), then build, test and demo.
in_checkout() { chrooted bash -c 'cd /root/marionette && "$@"' bash "$@"; }
make_test() { in_checkout make test 2>&1 | tee "$log_dir/make-test.log"; return "${PIPESTATUS[0]}"; }

demo_picture() {
  local png=$root/root/marionette/build/demo/marionette_demo.png
  [ -s "$png" ] || { echo "bare-root: make demo wrote no $png" >&2; return 1; }
  # Non-trivial: a few kB at least, and a picture with an object in it (not one flat colour).
  local check=$log_dir/demo-picture.log
  in_checkout blender -b --factory-startup --python-exit-code 1 --python-expr '
import bpy, numpy as np, os, sys
path = "build/demo/marionette_demo.png"
img = bpy.data.images.load(os.path.abspath(path))
w, h = img.size
px = np.array(img.pixels[:], dtype=np.float32).reshape(h, w, 4)[..., :3]
background = np.median(px.reshape(-1, 3), axis=0)
covered = float((np.abs(px - background).max(axis=2) > 0.1).mean())
print("bare-root: demo picture %dx%d, %d bytes, %.1f%% of it differs from the background"
      % (w, h, os.path.getsize(path), 100 * covered))
sys.exit(0 if w >= 64 and h >= 64 and os.path.getsize(path) > 4096 and 0.02 < covered < 0.98 else 1)
' >"$check" 2>&1 || { tail -20 "$check" >&2; echo "bare-root: the demo picture looks empty" >&2; return 1; }
  grep '^bare-root:' "$check"
}

# make package on the fresh machine; the zip is kept beside the logs (the root goes after a pass).
package_zip() {
  in_checkout make package >"$log_dir/make-package.log" 2>&1 || { tail -20 "$log_dir/make-package.log" >&2; return 1; }
  cp "$root"/root/marionette/build/marionette-*.zip "$log_dir/"
  say "kept $(cd "$log_dir" && ls marionette-*.zip)"
}

bare_root_init "${1:-/var/tmp/marionette-bare-root}"
phase "debootstrap"       bootstrap
phase "mounts, apt setup" mount_all
phase "git make ca-certs" bare_packages
phase "clone"             clone
phase "make deps"         in_checkout make deps
phase "make build"        in_checkout make build
phase "make test"         make_test
phase "make test-asan"    in_checkout make test-asan
phase "make fuzz"         in_checkout make fuzz
phase "make demo"         in_checkout make demo
phase "demo picture"      demo_picture
phase "make package"      package_zip

phase_table
# CTest's summary as the plain closing line CI reads.
sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\2 \1/p' "$log_dir/make-test.log" \
  | awk '{printf "bare-root: %d passed, %d failed\n", $1 - $2, $2}'
