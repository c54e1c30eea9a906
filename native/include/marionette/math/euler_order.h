#pragma once
// The six Euler orders (Tait-Bryan: three distinct axes) and their axis roles.
//
// Blender's convention: order "XYZ" applies the X rotation first, then Y, then
// Z, all about the fixed (parent) axes: R = Rz(z) Ry(y) Rx(x). Read
// right to left that is the same as intrinsic Z, then Y', then X''.
#include <string>

namespace marionette {

enum class EulerOrder { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

// The axes (0 = X, 1 = Y, 2 = Z) in the order they apply: R = R_k R_j R_i.
// odd: (i, j, k) is an odd permutation of (X, Y, Z) (XZY, YXZ, ZYX).
struct EulerAxes {
  int i, j, k;
  bool odd;
};

constexpr EulerAxes euler_axes(EulerOrder order) {
  switch (order) {
    case EulerOrder::XYZ: return {0, 1, 2, false};
    case EulerOrder::XZY: return {0, 2, 1, true};
    case EulerOrder::YXZ: return {1, 0, 2, true};
    case EulerOrder::YZX: return {1, 2, 0, false};
    case EulerOrder::ZXY: return {2, 0, 1, false};
    case EulerOrder::ZYX: return {2, 1, 0, true};
  }
  return {0, 1, 2, false};
}

// "XYZ", "XZY", ... (upper case, as mathutils spells them) -> EulerOrder;
// anything else throws invalid_input naming the six accepted.
EulerOrder euler_order(const std::string& name);

// EulerOrder -> "XYZ", ...
const char* euler_order_name(EulerOrder order);

}  // namespace marionette
