// The helper thread (see helper_thread.hpp).
#include "latctl/hal/helper_thread.hpp"

#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>

namespace latctl::hal {

bool HelperThread::start(const char* name, std::int64_t period_ns, Fn fn, void* ctx, std::string& error,
                         std::size_t stack_bytes) {
  if (joinable_) {
    error = "already running";
    return false;
  }
  period_ns_ = period_ns > 0 ? period_ns : 1'000'000;
  fn_ = fn;
  ctx_ = ctx;
  quit_ = false;
  pthread_attr_t attr;
  int rc = ::pthread_attr_init(&attr);
  if (rc == 0) rc = ::pthread_attr_setstacksize(&attr, stack_bytes);
  if (rc != 0) {
    error = std::string("pthread_attr: ") + std::strerror(rc);
    return false;
  }
  sigset_t all, old;
  sigfillset(&all);
  (void)::pthread_sigmask(SIG_SETMASK, &all, &old);  // inherited by the new thread
  rc = ::pthread_create(&thread_, &attr, &HelperThread::main, this);
  (void)::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  (void)::pthread_attr_destroy(&attr);
  if (rc != 0) {
    error = std::string("pthread_create: ") + std::strerror(rc);
    return false;
  }
  joinable_ = true;
  if (name != nullptr) (void)::pthread_setname_np(thread_, name);
  return true;
}

void* HelperThread::main(void* self) noexcept {
  static_cast<HelperThread*>(self)->loop();
  return nullptr;
}

void HelperThread::loop() noexcept {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!quit_) {
    // steady_clock is CLOCK_MONOTONIC: a wall-clock step does not change the period.
    wake_.wait_for(lock, std::chrono::nanoseconds(period_ns_), [this] { return quit_; });
    if (quit_) break;
    lock.unlock();
    fn_(ctx_);
    lock.lock();
  }
}

bool HelperThread::stop(std::int64_t timeout_ns) noexcept {
  if (!joinable_) return true;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (timeout_ns < 0) {
    (void)::pthread_join(thread_, nullptr);
  } else {
    timespec until{};
    ::clock_gettime(CLOCK_MONOTONIC, &until);
    const std::int64_t t = static_cast<std::int64_t>(until.tv_nsec) + timeout_ns % 1'000'000'000;
    until.tv_sec += static_cast<time_t>(timeout_ns / 1'000'000'000 + t / 1'000'000'000);
    until.tv_nsec = static_cast<long>(t % 1'000'000'000);
    if (::pthread_clockjoin_np(thread_, nullptr, CLOCK_MONOTONIC, &until) != 0) return false;
  }
  joinable_ = false;
  return true;
}

}  // namespace latctl::hal
