"""mn.lipsync_read against the add-on's former pure-Python reader, kept here as the oracle.

The native reader replaced `read_timing`'s parsing (addon/blendshape/lipsync.py before the
native reader, copied below unchanged apart from bpy). Mutated files of the three formats must
be accepted or refused alike and read to the same cues; the native messages add "file:line:".
"""
import json
import math
import random
import re

import pytest


class TimingError(ValueError):
    pass


def _number(text, where):
    try:
        x = float(text)
    except ValueError:
        raise TimingError("%s: %r is not a time in seconds" % (where, text)) from None
    if not math.isfinite(x) or x < 0:
        raise TimingError("%s: time %r must be finite and >= 0" % (where, text))
    return x


def oracle_read_timing(path):
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as ex:
        raise TimingError("cannot read timing file %r: %s" % (path, ex)) from None
    if path.lower().endswith(".json") or text.lstrip().startswith("{"):
        try:
            cues = json.loads(text)["mouthCues"]
            out = [(str(c["value"]), _number(c["start"], "cue %d" % i), _number(c["end"], "cue %d" % i))
                   for i, c in enumerate(cues)]
        except (ValueError, KeyError, TypeError) as ex:
            raise TimingError("%r is not Rhubarb JSON (mouthCues of start, end, value): %s" % (path, ex)) from None
    else:
        rows = [(n + 1, re.split(r"\t|\s+", line.strip())) for n, line in enumerate(text.splitlines())
                if line.strip() and not line.lstrip().startswith("#")]
        if rows and len(rows[0][1]) == 3 and not _is_number(rows[0][1][1]):
            rows = rows[1:]  # a header line
        if rows and all(len(r) == 2 for _, r in rows):  # Rhubarb TSV: start, shape
            times = [(_number(r[0], "line %d" % n), r[1]) for n, r in rows]
            out = [(shape, t, times[i + 1][0] if i + 1 < len(times) else t) for i, (t, shape) in enumerate(times)]
        elif rows and all(len(r) == 3 for _, r in rows):
            out = [(r[0], _number(r[1], "line %d" % n), _number(r[2], "line %d" % n)) for n, r in rows]
        else:
            raise TimingError("%r is neither phoneme/start/end TSV nor Rhubarb TSV (start, shape)" % path)
    if not out:
        raise TimingError("timing file %r has no cues" % path)
    for phoneme, start, end in out:
        if end < start:
            raise TimingError("cue %r ends (%g s) before it starts (%g s)" % (phoneme, end, start))
    return out


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


SEEDS = [b"phoneme\tstart\tend\n# c\n\nsil\t0\t0.5\r\nM\t0.5\t1\n", b"0\tA\n0.5\tX\n2.5\tX\n",
         json.dumps({"metadata": {"duration": 1.0}, "mouthCues": [{"start": 0.0, "end": 0.5, "value": "X"},
                                                                  {"start": 0.5, "end": 1.0, "value": "A"}]}).encode()]
# Bytes the formats turn on: separators, breaks Python knows (\v \f \x1c, U+00A0, U+2028), JSON.
ALPHABET = [bytes([c]) for c in b"\t \n\r#{}[]:,\"0123456789.e-+AXinfa\x0b\x0c\x1c\x1f\\u"] + \
    [b"\xc2\xa0", b"\xe2\x80\xa8", b"\xff", b"NaN", b"1e-400", b"1e400", b"\t\t"]


def mutations(seed, count):
    rng = random.Random(seed)
    for _ in range(count):
        d = bytearray(rng.choice(SEEDS))
        for _ in range(rng.randint(1, 4)):
            p = rng.randint(0, len(d))
            op = rng.randint(0, 2)
            if op == 0 and d:
                del d[min(p, len(d) - 1)]
            elif op == 1:
                d[p:p] = rng.choice(ALPHABET)
            elif d:
                d[min(p, len(d) - 1):min(p, len(d) - 1) + 1] = rng.choice(ALPHABET)
        yield bytes(d), rng.choice(["tsv", "json", "TXT"])


@pytest.mark.parametrize("seed", [1, 2])
def test_agrees_with_the_python_reader_on_mutated_files(native, tmp_path, seed):
    agreed_reads = agreed_refusals = 0
    for k, (data, ext) in enumerate(mutations(seed, 1500)):
        path = str(tmp_path / ("%d.%s" % (k, ext)))
        with open(path, "wb") as f:
            f.write(data)
        try:
            want = oracle_read_timing(path)
        except TimingError:
            want = None
        except RecursionError:
            continue  # the oracle's own limit (native: "nested deeper than 512")
        try:
            got = native.lipsync_read(path)
        except native.InvalidInput as ex:
            assert want is None, (data, ext, str(ex), want)
            assert re.match(re.escape(path) + r":[1-9][0-9]*: ", str(ex)), str(ex)
            agreed_refusals += 1
            continue
        assert want is not None, (data, ext, got)
        assert got == want, (data, ext)
        agreed_reads += 1
    # Both outcomes are exercised (the mutations keep many files readable).
    assert agreed_reads > 200 and agreed_refusals > 200, (agreed_reads, agreed_refusals)
