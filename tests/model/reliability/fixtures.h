#pragma once
// Fixtures of the reliability tests: a small generated scan folder with
// exactly known landmark tracks, to be edited into degenerate cases.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/scan/mesh_io.h"
#include "model/track/tracks.h"
#include "tests/model/geom/fixtures.h"

namespace hf::test {

inline std::string frame_stem(int f) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d", f);
  return name;
}

// A small generated scan folder with exactly known landmark tracks: a dome
// (80 mm sphere cap) whose bump grows and shrinks per frame, seen
// orthographically, so each landmark keeps its texture pixel. `bumps[f]` is
// frame f's bump amplitude (mm); equal amplitudes give identical frames.
struct Dome {
  geom::test::OrthoUV ortho;
  std::filesystem::path scan, tracks;
  int frames = 0;
  int landmarks = 0;
};

inline Dome write_dome(const std::filesystem::path& root, const std::vector<double>& bumps,
                       int size = 128) {
  Dome d;
  d.ortho.size = size;
  d.scan = root / "scan";
  d.tracks = root / "tracks.json";
  d.frames = static_cast<int>(bumps.size());
  cv::Mat noise(size / 8, size / 8, CV_8UC3);
  cv::RNG rng(17);
  rng.fill(noise, cv::RNG::UNIFORM, 30, 225);
  cv::Mat tex;
  cv::resize(noise, tex, {size, size}, 0, 0, cv::INTER_CUBIC);
  for (int f = 0; f < d.frames; ++f) {
    double a = bumps[static_cast<std::size_t>(f)];
    auto z = [a](float x, float y) {
      return geom::test::sphere_z(x, y) +
             static_cast<float>(a) *
                 std::exp(-((x - 10) * (x - 10) + (y - 5) * (y - 5)) / (2 * 8.f * 8.f));
    };
    Mesh m = geom::test::height_field_mesh(z, 45.f, 3.f, d.ortho);
    write_obj(d.scan / (frame_stem(f) + ".obj"), m, frame_stem(f) + ".png");
    write_image_atomic(d.scan / (frame_stem(f) + ".png"), tex);
  }
  MatX2f px = geom::test::to_pixels(geom::test::jittered_disc(30.f, 12.f, 1.5f, 3), d.ortho);
  d.landmarks = static_cast<int>(px.rows());
  track::Tracks t;
  t.num_frames = d.frames;
  t.image_width = t.image_height = size;
  for (Eigen::Index i = 0; i < px.rows(); ++i) {
    track::Track tr;
    tr.name = std::to_string(i);
    tr.name.insert(tr.name.begin(),
                   'p');  // not "p" + ...: a GCC 12 -Wstringop-overflow false alarm
    tr.kind = track::LandmarkKind::Hand;
    tr.px.assign(static_cast<std::size_t>(d.frames), px.row(i).transpose());
    tr.confidence.assign(static_cast<std::size_t>(d.frames), 1.f);
    t.tracks.push_back(tr);
  }
  track::write_tracks(d.tracks, t);
  return d;
}

inline std::vector<double> varied(int n) {
  std::vector<double> a;
  for (int f = 0; f < n; ++f) a.push_back(3.0 * std::sin(1.3 * f + 0.4));
  return a;
}

}  // namespace hf::test
