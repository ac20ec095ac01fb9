// `comutar robot --restarts N` (issue #17 item 4): the robot runs in a child process, this
// executable again without --restarts. A child that ends by a fault is reported and started again:
// a fatal signal (a plugin's segmentation fault or abort()), a plugin's exit() inside a hook
// (PluginWatch::kExitInPlugin) or a step() that got stuck (PluginWatch::kExitOverrun, after the
// robot left the domain). Restarts wait 1 s, then twice as long each time, at most 30 s; after N the
// supervisor gives up with exit status 1. A clean end (0), a robot that could not start (1) or a
// bad command line (2) ends the supervisor with the same status. SIGINT and SIGTERM are passed on.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "robot/plugin_watch.hpp"

namespace comutar::cli {
namespace {

std::atomic<pid_t> g_child{0};
std::atomic<bool> g_stopping{false};
void pass_on(int sig) {
  g_stopping = true;
  if (const pid_t c = g_child.load(); c > 0) ::kill(c, sig);
}

// The command line without --restarts (either spelling).
std::vector<std::string> child_args(int argc, char** argv) {
  std::vector<std::string> out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--restarts") {
      ++i;
      continue;
    }
    if (a.rfind("--restarts=", 0) == 0) continue;
    out.push_back(a);
  }
  return out;
}

// Why the child ended, or "" when it was not a fault.
std::string fault_of(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGTERM || sig == SIGINT) return {};
    return std::string("it was killed by signal ") + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  }
  const int code = WEXITSTATUS(status);
  if (code == PluginWatch::kExitInPlugin) return "a plugin called exit() inside a hook";
  if (code == PluginWatch::kExitOverrun) return "a plugin's step() got stuck";
  return {};
}

pid_t start_child(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execv("/proc/self/exe", argv.data());
    std::cerr << "error: cannot start the robot process: " << std::strerror(errno) << std::endl;
    ::_exit(1);
  }
  return pid;
}

int wait_child(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  g_child = 0;
  return status;
}

// False when a signal asked to stop while waiting.
bool pause_for(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (g_stopping) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return !g_stopping;
}

}  // namespace

int supervise(int argc, char** argv, unsigned restarts) {
  const std::vector<std::string> args = child_args(argc, argv);
  std::signal(SIGINT, pass_on);
  std::signal(SIGTERM, pass_on);
  for (unsigned restarted = 0;; ++restarted) {
    const pid_t pid = start_child(args);
    if (pid < 0) {
      std::cerr << "error: cannot start the robot process: " << std::strerror(errno) << "\n";
      return 1;
    }
    g_child = pid;
    if (g_stopping) ::kill(pid, SIGTERM);  // a signal came before the pid was known
    const int status = wait_child(pid);
    const std::string fault = fault_of(status);
    if (fault.empty() || g_stopping) return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    std::cerr << "[supervisor] the robot process " << pid << " ended: " << fault << std::endl;
    if (restarted == restarts) {
      std::cerr << "[supervisor] giving up after " << restarts << " restart(s)" << std::endl;
      return 1;
    }
    const double wait = std::min(30.0, static_cast<double>(1u << std::min(restarted, 5u)));
    std::cerr << "[supervisor] restarting it in " << wait << " s (restart " << restarted + 1 << " of " << restarts << ")"
              << std::endl;
    if (!pause_for(wait)) return 1;
  }
}

}  // namespace comutar::cli
