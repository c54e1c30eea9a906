#include "marionette/math/euler_order.h"

#include "marionette/error.h"

namespace marionette {

namespace {
constexpr EulerOrder all_orders[] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                                     EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};
}

const char* euler_order_name(EulerOrder order) {
  static const char* const names[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  return names[static_cast<int>(order)];
}

EulerOrder euler_order(const std::string& name) {
  for (EulerOrder order : all_orders)
    if (name == euler_order_name(order)) return order;
  throw invalid_input("unknown Euler order '" + name +
                      "': expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");
}

}  // namespace marionette
