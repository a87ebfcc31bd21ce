#pragma once
// The app's one background-job type: work on a worker thread with progress
// and cancel (a build, a load, an export). The worker reports its stage and
// fraction through the Progress it is given and returns its result or throws;
// the GL thread polls status() and done(), then take()s the outcome. A job
// that hands things over while it runs (the stepped read's preview and mode
// layers) puts them in its Stream, read and written under the job's lock.
// No ImGui and no GL here.
#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>

#include "model/core/progress.h"

namespace hf::gui {

struct JobStatus {
  std::string stage = "starting";
  double fraction = 0.0;
};

template <class Result, class Stream = std::monostate>
class Job {
 public:
  explicit Job(std::string title) : title_(std::move(title)) {}
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;
  ~Job() {
    cancel_ = true;
    if (thread_.joinable()) thread_.join();
  }

  // Runs work(progress, *this) on a new worker thread; what it returns is the
  // result. hf::Cancelled (thrown by progress once cancel() was called) ends
  // it as cancelled, any other exception as failed with its message.
  template <class Work>
  void start(Work work) {
    thread_ = std::thread([this, work = std::move(work)]() mutable {
      const Progress progress(
          [this](std::string_view stage, double f) {
            std::lock_guard lock(mutex_);
            status_.stage = std::string(stage);
            status_.fraction = f;
          },
          &cancel_);
      try {
        Result r = work(progress, *this);
        std::lock_guard lock(mutex_);
        result_ = std::move(r);
      } catch (const Cancelled&) {
        std::lock_guard lock(mutex_);
        error_ = "cancelled";
        cancelled_ = true;
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        error_ = e.what();
      }
      done_ = true;
    });
  }

  const std::string& title() const { return title_; }
  JobStatus status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }
  void cancel() { cancel_ = true; }
  bool cancelling() const { return cancel_; }
  bool done() const { return done_; }

  // f(stream) under the job's lock, from either thread.
  template <class F>
  auto with_stream(F f) {
    std::lock_guard lock(mutex_);
    return f(stream_);
  }

  // Once done(): waits for the worker, then gives its result (none when it
  // failed or was cancelled). `error` gets the failure's message, "cancelled",
  // or "" on success.
  std::optional<Result> take(std::string* error = nullptr) {
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mutex_);
    if (error) *error = error_;
    return std::exchange(result_, std::nullopt);
  }
  bool cancelled() const {
    std::lock_guard lock(mutex_);
    return cancelled_;
  }
  // The failure's message, "cancelled", or "" (running, or succeeded).
  std::string error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  const std::string title_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> done_{false};
  mutable std::mutex mutex_;
  JobStatus status_;
  std::optional<Result> result_;
  std::string error_;
  bool cancelled_ = false;
  Stream stream_;
  std::thread thread_;  // last: started after every other member exists
};

}  // namespace hf::gui
