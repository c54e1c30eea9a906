"""bpy.ops.marionette.lipsync: viseme shape-key keyframes from a phoneme timing file.

Formats (times in seconds):
  simple TSV     phoneme<TAB>start<TAB>end per line ('#' comments, an optional header line)
  Rhubarb TSV    start<TAB>mouth shape per line, each shape lasting until the next line
  Rhubarb JSON   {"mouthCues": [{"start": s, "end": e, "value": "A"}, ...]}
(read natively, mn.lipsync_read: native/include/marionette/blendshape/lipsync_read.h has the rules)
Phonemes go to shape keys through scene.marionette_lipsync_mapping (editable):
an entry for the phoneme itself wins; ARPAbet phonemes (stress digits ignored)
otherwise go through their Rhubarb / Preston Blair mouth shape A-H, X.

Coarticulation: each cue of a viseme is a trapezoid that cross-fades with its
neighbours over `blend` seconds centred on the cue boundaries, so
neighbouring visemes sum to one through a transition, and a cue shorter than
`blend` never fully opens (its neighbours dominate it); cues of the same key
take the maximum. The envelope is sampled per frame and keyed at its corners.
"""
import math
import re

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, StringProperty

from .. import native
from ..util import value_path
from .common import keyframe_values

# Rhubarb's mouth shapes and their Preston Blair names (the default shape keys).
DEFAULT_MAPPING = (("A", "MBP"), ("B", "etc"), ("C", "E"), ("D", "AI"), ("E", "O"), ("F", "U"),
                   ("G", "FV"), ("H", "L"), ("X", "rest"))
# ARPAbet phonemes -> Rhubarb mouth shapes.
ARPABET = dict(
    [(p, "A") for p in ("M", "B", "P")] + [(p, "G") for p in ("F", "V")] + [("L", "H")] +
    [(p, "D") for p in ("AA", "AW", "AY")] + [(p, "C") for p in ("AE", "AH", "EH", "EY")] +
    [(p, "E") for p in ("AO", "ER", "OY")] + [(p, "F") for p in ("OW", "UH", "UW", "W")] +
    [(p, "B") for p in ("IH", "IY", "CH", "D", "DH", "G", "HH", "JH", "K", "N", "NG", "R", "S", "SH", "T",
                        "TH", "Y", "Z", "ZH")] +
    [(p, "X") for p in ("SIL", "SP", "SPN", "REST", "")])


class TimingError(ValueError):
    pass


def read_timing(path):
    """[(phoneme, start, end)] from a simple TSV, Rhubarb TSV or Rhubarb JSON file.

    The native reader (native/src/blendshape/lipsync_read.cpp, fuzzed by make fuzz) parses;
    its errors name the file and line ("t.tsv:2: 'soon' is not a time in seconds")."""
    try:
        return native.lipsync_read(bpy.path.abspath(path))
    except native.InvalidInput as ex:
        raise TimingError(str(ex)) from None


def parse_mapping(text):
    """'A=MBP; B=etc' -> {'A': 'MBP', 'B': 'etc'}."""
    out = {}
    for item in re.split(r"[;,]", text):
        if item.strip():
            if "=" not in item:
                raise TimingError("mapping entry %r is not PHONEME=shape key" % item.strip())
            k, v = item.split("=", 1)
            out[k.strip()] = v.strip()
    return out


def ensure_default_mapping(scene):
    mapping = scene.marionette_lipsync_mapping
    if len(mapping) == 0:
        for phoneme, key in DEFAULT_MAPPING:
            item = mapping.add()
            item.phoneme, item.shape_key = phoneme, key
    return mapping


def key_for(phoneme, table):
    """The shape key name for a phoneme or mouth shape, or None."""
    if phoneme in table:
        return table[phoneme]
    arpabet = re.sub(r"\d", "", phoneme).upper()
    shape = ARPABET.get(arpabet)
    return table.get(shape) if shape else None


def envelopes(cues, names, fps, start_frame, blend, strength):
    """(frames, #frames by #names values): the coarticulated viseme weights per frame."""
    half = blend / 2
    first = math.floor(start_frame + (min(c[1] for c in cues) - half) * fps)
    last = math.ceil(start_frame + (max(c[2] for c in cues) + half) * fps)
    frames = np.arange(first, last + 1)
    t = (frames - start_frame) / fps
    values = np.zeros((len(frames), len(names)))
    column = {n: i for i, n in enumerate(names)}
    for name, s, e in cues:
        if name not in column:
            continue
        if blend > 0:
            v = np.clip(np.minimum((t - s) / blend + 0.5, (e - t) / blend + 0.5), 0.0, 1.0)
        else:
            v = ((t >= s) & (t <= e)).astype(np.float64)
        values[:, column[name]] = np.maximum(values[:, column[name]], strength * v)
    return frames, values


