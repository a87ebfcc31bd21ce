#pragma once
// The GUI tests' handles: a small scan folder with its model built once per
// test process (synthetic, 6 frames, R = 64), and a runner for the GUI
// binary (windowed under Xvfb when there is no display, or --headless) that
// returns its exit status, output, --stats JSON and --screenshot image.
#ifdef HEIGHTFACE_GUI_PATH
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>

#include "tests/app/pixel_diff.h"
#include "tests/app/small_scan.h"
#include "tests/helpers.h"

namespace hf::test::gui {

namespace fs = std::filesystem;

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The window size every test uses: the 3D view lies between the panel
// columns (360 px left, 330 px right).
inline constexpr int kWidth = 1024, kHeight = 640;
// The 3D view's pixels below the collapsed landmark editor's title bar.
inline cv::Rect view_rect() { return cv::Rect(362, 60, kWidth - 330 - 362, kHeight - 60); }

// Whether windowed runs can get an X display (a real one or xvfb-run).
inline bool have_display() {
  const char* d = std::getenv("DISPLAY");
  return (d && *d) || std::system("command -v xvfb-run > /dev/null 2>&1") == 0;
}

struct GuiRun {
  int status = -1;
  std::string output;
  nlohmann::json stats;
  cv::Mat shot;  // CV_8UC3 BGR, empty when none was written
};

// Runs `heightface INPUT ARGS --size 1024x640 --frames 3 --screenshot --stats`
// in `work` (a folder of the caller's), windowed or headless.
inline GuiRun run_gui(const fs::path& input, const std::string& args, const fs::path& work,
                      bool headless, const std::string& label = "run") {
  const fs::path shot = work / (label + ".png"), stats = work / (label + ".json"),
                 log = work / (label + ".log");
  std::string cmd = std::string(HEIGHTFACE_GUI_PATH) + " " + quote(input.string()) + " " + args +
                    " --size " + std::to_string(kWidth) + "x" + std::to_string(kHeight) +
                    " --screenshot " + quote(shot.string()) + " --stats " + quote(stats.string());
  if (args.find("--frames") == std::string::npos) cmd += " --frames 3";
  if (headless) {
    cmd += " --headless";
  } else {
    const char* d = std::getenv("DISPLAY");
    if (!(d && *d)) cmd = "xvfb-run -a -s '-screen 0 1280x800x24' " + cmd;
  }
  cmd += " > " + quote(log.string()) + " 2>&1";
  GuiRun r;
  // xvfb-run -a races other X servers starting at the same time (the display
  // it picked is gone when the app opens it): then the app never started, so
  // try again.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int st = std::system(cmd.c_str());
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.output = "$ " + cmd + "\n" + (fs::exists(log) ? hf::read_file(log) : std::string());
    const bool no_display = r.output.find("cannot initialise GLFW") != std::string::npos ||
                            r.output.find("xvfb-run: error") != std::string::npos;
    if (r.status == 0 || headless || !no_display) break;
    // The X server refused the connection (seen once with ctest -j2 under one
    // xvfb-run): give it a moment before the next try.
    std::this_thread::sleep_for(std::chrono::milliseconds(500 * (attempt + 1)));
  }
  if (fs::exists(stats)) r.stats = nlohmann::json::parse(hf::read_file(stats));
  if (fs::exists(shot)) r.shot = cv::imread(shot.string(), cv::IMREAD_COLOR);
  return r;
}

}  // namespace hf::test::gui
#endif
