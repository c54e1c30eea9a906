#!/usr/bin/env bash
# The README's two commands on a fresh Debian 12 machine: debootstraps a bare bookworm root
# (minbase + git, make, ca-certificates, nothing else), clones this checkout into it and runs
# `make test` then `make demo` there as root, then checks the demo picture.
#
#   scripts/bare-root-check.sh [DIR]      (as root; DIR defaults to /var/tmp/marionette-bare-root)
#
# It tests the checkout's committed HEAD (a git clone), not uncommitted edits. Apt in the root uses
# the Debian mirrors the host's apt uses. Fails loudly on the first failing step; on any exit it
# kills the processes left in the root (by pid) and unmounts everything. The root is removed after
# a pass and kept after a failure (for a look inside), unless MARIONETTE_BARE_KEEP=1 keeps it always.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
root=$(realpath -m "${1:-/var/tmp/marionette-bare-root}")
suite=bookworm
log_dir="$root.logs"
phases=()

fail() { echo "bare-root: FAILED: $*" >&2; exit 1; }
say() { echo "bare-root: $*"; }

[ "$(id -u)" -eq 0 ] || fail "needs root (debootstrap, mount, chroot); run it as root"
case "$root" in /|/usr*|/etc*|/home|/root|/var|/var/tmp|/tmp) fail "refusing to use $root as the root";; esac
git -C "$here" rev-parse --verify -q HEAD >/dev/null || fail "$here is not a git checkout"
[ -z "$(git -C "$here" status --porcelain --untracked-files=no)" ] \
  || say "note: $here has uncommitted changes; they are not tested (the root gets a clone of HEAD)"

# One run at a time per root.
mkdir -p "$(dirname "$root")"
exec 9>"$root.lock"
flock -n 9 || fail "another bare-root check holds $root.lock"

mounts_under() { awk -v r="$root" '$2 == r || index($2, r "/") == 1 {print $2}' /proc/mounts | sort -r; }

