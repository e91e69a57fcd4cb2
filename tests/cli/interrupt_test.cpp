// SIGINT and SIGTERM while an output is written: the previous file stays as it was, no temporary
// is left beside it, and the exit status is 128 + the signal with one line on stderr.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "cli/cli_fixture.h"

extern char** environ;

namespace {

using scanfit::test::Cli;
using scanfit::test::slurp;
namespace fs = std::filesystem;

class Interrupt : public Cli {
 protected:
  // Starts `scanfit args...` with stderr to `err`, stdout to /dev/null.
  pid_t start(std::vector<std::string> args, const fs::path& err) const {
    args.insert(args.begin(), SCANFIT_BINARY);
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int failed = posix_spawn(&pid, SCANFIT_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return failed ? -1 : pid;
  }
};

TEST_F(Interrupt, DuringAWriteLeavesThePreviousFileAndNoTemporary) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path out = file("scan.ply", "the previous output\n");
    const fs::path err = dir_ / "stderr.txt";
    // A million ascii points: the write takes long enough to be caught in the act.
    const pid_t pid = start({"generate", "panel", out.string(), "--n", "1000000", "--ascii", "-q"}, err);
    ASSERT_GT(pid, 0);
    const fs::path temporary = out.string() + ".tmp-" + std::to_string(pid);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    bool writing = false;
    int status = 0;
    while (!writing && std::chrono::steady_clock::now() < deadline) {
      writing = fs::exists(temporary);
      if (!writing && waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we saw it
      if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(writing) << "never saw " << temporary;
    ASSERT_EQ(kill(pid, signal), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
    const std::string message = slurp(err);
    EXPECT_EQ(message, signal == SIGINT ? "error: interrupted (SIGINT); no output was left half-written\n"
                                        : "error: terminated (SIGTERM); no output was left half-written\n");
    EXPECT_EQ(slurp(out), "the previous output\n");
    EXPECT_FALSE(fs::exists(temporary));
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

}  // namespace
