// Bindings for rotations (filled in by its capability).
#include "arrays.h"

void bind_rotations(pybind11::module_& m) { (void)m; }
