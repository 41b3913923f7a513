#include "fbd/core/enum_names.h"

#include <gtest/gtest.h>

namespace fbd {
namespace {

enum class Shade { kLight, kDark };
constexpr EnumNames<Shade, 2> kShadeNames{{{Shade::kLight, "light"}, {Shade::kDark, "dark"}}};

TEST(EnumNames, BothDirectionsFromOneTable) {
  EXPECT_EQ(enum_name(kShadeNames, Shade::kDark), "dark");
  EXPECT_EQ(parse_enum(kShadeNames, "light", "shade", "shade"), Shade::kLight);
}

TEST(EnumNames, UnknownNameListsTheValidOnes) {
  try {
    parse_enum(kShadeNames, "grey", "shade", "shade");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("grey"), std::string::npos) << what;
    EXPECT_NE(what.find("light, dark"), std::string::npos) << what;
    EXPECT_EQ(e.exit_code(), 2);
  }
}

}  // namespace
}  // namespace fbd
