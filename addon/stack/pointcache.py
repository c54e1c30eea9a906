"""PC2 point caches (the format Blender's Mesh Cache modifier reads).

Layout: a 32-byte header ("POINTCACHE2\\0", int32 version 1, int32 points,
float32 start frame, float32 sample rate, int32 samples), then samples x
points x 3 little-endian float32 positions.
"""
import struct

import numpy as np

_HEADER = struct.Struct("<12siiffi")
MAGIC = b"POINTCACHE2\0"


class PC2Writer:
    """Streams frames to a PC2 file; the sample count is fixed up on close."""

    def __init__(self, path, points, start_frame, sample_rate=1.0):
        self.path, self.points, self.samples = path, points, 0
        self.start, self.rate = start_frame, sample_rate
        self.file = open(path, "wb")
        self.file.write(_HEADER.pack(MAGIC, 1, points, start_frame, sample_rate, 0))

    def write(self, positions):
        positions = np.ascontiguousarray(positions, dtype="<f4")
        if positions.shape != (self.points, 3):
            raise ValueError("frame has shape %s, cache holds %d points" % (positions.shape, self.points))
        self.file.write(positions.tobytes())
        self.samples += 1

    def close(self):
        self.file.seek(0)
        self.file.write(_HEADER.pack(MAGIC, 1, self.points, self.start, self.rate, self.samples))
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read(path):
    """(start_frame, sample_rate, frames as samples x points x 3 float32)."""
    with open(path, "rb") as f:
        magic, version, points, start, rate, samples = _HEADER.unpack(f.read(_HEADER.size))
        if magic != MAGIC or version != 1:
            raise ValueError("%s is not a PC2 point cache" % path)
        data = np.frombuffer(f.read(), dtype="<f4")
    if data.size != samples * points * 3:
        raise ValueError("%s is truncated: %d floats for %d samples of %d points" % (path, data.size, samples, points))
    return start, rate, data.reshape(samples, points, 3)
