#include "imhap/io/sequence_json.h"

#include <gtest/gtest.h>

namespace imhap {
namespace {

TEST(SequenceJson, ReadsTheDocumentedShape) {
  auto file = SequenceFromJson(R"({"body": "child", "fps": 30, "sequence": [
      {"motion": "stand-up", "chair_height": 0.35, "easing": "ease-in-out"},
      {"motion": "squat", "hip_height": 0.3}, {"motion": "rise"}]})",
                               "s.json", "/data");
  ASSERT_TRUE(file) << file.error().message;
  EXPECT_EQ(file->body, "child");
  EXPECT_EQ(*file->fps, 30.0);
  ASSERT_EQ(file->steps.size(), 3u);
  EXPECT_EQ(file->steps[0].motion, "stand-up");
  EXPECT_EQ(file->steps[0].settings[0].name, "chair_height");
  EXPECT_EQ(file->steps[0].settings[0].value, "0.35");
  EXPECT_EQ(file->steps[0].settings[1].value, "ease-in-out");
  EXPECT_EQ(file->steps[2].where, "s.json: sequence[2]");
  EXPECT_TRUE(file->steps[2].settings.empty());
}

TEST(SequenceJson, BodiesAreNamesPathsOrObjects) {
  auto file = SequenceFromJson(R"({"body": "bodies/me.json", "sequence": [{"motion": "squat"}]})", "s.json", "/data");
  ASSERT_TRUE(file);
  EXPECT_EQ(file->body, "/data/bodies/me.json");
  file = SequenceFromJson(R"({"body": {"preset": "adult-female", "segments": {"pelvis": {"mass": 12}}},
                              "sequence": [{"motion": "squat"}]})",
                          "s.json", ".");
  ASSERT_TRUE(file) << file.error().message;
  ASSERT_TRUE(file->inline_body);
  EXPECT_EQ(file->inline_body->segments[Index(Joint::kSacroiliac)].mass, 12.0);
}

TEST(SequenceJson, ErrorsGiveTheLineOrTheField) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"{\"sequence\": [\n  {\"motion\": \"squat\",}\n]}", "s.json: line 2, column 22: parse error: syntax error"},
      {"{\"sequence\": []}", "s.json: sequence: expected a non-empty array of motions"},
      {"{\"sequence\": [{\"hip_height\": 0.4}]}", "s.json: sequence[0].motion: missing, or not a motion name"},
      {"{\"sequence\": [{\"motion\": \"squat\", \"hip_height\": [1]}]}",
       "s.json: sequence[0].hip_height: expected a number, a name or true/false"},
      {"{\"sequnce\": []}", "s.json: sequnce: unknown key (keys: body, fps, sequence, insert_transitions, description)"},
      {"{\"body\": 3, \"sequence\": [{\"motion\": \"squat\"}]}",
       "s.json: body: expected a preset name, a body file's path or a body object"},
  };
  for (const Case& c : cases) {
    auto file = SequenceFromJson(c.text, "s.json", ".");
    ASSERT_FALSE(file) << c.text;
    EXPECT_EQ(file.error().message.rfind(c.message, 0), 0u) << file.error().message;
  }
}

}  // namespace
}  // namespace imhap
