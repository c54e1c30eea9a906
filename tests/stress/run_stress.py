#!/usr/bin/python3
"""Random, seeded sequences of what users do to a stack, each checked after every step.

    tests/stress/run_stress.py [--sequences N] [--steps N] [--seconds T] [--seed S]
    tests/stress/run_stress.py --seed S --steps i,j,k        # replay (what a failure prints)

Sequence n has seed S+n; its step i is chosen and parameterised by random.Random("seed:i")
alone (run_child.py), so dropping steps leaves the others as they were. The sequences run in
a child Blender (tests/stress/run_child.py), a batch per process; a crash, a hang, a broken
invariant or a Python traceback printed by a handler fails the sequence, the child is
restarted, and the failure is shrunk (steps dropped while it still fails the same check)
to the shortest list, printed as the command that replays it. Plain /usr/bin/python3.
"""
import argparse
import json
import os
import select
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))
PREFIX = "@@STRESS "
STEP_TIMEOUT = 120.0  # seconds without an answer: a hang


class Child:
    """One Blender running run_child.py."""

    def __init__(self, blender):
        env = dict(os.environ)
        env.setdefault("BLENDER_USER_SCRIPTS", os.path.join(SOURCE, "build", "stage"))
        env.setdefault("MARIONETTE_SOURCE", SOURCE)
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        self.proc = subprocess.Popen(
            [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
             os.path.join(HERE, "run_child.py")],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, bufsize=0, env=env)
        self.tail, self.buffer, self.traceback = [], b"", False
        ready = self._next()
        if ready is None or not ready.get("ready"):
            raise SystemExit("stress: the child Blender did not start:\n" + "".join(self.tail[-40:]))

    def _line(self):
        """The child's next output line ('' at its end, None when it hung): select on the raw
        pipe, with our own buffer (a text file's would hide lines from select)."""
        while b"\n" not in self.buffer:
            ready, _, _ = select.select([self.proc.stdout], [], [], STEP_TIMEOUT)
            if not ready:
                return None
            chunk = os.read(self.proc.stdout.fileno(), 65536)
            if not chunk:
                line, self.buffer = self.buffer, b""
                return line.decode(errors="replace")
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line.decode(errors="replace") + "\n"

    def _next(self):
        """The next message; None when the child died or hung. Keeps a tail of its output
        and notes Python tracebacks (a handler's error, which Blender only prints)."""
        while True:
            line = self._line()
            if line is None:
                self.tail.append("(no answer for %d s: hung)\n" % STEP_TIMEOUT)
                self.kill()
                return None
            if not line:
                self.proc.wait()
                self.tail.append("(Blender exited with status %s)\n" % self.proc.returncode)
                return None
            if line.startswith(PREFIX):
                return json.loads(line[len(PREFIX):])
            self.tail = self.tail[-200:] + [line]
            if line.startswith("Traceback (most recent call last)"):
                self.traceback = True

    def run(self, seed, indices, log=False):
        """{"ok"...} or {"fail"...} for one sequence (a crash or a hang is a failure too)."""
        self.traceback, at, name = False, None, None
        self.tail, self.log = [], []
        self.proc.stdin.write((json.dumps({"seed": seed, "steps": indices, "log": log}) + "\n").encode())
        self.proc.stdin.flush()
        while True:
            msg = self._next()
            if msg is None:
                return {"fail": True, "seed": seed, "check": "Blender alive", "at": at, "name": name,
                        "message": "Blender died or hung during step %s (%s)" % (at, name), "log": self.log,
                        "output": "".join(self.tail[-30:])}
            if "did" in msg:
                self.log.append(msg["did"])
                continue
            if "at" in msg and len(msg) == 2:
                if self.traceback:
                    return self._handler_error(seed, at, name)
                at, name = msg["at"], msg["name"]
                continue
            if self.traceback:
                return self._handler_error(seed, at, name)
            msg.setdefault("at", at)
            msg.setdefault("name", name)
            return msg

    def _handler_error(self, seed, at, name):
        self.kill()
        return {"fail": True, "seed": seed, "check": "no Python errors", "at": at, "name": name,
                "message": "a Python error was printed during step %s (%s)" % (at, name), "log": self.log,
                "output": "".join(self.tail[-30:])}

    def alive(self):
        return self.proc.poll() is None

    def close(self):
        if self.alive():
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.kill()

    def kill(self):
        if self.alive():
            self.proc.kill()
            self.proc.wait()


