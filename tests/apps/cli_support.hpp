// SPDX-License-Identifier: MIT
#pragma once
// Running the `ctrfe` executable from a test: to completion (ctrfe), or in the background to signal
// it (spawn_ctrfe), and a fresh folder per test (Cli).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace cli_test {

namespace fs = std::filesystem;

struct Outcome {
  int status = -1;
  std::string out;
};

/// Runs ctrfe; out holds stdout and stderr together, or stdout alone when stdout_only.
inline Outcome run_ctrfe(const std::string& args, bool stdout_only = false) {
  const std::string cmd =
      std::string(CTRFE_EXE) + " " + args + (stdout_only ? " 2>/dev/null" : " 2>&1");
  Outcome o;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return o;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), pipe)) o.out += buf.data();
  const int rc = pclose(pipe);
  o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return o;
}

inline std::string scene(const std::string& name) {
  return std::string(CTRFE_SOURCE_DIR) + "/scenes/" + name + ".toml";
}

inline std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const auto pos = t.rfind('\n');
  return pos == std::string::npos ? t : t.substr(pos + 1);
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ctrfe_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A ctrfe process in the background, its stdout and stderr in `log`.
struct Child {
  pid_t pid = -1;
  fs::path log;
};

/// Standard output goes to `log`, standard error too unless `errors` names another file.
inline Child spawn_ctrfe(const std::vector<std::string>& args, const fs::path& log,
                         const fs::path& errors = {}) {
  Child c;
  c.log = log;
  c.pid = fork();
  if (c.pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(errors.empty() ? fd : open(errors.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
    std::vector<std::string> all{CTRFE_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(CTRFE_EXE, argv.data());
    _exit(127);
  }
  return c;
}

/// The child's exit status (128 + signal if a signal ended it), or -1 after `timeout` (the child
/// is then killed): a hang.
inline int wait_for(const Child& c, std::chrono::duration<double> timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (waitpid(c.pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Waits until the child's log holds `text`; false after `timeout` or when the child ended
/// without writing it.
inline bool wait_for_text(const Child& c, const std::string& text,
                          std::chrono::duration<double> timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (read_file(c.log).find(text) != std::string::npos) return true;
    siginfo_t info{};
    if (waitid(P_PID, id_t(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid != 0)
      return read_file(c.log).find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace cli_test
