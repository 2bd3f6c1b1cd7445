// imhap check's dynamic balance and imhap render --norms, through the real binary.
#include <gtest/gtest.h>

#include "cli/cli_fixture.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

using Result = imhap::test::CliResult;
using imhap::test::Slurp;

class ZmpCli : public imhap::test::CliFolder {
 protected:
  ZmpCli() : CliFolder("imhap_zmp_cli_") {}
};

const std::string kNorms = std::string(IMHAP_SOURCE_DIR) + "/data/norms/winter_walk.json";

TEST_F(ZmpCli, CheckReportsTheZeroMomentPointOfEveryMotion) {
  ASSERT_EQ(Run("generate walk --set steps=4 --fps 30 -o w.json").code, 0);
  Result r = Run("check w.json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;  // the paper's walk is not marked dynamic: reported only
  const auto j = nlohmann::json::parse(r.out);
  const auto& z = j.at("zmp_outside_support_mm");
  EXPECT_EQ(z.at("limit"), 20.0);
  EXPECT_EQ(z.at("dynamic_frames"), 0);
  ASSERT_EQ(z.at("motions").size(), 1u);
  const auto& walk = z.at("motions")[0];
  EXPECT_EQ(walk.at("motion"), "walk");
  EXPECT_EQ(walk.at("dynamic"), false);
  EXPECT_GT(walk.at("max").get<double>(), 20.0);  // its keyframe pops
  EXPECT_GT(walk.at("frames_over_limit").get<int>(), 0);
  EXPECT_EQ(walk.at("first_frame"), 0);
  // the clip file carries the ZMP of every frame and the motion's flag
  const std::string text = Slurp(folder_ / "w.json");
  EXPECT_NE(text.find("\"dynamic\": false"), std::string::npos);
  EXPECT_NE(text.find(",\"zmp\":["), std::string::npos);
  // marked dynamic, the same clip fails with exit 1 and says where
  std::string edited = text;
  edited.replace(edited.find("\"dynamic\": false"), 16, "\"dynamic\": true");
  std::ofstream(folder_ / "d.json") << edited;
  r = Run("check d.json");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("walk: zero-moment point "), std::string::npos) << r.out;
  EXPECT_EQ(Run("check d.json --max-zmp-outside-mm 100000").code, 0);
  r = Run("check d.json --max-zmp-outside-mm -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("threshold zmp_outside_mm = -1 must be a non-negative number"), std::string::npos) << r.err;
}

TEST_F(ZmpCli, RenderDrawsNormativeBands) {
  ASSERT_EQ(Run("generate walk --set steps=6 -o w.json").code, 0);
  Result r = Run("render w.json --view curves --norms '" + kNorms + "' -o n.png -o n.svg --width 800 --height 600");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "wrote n.png: curves view of " + std::to_string(nlohmann::json::parse(Slurp(folder_ / "w.json")).at("frame_count").get<int>()) +
                       " frames\nwrote n.svg: curves view of " +
                       std::to_string(nlohmann::json::parse(Slurp(folder_ / "w.json")).at("frame_count").get<int>()) + " frames\n");
  EXPECT_GT(fs::file_size(folder_ / "n.png"), 10000u);
  r = Run("render w.json --view side --norms '" + kNorms + "' -o s.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "imhap: error: --norms needs --view curves (the view is side)\n");
  EXPECT_FALSE(fs::exists(folder_ / "s.png"));
  std::ofstream(folder_ / "bad.json") << R"({"format": "imhap-norms", "citation": "X", "percent": [0, 100],
    "curves": [{"quantity": "knee_flexion", "mean": [1], "sd": [1, 1]}]})";
  r = Run("render w.json --view curves --norms bad.json -o b.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "imhap: error: bad.json: curves[0].mean: 1 values for 2 percent points\n");
  r = Run("render w.json --view curves --norms missing.json -o b.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.json"), std::string::npos);
}

}  // namespace
