#include "stop_signals.hpp"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <chrono>

namespace tgboa::app {

namespace {
sigset_t stop_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

void StopSignals::block() {
  const sigset_t set = stop_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

StopSignals::StopSignals(std::function<void()> stop, double duration_s) : stop_(std::move(stop)) {
  thread_ = std::thread([this, duration_s] {
    const sigset_t set = stop_set();
    const auto start = std::chrono::steady_clock::now();
    bool stopped = false;
    while (!done_.load()) {
      timespec slice{0, 50'000'000};
      const int sig = sigtimedwait(&set, nullptr, &slice);
      if (sig > 0 && !stopped) {
        signal_.store(sig);
        stopped = true;
        stop_();
      }
      if (!stopped && duration_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= duration_s) {
        stopped = true;
        stop_();
      }
    }
  });
}

StopSignals::~StopSignals() {
  done_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace tgboa::app
