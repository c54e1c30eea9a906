"""Playback of a whole character (bench/character.py): 100k vertices, 16 animated
shape keys -> skin (30 bones, 4 influences) on a rig whose legs and tail follow
animated targets by IK. Marionette's deformers and IK against Blender's shape
keys, Armature modifier and IK constraints, frame_set over 100 frames.

Both sides are in one file, each in its own collection; while one side plays the
other is excluded from the view layer, and while Blender's side plays
Marionette's handlers are off. The sides take turns, round after round, and a
round plays all 100 frames (ms a frame = the round's mean; the median and range
over rounds are recorded, and ratio_of_rounds, the median of each round's ratio to
the Blender round after it). A frame is frame_set(f) and reading the evaluated mesh.
*_cpu_ms: the process's CPU time a frame, the steadier figure on a shared machine.

Where the time goes, from separate passes that are not the timed rounds:
  handlers_ms   each of Marionette's bpy.app.handlers functions, ms a frame
  python_ms     cProfile's top functions of our side (tottime, ms a frame)
  ours_handlers_off_ms  our side played with our handlers off: Blender's one pass
                over our rig, for the C-side share
  evaluations   what Blender evaluated a frame (--debug-depsgraph-eval lines:
                mesh geometry, armature pose, modifiers), counted per object;
                body_evaluations_* and pose_evaluations_* pick out the two that matter
  skin_error    our mesh against Blender's shape keys + Armature modifier on our
                rig's pose, after one frame_set (0 up to rounding when the skin
                shows the pose of its frame)
"""
import cProfile
import os
import pstats
import re
import statistics
import sys
import tempfile
import time
from contextlib import contextmanager, nullcontext

import bpy
import numpy as np

import character
import scenes


def _handler_lists():
    h = bpy.app.handlers
    return {name: getattr(h, name) for name in dir(h)
            if not name.startswith("_") and isinstance(getattr(h, name), list)}


def _ours(fn):
    return getattr(fn, "__module__", "").startswith("marionette")


@contextmanager
def marionette_handlers_off():
    """Every bpy.app.handlers function of the add-on taken out, then put back in place
    (whichever module registered it: this bench doesn't depend on how they are organised)."""
    removed = []
    for name, handlers in _handler_lists().items():
        for i in reversed(range(len(handlers))):
            if _ours(handlers[i]):
                removed.append((handlers, i, handlers.pop(i)))
    try:
        yield
    finally:
        for handlers, i, fn in reversed(removed):
            handlers.insert(i, fn)


def _frame(scene, obj, f):
    scene.frame_set(f)
    scenes.evaluated_count(obj)


def play(scene, obj, frames):
    """Per-frame ms of frame_set(f) + the evaluated mesh, for f in frames."""
    times = []
    for f in frames:
        t0 = time.perf_counter()
        _frame(scene, obj, f)
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def _enter(sides, name, scene):
    character.show_only(sides, name)
    _frame(scene, sides[name][1], character.FRAMES)  # untimed: rebuilds the depsgraph, fills caches
    _frame(scene, sides[name][1], 1)


def rounds(sides, count):
    """({side: [ms a frame of each round]}, {side: [CPU ms a frame]}), the sides in turn.
    CPU time (every thread of the process) is less at the mercy of other jobs on the
    machine than wall time, though it counts both threads of a parallel kernel."""
    scene = bpy.context.scene
    frames = range(1, character.FRAMES + 1)
    wall, cpu = {"marionette": [], "blender": []}, {"marionette": [], "blender": []}
    for _ in range(count):
        for name in ("marionette", "blender"):
            with marionette_handlers_off() if name == "blender" else nullcontext():
                _enter(sides, name, scene)
                c0 = time.process_time()
                times = play(scene, sides[name][1], frames)
                cpu[name].append((time.process_time() - c0) * 1e3 / len(frames))
            wall[name].append(statistics.fmean(times))
    return wall, cpu


def handler_times(sides):
    """{handler list.function: ms a frame} of our side, each function wrapped in a timer."""
    scene = bpy.context.scene
    totals = {}
    wrapped = []

    def timed(label, fn):
        def wrapper(*args):
            t0 = time.perf_counter()
            try:
                return fn(*args)
            finally:
                totals[label] = totals.get(label, 0.0) + (time.perf_counter() - t0) * 1e3
        return wrapper

    _enter(sides, "marionette", scene)
    for name, handlers in _handler_lists().items():
        for i, fn in enumerate(handlers):
            if _ours(fn):
                wrapped.append((handlers, i, fn))
                handlers[i] = timed("%s %s.%s" % (name, fn.__module__.split(".", 1)[-1], fn.__name__), fn)
    try:
        t = play(scene, sides["marionette"][1], range(1, character.FRAMES + 1))
    finally:
        for handlers, i, fn in wrapped:
            handlers[i] = fn
    n = character.FRAMES
    return {k: round(v / n, 3) for k, v in sorted(totals.items(), key=lambda kv: -kv[1])}, statistics.fmean(t)


def blender_only_ms(sides):
    """ms a frame of our side with our handlers off: Blender's own single pass over the
    Marionette rig (the holder and the IK bones keep what they hold)."""
    scene = bpy.context.scene
    with marionette_handlers_off():
        _enter(sides, "marionette", scene)
        return statistics.fmean(play(scene, sides["marionette"][1], range(1, character.FRAMES + 1)))


