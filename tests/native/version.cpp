#include "marionette/version.h"

#include <gtest/gtest.h>

#include <regex>

TEST(version, is_semantic) {
  EXPECT_TRUE(std::regex_match(marionette::version(), std::regex(R"(\d+\.\d+\.\d+)")));
}