cleanup() {
  local rc=$? pid left
  trap - EXIT INT TERM
  rm -f "${times_file:-}"
  [ -z "${phase_pid:-}" ] || { kill -TERM -- "-$phase_pid" 2>/dev/null && sleep 2; } || true
  # Processes whose root directory is the chroot: TERM, then KILL, each by its pid.
  for sig in TERM KILL; do
    left=""
    for pid in $(ls /proc | grep -E '^[0-9]+$'); do
      [ "$(readlink "/proc/$pid/root" 2>/dev/null)" = "$root" ] && left="$left $pid"
    done
    [ -z "$left" ] && break
    say "stopping processes left in the root ($sig):$left"
    kill -s "$sig" $left 2>/dev/null || true
    sleep 2
  done
  for m in $(mounts_under); do umount "$m" 2>/dev/null || umount -l "$m" || echo "bare-root: could not unmount $m" >&2; done
  [ -z "$(mounts_under)" ] || { echo "bare-root: FAILED: still mounted under $root:" $(mounts_under) >&2; exit 1; }
  if [ "$rc" -eq 0 ] && [ "${MARIONETTE_BARE_KEEP:-0}" != 1 ]; then
    rm -rf --one-file-system "$root"
  elif [ -d "$root" ]; then
    echo "bare-root: the root is kept at $root (logs in $log_dir)" >&2
  fi
  [ "$rc" -eq 0 ] || echo "bare-root: FAILED (exit $rc); see the messages above and $log_dir" >&2
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# cpu: CPU seconds (user + system) of this shell's finished children so far (`times` must run in
# this shell, not in a $(...) subshell).
times_file=$(mktemp)
cpu_now() { times >"$times_file"; cpu=$(awk 'NR == 2 {gsub(/[ms]/, " "); print $1 * 60 + $2 + $3 * 60 + $4}' "$times_file"); }

# phase NAME CMD...: runs CMD in a subshell under set -e (so its first failing command stops it),
# records its wall and CPU time, and fails the check with NAME if it fails.
phase_pid=""
phase() {
  local name=$1 t0 c0 rc wall used
  shift
  t0=$(date +%s)
  cpu_now; c0=$cpu
  say "== $name"
  # In the background, in a process group of its own (set -m), and waited for: a TERM or INT
  # reaches the trap at once, and the cleanup stops the phase's whole group by its id.
  set -m
  (set -e; "$@") &
  phase_pid=$!
  set +m
  wait "$phase_pid" && rc=0 || rc=$?
  phase_pid=""
  cpu_now
  wall=$(( $(date +%s) - t0 )); used=$(awk -v a="$c0" -v b="$cpu" 'BEGIN {printf "%.0f", b - a}')
  phases+=("$(printf '%-18s %6d %8d' "$name" "$wall" "$used")")
  say "$name: ${wall} s wall, ${used} s CPU"
  [ "$rc" -eq 0 ] || fail "$name (exit $rc)"
}

# chrooted CMD...: CMD as root in the bare root with a login's plain environment.
chrooted() {
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb DEBIAN_FRONTEND=noninteractive \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$@"
}

# The host's Debian archive entries (those whose Release says Origin: Debian), as sources.list lines.
host_sources() {
  apt-get indextargets --format '$(REPO_URI) $(CODENAME) $(COMPONENT)' 'Created-By: Packages' 'Origin: Debian' \
    | sort -u | awk '{c[$1" "$2] = c[$1" "$2] " " $3} END {for (k in c) print "deb " k c[k]}' | sort
}

host_tools() {
  [ -n "$(host_sources)" ] || apt-get update -qq
  command -v debootstrap >/dev/null \
    || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
}

bootstrap() {
  [ -z "$(mounts_under)" ] || fail "something is still mounted under $root: $(mounts_under)"
  rm -rf --one-file-system "$root" "$log_dir"
  mkdir -p "$log_dir"
  debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$log_dir/debootstrap.log" 2>&1 \
    || { tail -20 "$log_dir/debootstrap.log" >&2; return 1; }
}

mount_all() {
  mount -t proc proc "$root/proc"
  mount --bind /sys "$root/sys"
  mount --bind /dev "$root/dev"
  mount --bind /dev/pts "$root/dev/pts"
  mount --bind /dev/shm "$root/dev/shm"
  cp -L /etc/resolv.conf "$root/etc/resolv.conf"
  printf '%s\n' "$sources" >"$root/etc/apt/sources.list"
  # The host's settings for reaching its mirror (proxies, a frozen archive's Valid-Until).
  apt-config dump Acquire::http::Proxy Acquire::https::Proxy Acquire::Check-Valid-Until Acquire::Check-Date \
    >"$root/etc/apt/apt.conf.d/90host-mirror"
}

bare_packages() {
  chrooted apt-get update -qq
  chrooted apt-get install -y -qq --no-install-recommends git make ca-certificates >"$log_dir/apt-bare.log" 2>&1 \
    || { tail -20 "$log_dir/apt-bare.log" >&2; return 1; }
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

t_start=$(date +%s)
phase "host tools"        host_tools
sources=$(host_sources)
[ -n "$sources" ] || fail "the host's apt knows no Debian archive (apt-get indextargets found no Origin: Debian)"
mirror=$(awk -v s="$suite" '$3 == s {print $2; exit}' <<<"$sources")
[ -n "$mirror" ] || fail "the host's apt has no $suite entry: $sources"
say "mirror $mirror; the root's sources.list:"
sed 's/^/    /' <<<"$sources"
phase "debootstrap"       bootstrap
phase "mounts, apt setup" mount_all
phase "git make ca-certs" bare_packages
phase "clone"             clone
phase "make deps"         in_checkout make deps
phase "make build"        in_checkout make build
phase "make test"         make_test
phase "make demo"         in_checkout make demo
phase "demo picture"      demo_picture

say "every phase passed; seconds (wall, and CPU user+system of all its processes):"
printf '    %-18s %6s %8s\n' phase wall cpu
printf '    %s\n' "${phases[@]}"
cpu_now
printf '    %-18s %6d %8.0f\n' total $(( $(date +%s) - t_start )) "$cpu"
# CTest's summary as the plain closing line CI reads.
sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\2 \1/p' "$log_dir/make-test.log" \
  | awk '{printf "bare-root: %d passed, %d failed\n", $1 - $2, $2}'
