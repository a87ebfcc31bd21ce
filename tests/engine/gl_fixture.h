#pragma once
// The GL tests' shared context: one headless EGL context for the process,
// made current on first use (needs no X server).
#include "engine/gl/context.h"

namespace hf::test {

inline engine::HeadlessContext& gl() {
  static engine::HeadlessContext ctx;
  ctx.make_current();
  return ctx;
}

}  // namespace hf::test