class Runner:
    def __init__(self, blender, batch):
        self.blender, self.batch = blender, batch
        self.child, self.used = None, 0
        self.steps = self.checks = self.sequences = 0
        self.busy = 0.0  # seconds inside sequences (Blender's start excluded)

    def run(self, seed, indices, log=False):
        if self.child is None or not self.child.alive() or self.used >= self.batch:
            if self.child is not None:
                self.child.close()
            self.child, self.used = Child(self.blender), 0
        self.used += 1
        start = time.time()
        result = self.child.run(seed, indices, log)
        self.busy += time.time() - start
        if result.get("ok"):
            self.steps += result["steps"]
            self.checks += result["checks"]
            self.sequences += 1
        else:  # restart after any failure: the child's state is suspect
            self.child.kill()
            self.child = None
        return result

    def close(self):
        if self.child is not None:
            self.child.close()


def shrink(runner, seed, indices, check, deadline):
    """Drop chunks of steps (halves, quarters, ... single steps) while the sequence still
    fails the same check; returns the shortest failing list found."""
    chunk = max(len(indices) // 2, 1)
    last = [None]
    while chunk >= 1 and time.time() < deadline:
        i = 0
        while i < len(indices) and time.time() < deadline:
            candidate = indices[:i] + indices[i + chunk:]
            result = runner.run(seed, candidate) if candidate else {"ok": True}
            if not result.get("ok") and result["check"] == check:
                indices, last[0] = candidate, result
            else:
                i += chunk
        chunk //= 2
    return indices, last[0]


def replay_command(seed, indices):
    return "tests/stress/run_stress.py --seed %d --steps %s" % (seed, ",".join(map(str, indices)) +
                                                                   ("," if len(indices) == 1 else ""))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sequences", type=int, default=None, help="how many sequences (default 100)")
    ap.add_argument("--steps", default="30", help="steps per sequence, or the indices i,j,k to replay")
    ap.add_argument("--seconds", type=float, default=None, help="time budget: stop starting sequences after it")
    ap.add_argument("--seed", type=int, default=1, help="the first sequence's seed")
    ap.add_argument("--batch", type=int, default=25, help="sequences per Blender process")
    ap.add_argument("--max-failures", type=int, default=3, help="stop after this many failing sequences")
    ap.add_argument("--shrink-seconds", type=float, default=600, help="time allowed to shrink one failure")
    ap.add_argument("--no-shrink", action="store_true")
    ap.add_argument("--blender", default=os.environ.get("BLENDER", "blender"))
    args = ap.parse_args(argv)

    replay = "," in args.steps
    if replay:
        plan = [int(s) for s in args.steps.split(",") if s.strip()]
        count = args.sequences or 1
    else:
        plan = list(range(int(args.steps)))
        count = args.sequences or (10 ** 9 if args.seconds else 100)
    runner = Runner(args.blender, args.batch)
    start = time.time()
    failures = []
    n = 0
    try:
        while n < count and (args.seconds is None or time.time() - start < args.seconds):
            seed = args.seed + n
            n += 1
            result = runner.run(seed, plan, log=replay)
            if result.get("ok"):
                if replay:
                    print("\n".join(result["log"]))
                continue
            print("stress: seed %d FAILED at step %s (%s): %s" % (seed, result.get("at"), result.get("name"),
                                                                  result["message"]))
            if result.get("log"):
                print("    " + "\n    ".join(result["log"]))
            if result.get("output"):
                print(result["output"].rstrip())
            if result.get("traceback"):
                print(result["traceback"].rstrip())
            failing = plan
            if result.get("at") in plan:  # the steps after the failing one never ran
                failing = plan[:plan.index(result["at"]) + 1]
            if not args.no_shrink and not replay:
                failing, shrunk = shrink(runner, seed, failing, result["check"], time.time() + args.shrink_seconds)
                result["last_log"] = (shrunk or result).get("log")
            failures.append((seed, failing, result))
            print("stress: shortest failing sequence (%d steps, check %r):\n    %s"
                  % (len(failing), result["check"], replay_command(seed, failing)))
            if len(failures) >= args.max_failures:
                break
    finally:
        runner.close()
    wall = time.time() - start
    print("stress: %d sequences passed, %d failed; %d steps, %d invariants checked; %.1f s "
          "(%.1f steps/s in Blender, %.1f overall)"
          % (runner.sequences, len(failures), runner.steps, runner.checks, wall,
             runner.steps / max(runner.busy, 1e-9), runner.steps / max(wall, 1e-9)))
    for seed, failing, result in failures:
        print("stress: FAILED %s: %s\n    %s" % (result["check"], result["message"][:300],
                                                 replay_command(seed, failing)))
        if result.get("last_log"):
            print("      " + "\n      ".join(result["last_log"]))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