def corner_frames(values):
    """Indices of samples where the per-frame curve bends (plus both ends)."""
    keep = np.zeros(len(values), dtype=bool)
    keep[[0, -1]] = True
    if len(values) > 2:
        keep[1:-1] = np.abs(values[:-2] - 2 * values[1:-1] + values[2:]) > 1e-9
    return np.flatnonzero(keep)


class MARIONETTE_OT_lipsync(bpy.types.Operator):
    """Key the active mesh's viseme shape keys from a phoneme timing file (simple TSV,
    Rhubarb TSV or JSON), with coarticulation smoothing between visemes"""
    bl_idname = "marionette.lipsync"
    bl_label = "Lip Sync from File"
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(name="Timing File", subtype='FILE_PATH')
    mapping: StringProperty(name="Mapping", description="Overrides of the scene's mapping: 'A=MBP; AA=Open'")
    start_frame: IntProperty(name="Start Frame", default=1, description="Frame at time 0 of the file")
    blend: FloatProperty(name="Blend", default=0.08, min=0.0, soft_max=0.3, unit='TIME_ABSOLUTE',
                         description="Coarticulation: seconds over which neighbouring visemes cross-fade")
    strength: FloatProperty(name="Strength", default=1.0, min=0.0, soft_max=1.0)

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and obj.mode != 'EDIT'

    def execute(self, context):
        obj, scene = context.active_object, context.scene
        key = obj.data.shape_keys
        if key is None or len(key.key_blocks) < 2:
            self.report({'ERROR'}, "%s has no viseme shape keys" % obj.name)
            return {'CANCELLED'}
        try:
            cues = read_timing(self.filepath)
            table = {m.phoneme: m.shape_key for m in ensure_default_mapping(scene)}
            table.update(parse_mapping(self.mapping))
        except TimingError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        named = [(key_for(p, table), s, e) for p, s, e in cues]
        unknown = sorted({p for (p, _, _), (k, _, _) in zip(cues, named) if k is None})
        wanted = sorted({k for k, _, _ in named if k})
        blocks = [key.key_blocks[k] for k in wanted if k in key.key_blocks]
        missing = [k for k in wanted if k not in key.key_blocks]
        if not blocks:
            self.report({'ERROR'}, "none of the viseme shape keys %s exists on %s" % (wanted, obj.name))
            return {'CANCELLED'}
        fps = scene.render.fps / scene.render.fps_base
        frames, values = envelopes(named, [b.name for b in blocks], fps, self.start_frame, self.blend,
                                   self.strength)
        self.clear_range(key, blocks, frames[0], frames[-1])
        for i, b in enumerate(blocks):
            at = corner_frames(values[:, i])
            keyframe_values(key, [b], frames[at], values[at, i:i + 1])
        if missing or unknown:
            self.report({'WARNING'}, "skipped: missing shape keys %s, unmapped phonemes %s" % (missing, unknown))
        self.report({'INFO'}, "Keyed %d visemes from %d cues over frames %d-%d" % (
            len(blocks), len(cues), frames[0], frames[-1]))
        return {'FINISHED'}

    @staticmethod
    def clear_range(key, blocks, first, last):
        """Drop the visemes' existing keyframes inside the range being written."""
        action = key.animation_data.action if key.animation_data else None
        if action is None:
            return
        for b in blocks:
            fc = action.fcurves.find(value_path(b))
            if fc is None:
                continue
            for p in [p for p in fc.keyframe_points if first <= p.co.x <= last][::-1]:
                fc.keyframe_points.remove(p, fast=True)


class MARIONETTE_OT_lipsync_mapping_reset(bpy.types.Operator):
    """Reset the phoneme -> shape key mapping to Rhubarb's A-H, X shapes with Preston Blair names"""
    bl_idname = "marionette.lipsync_mapping_reset"
    bl_label = "Reset Viseme Mapping"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        context.scene.marionette_lipsync_mapping.clear()
        ensure_default_mapping(context.scene)
        return {'FINISHED'}


classes = (MARIONETTE_OT_lipsync, MARIONETTE_OT_lipsync_mapping_reset)
