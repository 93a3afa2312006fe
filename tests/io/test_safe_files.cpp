// SPDX-License-Identifier: MIT
// The one safe writer (io/safe_output.hpp) and the input-file reader (io/input_file.hpp): what a
// path, a link, a FIFO or a stale temporary file can make them do. The tests make their own FIFOs
// and links in a temporary folder (never /dev/null), and rely on no permission error, since CI
// runs as root.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/input_file.hpp"
#include "io/safe_output.hpp"

namespace ctrfe {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

class SafeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ctrfe_safe_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Every entry of the folder but `keep`: what a write left behind.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

  fs::path dir_;
};

TEST_F(SafeFiles, WritesNewAndReplacesRegularFilesLeavingNoTemporary) {
  const fs::path target = dir_ / "sub" / "out.h5";
  write_file_atomically(target.string(), "first");
  EXPECT_EQ(read_text(target), "first");
  write_file_atomically(target.string(), "second, longer");
  EXPECT_EQ(read_text(target), "second, longer");
  EXPECT_EQ(entries(), std::vector<std::string>{"sub"});
  std::vector<std::string> inside;
  for (const auto& e : fs::directory_iterator(dir_ / "sub"))
    inside.push_back(e.path().filename().string());
  EXPECT_EQ(inside, std::vector<std::string>{"out.h5"});
}

TEST_F(SafeFiles, RefusesAFifoADirectoryAndALinkAsTarget) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path folder = dir_ / "folder.h5";
  fs::create_directory(folder);
  const fs::path victim = dir_ / "victim.txt";
  write_text(victim, "keep me");
  const fs::path link = dir_ / "link.h5";
  fs::create_symlink(victim, link);
  for (const fs::path& p : {fifo, folder, link}) {
    EXPECT_THROW(check_output_path(p.string(), "--out", PathOrigin::command_line), OutputPathError)
        << p;
    try {
      write_file_atomically(p.string(), "data");
      ADD_FAILURE() << "wrote " << p;
    } catch (const OutputPathError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read_text(victim), "keep me");
  // Nothing else was left: no temporary file beside any of them.
  EXPECT_EQ(entries(), (std::vector<std::string>{"fifo", "folder.h5", "link.h5", "victim.txt"}));
}

TEST_F(SafeFiles, RefusesACharacterDeviceWhereOneCanBeMade) {
  const fs::path device = dir_ / "null.h5";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "cannot make a device node here (not root, or a restricted container)";
  EXPECT_THROW(check_output_path(device.string(), "--out", PathOrigin::command_line),
               OutputPathError);
  EXPECT_THROW(write_file_atomically(device.string(), "data"), OutputPathError);
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(device)));
}

TEST_F(SafeFiles, APlantedPartialLinkIsNotFollowed) {
  const fs::path victim = dir_ / "victim.txt";
  write_text(victim, "keep me");
  const fs::path target = dir_ / "sym.h5";
  fs::create_symlink(victim, dir_ / "sym.h5.partial");
  write_file_atomically(target.string(), "results");
  EXPECT_EQ(read_text(victim), "keep me");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(target)));
  EXPECT_EQ(read_text(target), "results");
}

TEST_F(SafeFiles, SceneFilePathsStayInsideTheWorkingDirectory) {
  EXPECT_THROW(check_output_path("/tmp/x.h5", "output.file", PathOrigin::scene), OutputPathError);
  EXPECT_THROW(check_output_path("../x.h5", "output.file", PathOrigin::scene), OutputPathError);
  EXPECT_THROW(check_output_path("results/../../x.h5", "output.file", PathOrigin::scene),
               OutputPathError);
  // A linked folder on the way leads elsewhere: refused for a scene's path, allowed for --out.
  const fs::path elsewhere = dir_ / "elsewhere";
  fs::create_directory(elsewhere);
  const fs::path linked = dir_ / "linked";
  fs::create_symlink(elsewhere, linked);
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  EXPECT_THROW(check_output_path("linked/x.h5", "output.file", PathOrigin::scene), OutputPathError);
  EXPECT_NO_THROW(check_output_path("linked/x.h5", "--out", PathOrigin::command_line));
  EXPECT_NO_THROW(check_output_path("results/x.h5", "output.file", PathOrigin::scene));
  fs::current_path(cwd);
  EXPECT_NO_THROW(check_output_path((dir_ / "x.h5").string(), "--out", PathOrigin::command_line));
  // A regular file where a folder must be.
  write_text(dir_ / "plain", "x");
  EXPECT_THROW(
      check_output_path((dir_ / "plain" / "x.h5").string(), "--out", PathOrigin::command_line),
      OutputPathError);
}

