// The library side of the command line's guarantees (issue 12): GenerateOptions::max_frames in
// every generator and in sequences, defaults that adapt, strict numbers, and AtomicFileSet.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixture.h"
#include "imhap/io/atomic_file.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/params.h"
#include "imhap/motion/sequence.h"
#include "imhap/motion/stand_up.h"

namespace imhap {
namespace {

namespace fs = std::filesystem;

// --- the frame budget ---------------------------------------------------------------------------

TEST(FrameBudget, EveryMotionFailsWithKLimitOneFrameOverItsBudgetAndFitsAtIt) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  for (const MotionInfo& motion : Motions()) {
    auto free = GenerateMotion(motion.name, sk, {}, GenerateOptions{60.0});
    ASSERT_TRUE(free) << motion.name << ": " << free.error().message;
    const auto frames = std::int64_t(free->frames.size());
    GenerateOptions at;
    at.max_frames = frames;
    auto fits = GenerateMotion(motion.name, sk, {}, at);
    ASSERT_TRUE(fits) << motion.name << ": " << fits.error().message;
    EXPECT_EQ(std::int64_t(fits->frames.size()), frames);
    GenerateOptions under;
    under.max_frames = frames - 1;
    auto over = GenerateMotion(motion.name, sk, {}, under);
    ASSERT_FALSE(over) << motion.name;
    EXPECT_EQ(over.error().code, ErrorCode::kLimit) << motion.name;
    const std::string expected = std::string(motion.name) + ": " + std::to_string(frames) + " frames (";
    EXPECT_EQ(over.error().message.rfind(expected, 0), 0u) << over.error().message;
    EXPECT_NE(over.error().message.find("are over the budget of " + std::to_string(frames - 1) + " frames per clip; to fit, ask for"),
              std::string::npos)
        << over.error().message;
  }
}

TEST(FrameBudget, TheMessageSaysHowToGetUnder) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  GenerateOptions options{1000.0};
  options.max_frames = 100000;
  const std::vector<ParamSetting> settings = {{"steps", "200"}, {"cadence", "20"}};
  auto walk = GenerateMotion("walk", sk, settings, options);
  ASSERT_FALSE(walk);
  EXPECT_EQ(walk.error().code, ErrorCode::kLimit);
  EXPECT_EQ(walk.error().message,
            "walk: 602497 frames (602.496 s at 1000 fps) are over the budget of 100000 frames per clip; to fit, ask for "
            "fewer steps, a higher cadence, or an fps of at most about 165");
  // at that fps it fits
  options.fps = 165.0;
  auto slower = GenerateMotion("walk", sk, settings, options);
  ASSERT_TRUE(slower) << slower.error().message;
  EXPECT_LE(std::int64_t(slower->frames.size()), 100000);
  // 0 is no limit
  EXPECT_TRUE(CheckFrameBudget("x", 1 << 30, GenerateOptions{}, ""));
}

TEST(FrameBudget, ASequenceIsOneBudgetWithSharedBoundaryFrames) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  const std::vector<SequenceStep> steps = {{"stand-up", {}, "s[0]"}, {"walk", {}, "s[1]"}, {"sit-down", {}, "s[2]"}};
  auto whole = GenerateSequence(sk, steps, GenerateOptions{60.0});
  ASSERT_TRUE(whole) << whole.error().message;
  const auto frames = std::int64_t(whole->frames.size());
  EXPECT_EQ(frames, 121 + 161 + 121 - 2);
  for (bool keep_parts : {true, false}) {
    GenerateOptions at{60.0};
    at.max_frames = frames;
    SequenceBuilder builder(sk, at, Vec3::Zero(), 0.0, keep_parts);
    for (const SequenceStep& step : steps) ASSERT_TRUE(builder.Add(step)) << keep_parts;
    auto joined = builder.Join();
    ASSERT_TRUE(joined);
    EXPECT_EQ(std::int64_t(joined->frames.size()), frames);
    GenerateOptions under = at;
    under.max_frames = frames - 1;
    SequenceBuilder tight(sk, under, Vec3::Zero(), 0.0, keep_parts);
    ASSERT_TRUE(tight.Add(steps[0]));
    ASSERT_TRUE(tight.Add(steps[1]));
    auto last = tight.Add(steps[2]);
    ASSERT_FALSE(last);
    EXPECT_EQ(last.error().code, ErrorCode::kLimit);
    EXPECT_EQ(last.error().message,
              "s[2]: sit-down: 121 frames (2 s at 60 fps) are over the budget of 120 frames per clip; to fit, ask for a "
              "shorter duration, or an fps of at most about 59 (the sequence's budget is " +
                  std::to_string(frames - 1) + " frames, and the motions before this one take 281)");
  }
  GenerateOptions under{60.0};
  under.max_frames = frames - 1;
  auto over = GenerateSequence(sk, steps, under);
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, ErrorCode::kLimit);
}

