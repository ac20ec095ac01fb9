#include "simhost/dispatcher_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#include "model/format.hpp"
#include "simhost/spawn.hpp"

namespace comutar::simhost {

Result<std::unique_ptr<DispatcherProcess>> DispatcherProcess::start(const DispatcherProcessOptions& options,
                                                                    std::function<void(const std::string&)> on_line) {
  std::error_code ec;
  for (const char* tail : {"", "-wal", "-shm"}) std::filesystem::remove(options.store.string() + tail, ec);
  const SupervisionSpec& sv = options.supervision;
  std::vector<std::string> args{options.self.string(), "dispatcher", "-d", std::to_string(options.domain), "--store",
                                options.store.string(), "--id", options.id, "--sim-clock", "--quiet-steps",
                                "--give-up-after", format_number(sv.give_up_after), "--fail-after",
                                format_number(sv.fail_after), "--stale-after", format_number(sv.stale_after),
                                "--min-progress", format_number(sv.min_progress)};
  if (!sv.multitask) args.emplace_back("--no-multitask");
  args.insert(args.end(), {"--transport", transport_name(options.transport)});
  if (!options.security.empty()) args.insert(args.end(), {"--security", options.security});
  args.insert(args.end(), {"--holder-lease", format_number(options.holder_lease)});
  if (options.http_port >= 0) {
    args.insert(args.end(), {"--http", std::to_string(options.http_port), "--http-host", options.http_host});
    if (!options.http_token.empty()) args.insert(args.end(), {"--http-token", options.http_token});
    if (!options.world.empty()) args.insert(args.end(), {"--world", options.world.string()});
  }
  if (!options.expect.empty()) {
    std::string ids;
    for (const std::string& id : options.expect) ids += (ids.empty() ? "" : ",") + id;
    args.insert(args.end(), {"--expect", ids, "--expect-wait", format_number(options.expect_wait)});
  }
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    return Error(ErrorCode::kInternal, std::string("cannot start the dispatcher: pipe: ") + std::strerror(errno));
  }
  auto spawned = spawn(args, {}, fds[1], "the dispatcher");
  close(fds[1]);
  if (!spawned) {
    close(fds[0]);
    return spawned.error();
  }
  std::unique_ptr<DispatcherProcess> d(new DispatcherProcess());
  d->pid_ = *spawned;
  d->prefix_ = "[" + options.id + "] ";
  d->relay_ = std::thread([fd = fds[0], prefix = d->prefix_, on_line = std::move(on_line)] {
    FILE* in = fdopen(fd, "r");
    if (in == nullptr) {
      close(fd);
      return;
    }
    char* line = nullptr;
    std::size_t size = 0;
    ssize_t n = 0;
    while ((n = getline(&line, &size, in)) >= 0) {
      std::string text(line, static_cast<std::size_t>(n));
      if (!text.empty() && text.back() == '\n') text.pop_back();
      if (text.rfind(prefix, 0) == 0) text.erase(0, prefix.size());
      if (on_line) on_line(text);
    }
    std::free(line);
    std::fclose(in);
  });
  return d;
}

std::optional<std::string> DispatcherProcess::exited() {
  if (pid_ <= 0) return std::nullopt;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) != pid_) return std::nullopt;
  pid_ = 0;
  if (relay_.joinable()) relay_.join();  // its last words relayed
  return how_it_ended(status);
}

void DispatcherProcess::stop() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = 0;
  }
  if (relay_.joinable()) relay_.join();
}

}  // namespace comutar::simhost
