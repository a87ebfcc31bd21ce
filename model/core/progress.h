#pragma once
// Progress reporting and cancellation for long work. A stage takes a
// `Progress&` (or a default no-op one), calls step() as it goes and
// check_cancel() between units of work. The CLI draws a bar on stderr; the GUI
// a progress bar with a cancel button.
#include <atomic>
#include <functional>
#include <string>
#include <string_view>

#include "model/core/error.h"

namespace hf {

class Progress {
 public:
  // fraction in [0, 1] of the current stage; stage is a short human label.
  using Callback = std::function<void(std::string_view stage, double fraction)>;

  Progress() = default;
  explicit Progress(Callback cb, const std::atomic<bool>* cancel = nullptr)
      : cb_(std::move(cb)), cancel_(cancel) {}

  void report(std::string_view stage, double fraction) const {
    if (cb_) cb_(stage, fraction);
  }
  // Throws hf::Cancelled when the user asked to stop.
  void check_cancel() const {
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled();
  }
  // report() then check_cancel(): the usual call inside a loop.
  void step(std::string_view stage, double fraction) const {
    report(stage, fraction);
    check_cancel();
  }
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }

  // A progress that maps [0,1] of a sub-task onto [lo,hi] of this one.
  Progress sub(double lo, double hi) const {
    Callback parent = cb_;
    return Progress(
        [parent, lo, hi](std::string_view s, double f) {
          if (parent) parent(s, lo + (hi - lo) * f);
        },
        cancel_);
  }

 private:
  Callback cb_;
  const std::atomic<bool>* cancel_ = nullptr;
};

inline const Progress& no_progress() {
  static const Progress p;
  return p;
}

}  // namespace hf
