#include "marionette/version.h"

namespace marionette {
const char* version() { return MARIONETTE_VERSION; }
}  // namespace marionette
