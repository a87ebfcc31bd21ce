#include "app/cli/cli.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

namespace hf::cli {

Args::Args(const std::vector<std::string>& argv, const std::vector<std::string>& flags_with_value,
           const std::vector<std::string>& bool_flags) {
  auto takes_value = [&](const std::string& f) {
    return std::find(flags_with_value.begin(), flags_with_value.end(), f) != flags_with_value.end();
  };
  auto is_bool = [&](const std::string& f) {
    return std::find(bool_flags.begin(), bool_flags.end(), f) != bool_flags.end();
  };
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(a[1]) || a[1] == '.'))) {
      std::string name = a, value;
      bool has_eq = false;
      if (auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        has_eq = true;
      }
      if (takes_value(name)) {
        if (!has_eq) {
          if (i + 1 >= argv.size()) throw UsageError(name + " needs a value");
          value = argv[++i];
        }
        values_[name] = value;
      } else if (is_bool(name) && !has_eq) {
        bools_[name] = true;
      } else {
        throw UsageError("unknown option " + name);
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::positional_at(size_t i, const char* what) const {
  if (i >= positional_.size()) throw UsageError(std::string("missing ") + what);
  return positional_[i];
}
bool Args::has(const std::string& flag) const { return bools_.count(flag) || values_.count(flag); }
std::optional<std::string> Args::get(const std::string& flag) const {
  auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}
std::string Args::get_or(const std::string& flag, const std::string& fallback) const {
  return get(flag).value_or(fallback);
}
int Args::get_int(const std::string& flag, int fallback) const {
  auto v = get(flag);
  if (!v) return fallback;
  try {
    size_t used = 0;
    long long x = std::stoll(*v, &used);
    if (used != v->size() || x < INT32_MIN || x > INT32_MAX) throw std::invalid_argument("");
    return static_cast<int>(x);
  } catch (const std::exception&) {
    throw UsageError(flag + " expects an integer, got '" + *v + "'");
  }
}
double Args::get_double(const std::string& flag, double fallback) const {
  auto v = get(flag);
  if (!v) return fallback;
  try {
    size_t used = 0;
    double x = std::stod(*v, &used);
    if (used != v->size() || !std::isfinite(x)) throw std::invalid_argument("");
    return x;
  } catch (const std::exception&) {
    throw UsageError(flag + " expects a number, got '" + *v + "'");
  }
}

namespace {
struct BarState {
  std::mutex mu;
  std::string stage;
  int last_decile = -1;
  bool drawn = false;
  std::chrono::steady_clock::time_point last_draw{};
};
BarState& bar() {
  static BarState s;
  return s;
}
}  // namespace

namespace {
std::atomic<bool> g_cancel{false};
extern "C" void on_sigint(int) {
  // First Ctrl-C asks the running stage to stop cleanly (files stay whole);
  // a second one kills the process the usual way.
  if (g_cancel.exchange(true)) {
    ::signal(SIGINT, SIG_DFL);
    ::raise(SIGINT);
  }
}
}  // namespace

const std::atomic<bool>* cancel_flag() {
  static bool installed = [] {
    ::signal(SIGINT, on_sigint);
    ::signal(SIGTERM, on_sigint);
    return true;
  }();
  (void)installed;
  return &g_cancel;
}

Progress make_progress(const Globals& g) {
  if (g.quiet) return Progress(nullptr, cancel_flag());
  const bool tty = ::isatty(STDERR_FILENO);
  return Progress(
      [tty](std::string_view stage, double f) {
        BarState& b = bar();
        std::lock_guard lock(b.mu);
        f = std::clamp(f, 0.0, 1.0);
        if (stage != b.stage) {
          if (b.drawn && tty) std::fputc('\n', stderr);
          b.stage = std::string(stage);
          b.last_decile = -1;
          b.drawn = false;
        }
        if (tty) {
          auto now = std::chrono::steady_clock::now();
          if (f < 1.0 && b.drawn && now - b.last_draw < std::chrono::milliseconds(50)) return;
          b.last_draw = now;
          const int width = 30;
          int filled = static_cast<int>(std::lround(f * width));
          std::fprintf(stderr, "\r%-24.24s [%s%s] %3d%%", b.stage.c_str(),
                       std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                       static_cast<int>(std::lround(f * 100)));
          b.drawn = true;
        } else {
          int decile = static_cast<int>(f * 10);
          if (decile != b.last_decile) {
            b.last_decile = decile;
            std::fprintf(stderr, "%s: %d%%\n", b.stage.c_str(), decile * 10);
          }
        }
        std::fflush(stderr);
      },
      cancel_flag());
}

void finish_progress(const Globals& g) {
  BarState& b = bar();
  std::lock_guard lock(b.mu);
  if (!g.quiet && b.drawn && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  b.drawn = false;
  b.stage.clear();
}

}  // namespace hf::cli
