// The command line against what a new user and a hostile one hit first (issue 12): frame and
// clip budgets, all-or-nothing writes, signals, symlinks, strict numbers, notes, adapting
// defaults. Run through the real imhap binary.
#include <gtest/gtest.h>

#include "cli/cli_fixture.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

using Result = imhap::test::CliResult;
using imhap::test::Slurp;

// FNV-1a, to pin a file's bytes
std::uint64_t Fnv(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

class CliHardening : public imhap::test::CliFolder {
 protected:
  CliHardening() : CliFolder("imhap_cli_hard_") {}
  void Write(const std::string& name, const std::string& text) { std::ofstream(folder_ / name, std::ios::binary) << text; }
  std::string Read(const std::string& name) { return Slurp(folder_ / name); }
  bool Exists(const std::string& name) const { return fs::exists(fs::symlink_status(folder_ / name)); }
  // temporaries the writes left (".<name>.XXXXXX")
  int Temporaries() const {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(folder_)) {
      if (e.path().filename().string().rfind('.', 0) == 0) ++n;
    }
    return n;
  }
};

// --- item 11: the frame budget and the clip budget ----------------------------------------------

TEST_F(CliHardening, AWalkOverTheFrameBudgetFailsFastNamingTheBudgetAndTheWayOut) {
  // (before: 1.6-4.0 GB and 16-35 s, then a 361 MB file)
  Result r = Run("generate walk --set steps=200 cadence=20 --fps 1000 -o w.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("walk: 602497 frames (602.496 s at 1000 fps) are over the budget of 40000 frames per clip; "
                       "to fit, ask for fewer steps, a higher cadence, or an fps of at most about 66"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("raise the budget with --max-frames N"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists("w.json"));
  // the whole documented range fits at 60 fps; --max-frames lowers or raises the budget
  r = Run("generate walk --set steps=10 --max-frames 358 -o w.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("walk: 359 frames (5.96667 s at 60 fps) are over the budget of 358 frames per clip"), std::string::npos) << r.err;
  r = Run("generate walk --set steps=10 --max-frames 359 -o w.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("walk, 359 frames"), std::string::npos) << r.out;
  for (const char* bad : {"0", "-5", "1000001"}) {
    r = Run(std::string("generate squat --max-frames ") + bad + " -o s.bvh");
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("--max-frames"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(Exists("s.bvh"));
}

TEST_F(CliHardening, ASequenceIsHeldToOneBudgetForTheWholeClip) {
  // (before: three 200-step walks at 1000 fps took 5.5 GB)
  Write("long.json", R"({"fps": 1000, "sequence": [
    {"motion": "walk", "steps": 200, "cadence": 20},
    {"motion": "walk", "steps": 200, "cadence": 20},
    {"motion": "walk", "steps": 200, "cadence": 20}]})");
  Result r = Run("generate --sequence long.json -o long.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("walk: 602497 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("budget of 40000 frames"), std::string::npos) << r.err;
  // two stand-ups of 121 frames share a boundary frame: 241 frames in all
  Write("two.json", R"({"sequence": [
    {"motion": "stand-up"}, {"motion": "sit-down"}]})");
  r = Run("generate --sequence two.json --max-frames 240 -o two.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("sit-down: 121 frames (2 s at 60 fps) are over the budget of 120 frames per clip"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the sequence's budget is 240 frames, and the motions before this one take 121"), std::string::npos)
      << r.err;
  r = Run("generate --sequence two.json --max-frames 241 -o two.bvh");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 motions, 241 frames"), std::string::npos) << r.out;
}

