#include "robot/plugin_watch.hpp"

#include <dlfcn.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

namespace comutar {
namespace {

struct alignas(64) Slot {  // a cache line each: threads marking their hooks do not share one
  std::atomic<bool> taken{false};
  std::atomic<const char*> holder{nullptr};  // null: the thread is in no hook
  std::atomic<const char*> hook{nullptr};
  std::atomic<bool> watched{false};
  std::atomic<std::uint64_t> entries{0};     // hooks entered: the watchdog tells calls apart
};
std::array<Slot, PluginWatch::kSlots> g_slots;

// This thread's slot, taken on its first hook and given back when the thread ends.
struct SlotOfThisThread {
  int index = -2;  // -2: none taken yet; -1: every slot was taken
  ~SlotOfThisThread() {
    if (index >= 0) g_slots[static_cast<std::size_t>(index)].taken.store(false);
  }
  int get() {
    if (index != -2) return index;
    index = -1;
    for (int i = 0; i < PluginWatch::kSlots; ++i) {
      bool expected = false;
      if (g_slots[static_cast<std::size_t>(i)].taken.compare_exchange_strong(expected, true)) {
        index = i;
        break;
      }
    }
    return index;
  }
};
// Initial-exec: this library is loaded with the executable (never dlopen()ed), so its thread
// locals sit at a fixed offset from the thread pointer, without a __tls_get_addr call per hook.
thread_local SlotOfThisThread t_slot __attribute__((tls_model("initial-exec")));

// Async-signal-safe: write(2) only.
void say(const char* text) {
  std::size_t n = std::strlen(text);
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<std::size_t>(w);
  }
}

// "in r1/faulty step()" for this thread, or the fallback.
void say_where(const char* otherwise) {
  const int i = t_slot.index;
  const char* holder = i >= 0 ? g_slots[static_cast<std::size_t>(i)].holder.load() : nullptr;
  if (holder == nullptr) return say(otherwise);
  say(" in ");
  say(holder);
  say(" ");
  say(g_slots[static_cast<std::size_t>(i)].hook.load());
  say("()");
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV (segmentation fault)";
    case SIGBUS: return "SIGBUS (bus error)";
    case SIGFPE: return "SIGFPE (arithmetic fault)";
    case SIGILL: return "SIGILL (illegal instruction)";
    case SIGABRT: return "SIGABRT (abort)";
    default: return "a fatal signal";
  }
}

void on_fatal_signal(int sig) {
  say("fatal: ");
  say(signal_name(sig));
  say_where(" (outside every plugin hook)");
  say(": the process ends\n");
  std::signal(sig, SIG_DFL);  // SA_RESETHAND did so already; raise it again as it was
  std::raise(sig);
}

// The process that armed report_faults(): a child a hook forks ends as it asks.
std::atomic<pid_t> g_armed{0};

// Ends the process at once, as libc's _exit() does (which is interposed below).
[[noreturn]] void end_now(int status) {
  for (;;) (void)::syscall(SYS_exit_group, status);
}

// Whether this thread of the armed process is inside a hook.
bool in_hook() {
  const int i = t_slot.index;
  return i >= 0 && g_slots[static_cast<std::size_t>(i)].holder.load() != nullptr && g_armed.load() != 0 &&
         g_armed.load() == ::getpid();
}

// `call` ("exit()") inside a hook: said, and the process ends with kExitInPlugin.
[[noreturn]] void exit_in_hook(const char* call) {
  say("fatal: ");
  say(call);
  say(" called");
  say_where("");
  say(": a plugin may not end the process\n");
  end_now(PluginWatch::kExitInPlugin);
}

void on_exit_call() {
  if (in_hook()) exit_in_hook("exit()");
}

