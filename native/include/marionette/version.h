#pragma once
// The library's version string, "major.minor.patch".
namespace marionette {
const char* version();
}
