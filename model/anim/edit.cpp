#include "model/anim/edit.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hf::anim {
namespace {

Curve& curve_for(Animation& a, const Target& t) {
  if (Curve* c = a.find(t)) return *c;
  Curve c;
  c.target = t;
  const auto at = std::lower_bound(a.curves.begin(), a.curves.end(), t,
                                   [](const Curve& x, const Target& y) { return x.target < y; });
  return *a.curves.insert(at, c);
}

void put_key(Curve& c, double t, double v) {
  if (const int i = key_at(c, t); i >= 0) {
    c.keys[i].v = v;
    return;
  }
  const auto at = std::lower_bound(c.keys.begin(), c.keys.end(), t,
                                   [](const Key& k, double x) { return k.t < x; });
  c.keys.insert(at, Key{t, v});
}

void drop_empty(Animation& a) {
  a.curves.erase(std::remove_if(a.curves.begin(), a.curves.end(),
                                [](const Curve& c) { return c.keys.empty(); }),
                 a.curves.end());
}

}  // namespace

int key_at(const Curve& c, double t) {
  for (size_t i = 0; i < c.keys.size(); ++i)
    if (std::abs(c.keys[i].t - t) < kTimeEpsilon) return static_cast<int>(i);
  return -1;
}

void KeyEditor::commit(Animation next) {
  if (next == anim_) return;
  undo_.push_back(std::move(anim_));
  anim_ = std::move(next);
  redo_.clear();
  ++version_;
}

void KeyEditor::replace(Animation a) { commit(std::move(a)); }

void KeyEditor::set_key(const Target& target, double t, double v) { set_keys({{target, v}}, t); }

void KeyEditor::set_keys(const std::vector<std::pair<Target, double>>& values, double t) {
  Animation next = anim_;
  t = std::max(0.0, t);
  for (const auto& [target, v] : values) put_key(curve_for(next, target), t, v);
  commit(std::move(next));
}

bool KeyEditor::delete_key(const Target& target, double t) {
  Animation next = anim_;
  Curve* c = next.find(target);
  const int i = c ? key_at(*c, t) : -1;
  if (i < 0) return false;
  c->keys.erase(c->keys.begin() + i);
  drop_empty(next);
  commit(std::move(next));
  return true;
}

bool KeyEditor::move_key(const Target& target, double from, double to) {
  Animation next = anim_;
  Curve* c = next.find(target);
  const int i = c ? key_at(*c, from) : -1;
  if (i < 0) return false;
  const double v = c->keys[i].v;
  c->keys.erase(c->keys.begin() + i);
  put_key(*c, std::max(0.0, to), v);
  commit(std::move(next));
  return true;
}

int KeyEditor::copy_keys(double from, double to) {
  Animation next = anim_;
  int n = 0;
  for (Curve& c : next.curves)
    if (const int i = key_at(c, from); i >= 0) {
      put_key(c, std::max(0.0, to), c.keys[i].v);
      ++n;
    }
  commit(std::move(next));
  return n;
}

void KeyEditor::set_interpolation(const Target& target, Interpolation i) {
  Animation next = anim_;
  if (Curve* c = next.find(target)) c->interpolation = i;
  commit(std::move(next));
}

void KeyEditor::set_fps(double fps) {
  assert(fps > 0);
  Animation next = anim_;
  next.fps = fps;
  commit(std::move(next));
}

void KeyEditor::set_presets(std::vector<Preset> presets) {
  Animation next = anim_;
  next.presets = std::move(presets);
  commit(std::move(next));
}

void KeyEditor::replace_range(const Target& target, double t0, double t1,
                              const std::vector<Key>& keys, Interpolation i) {
  Animation next = anim_;
  Curve& c = curve_for(next, target);
  const bool fresh = c.keys.empty();
  c.keys.erase(std::remove_if(c.keys.begin(), c.keys.end(),
                              [&](const Key& k) {
                                return k.t >= t0 - kTimeEpsilon && k.t <= t1 + kTimeEpsilon;
                              }),
               c.keys.end());
  for (const Key& k : keys) put_key(c, k.t, k.v);
  if (fresh) c.interpolation = i;
  drop_empty(next);
  commit(std::move(next));
}

void KeyEditor::undo() {
  if (undo_.empty()) return;
  redo_.push_back(std::move(anim_));
  anim_ = std::move(undo_.back());
  undo_.pop_back();
  ++version_;
}

void KeyEditor::redo() {
  if (redo_.empty()) return;
  undo_.push_back(std::move(anim_));
  anim_ = std::move(redo_.back());
  redo_.pop_back();
  ++version_;
}

void Transport::advance(double dt, double duration) {
  if (!playing) return;
  time += dt * speed;
  if (duration <= 0) {
    time = 0;
    playing = false;
  } else if (time >= duration) {
    if (loop) {
      time = std::fmod(time, duration);
    } else {
      time = duration;
      playing = false;
    }
  }
}

std::vector<Key> simplify(const std::vector<Key>& samples, double tolerance,
                          Interpolation interpolation, const std::vector<Key>& around) {
  if (samples.size() <= 2) return samples;
  const auto before = std::find_if(around.begin(), around.end(),
                                   [&](const Key& k) { return k.t > samples.front().t; });
  // Indices of the samples kept as keys, in order.
  std::vector<size_t> kept = {0, samples.size() - 1};
  Curve c;
  c.interpolation = interpolation;
  for (;;) {
    c.keys.assign(around.begin(), before);
    for (size_t i : kept) c.keys.push_back(samples[i]);
    for (auto k = before; k != around.end(); ++k)
      if (k->t > samples.back().t) c.keys.push_back(*k);
    double worst = tolerance;
    size_t at = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      const double e = std::abs(evaluate(c, samples[i].t) - samples[i].v);
      if (e > worst) {
        worst = e;
        at = i;
      }
    }
    if (at == 0) {
      std::vector<Key> keys;
      for (size_t i : kept) keys.push_back(samples[i]);
      return keys;
    }
    kept.insert(std::lower_bound(kept.begin(), kept.end(), at), at);
  }
}

void Recorder::sample(const Target& target, double t, double v) {
  if (!recording_) return;
  std::vector<Key>& s = samples_[target];
  if (!s.empty() && t <= s.back().t + kTimeEpsilon) {
    if (std::abs(t - s.back().t) < kTimeEpsilon) s.back().v = v;  // the same frame again
    return;  // a wrapped loop or a step back: the take ends at its latest time
  }
  s.push_back({t, v});
}

int Recorder::stop(KeyEditor& editor) {
  recording_ = false;
  int n = 0;
  for (const auto& [target, s] : samples_) {
    if (s.empty()) continue;
    // The curve's keys outside the take stay: the take is fitted with them.
    std::vector<Key> around;
    const Curve* c = editor.animation().find(target);
    if (c)
      for (const Key& k : c->keys)
        if (k.t < s.front().t - kTimeEpsilon || k.t > s.back().t + kTimeEpsilon)
          around.push_back(k);
    const Interpolation i = c ? c->interpolation : interpolation;
    const std::vector<Key> keys = simplify(s, tolerance, i, around);
    editor.replace_range(target, s.front().t, s.back().t, keys, i);
    n += static_cast<int>(keys.size());
  }
  samples_.clear();
  return n;
}

}  // namespace hf::anim
