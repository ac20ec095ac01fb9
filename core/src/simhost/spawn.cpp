#include "simhost/spawn.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstring>

#include <unistd.h>

namespace comutar::simhost {

Result<pid_t> spawn(const std::vector<std::string>& args, const std::string& log, int out_fd, const std::string& what,
                    bool append) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  } else {
    posix_spawn_file_actions_adddup2(&files, out_fd, 1);
  }
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, copy.front().c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (rc != 0) return Error(ErrorCode::kInternal, "cannot start the process of " + what + ": " + std::strerror(rc));
  return pid;
}

std::string how_it_ended(int status) {
  return WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                             : "exit status " + std::to_string(WEXITSTATUS(status));
}

}  // namespace comutar::simhost
