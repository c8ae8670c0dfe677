#pragma once
// SIGINT/SIGTERM handling for the long-running commands: the signals are
// blocked in every thread (call block() before starting any), and one watcher
// thread waits for them with sigtimedwait and runs the stop action, so the
// pipeline shuts down in order and writes its summary and complete JSONL.
// A second signal while stopping is ignored; the watcher also enforces an
// optional duration limit. Main thread: construct, then destroy after the run.

#include <atomic>
#include <functional>
#include <thread>

namespace tgboa::app {

class StopSignals {
 public:
  // Blocks SIGINT and SIGTERM in the calling thread (and threads it creates later).
  static void block();

  // stop() is called once: on a signal, or after duration_s (<= 0: never).
  StopSignals(std::function<void()> stop, double duration_s);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  [[nodiscard]] int signal_received() const noexcept { return signal_.load(); }

 private:
  std::function<void()> stop_;
  std::atomic<bool> done_{false};
  std::atomic<int> signal_{0};
  std::thread thread_;
};

}  // namespace tgboa::app
