// Starting a child process of this executable with its output in a file or a pipe.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "comutar/result.hpp"

namespace comutar::simhost {

// Starts args[0] with `args`, stdout and stderr into `log` (created or truncated; appended to
// with `append`), or into the descriptor `out_fd` when `log` is empty. The error says what could
// not be started.
Result<pid_t> spawn(const std::vector<std::string>& args, const std::string& log, int out_fd, const std::string& what,
                    bool append = false);

// "exit status 1", "killed by signal 9".
std::string how_it_ended(int wait_status);

}  // namespace comutar::simhost
