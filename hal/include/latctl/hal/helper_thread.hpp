// A helper thread for work the real-time loop must not do itself (a syscall that may block on another process,
// such as sd_notify to PID 1). It runs at the policy and on the CPUs the process had when it was started (start it
// before the real-time set-up), with a small stack (mlockall locks all of a thread's stack) and every asynchronous
// signal blocked, so that signals keep going to the loop's thread. It calls `fn(ctx)` once per period until
// stop(), which wakes it at once and joins it, or gives up after a timeout when `fn` is blocked (then the thread
// and this object must be left alone: the owner keeps the object alive until the process exits).
#pragma once

#include <pthread.h>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

namespace latctl::hal {

class HelperThread {
 public:
  using Fn = void (*)(void* ctx) noexcept;

  HelperThread() = default;
  ~HelperThread() { stop(); }
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  // Not real-time. False (with the reason in `error`) when the thread cannot be created.
  bool start(const char* name, std::int64_t period_ns, Fn fn, void* ctx, std::string& error,
             std::size_t stack_bytes = std::size_t{128} * 1024);
  // Wakes the thread, waits for the call in progress (if any) to return, joins; true once joined. With
  // timeout_ns >= 0 it waits at most that long and returns false if the thread is still inside `fn`. Idempotent.
  bool stop(std::int64_t timeout_ns = -1) noexcept;
  [[nodiscard]] bool running() const noexcept { return joinable_; }

 private:
  static void* main(void* self) noexcept;
  void loop() noexcept;

  pthread_t thread_{};
  bool joinable_ = false;
  std::int64_t period_ns_ = 0;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
};

}  // namespace latctl::hal
