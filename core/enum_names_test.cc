#include "core/enum_names.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace swarmfuse {
namespace {

enum class Color { kRed, kGreen };
constexpr EnumName<Color> kColors[] = {
    {Color::kRed, "red"}, {Color::kGreen, "green"}, {Color::kRed, "r"}};

TEST(EnumNamesTest, NamesParseCaseInsensitivelyWithAliases) {
  EXPECT_EQ(EnumToName(kColors, Color::kRed), "red") << "the first row is the name";
  EXPECT_EQ(EnumFromName(kColors, "GREEN"), Color::kGreen);
  EXPECT_EQ(EnumFromName(kColors, "R"), Color::kRed);
  EXPECT_FALSE(EnumFromName(kColors, "blue"));
  EXPECT_FALSE(EnumFromName(kColors, ""));
  EXPECT_EQ(ParseEnum(kColors, "Red", "color"), Color::kRed);
}

TEST(EnumNamesTest, AnUnknownNameListsTheKnownOnes) {
  try {
    ParseEnum(kColors, "blue", "color");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown color \"blue\" (expected one of: red, green, r)");
  }
}

}  // namespace
}  // namespace swarmfuse
