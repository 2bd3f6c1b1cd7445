// Shared by the CLI test programs: a fresh folder per test and the imhap command run in it.
// Each program defines IMHAP_CLI (the imhap binary) and includes this once.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace imhap::test {

struct CliResult {
  int code = 0;
  std::string out, err;
};

inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// a test with its own empty folder (named `prefix` + the test's name), removed afterwards
class CliFolder : public ::testing::Test {
 protected:
  explicit CliFolder(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              (prefix_ + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // runs imhap in the test's folder
  CliResult Run(const std::string& args) {
    const std::string command = "cd '" + folder_.string() + "' && '" IMHAP_CLI "' " + args + " > stdout.txt 2> stderr.txt";
    const int status = std::system(command.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(folder_ / "stdout.txt");
    r.err = Slurp(folder_ / "stderr.txt");
    return r;
  }

  std::string prefix_;
  std::filesystem::path folder_;
};

}  // namespace imhap::test
