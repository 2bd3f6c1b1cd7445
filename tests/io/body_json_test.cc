#include "imhap/io/body_json.h"

#include <gtest/gtest.h>

namespace imhap {
namespace {

TEST(BodyJson, PresetStatureMassAndSegmentOverrides) {
  auto body = BodyFromJson(R"({"preset": "adult-female", "name": "heavy pelvis", "stature": 1.7, "mass": 70,
                               "segments": {"pelvis": {"mass": 20}, "thigh": {"length": 0.45}}})",
                           "b.json");
  ASSERT_TRUE(body) << body.error().message;
  EXPECT_EQ(body->name, "heavy pelvis");
  EXPECT_TRUE(body->description.empty());
  EXPECT_EQ(body->segments[Index(Joint::kSacroiliac)].mass, 20.0);
  EXPECT_EQ(body->segments[Index(Joint::kLHip)].length, 0.45);
  EXPECT_EQ(body->segments[Index(Joint::kRHip)].length, 0.45);
  auto sk = BuildSkeleton(*body);
  ASSERT_TRUE(sk);
  EXPECT_GT(sk->total_mass, 70.0);  // the pelvis override adds to the preset's 70 kg
}

TEST(BodyJson, KeepsTheDescription) {
  auto body = BodyFromJson(R"({"description": "for the chair study"})", "b.json");
  ASSERT_TRUE(body);
  EXPECT_EQ(body->description, "for the chair study");
  EXPECT_EQ(BuildSkeleton(*body)->description, "for the chair study");
}

TEST(BodyJson, ErrorsNameTheFileAndTheField) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"{\"preset\": \"adult-male\",", "b.json: line 1, column 25: parse error"},
      {"{\"statur\": 1.8}", "b.json: statur: unknown key (keys: preset, name, description, stature, mass, segments)"},
      {"{\"stature\": \"tall\"}", "b.json: stature: expected a number, found string"},
      {"{\"preset\": \"giant\"}", "b.json: unknown body preset 'giant'"},
      {"{\"segments\": {\"pelvis\": {\"mass\": -3}}}", "b.json: body.pelvis.mass = -3 kg is outside [0, 400] kg"},
      {"{\"segments\": {\"wing\": {\"mass\": 1}}}", "b.json: body.wing.mass: unknown segment 'wing'"},
      {"[1, 2]", "b.json: (top level): expected an object"},
      {"666666666e6677", "b.json: [json.exception.out_of_range.406] number overflow"},
  };
  for (const Case& c : cases) {
    auto body = BodyFromJson(c.text, "b.json");
    ASSERT_FALSE(body) << c.text;
    EXPECT_EQ(body.error().message.rfind(c.message, 0), 0u) << body.error().message;
  }
}

TEST(BodyJson, MissingFileNamesThePath) {
  auto body = LoadBodyFile("/nonexistent/body.json");
  ASSERT_FALSE(body);
  EXPECT_EQ(body.error().message, "/nonexistent/body.json: cannot be read (No such file or directory)");
}

}  // namespace
}  // namespace imhap
