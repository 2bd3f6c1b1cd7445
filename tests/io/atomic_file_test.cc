#include "imhap/io/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace imhap {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesReplacesAndLeavesNoTemporaryFiles) {
  const fs::path folder = fs::temp_directory_path() / "imhap_atomic_test";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const std::string path = (folder / "out.txt").string();
  ASSERT_TRUE(WriteFileAtomically(path, "first"));
  ASSERT_TRUE(WriteFileAtomically(path, "second"));
  auto text = ReadFile(path);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "second");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(folder);
}

TEST(AtomicFile, AMissingFolderIsAnError) {
  Status s = WriteFileAtomically("/nonexistent/folder/out.bvh", "x");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "/nonexistent/folder/out.bvh: the folder /nonexistent/folder does not exist");
}

TEST(AtomicFile, TextPositionCountsLinesAndColumns) {
  EXPECT_EQ(TextPosition("ab\ncd", 0), "line 1, column 1");
  EXPECT_EQ(TextPosition("ab\ncd", 4), "line 2, column 2");
}

}  // namespace
}  // namespace imhap
