// Which plugin hook each thread is in, so that a plugin's fault is never silent (issue #17 item 4):
// a fatal signal or an exit() inside a hook is reported with the robot, the instance and the
// hook; a hook that does not return within a time limit is reported by a watchdog, which then
// lets the process end (after `on_overrun`, say leaving the DDS domain) instead of hanging there.
// Every hook call goes through robot_internal.hpp's guarded(), which marks it.
//
// Threads take a slot each (kSlots; more threads go unwatched); a slot is written by its thread
// only and read by the watchdog and by signal handlers, so it is plain atomics and a fixed buffer.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace comutar {

class PluginWatch {
 public:
  static constexpr int kSlots = 16;

  // Marks this thread in `hook` of `holder` ("<robot>/<instance>") until the Scope goes; the
  // watchdog times it if `watched`. Both strings must outlive the Scope (nothing is copied: this
  // runs for every candidate motion a plugin scores).
  class Scope {
   public:
    Scope(const std::string& holder, const char* hook, bool watched);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    int slot_;
  };

  // Fatal signals (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) and exit() while this thread is in a
  // hook are written to stderr as `fatal: <what> in <robot>/<instance> <hook>()`. A signal then
  // ends the process as it would have; an exit() inside a hook ends it with kExitInPlugin, so a
  // plugin's exit(0) is never taken for a clean stop. Once per process.
  static constexpr int kExitInPlugin = 70;
  static void report_faults();

  // From now on, a hook that has not returned for `seconds` (of this process running: a paused
  // process does not count) is written to stderr, `on_overrun(where, seconds)` runs on the
  // watchdog's thread, and the process ends with kExitOverrun. Once per process; `seconds` <= 0
  // does nothing.
  static constexpr int kExitOverrun = 71;
  static void watchdog(double seconds, std::function<void(const std::string& where)> on_overrun = {});

  // What this thread is in ("r1/faulty step()"), or "" outside every hook.
  static std::string current();
};

}  // namespace comutar
