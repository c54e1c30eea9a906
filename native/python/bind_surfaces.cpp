// Bindings for surfaces (filled in by its capability).
#include "arrays.h"

void bind_surfaces(pybind11::module_& m) { (void)m; }