TEST_F(CliHardening, CheckReadsOnlyClipsWithinTheClipBudgetAndOnlyRegularFiles) {
  // (before: a 1.3 GB clip took 7.6 GB) a sparse file of 97 MiB: refused before it is read
  {
    std::ofstream(folder_ / "huge.json") << "{";
  }
  fs::resize_file(folder_ / "huge.json", 97u << 20);
  Result r = Run("check huge.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("huge.json: 101711872 bytes is over the budget of 100663296 bytes (96 MiB) for a JSON clip"),
            std::string::npos)
      << r.err;
  r = Run("render huge.json -o x.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("over the budget of 100663296 bytes"), std::string::npos) << r.err;
  // a FIFO would block a reader for ever
  ASSERT_EQ(::mkfifo((folder_ / "pipe.json").c_str(), 0600), 0);
  r = Run("check pipe.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("pipe.json: is not a regular file"), std::string::npos) << r.err;
}

// --- item 13: all-or-nothing writes, signals, symlinks ------------------------------------------

TEST_F(CliHardening, AFailingOutputKeepsEveryOldFile) {
  Write("a.bvh", "old a");
  Write("b.json", "old b");
  fs::create_directories(folder_ / "dir.json");
  // (before: a.bvh was replaced, then deleted when the second -o failed)
  for (const char* second : {"missing/b.json", "dir.json"}) {
    Result r = Run(std::string("generate walk -o a.bvh -o b.json -o ") + second);
    EXPECT_EQ(r.code, 2) << second;
    EXPECT_TRUE(Read("a.bvh") == "old a") << second;
    EXPECT_TRUE(Read("b.json") == "old b") << second;
    EXPECT_EQ(Temporaries(), 0) << second;
  }
  Write("scene.json", Slurp(IMHAP_SOURCE_DIR "/examples/scenes/office.json"));
  Result r = Run("plan scene.json -o a.bvh --plan-out b.json --scene-out missing/s.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Read("a.bvh") == "old a");
  EXPECT_TRUE(Read("b.json") == "old b");
  // the same output twice is refused, not written twice
  r = Run("generate walk -o a.bvh -o ./a.bvh");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("./a.bvh: is given twice"), std::string::npos) << r.err;
  EXPECT_TRUE(Read("a.bvh") == "old a");
  // and all of them when all work
  r = Run("generate walk -o a.bvh -o b.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Read("a.bvh").substr(0, 9), "HIERARCHY");
  EXPECT_EQ(Read("b.json").substr(0, 1), "{");
  EXPECT_EQ(Temporaries(), 0);
}

TEST_F(CliHardening, ASymlinkedOutputIsWrittenThrough) {
  fs::create_directories(folder_ / "real");
  Write("real/target.bvh", "old");
  fs::create_symlink("real/target.bvh", folder_ / "link.bvh");
  fs::create_symlink("real/new.json", folder_ / "dangling.json");
  Result r = Run("generate walk -o link.bvh -o dangling.json");
  ASSERT_EQ(r.code, 0) << r.err;
  // (before: the link was replaced by a plain file)
  EXPECT_TRUE(fs::is_symlink(folder_ / "link.bvh"));
  EXPECT_EQ(fs::read_symlink(folder_ / "link.bvh"), "real/target.bvh");
  EXPECT_EQ(Read("real/target.bvh").substr(0, 9), "HIERARCHY");
  EXPECT_TRUE(fs::is_symlink(folder_ / "dangling.json"));
  EXPECT_EQ(Read("real/new.json").substr(0, 1), "{");
  EXPECT_EQ(Temporaries(), 0);
}

TEST_F(CliHardening, SigtermAndSigintDuringAWriteLeaveNoTemporaryFile) {
  for (int signal : {SIGTERM, SIGINT}) {
    // a write of many large outputs (a long walk in every format), stopped once the first
    // temporary is on disk
    std::vector<std::string> args = {IMHAP_CLI, "generate", "walk", "--set", "steps=200", "cadence=20"};
    for (const char* ext : {"bvh", "dae", "json", "fbx", "x3d", "glb"}) {
      args.push_back("-o");
      args.push_back((folder_ / ("big." + std::string(ext))).string());
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    // (the signals at their defaults in the child, even where the test runs with SIGINT ignored,
    // as a background job does)
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    posix_spawnattr_setsigdefault(&attributes, &defaults);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attributes, &none);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, IMHAP_CLI, &actions, &attributes, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
    bool seen = false;
    for (int i = 0; i < 6000 && !seen; ++i) {  // at most 60 s
      seen = Temporaries() > 0;
      if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(seen) << "no temporary file appeared";
    ::kill(pid, signal);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // it ends as the signal ends a process, and takes its temporaries with it
    EXPECT_TRUE(WIFSIGNALED(status)) << signal;
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), signal);
    }
    EXPECT_EQ(Temporaries(), 0) << "signal " << signal;
    for (const char* ext : {"dae", "json", "fbx", "x3d", "glb", "bvh"}) EXPECT_FALSE(Exists("big." + std::string(ext)));
  }
}

// --- item 14: strict numbers --------------------------------------------------------------------

TEST_F(CliHardening, NumbersAreDecimalAndWholeAndMessagesShowThemAsGiven) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      // (before: 2^64 and 0x10 were taken as seeds)
      {"plan --random 2^64 -o r.bvh", "--random: '2^64' is not a whole number in decimal digits"},
      {"plan --random 0x10 -o r.bvh", "--random: '0x10' is not a whole number in decimal digits"},
      {"plan --random 18446744073709551616 -o r.bvh", "'18446744073709551616' is not a whole number"},
      {"plan --random -1 -o r.bvh", "'-1' is not a whole number"},
      {"plan --random ' 7' -o r.bvh", "' 7' is not a whole number"},
      // (before: hex floats and leading spaces were taken)
      {"generate stand-up --set chair_height=0x1p-1 -o x.bvh", "stand-up: chair_height = '0x1p-1' is not a number"},
      {"generate stand-up --set 'chair_height= 0.5' -o x.bvh", "stand-up: chair_height = ' 0.5' is not a number"},
      {"generate stand-up --set chair_height=+0.5 -o x.bvh", "chair_height = '+0.5' is not a number"},
      {"generate stand-up --set chair_height=inf -o x.bvh", "chair_height = 'inf' is not a number"},
      {"generate walk --set steps=0x10 -o x.bvh", "walk: steps = '0x10' is not a number"},
      {"generate squat --set body.pelvis.mass=0x14 -o x.bvh", "body.pelvis.mass = '0x14' is not a number"},
      {"generate stand-up --set chair_height=1.2000001 -o x.bvh", "chair_height = 1.2000001 m is outside [0.15, 1.2] m"},
      // (before: "fps = 1000 is outside [1, 1000]")
      {"generate squat --fps 1000.0001 -o x.bvh", "fps = 1000.0001 is outside [1, 1000]"},
      {"generate squat --fps 0x10 -o x.bvh", "--fps: '0x10' is not a decimal number"},
      {"generate squat --fps ' 30' -o x.bvh", "--fps: ' 30' is not a decimal number"},
      {"generate squat --fps nan -o x.bvh", "--fps: 'nan' is not a decimal number"},
      {"generate squat --stature 1.7m -o x.bvh", "--stature: '1.7m' is not a decimal number"},
      {"check x.json --max-skate-mm 0x1", "--max-skate-mm: '0x1' is not a decimal number"},
      {"render x.json --width 0x100 -o x.png", "--width: '0x100' is not a whole number"},
      {"render x.json --frames 1,0x2 -o x.png", "--frames 1,0x2: expected frame numbers"},
      {"generate walk --character x.bvh --character-units 0x1 -o x.bvh", "--character-units 0x1: expected"},
  };
  for (const Case& c : cases) {
    Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(Exists("x.bvh"));
  EXPECT_FALSE(Exists("r.bvh"));
  // decimal forms people write still work
  EXPECT_EQ(Run("generate squat --fps 1e2 --set hip_height=.45 -o a.bvh").code, 0);
  Result r = Run("generate squat --fps 30.0 --set hip_height=4.5e-1 -o b.json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("at 30 fps"), std::string::npos) << r.out;
}

// --- item 21 and 22: notes a user can read, defaults that adapt -----------------------------------

TEST_F(CliHardening, NotesReadAsPlainSentencesAndTheSolversOnesOnlyWithVerbose) {
  Result r = Run("generate walk -o w.bvh");
  ASSERT_EQ(r.code, 0) << r.err;
  // (before: "note: walk: legs of L = 0.9285 m ...", "... keeps 20 % of its easing ...")
  EXPECT_EQ(r.out.find("note:"), std::string::npos) << r.out;
  r = Run("generate walk --verbose -o w.bvh");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("note: walk: legs of L ="), std::string::npos) << r.out;
  r = Run("generate stand-up -o up.bvh");
  ASSERT_EQ(r.code, 0) << r.err;
  // (before: "leaning the trunk 60 deg was not enough; the pelvis slid 0.072 m instead of ...")
  EXPECT_NE(r.out.find("note: stand-up: K2: the trunk leans forward 60 deg and the pelvis slides 0.072 m along the seat "
                       "(0.022 m more than pelvis_advance) to bring the centre of mass over the heels"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("not enough"), std::string::npos) << r.out;
  r = Run("generate turn --set angle=-90 -o t.bvh");
  EXPECT_NE(r.out.find("note: turn: 2 pairs of steps of -45.0 deg, right foot first"), std::string::npos) << r.out;
}

TEST_F(CliHardening, ADefaultPelvisAdvanceAdaptsToAShallowSeatAndAGivenOneStillFails) {
  // (before: "pelvis_advance = 0.05 m would slide the pelvis off the seat" for the default)
  for (const char* motion : {"stand-up", "sit-down"}) {
    Result r = Run(std::string("generate ") + motion + " --set sitting_depth=0.05 -o a.json");
    ASSERT_EQ(r.code, 0) << motion << ": " << r.err;
    EXPECT_NE(r.out.find("pelvis_advance is 0.04 m, not its default 0.05 m, which would slide the pelvis off the seat "
                         "with sitting_depth 0.05 m"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(Run("check a.json").code, 0) << motion;
    r = Run(std::string("generate ") + motion + " --set sitting_depth=0.05 pelvis_advance=0.05 -o b.json");
    EXPECT_EQ(r.code, 2) << motion;
    EXPECT_NE(r.err.find(std::string(motion) + ": pelvis_advance = 0.05 m would slide the pelvis off the seat (sitting_depth 0.05 m); "
                         "pelvis_advance must be within [0, 0.040] m"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(Exists("b.json"));
  }
  // the paper's stand-up with every default is byte for byte what it was
  ASSERT_EQ(Run("generate stand-up -o up.bvh").code, 0);
  EXPECT_EQ(Fnv(Read("up.bvh")), 0xd42043e4c06fff2bull) << std::hex << Fnv(Read("up.bvh"));
}

}  // namespace
