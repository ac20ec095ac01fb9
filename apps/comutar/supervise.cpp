// `comutar robot --restarts N` (issue #17 item 4): the robot runs in a child process, this
// executable again without --restarts. A child that ends by a fault is reported and started again:
// a fatal signal (a plugin's segmentation fault or abort()), a plugin's exit() inside a hook
// (PluginWatch::kExitInPlugin) or a step() that got stuck (PluginWatch::kExitOverrun, after the
// robot left the domain). Restarts wait 1 s, then twice as long each time, at most 30 s; after N the
// supervisor gives up with exit status 1. A clean end (0), a robot that could not start (1) or a
// bad command line (2) ends the supervisor with the same status. SIGINT and SIGTERM are passed on.
// An end counts as clean only when the child says so: the supervisor gives it a pipe
// (COMUTAR_SUPERVISOR_FD), and the child writes its pid there from an atexit() handler, which
// every end through exit() or a return from main runs. A plugin that makes the exit_group system
// call itself skips that handler, so its end, even with status 0, is reported and restarted.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstdlib>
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

constexpr const char* kSupervisorFd = "COMUTAR_SUPERVISOR_FD";

// Why the child ended, or "" when it was not a fault. `said_clean`: it wrote its pid on the pipe.
std::string fault_of(int status, bool said_clean) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGTERM || sig == SIGINT) return {};
    return std::string("it was killed by signal ") + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  }
  const int code = WEXITSTATUS(status);
  if (code == PluginWatch::kExitInPlugin) return "a plugin called exit() inside a hook";
  if (code == PluginWatch::kExitOverrun) return "a plugin's step() got stuck";
  if (!said_clean)
    return "it ended with status " + std::to_string(code) +
           " without going through exit() (a plugin may have made the exit system call itself)";
  return {};
}

// The child's end of the pipe: its pid, written by the atexit() handler of that very process (a
// child it forks and that calls exit() must not speak for it).
int g_report_fd = -1;
pid_t g_report_pid = 0;
void say_clean_end() {
  if (g_report_fd < 0 || ::getpid() != g_report_pid) return;
  const std::string pid = std::to_string(g_report_pid) + "\n";
  [[maybe_unused]] const ssize_t n = ::write(g_report_fd, pid.data(), pid.size());
}

// Whether the pipe holds `pid`'s word; reads what is there without waiting.
bool said_clean(int fd, pid_t pid) {
  std::string got;
  char buf[64];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  return got.find(std::to_string(pid) + "\n") != std::string::npos;
}

pid_t start_child(const std::vector<std::string>& args, int report_fd) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv(kSupervisorFd, std::to_string(report_fd).c_str(), 1);
    ::fcntl(report_fd, F_SETFD, 0);  // the one descriptor the robot keeps across exec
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

void report_end_to_supervisor() {
  const char* fd = std::getenv(kSupervisorFd);
  if (fd == nullptr) return;
  char* end = nullptr;
  const long n = std::strtol(fd, &end, 10);
  ::unsetenv(kSupervisorFd);  // not for what the robot starts
  if (end == fd || *end != '\0' || n < 0 || n > 1 << 20 || ::fcntl(static_cast<int>(n), F_GETFD) < 0) return;
  g_report_fd = static_cast<int>(n);
  g_report_pid = ::getpid();
  ::fcntl(g_report_fd, F_SETFD, FD_CLOEXEC);
  std::atexit(say_clean_end);
}

int supervise(int argc, char** argv, unsigned restarts) {
  const std::vector<std::string> args = child_args(argc, argv);
  std::signal(SIGINT, pass_on);
  std::signal(SIGTERM, pass_on);
  int report[2];
  if (::pipe2(report, O_CLOEXEC | O_NONBLOCK) != 0) {
    std::cerr << "error: cannot make the supervisor's pipe: " << std::strerror(errno) << "\n";
    return 1;
  }
  for (unsigned restarted = 0;; ++restarted) {
    const pid_t pid = start_child(args, report[1]);
    if (pid < 0) {
      std::cerr << "error: cannot start the robot process: " << std::strerror(errno) << "\n";
      return 1;
    }
    g_child = pid;
    if (g_stopping) ::kill(pid, SIGTERM);  // a signal came before the pid was known
    const int status = wait_child(pid);
    const std::string fault = fault_of(status, said_clean(report[0], pid));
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
