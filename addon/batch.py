"""The in-Blender half of scripts/marionette-batch (pipelines and render farms).

    blender -b FILE.blend --addons marionette --python-exit-code 1 \
        --python-expr "import marionette.batch as b; b.main()" -- bake --frames 1-250 [...]

Prints one progress line per frame, raises (a non-zero exit) with a message on
any failure, and never saves over the input file unless --overwrite is given.
"""
import argparse
import os
import sys

import bpy


class BatchError(RuntimeError):
    pass


def frame_range(text):
    try:
        first, _, last = text.partition("-")
        start, end = int(first), int(last or first)
    except ValueError:
        raise argparse.ArgumentTypeError("frames must look like 1-250 or 12, not %r" % text) from None
    if end < start:
        raise argparse.ArgumentTypeError("frame range %s is empty" % text)
    return start, end


def parser():
    ap = argparse.ArgumentParser(prog="marionette-batch FILE.blend")
    sub = ap.add_subparsers(dest="command", required=True)
    bake = sub.add_parser("bake", help="bake Marionette deformers to PC2 caches played by Mesh Cache")
    bake.add_argument("--frames", type=frame_range, required=True, help="first-last, e.g. 1-250")
    bake.add_argument("--objects", nargs="+", default=None, help="objects to bake (default: all with deformers)")
    bake.add_argument("--cache-dir", default=None, help="folder for the .pc2 files (default: beside the output file)")
    where = bake.add_mutually_exclusive_group()
    where.add_argument("--output", default=None, help="save the baked .blend here (default: FILE.baked.blend)")
    where.add_argument("--overwrite", action="store_true", help="save over the input file")
    render = sub.add_parser("render", help="render frames with live Marionette deformers")
    render.add_argument("--frames", type=frame_range, required=True)
    render.add_argument("--output", required=True, help="folder for the rendered frames")
    return ap


def _stack_objects(names):
    from .stack import evaluate
    if names is None:
        objs = [o for o in bpy.context.scene.objects if evaluate.has_stack(o)]
        if not objs:
            raise BatchError("no object in scene %s has Marionette deformers" % bpy.context.scene.name)
        return objs
    objs = []
    for name in names:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise BatchError("no object named %r in %s" % (name, bpy.data.filepath))
        if not evaluate.has_stack(obj):
            raise BatchError("object %r has no Marionette deformers" % name)
        objs.append(obj)
    return objs


def bake(args):
    from .stack.operators import bake as bake_object
    source = bpy.data.filepath
    target = source if args.overwrite else (args.output or os.path.splitext(source)[0] + ".baked.blend")
    target = os.path.abspath(target)
    cache_dir = os.path.abspath(args.cache_dir or os.path.join(os.path.dirname(target), "marionette_cache"))
    start, end = args.frames
    objs = _stack_objects(args.objects)
    # Relative paths resolve against the file being written, so save there first.
    if target != source:
        bpy.ops.wm.save_as_mainfile(filepath=target, copy=False)
    for obj in objs:
        path = os.path.join(cache_dir, "%s_%d-%d.pc2" % (bpy.path.clean_name(obj.name), start, end))
        try:
            rel = bpy.path.relpath(path)
        except ValueError:  # another drive: keep it absolute
            rel = path
        bake_object(obj, bpy.context.scene, start, end, rel)
    bpy.ops.wm.save_as_mainfile(filepath=target, copy=False)
    print("marionette-batch: baked %d object(s), frames %d-%d, saved %s" % (len(objs), start, end, target), flush=True)


def render(args):
    scene = bpy.context.scene
    if scene.camera is None:
        raise BatchError("scene %s has no camera to render with" % scene.name)
    start, end = args.frames
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    count = end - start + 1
    for i, f in enumerate(range(start, end + 1)):
        scene.frame_set(f)
        scene.render.filepath = os.path.join(out, "frame_%04d" % f)
        bpy.ops.render.render(write_still=True)
        print("marionette-batch: rendered frame %d (%d/%d) -> %s%s"
              % (f, i + 1, count, scene.render.filepath, scene.render.file_extension), flush=True)


def main(argv=None):
    if argv is None:
        argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    import addon_utils
    if not addon_utils.check("marionette")[1]:
        raise BatchError("the marionette add-on is not enabled: run `make install` in the Marionette source folder")
    if not bpy.data.filepath:
        raise BatchError("no .blend file was opened")
    try:
        args = parser().parse_args(argv)
    except SystemExit as ex:  # argparse already printed why
        raise BatchError("bad arguments") from ex
    {"bake": bake, "render": render}[args.command](args)
