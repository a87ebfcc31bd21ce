// Command-line options of the GUI.
#include <cstdlib>
#include <string>

#include "app/session/session.h"
#include "model/core/error.h"

namespace hf::gui {

CommandLine parse_options(int argc, char** argv) {
  CommandLine cl;
  Options& o = cl.options;
  TestHooks& t = cl.hooks;
  auto value = [&](int& i, const std::string& flag) -> std::string {
    if (i + 1 >= argc) throw Error(flag + " needs a value");
    return argv[++i];
  };
  auto to_int = [](const std::string& s, const std::string& flag) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (!end || *end || s.empty()) throw Error(flag + ": '" + s + "' is not an integer");
    return static_cast<int>(v);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      cl.help = true;
      return cl;
    } else if (a == "--screenshot") {
      o.screenshot = value(i, a);
    } else if (a == "--frames" || a == "--after-frames") {
      o.frames = to_int(value(i, a), a);
      if (o.frames < 1) throw Error(a + " must be at least 1");
    } else if (a == "--lod") {
      o.lod = to_int(value(i, a), a);
      if (o.lod < 1 || o.lod > 64) throw Error("--lod must be between 1 and 64");
    } else if (a == "--sweep-mode") {
      t.sweep_mode = to_int(value(i, a), a);
      if (t.sweep_mode < 0) throw Error("--sweep-mode must be a mode index (0-based)");
    } else if (a == "--orbit") {
      t.orbit = true;
    } else if (a == "--keys") {
      o.keys = value(i, a);
    } else if (a == "--time") {
      const std::string v = value(i, a);
      char* end = nullptr;
      o.time = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(o.time >= 0)) throw Error("--time takes seconds >= 0");
    } else if (a == "--play") {
      o.play = true;
    } else if (a == "--auto-lod") {
      o.auto_lod = true;
    } else if (a == "--frame") {
      o.frame = to_int(value(i, a), a);
    } else if (a == "--mode" || a == "--control") {
      const std::string v = value(i, a);
      const char* what = a == "--mode" ? "mode" : "control";
      const auto eq = v.find('=');
      if (eq == std::string::npos)
        throw Error(a + " takes I=V (" + what + " index = standard deviations)");
      char* end = nullptr;
      const float sd = std::strtof(v.c_str() + eq + 1, &end);
      if (!end || *end) throw Error(a + " " + v + ": the value is not a number");
      (a == "--mode" ? o.modes : o.controls).emplace_back(to_int(v.substr(0, eq), a), sd);
    } else if (a == "--size") {
      const std::string v = value(i, a);
      const auto x = v.find('x');
      if (x == std::string::npos) throw Error("--size takes WxH, e.g. 1280x720");
      o.width = to_int(v.substr(0, x), a);
      o.height = to_int(v.substr(x + 1), a);
      if (o.width < 320 || o.height < 240) throw Error("--size must be at least 320x240");
    } else if (a == "--export") {
      o.export_path = value(i, a);
    } else if (a == "--export-options") {
      o.export_options = value(i, a);
      exports::parse_export_options(o.export_options);  // reject bad options now
    } else if (a == "--autosave") {
      t.autosave_batch = true;
    } else if (a == "--recover") {
      const std::string v = value(i, a);
      if (v == "yes")
        t.recover = TestHooks::Recover::Yes;
      else if (v == "no")
        t.recover = TestHooks::Recover::No;
      else if (v == "ask")
        t.recover = TestHooks::Recover::Ask;
      else
        throw Error("--recover takes yes, no or ask");
    } else if (a == "--view") {
      o.view = parse_view_settings(value(i, a));
    } else if (a == "--split") {
      o.split = true;
    } else if (a == "--headless") {
      o.headless = true;
    } else if (a == "--msaa") {
      const std::string v = value(i, a);
      o.msaa = v == "auto" ? -1 : to_int(v, a);
      if (o.msaa < -1 || o.msaa > 16) throw Error("--msaa must be auto or between 0 and 16");
    } else if (a == "--stats") {
      t.stats = value(i, a);
    } else if (a == "--drag-landmark") {
      // NAME:FRAME:X,Y (the name may not hold ':')
      const std::string v = value(i, a);
      const auto c1 = v.find(':'), c2 = v.find(':', c1 == std::string::npos ? c1 : c1 + 1);
      const auto comma = v.find(',', c2 == std::string::npos ? c2 : c2 + 1);
      if (c1 == std::string::npos || c2 == std::string::npos || comma == std::string::npos)
        throw Error("--drag-landmark takes NAME:FRAME:X,Y (texture pixels), got '" + v + "'");
      LandmarkDrag d;
      d.name = v.substr(0, c1);
      d.frame = to_int(v.substr(c1 + 1, c2 - c1 - 1), a);
      char* end = nullptr;
      const std::string xs = v.substr(c2 + 1, comma - c2 - 1), ys = v.substr(comma + 1);
      d.x = std::strtof(xs.c_str(), &end);
      if (xs.empty() || *end) throw Error("--drag-landmark " + v + ": X is not a number");
      d.y = std::strtof(ys.c_str(), &end);
      if (ys.empty() || *end) throw Error("--drag-landmark " + v + ": Y is not a number");
      t.drags.push_back(d);
    } else if (!a.empty() && a[0] == '-') {
      throw Error("unknown option " + a);
    } else if (o.input.empty()) {
      o.input = a;
    } else {
      throw Error("one folder only (got " + o.input.string() + " and " + a + ")");
    }
  }
  if ((o.time >= 0 || o.play) && o.keys.empty()) throw Error("--time and --play need --keys FILE");
  if (o.headless && o.screenshot.empty() && t.stats.empty())
    throw Error(
        "--headless needs --screenshot FILE or --stats FILE (there is no window to look at)");
  return cl;
}

}  // namespace hf::gui