// --- defaults that adapt ------------------------------------------------------------------------

TEST(AdaptingDefaults, PelvisAdvanceLeftAtItsDefaultFitsTheSeat) {
  const MotionInfo& up = *FindMotion("stand-up");
  std::string note;
  const std::vector<ParamSetting> shallow = {{"sitting_depth", "0.05"}};
  auto values = ResolveMotionParams(up, shallow, {}, &note);
  ASSERT_TRUE(values);
  EXPECT_DOUBLE_EQ((*values)[3], 0.04);
  EXPECT_EQ(note, "pelvis_advance is 0.04 m, not its default 0.05 m, which would slide the pelvis off the seat with "
                  "sitting_depth 0.05 m");
  // a given value is kept (and the generator then names it)
  const std::vector<ParamSetting> given = {{"sitting_depth", "0.05"}, {"pelvis_advance", "0.05"}};
  values = ResolveMotionParams(up, given, {}, &note);
  ASSERT_TRUE(values);
  EXPECT_DOUBLE_EQ((*values)[3], 0.05);
  EXPECT_TRUE(note.empty());
  // unless the caller says it was a default (a sequence's carried value)
  const std::vector<std::string> carried = {"pelvis_advance"};
  values = ResolveMotionParams(up, given, carried, &note);
  ASSERT_TRUE(values);
  EXPECT_DOUBLE_EQ((*values)[3], 0.04);
  // the defaults are the paper's, untouched
  values = ResolveMotionParams(up, {}, {}, &note);
  ASSERT_TRUE(values);
  EXPECT_EQ(*values, StandUpParams{}.ToValues());
  EXPECT_TRUE(note.empty());

  const Skeleton sk = test::PresetSkeleton("adult-male");
  auto clip = GenerateMotion("stand-up", sk, shallow, GenerateOptions{});
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->motions[0].notes.front().rfind("pelvis_advance is 0.04 m", 0), 0u);
  EXPECT_EQ(clip->motions[0].parameters[3].value, 0.04);
  auto refused = GenerateMotion("stand-up", sk, given, GenerateOptions{});
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kInfeasible);
}

TEST(AdaptingDefaults, ACarriedDefaultAdaptsInASequence) {
  const Skeleton sk = test::PresetSkeleton("adult-male");
  // the stand-up's default pelvis_advance (0.05) is carried to the sit-down on a shallower seat
  const std::vector<SequenceStep> steps = {{"stand-up", {}, "s[0]"}, {"sit-down", {{"sitting_depth", "0.05"}}, "s[1]"}};
  auto clip = GenerateSequence(sk, steps, GenerateOptions{});
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->motions[1].parameters[3].value, 0.04);
  // one the sequence gave stays given
  const std::vector<SequenceStep> given = {{"stand-up", {{"pelvis_advance", "0.05"}}, "s[0]"},
                                           {"sit-down", {{"sitting_depth", "0.05"}}, "s[1]"}};
  auto refused = GenerateSequence(sk, given, GenerateOptions{});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("s[1]: sit-down: pelvis_advance = 0.05 m would slide the pelvis off the seat"),
            std::string::npos)
      << refused.error().message;
}

// --- strict numbers -----------------------------------------------------------------------------

TEST(StrictNumbers, OnlyWholeDecimalTextIsANumber) {
  for (const char* good : {"0.45", "-90", "1e-3", ".5", "5.", "1E2", "0"}) EXPECT_TRUE(ParseDecimal(good)) << good;
  EXPECT_EQ(*ParseDecimal("1000.0001"), 1000.0001);
  for (const char* bad : {"", " 1", "1 ", "+1", "0x10", "0x1p-1", "inf", "-inf", "nan", "1e999", "1,5", "1.2.3", "e3", "1e",
                          "٣"}) {
    EXPECT_FALSE(ParseDecimal(bad)) << "'" << bad << "'";
  }
  EXPECT_EQ(*ParseWholeNumber("-42"), -42);
  EXPECT_EQ(*ParseWholeNumber("9223372036854775807"), 9223372036854775807);
  for (const char* bad : {"", "+1", " 1", "0x10", "1.0", "1e3", "9223372036854775808", "2^64"}) {
    EXPECT_FALSE(ParseWholeNumber(bad)) << "'" << bad << "'";
  }
  const ParamSpec fps{"x", ParamKind::kNumber, "m", 0.5, 0.0, 1.0, "x"};
  auto out = ParseParamValue("m", fps, "1.0000001");
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().message, "m: x = 1.0000001 m is outside [0, 1] m");
  GenerateOptions options{1000.0001};
  EXPECT_EQ(CheckFps(options).error().message, "fps = 1000.0001 is outside [1, 1000]");
}

