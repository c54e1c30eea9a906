"""mathutils matrices as numpy arrays, on the per-evaluation paths."""
from itertools import chain

import numpy as np


def matrix_rows(matrix):
    """A mathutils Matrix as a float64 array of its rows. Reading the floats in
    one pass is ~4x faster than np.array(matrix), which walks the matrix as a
    sequence of Vectors (1.7 vs 6.5 us for a 4x4, Blender 3.4)."""
    rows = len(matrix)
    return np.fromiter(chain.from_iterable(matrix), dtype=np.float64, count=rows * len(matrix[0])).reshape(rows, -1)
