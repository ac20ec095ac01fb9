// The task service of a simulated run: a `comutar dispatcher --sim-clock` process (this
// executable) on the run's domain and its own store, supervising the scenario's tasks as
// `supervision` says, on the simulator's time. Its log lines come back through `on_line`.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"
#include "manifest/manifest.hpp"

namespace comutar::simhost {

struct DispatcherProcessOptions {
  std::filesystem::path self;   // the comutar executable
  std::filesystem::path store;  // its SQLite store (a run's own: an old one is replaced)
  int domain = 0;
  SupervisionSpec supervision;
  std::string id = "dispatcher";
  DataPlaneOptions::Transport transport = DataPlaneOptions::Transport::kDefault;
  std::vector<std::string> expect;  // robots it hears before announcing (--expect)
  double expect_wait = 0.0;
  double holder_lease = kDefaultHolderLease;  // --holder-lease
  std::string security;                       // its identity folder (--security); empty: off
  int http_port = -1;                         // --http (its dashboard); -1: none
  std::string http_host = "127.0.0.1", http_token;
  std::filesystem::path world;                // --world, drawn on the dashboard's map
};

class DispatcherProcess {
 public:
  // Starts it; `on_line` gets each line it prints, without its "[id] " prefix, on a thread of
  // this object's own.
  static Result<std::unique_ptr<DispatcherProcess>> start(const DispatcherProcessOptions& options,
                                                          std::function<void(const std::string&)> on_line);
  ~DispatcherProcess() { stop(); }
  DispatcherProcess(const DispatcherProcess&) = delete;
  DispatcherProcess& operator=(const DispatcherProcess&) = delete;

  pid_t pid() const { return pid_; }
  // How it ended, once, if it ended without being told to.
  std::optional<std::string> exited();
  // A clean stop (SIGTERM), waited for, its last lines relayed; what it said when it ended
  // otherwise is kept by `exited`.
  void stop();

 private:
  DispatcherProcess() = default;
  pid_t pid_ = 0;  // 0 once reaped
  std::string prefix_;
  std::thread relay_;
};

}  // namespace comutar::simhost