// --- AtomicFileSet ------------------------------------------------------------------------------

class AtomicFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("imhap_atomic_set_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string P(const std::string& name) const { return (folder_ / name).string(); }
  std::string Read(const std::string& name) const {
    std::ifstream in(folder_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  int Entries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(folder_)) {
      (void)e;
      ++n;
    }
    return n;
  }
  fs::path folder_;
};

TEST_F(AtomicFiles, NothingIsReplacedUntilTheCommitAndNothingOnAFailure) {
  ASSERT_TRUE(WriteFileAtomically(P("a"), "old a"));
  ASSERT_TRUE(WriteFileAtomically(P("b"), "old b"));
  {
    AtomicFileSet set;
    ASSERT_TRUE(set.Stage(P("a"), "new a"));
    ASSERT_TRUE(set.Stage(P("b"), "new b"));
    EXPECT_EQ(Read("a"), "old a");
    EXPECT_EQ(Entries(), 4);  // two temporaries beside them
    // destroyed without a commit: the temporaries go
  }
  EXPECT_EQ(Entries(), 2);
  EXPECT_EQ(Read("a"), "old a");
  {
    AtomicFileSet set;
    ASSERT_TRUE(set.Stage(P("a"), "new a"));
    Status failed = set.Stage(P("missing/b"), "new b");
    ASSERT_FALSE(failed);
    EXPECT_EQ(failed.error().message, P("missing/b") + ": the folder " + P("missing") + " does not exist");
    EXPECT_EQ(Entries(), 2);  // the first temporary went at once
  }
  EXPECT_EQ(Read("a"), "old a");
  AtomicFileSet set;
  ASSERT_TRUE(set.Stage(P("a"), "new a"));
  ASSERT_TRUE(set.Stage(P("c"), "new c"));
  ASSERT_TRUE(set.Commit());
  EXPECT_EQ(Read("a"), "new a");
  EXPECT_EQ(Read("c"), "new c");
  EXPECT_EQ(Read("b"), "old b");
  EXPECT_EQ(Entries(), 3);
}

TEST_F(AtomicFiles, ARenameThatFailsPutsBackTheFilesReplacedBeforeIt) {
  ASSERT_TRUE(WriteFileAtomically(P("a"), "old a"));
  AtomicFileSet set;
  ASSERT_TRUE(set.Stage(P("a"), "new a"));
  ASSERT_TRUE(set.Stage(P("b"), "new b"));
  // b becomes a folder with something in it after staging: its rename fails
  fs::create_directories(folder_ / "b" / "inside");
  Status committed = set.Commit();
  ASSERT_FALSE(committed);
  EXPECT_EQ(Read("a"), "old a");
  EXPECT_TRUE(fs::is_directory(folder_ / "b"));
  EXPECT_EQ(Entries(), 2);  // a and the folder b: no temporaries, no backups
}

TEST_F(AtomicFiles, LinksAreWrittenThroughAndModesKept) {
  ASSERT_TRUE(WriteFileAtomically(P("target"), "old"));
  ::chmod(P("target").c_str(), 0600);
  fs::create_symlink("target", folder_ / "link");
  fs::create_symlink("link", folder_ / "link2");
  ASSERT_TRUE(WriteFileAtomically(P("link2"), "new"));
  EXPECT_TRUE(fs::is_symlink(folder_ / "link2"));
  EXPECT_TRUE(fs::is_symlink(folder_ / "link"));
  EXPECT_EQ(Read("target"), "new");
  EXPECT_EQ(fs::status(folder_ / "target").permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  fs::create_symlink("sub/made", folder_ / "dangling");
  fs::create_directories(folder_ / "sub");
  ASSERT_TRUE(WriteFileAtomically(P("dangling"), "made"));
  EXPECT_EQ(Read("sub/made"), "made");
  EXPECT_TRUE(fs::is_symlink(folder_ / "dangling"));
  fs::create_symlink("loop2", folder_ / "loop1");
  fs::create_symlink("loop1", folder_ / "loop2");
  Status loop = WriteFileAtomically(P("loop1"), "x");
  ASSERT_FALSE(loop);
  EXPECT_NE(loop.error().message.find("too many levels of symbolic links"), std::string::npos) << loop.error().message;
  auto resolved = ResolveWriteTarget(P("link2"));
  ASSERT_TRUE(resolved);
  EXPECT_EQ(fs::path(*resolved).filename(), "target");
}

}  // namespace
}  // namespace imhap
