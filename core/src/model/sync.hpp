// Locks whose use the compiler checks. Clang's thread-safety analysis (-Wthread-safety, the
// `thread_safety` CI build) reads these annotations; other compilers ignore them:
//   Mutex mu_;  T x_ COMUTAR_GUARDED_BY(mu_);     x_ only with mu_ held
//   void f() COMUTAR_REQUIRES(mu_);                 f only called with mu_ held
//   void g() COMUTAR_EXCLUDES(mu_);                 g takes mu_ itself
//   MutexLock lock(mu_);                            holds mu_ for the scope; lock.wait(cv, pred)
// A predicate run under the lock (a condition variable's) says so with mu_.assert_held().
#pragma once

#include <condition_variable>
#include <mutex>

#if defined(__clang__)
#define COMUTAR_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define COMUTAR_THREAD_ANNOTATION(x)
#endif
#define COMUTAR_CAPABILITY(x) COMUTAR_THREAD_ANNOTATION(capability(x))
#define COMUTAR_SCOPED_CAPABILITY COMUTAR_THREAD_ANNOTATION(scoped_lockable)
#define COMUTAR_GUARDED_BY(x) COMUTAR_THREAD_ANNOTATION(guarded_by(x))
#define COMUTAR_PT_GUARDED_BY(x) COMUTAR_THREAD_ANNOTATION(pt_guarded_by(x))
#define COMUTAR_RETURN_CAPABILITY(x) COMUTAR_THREAD_ANNOTATION(lock_returned(x))
#define COMUTAR_REQUIRES(...) COMUTAR_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
#define COMUTAR_EXCLUDES(...) COMUTAR_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
#define COMUTAR_ACQUIRE(...) COMUTAR_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define COMUTAR_RELEASE(...) COMUTAR_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
#define COMUTAR_ASSERT_CAPABILITY(x) COMUTAR_THREAD_ANNOTATION(assert_capability(x))
// For the few lock wrappers the analysis cannot follow (a lock that may be absent); say why.
#define COMUTAR_NO_THREAD_SAFETY_ANALYSIS COMUTAR_THREAD_ANNOTATION(no_thread_safety_analysis)

namespace comutar {

class COMUTAR_CAPABILITY("mutex") Mutex {
 public:
  void lock() COMUTAR_ACQUIRE() { m_.lock(); }
  void unlock() COMUTAR_RELEASE() { m_.unlock(); }
  // Tells the analysis the calling code holds this mutex (a predicate a wait runs under it).
  void assert_held() const COMUTAR_ASSERT_CAPABILITY(this) {}

 private:
  friend class MutexLock;
  std::mutex m_;
};

// A Mutex that may be absent: a capability to the analysis either way, so that what it guards
// is checked the same whether or not another thread shares it (the embedded runtime steps every
// robot on one thread and gives none).
class COMUTAR_CAPABILITY("mutex") OptionalMutex {
 public:
  explicit OptionalMutex(Mutex* m = nullptr) : m_(m) {}
  // The analysis sees this capability taken, not the Mutex behind it (which it cannot name here).
  void lock() COMUTAR_ACQUIRE() COMUTAR_NO_THREAD_SAFETY_ANALYSIS {
    if (m_ != nullptr) m_->lock();
  }
  void unlock() COMUTAR_RELEASE() COMUTAR_NO_THREAD_SAFETY_ANALYSIS {
    if (m_ != nullptr) m_->unlock();
  }

 private:
  Mutex* const m_;
};

class COMUTAR_SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& m) COMUTAR_ACQUIRE(m) : lock_(m.m_) {}
  ~MutexLock() COMUTAR_RELEASE() {}
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

  // A condition variable's wait: the mutex is released while waiting, held again on return.
  template <class Pred>
  void wait(std::condition_variable& cv, Pred pred) {
    cv.wait(lock_, pred);
  }
  template <class TimePoint, class Pred>
  bool wait_until(std::condition_variable& cv, const TimePoint& until, Pred pred) {
    return cv.wait_until(lock_, until, pred);
  }
  template <class TimePoint>
  void wait_until(std::condition_variable& cv, const TimePoint& until) {
    (void)cv.wait_until(lock_, until);
  }
  template <class Duration, class Pred>
  bool wait_for(std::condition_variable& cv, const Duration& d, Pred pred) {
    return cv.wait_for(lock_, d, pred);
  }
  // Gives the mutex up for a while inside the scope (to call out), and takes it again.
  void unlock() COMUTAR_RELEASE() { lock_.unlock(); }
  void lock() COMUTAR_ACQUIRE() { lock_.lock(); }

 private:
  std::unique_lock<std::mutex> lock_;
};

}  // namespace comutar
