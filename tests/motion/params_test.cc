#include "imhap/motion/params.h"

#include <gtest/gtest.h>

namespace imhap {
namespace {

constexpr std::string_view kChoices[] = {"linear", "ease-in-out"};
constexpr ParamSpec kSpecs[] = {
    {"chair_height", ParamKind::kNumber, "m", 0.45, 0.2, 1.0, "seat height"},
    {"steps", ParamKind::kInteger, "", 4, 1, 100, "steps"},
    {"mirror", ParamKind::kBoolean, "", 0, 0, 1, "mirror"},
    {"easing", ParamKind::kChoice, "", 0, 0, 1, "timing", kChoices},
};

TEST(Params, DefaultsThenSettingsInOrder) {
  const std::vector<ParamSetting> settings = {{"chair_height", "0.5"}, {"steps", "7"}, {"mirror", "true"},
                                              {"easing", "ease-in-out"}, {"chair_height", "0.6"}};
  auto values = ResolveParams("test", kSpecs, settings);
  ASSERT_TRUE(values);
  EXPECT_EQ(*values, (std::vector<double>{0.6, 7, 1, 1}));
  values = ResolveParams("test", kSpecs, {});
  ASSERT_TRUE(values);
  EXPECT_EQ(*values, (std::vector<double>{0.45, 4, 0, 0}));
}

TEST(Params, EveryInvalidInputNamesTheFieldAndTheRange) {
  struct Case {
    const char* name;
    const char* value;
    const char* message;
  };
  const Case cases[] = {
      {"chair_height", "1.5", "test: chair_height = 1.5 m is outside [0.2, 1] m"},
      {"chair_height", "-0.1", "test: chair_height = -0.1 m is outside [0.2, 1] m"},
      {"chair_height", "abc", "test: chair_height = 'abc' is not a number (allowed: [0.2, 1] m)"},
      {"chair_height", "0.5m", "test: chair_height = '0.5m' is not a number (allowed: [0.2, 1] m)"},
      {"chair_height", "", "test: chair_height = '' is not a number (allowed: [0.2, 1] m)"},
      {"chair_height", "nan", "test: chair_height = 'nan' is not a number (allowed: [0.2, 1] m)"},
      {"steps", "2.5", "test: steps = '2.5' is not a whole number (allowed: [1, 100])"},
      {"steps", "0", "test: steps = 0 is outside [1, 100]"},
      {"mirror", "maybe", "test: mirror = 'maybe' is not true or false"},
      {"easing", "bounce", "test: easing = 'bounce' is not one of linear, ease-in-out"},
      {"height", "1", "test has no parameter 'height' (parameters: chair_height, steps, mirror, easing)"},
  };
  for (const Case& c : cases) {
    const std::vector<ParamSetting> settings = {{c.name, c.value}};
    auto values = ResolveParams("test", kSpecs, settings);
    ASSERT_FALSE(values) << c.name << "=" << c.value;
    EXPECT_EQ(values.error().message, c.message);
  }
}

TEST(Params, SettingsAreNameEqualsValue) {
  auto s = ParseSetting("chair_height=0.45");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->name, "chair_height");
  EXPECT_EQ(s->value, "0.45");
  for (const char* bad : {"chair_height", "=0.4", ""}) {
    auto e = ParseSetting(bad);
    ASSERT_FALSE(e) << bad;
    EXPECT_EQ(e.error().message, "--set '" + std::string(bad) + "' is malformed: expected name=value");
  }
}

TEST(Params, RangesAndValuesAreDescribedForPeople) {
  EXPECT_EQ(DescribeRange(kSpecs[0]), "[0.2, 1] m");
  EXPECT_EQ(DescribeRange(kSpecs[2]), "true or false");
  EXPECT_EQ(FormatParamValue(kSpecs[3], 1), "ease-in-out");
  EXPECT_EQ(FormatParamValue(kSpecs[0], 0.45), "0.45");
}

}  // namespace
}  // namespace imhap