TEST_F(SafeFiles, OneClaimPerOutputAndStalePartialsRemovedUnderIt) {
  const fs::path target = dir_ / "out.h5";
  const fs::path victim = dir_ / "victim.txt";
  write_text(victim, "keep me");
  // What killed runs left: a temporary of ours, one of an earlier version, and a planted link.
  write_text(dir_ / "out.h5.partial-AbC123", "half a file");
  write_text(dir_ / "out.h5.partial", "older half");
  fs::create_symlink(victim, dir_ / "out.h5.partial-link00");
  write_text(dir_ / "other.h5.partial-XyZ789", "another output's");
  {
    const OutputLock claim(target.string());
    EXPECT_EQ(claim.removed().size(), 3u);
    EXPECT_FALSE(fs::exists(fs::symlink_status(dir_ / "out.h5.partial-AbC123")));
    EXPECT_FALSE(fs::exists(fs::symlink_status(dir_ / "out.h5.partial-link00")));
    EXPECT_FALSE(fs::exists(fs::symlink_status(dir_ / "out.h5.partial")));
    EXPECT_TRUE(fs::exists(dir_ / "other.h5.partial-XyZ789"));
    EXPECT_EQ(read_text(victim), "keep me");
    // A second claim on the same output is refused, naming the holder.
    try {
      const OutputLock second(target.string());
      ADD_FAILURE() << "two claims on one output";
    } catch (const OutputWriteError& e) {
      EXPECT_NE(std::string(e.what()).find("another ctrfe run (pid " + std::to_string(getpid())),
                std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(fs::exists(dir_ / "out.h5.lock"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "out.h5.lock")) << "the claim's lock file is removed with it";
  const OutputLock again(target.string());
  EXPECT_TRUE(again.removed().empty());
}

TEST_F(SafeFiles, ALockFileThatIsALinkOrAHardLinkIsRefused) {
  const fs::path victim = dir_ / "victim.txt";
  write_text(victim, "keep me");
  fs::create_symlink(victim, dir_ / "a.h5.lock");
  EXPECT_THROW(OutputLock((dir_ / "a.h5").string()), OutputPathError);
  fs::create_hard_link(victim, dir_ / "b.h5.lock");
  EXPECT_THROW(OutputLock((dir_ / "b.h5").string()), OutputPathError);
  EXPECT_EQ(read_text(victim), "keep me");
}

TEST_F(SafeFiles, InputFilesMustBeRegularAndSmall) {
  const fs::path fifo = dir_ / "scene.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  // Refused at once, not waited on: no writer will ever open this FIFO.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(read_regular_file(fifo.string(), 1000), InputFileError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_THROW(require_regular_file(fifo.string()), InputFileError);
  EXPECT_THROW(read_regular_file(dir_.string(), 1000), InputFileError);
  EXPECT_THROW(read_regular_file("/dev/zero", 1000), InputFileError);
  EXPECT_THROW(read_regular_file((dir_ / "absent").string(), 1000), InputFileError);
  write_text(dir_ / "big.toml", std::string(1001, 'x'));
  try {
    (void)read_regular_file((dir_ / "big.toml").string(), 1000);
    ADD_FAILURE() << "read past the limit";
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("1001 bytes; the limit is 1000"), std::string::npos)
        << e.what();
  }
  write_text(dir_ / "ok.toml", std::string(1000, 'y'));
  EXPECT_EQ(read_regular_file((dir_ / "ok.toml").string(), 1000), std::string(1000, 'y'));
}

}  // namespace
}  // namespace ctrfe
