// Bindings for curves (filled in by its capability).
#include "arrays.h"

void bind_curves(pybind11::module_& m) { (void)m; }
