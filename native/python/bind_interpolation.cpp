// Bindings for interpolation (filled in by its capability).
#include "arrays.h"

void bind_interpolation(pybind11::module_& m) { (void)m; }