// Seconds each slot's current hook has been running, counted by the watchdog's own turns so that
// time the process did not run (paused, starved) does not count.
void watch(double seconds, const std::function<void(const std::string&)>& on_overrun) {
  const auto period = std::chrono::duration<double>(std::clamp(seconds / 20.0, 0.01, 0.25));
  std::array<std::uint64_t, PluginWatch::kSlots> seen{};
  std::array<double, PluginWatch::kSlots> running{};
  auto last = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(period);
    const auto now = std::chrono::steady_clock::now();
    const double turn = std::min(std::chrono::duration<double>(now - last).count(), 2 * period.count());
    last = now;
    for (std::size_t i = 0; i < g_slots.size(); ++i) {
      const Slot& s = g_slots[i];
      const char* holder = s.holder.load();
      const std::uint64_t entry = s.entries.load();
      if (holder == nullptr || !s.watched.load() || entry != seen[i]) {
        seen[i] = entry;
        running[i] = 0.0;
        continue;
      }
      running[i] += turn;
      if (running[i] < seconds) continue;
      const std::string where = std::string(holder) + " " + s.hook.load() + "()";
      std::fprintf(stderr, "fatal: %s has not returned for %.1f s (its plugin is stuck): the process ends\n",
                   where.c_str(), running[i]);
      std::fflush(stderr);
      if (on_overrun) on_overrun(where);
      ::_exit(PluginWatch::kExitOverrun);
    }
  }
}

}  // namespace

PluginWatch::Scope::Scope(const std::string& holder, const char* hook, bool watched) : slot_(t_slot.get()) {
  if (slot_ < 0) return;
  Slot& s = g_slots[static_cast<std::size_t>(slot_)];
  if (s.holder.load(std::memory_order_relaxed) != nullptr) {  // nested: the outer hook stays marked
    slot_ = -1;
    return;
  }
  s.hook.store(hook, std::memory_order_relaxed);
  s.watched.store(watched, std::memory_order_relaxed);
  // Only this thread writes its slot: a plain increment, not a locked one (which cost more than
  // the rest of the mark put together: 12 % of an embedded run, docs/benchmarks.md).
  s.entries.store(s.entries.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  s.holder.store(holder.c_str(), std::memory_order_release);
}

PluginWatch::Scope::~Scope() {
  if (slot_ >= 0) g_slots[static_cast<std::size_t>(slot_)].holder.store(nullptr, std::memory_order_release);
}

void PluginWatch::report_faults() {
  static std::once_flag once;
  std::call_once(once, [] {
    // The handler runs on its own stack: a plugin's stack overflow is reported too.
    static std::array<char, 64 * 1024> alt_stack;
    stack_t ss{};
    ss.ss_sp = alt_stack.data();
    ss.ss_size = alt_stack.size();
    (void)sigaltstack(&ss, nullptr);
    struct sigaction sa {};
    sa.sa_handler = on_fatal_signal;
    sa.sa_flags = SA_RESETHAND | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) (void)sigaction(sig, &sa, nullptr);
    (void)std::atexit(on_exit_call);
    g_armed.store(::getpid());
  });
}

void PluginWatch::watchdog(double seconds, std::function<void(const std::string& where)> on_overrun) {
  if (seconds <= 0) return;
  static std::once_flag once;
  std::call_once(once, [&] { std::thread(watch, seconds, std::move(on_overrun)).detach(); });
}

std::string PluginWatch::current() {
  const int i = t_slot.index;
  if (i < 0) return {};
  const Slot& s = g_slots[static_cast<std::size_t>(i)];
  const char* holder = s.holder.load();
  return holder == nullptr ? std::string() : std::string(holder) + " " + s.hook.load() + "()";
}

}  // namespace comutar

// _exit(), _Exit() and quick_exit() skip the atexit() handler above, so this library defines them
// and every call in the process binds here (libcomutar_core comes before libc in the search order
// of every executable linking it, and of every plugin they load). Outside a hook, or before
// report_faults(), they end the process as libc's do. Async-signal-safe, as _exit() must be. A raw
// exit_group system call is not caught (docs/security.md).
extern "C" {
__attribute__((noreturn, visibility("default"))) void _exit(int status) {
  if (comutar::in_hook()) comutar::exit_in_hook("_exit()");
  comutar::end_now(status);
}
__attribute__((noreturn, visibility("default"))) void _Exit(int status) {
  if (comutar::in_hook()) comutar::exit_in_hook("_Exit()");
  comutar::end_now(status);
}
__attribute__((noreturn, visibility("default"))) void quick_exit(int status) noexcept {
  if (comutar::in_hook()) comutar::exit_in_hook("quick_exit()");
  using QuickExit = void (*)(int);
  static const auto real = reinterpret_cast<QuickExit>(::dlsym(RTLD_NEXT, "quick_exit"));
  if (real != nullptr) real(status);
  comutar::end_now(status);
}
}
