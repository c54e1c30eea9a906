#pragma once
// The one exception type the library throws for bad input. The Python module
// registers it as marionette.native.InvalidInput, a subclass of ValueError.
#include <stdexcept>
#include <string>

namespace marionette {

struct invalid_input : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Throw invalid_input with `message` unless `condition` holds.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw invalid_input(message);
}

}  // namespace marionette
