#include "marionette/math/rotation_checks.h"

#include <cstdio>

namespace marionette {

void require_batch_shape(const char* what, std::ptrdiff_t got_rows, std::ptrdiff_t got_cols,
                         std::ptrdiff_t rows, std::ptrdiff_t cols) {
  require((rows < 0 || got_rows == rows) && got_cols == cols,
          std::string(what) + ": expected " + (rows < 0 ? std::string("#N") : std::to_string(rows)) +
              " by " + std::to_string(cols) + ", got " + std::to_string(got_rows) + " by " +
              std::to_string(got_cols));
}

std::ptrdiff_t broadcast_rows(const char* what, std::ptrdiff_t a, std::ptrdiff_t b) {
  if (a == b || b == 1) return a;
  if (a == 1) return b;
  throw invalid_input(std::string(what) + ": batches of " + std::to_string(a) + " and " +
                      std::to_string(b) + " items do not combine (sizes must match, or one be 1)");
}

std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

void reject_item(const char* what, std::ptrdiff_t n, const std::string& why) {
  throw invalid_input(std::string(what) + "[" + std::to_string(n) + "] " + why);
}

}  // namespace marionette