def python_profile(sides, top=12):
    """cProfile of our side's playback: {function: tottime ms a frame}, the top ones."""
    scene = bpy.context.scene
    _enter(sides, "marionette", scene)
    prof = cProfile.Profile()
    prof.enable()
    play(scene, sides["marionette"][1], range(1, character.FRAMES + 1))
    prof.disable()
    stats = pstats.Stats(prof).stats
    rows = sorted(((tt, "%s:%d(%s)" % (os.path.basename(f), line, fn)) for (f, line, fn), (_, _, tt, _, _)
                   in stats.items()), reverse=True)[:top]
    return {name: round(tt * 1e3 / character.FRAMES, 3) for tt, name in rows}


_EVAL_LINE = re.compile(r"\]: (\w+) on (.+?) \(0x")


@contextmanager
def _stdout_to(path):
    """The process's fd 1 (where Blender's C code prints) redirected to path."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(path, "w") as f:
        os.dup2(f.fileno(), 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def evaluations(frames=10):
    """{side: {'function on ID': count a frame}}: what Blender evaluates during playback
    of each side, from the lines --debug-depsgraph-eval prints (one per evaluated
    operation). A depsgraph takes that flag when it is made, so this builds the
    scene again with the flag on (the timed rounds never print)."""
    path = tempfile.mktemp(suffix=".txt")
    with _stdout_to(os.devnull):
        bpy.app.debug_depsgraph_eval = True
        try:
            sides = character.build()
        finally:
            bpy.app.debug_depsgraph_eval = False
    scene, out = bpy.context.scene, {}
    for name in ("marionette", "blender"):
        with marionette_handlers_off() if name == "blender" else nullcontext():
            with _stdout_to(os.devnull):
                _enter(sides, name, scene)
            with _stdout_to(path):
                play(scene, sides[name][1], range(2, 2 + frames))
        counts = {}
        with open(path) as f:
            for line in f:
                m = _EVAL_LINE.search(line)
                if m:
                    key = "%s on %s" % m.groups()
                    counts[key] = counts.get(key, 0) + 1
        out[name] = {k: round(v / frames, 2) for k, v in sorted(counts.items())}
    os.remove(path)
    return out


def skin_error(sides, frames=(1, 37, 73)):
    """Largest distance, after frame_set(f), between our side's evaluated mesh and what
    Blender's shape keys and Armature modifier make of the same keys on our rig's
    pose (the Blender body's modifier pointed at our armature for this): 0 up to
    rounding when our skin shows the pose of the frame it was evaluated for."""
    scene, worst = bpy.context.scene, 0.0
    character.show_only(sides, None)
    mod = sides["blender"][1].modifiers["Armature"]
    mod.object = sides["marionette"][2]
    try:
        for f in frames:
            scene.frame_set(f)
            dg = bpy.context.evaluated_depsgraph_get()
            co = []
            for name in ("marionette", "blender"):
                mesh = sides[name][1].evaluated_get(dg).data
                a = np.empty(len(mesh.vertices) * 3, np.float32)
                mesh.vertices.foreach_get("co", a)
                co.append(a.reshape(-1, 3))
            worst = max(worst, float(np.linalg.norm(co[0] - co[1], axis=1).max()))
    finally:
        mod.object = sides["blender"][2]
    return worst


def run(ctx):
    sides = character.build()
    n = len(sides["marionette"][1].data.vertices)
    count = 2 if ctx.quick else 7
    t, cpu = rounds(sides, count)
    ours, theirs = statistics.median(t["marionette"]), statistics.median(t["blender"])
    extra = dict(fps_ours=round(1e3 / ours, 1), fps_blender=round(1e3 / theirs, 1),
                 ours_range=[round(min(t["marionette"]), 2), round(max(t["marionette"]), 2)],
                 blender_range=[round(min(t["blender"]), 2), round(max(t["blender"]), 2)],
                 ratio_range=[round(min(o / b for o, b in zip(t["marionette"], t["blender"])), 3),
                              round(max(o / b for o, b in zip(t["marionette"], t["blender"])), 3)],
                 ratio_of_rounds=round(statistics.median(o / b for o, b in zip(t["marionette"], t["blender"])), 3),
                 ours_cpu_ms=round(statistics.median(cpu["marionette"]), 2),
                 blender_cpu_ms=round(statistics.median(cpu["blender"]), 2))
    if not ctx.quick:
        handlers, profiled_ms = handler_times(sides)
        extra.update(handlers_ms=handlers, handlers_round_ms=round(profiled_ms, 2),
                     python_ms=python_profile(sides), ours_handlers_off_ms=round(blender_only_ms(sides), 2))
    extra["skin_error"] = float("%.3g" % skin_error(sides))
    if not ctx.quick:
        counted = evaluations()  # (a new scene: last)
        extra.update(evaluations_ours=counted["marionette"], evaluations_blender=counted["blender"])
        for side, label in (("marionette", "ours"), ("blender", "blender")):
            c = counted[side]
            # The body's modifier stack (the whole 100k mesh) and the armature's pose, a frame.
            extra["body_evaluations_" + label] = c.get("BKE_object_handle_data_update on OB%s body" % side, 0)
            extra["pose_evaluations_" + label] = c.get("BKE_pose_eval_init on OB%s rig" % side, 0)
    ctx.record("playback character rig, ms a frame", n, ours,
               "blender shape keys + armature modifier + ik constraints", theirs, **extra)
    for key in ("handlers_ms", "python_ms", "evaluations_ours", "evaluations_blender"):
        for k, v in extra.get(key, {}).items():
            print("  %-20s %-60s %s" % (key, k, v), flush=True)
