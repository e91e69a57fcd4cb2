#pragma once
// The fixture of the command-line tests: runs the built binary in a fresh folder per test.

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace scanfit::test {

namespace fs = std::filesystem;

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanfit-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Outcome run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string command =
        std::string(SCANFIT_BINARY) + " " + args + " > " + out.string() + " 2> " + err.string() + " < /dev/null";
    const int raw = std::system(command.c_str());
    Outcome outcome;
    outcome.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    outcome.out = slurp(out);
    outcome.err = slurp(err);
    return outcome;
  }

  fs::path file(const std::string& name, const std::string& content) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }

  // A bad input must give exit 1 and exactly one line on stderr naming the file.
  void expect_input_error(const fs::path& path, const std::string& place = "") const {
    const Outcome o = run("info " + path.string());
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_NE(o.err.find("error: " + path.string()), std::string::npos) << o.err;
    if (!place.empty()) {
      EXPECT_NE(o.err.find(place), std::string::npos) << o.err;
    }
    EXPECT_TRUE(o.out.empty()) << o.out;
  }

  fs::path dir_;
};

}  // namespace scanfit::test
