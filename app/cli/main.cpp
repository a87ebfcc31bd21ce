// heightface-cli: the pipeline from the command line. Each command lives in
// its own cmd_<name>.cpp and registers itself; this file only dispatches.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "app/cli/cli.h"
#include "model/core/error.h"

namespace hf::cli {

namespace {
std::vector<const Command*>& registry() {
  static std::vector<const Command*> r;
  return r;
}
}  // namespace

Command::Command(const char* n, const char* s, const char* h, Fn f, int o)
    : name(n), summary(s), help(h), fn(f), order(o) {
  registry().push_back(this);
}
const std::vector<const Command*>& commands() {
  auto& r = registry();
  std::stable_sort(r.begin(), r.end(), [](auto* a, auto* b) { return a->order < b->order; });
  return r;
}
void print_json(const std::string& json_text) { std::printf("%s\n", json_text.c_str()); }

}  // namespace hf::cli

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "heightface-cli: build compact 3D facial appearance models from 4D scans\n\n"
               "usage: heightface-cli [--quiet] [--json] COMMAND [ARGS...]\n"
               "       heightface-cli COMMAND --help\n\ncommands:\n");
  for (const auto* c : hf::cli::commands()) std::fprintf(out, "  %-10s %s\n", c->name, c->summary);
  std::fprintf(out,
               "\nglobal options:\n"
               "  --quiet    no progress output\n"
               "  --json     print a machine-readable summary on stdout\n"
               "  --help     this text\n\n"
               "exit status: 0 success, 1 an error in the input (the message says what to do),\n"
               "             2 bad usage\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hf::cli;
  cv::setNumThreads(0);  // our own loops parallelise; avoid oversubscription
  Globals g;
  std::vector<std::string> rest;
  const Command* cmd = nullptr;
  bool want_help = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (!cmd && (a == "--quiet" || a == "-q"))
      g.quiet = true;
    else if (!cmd && a == "--json")
      g.json = true;
    else if (a == "--help" || a == "-h")
      want_help = true;
    else if (!cmd && a == "--version") {
      std::printf("heightface-cli 0.1.0\n");
      return kOk;
    } else if (!cmd) {
      for (const auto* c : commands())
        if (a == c->name) cmd = c;
      if (!cmd) {
        std::fprintf(stderr, "heightface-cli: unknown command '%s'\n\n", a.c_str());
        print_usage(stderr);
        return kUsage;
      }
    } else {
      if (a == "--quiet")
        g.quiet = true;
      else if (a == "--json")
        g.json = true;
      else
        rest.push_back(a);
    }
  }
  if (!cmd) {
    print_usage(want_help ? stdout : stderr);
    return want_help ? kOk : kUsage;
  }
  if (want_help) {
    std::printf("%s", cmd->help);
    return kOk;
  }
  try {
    int rc = cmd->fn(rest, g);
    finish_progress(g);
    return rc;
  } catch (const UsageError& e) {
    finish_progress(g);
    std::fprintf(stderr, "heightface-cli %s: %s\n\n%s", cmd->name, e.what(), cmd->help);
    return kUsage;
  } catch (const hf::Cancelled& e) {
    finish_progress(g);
    std::fprintf(stderr, "heightface-cli %s: cancelled\n", cmd->name);
    return kUserError;
  } catch (const hf::Error& e) {
    finish_progress(g);
    std::fprintf(stderr, "heightface-cli %s: error: %s\n", cmd->name, e.what());
    return kUserError;
  } catch (const std::exception& e) {
    finish_progress(g);
    std::fprintf(stderr,
                 "heightface-cli %s: internal error: %s\n(please report this with the input that "
                 "caused it)\n",
                 cmd->name, e.what());
    return 3;
  }
}
