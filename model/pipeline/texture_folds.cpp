#include "model/pipeline/texture_folds.h"

#include <algorithm>
#include <unordered_map>

#include "model/core/error.h"
#include "model/geom/coarse.h"

namespace hf::pipeline {

std::vector<char> unfold_movable(const std::vector<const track::Track*>& kept, int frame,
                                 int num_vertices) {
  std::vector<char> movable(static_cast<std::size_t>(num_vertices), 0);
  const int L = std::min(num_vertices, static_cast<int>(kept.size()));
  for (int v = 0; v < L; ++v) {
    const track::Track& t = *kept[static_cast<std::size_t>(v)];
    movable[static_cast<std::size_t>(v)] =
        t.kind == track::LandmarkKind::Auto &&
        std::binary_search(t.weak_frames.begin(), t.weak_frames.end(), frame) &&
        !std::binary_search(t.locks.begin(), t.locks.end(), frame);
  }
  return movable;
}

TextureFolds texture_folds(const track::Tracks& tracks, const geom::CoarseTopology& topology,
                           const std::vector<std::string>& names) {
  const int V = topology.num_landmarks();
  if (static_cast<int>(names.size()) < V)
    throw Error("the model names " + std::to_string(names.size()) + " of its " + std::to_string(V) +
                " coarse vertices; rebuild it");
  std::unordered_map<std::string, int> by_name;
  for (std::size_t i = 0; i < tracks.tracks.size(); ++i)
    if (tracks.tracks[i].status == track::TrackStatus::Kept)
      by_name.emplace(tracks.tracks[i].name, static_cast<int>(i));
  TextureFolds out;
  out.track_of_vertex.assign(static_cast<std::size_t>(V), -1);
  // The landmarks come first, then the Steiner vertices ("steiner N").
  int L = 0;
  while (L < V && names[static_cast<std::size_t>(L)].rfind("steiner ", 0) != 0) ++L;
  std::vector<const track::Track*> kept;
  for (int v = 0; v < L; ++v) {
    auto it = by_name.find(names[static_cast<std::size_t>(v)]);
    if (it == by_name.end())
      throw Error("the model's landmark \"" + names[static_cast<std::size_t>(v)] +
                  "\" is not a kept track of the tracks file; rebuild the model from it");
    const track::Track& t = tracks.tracks[static_cast<std::size_t>(it->second)];
    if (static_cast<int>(t.px.size()) != tracks.num_frames)
      throw Error("landmark \"" + t.name + "\" has " + std::to_string(t.px.size()) +
                  " positions for " + std::to_string(tracks.num_frames) + " frames");
    kept.push_back(&t);
    out.track_of_vertex[static_cast<std::size_t>(v)] = it->second;
  }
  // The triangles among the landmarks alone.
  geom::CoarseTopology sub = topology;
  std::vector<int> index;  // sub's triangle -> topology's
  for (int t = 0; t < topology.num_triangles(); ++t)
    if (topology.triangles.row(t).maxCoeff() < L) index.push_back(t);
  sub.triangles.resize(static_cast<Eigen::Index>(index.size()), 3);
  for (std::size_t k = 0; k < index.size(); ++k)
    sub.triangles.row(static_cast<Eigen::Index>(k)) = topology.triangles.row(index[k]);
  sub.mean_px = topology.mean_px.topRows(L);

  out.triangles.resize(static_cast<std::size_t>(tracks.num_frames));
  MatX2f p(L, 2);
  std::vector<int> left;
  for (int f = 0; f < tracks.num_frames; ++f) {
    for (int v = 0; v < L; ++v)
      p.row(v) = kept[static_cast<std::size_t>(v)]->px[static_cast<std::size_t>(f)].transpose();
    geom::unfold_coarse_frame(p, sub, unfold_movable(kept, f, L), 0.25f, 50, &left);
    std::vector<int>& here = out.triangles[static_cast<std::size_t>(f)];
    for (int t : left) here.push_back(index[static_cast<std::size_t>(t)]);
    if (!here.empty()) out.frames.push_back(f);
  }
  return out;
}

}  // namespace hf::pipeline
