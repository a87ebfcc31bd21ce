// The synthetic 4D scanner: orchestration and files (synth.h).
#include "model/synth/synth.h"

#include <atomic>
#include <cstdio>
#include <chrono>
#include <mutex>

#include <tbb/parallel_for.h>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/synth/head.h"
#include "model/synth/performance.h"
#include "model/synth/raster.h"
#include "model/synth/skin.h"

namespace hf::synth {
namespace fs = std::filesystem;

Summary generate(const fs::path& out_dir, const Options& o, const Progress& progress) {
  auto t0 = std::chrono::steady_clock::now();
  Head head = load_head(o.head_glb);
  Rig rig = make_rig(head);
  { int nb=0; for (auto k: head.kind) nb += k==TriangleKind::InnerMouth; std::fprintf(stderr,"V %d F %d bag %d\n",(int)head.V.rows(),(int)head.F.rows(),nb);
    for (auto& f: head.features) { auto p=head.point(f.where); std::fprintf(stderr,"%s %.1f %.1f %.1f\n",f.name.c_str(),p.x(),p.y(),p.z()); } }
  std::vector<FrameState> perf = make_performance(o.frames, o.seed);
  SkinMaterial skin(head.anatomy, o.seed);
  const int W = o.texture_size, ss = 2;
  std::mutex mu;
  std::atomic<int> done{0};
  tbb::parallel_for(0, o.frames, [&](int f) {
    MatX3f V = deform(head, rig, perf[f]);
    MatX3f N = vertex_normals(V, head.F);
    CylRaster r = rasterise(V, head.F, head.cylinder, W * ss, W * ss);
    cv::Mat tex = render_texture(r, head, N, skin, ss);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    write_image_atomic(out_dir / name, tex);
    int d = ++done;
    std::lock_guard lock(mu);
    progress.step("synth", static_cast<double>(d) / o.frames);
  });
  Summary s;
  s.frames = o.frames;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace hf::synth
