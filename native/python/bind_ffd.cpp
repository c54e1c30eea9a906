// Bindings for ffd (filled in by its capability).
#include "arrays.h"

void bind_ffd(pybind11::module_& m) { (void)m; }
