#pragma once
// Every reader Heightface has, as one fuzz entry point each: the bytes of a
// file in, and either a parsed value whose promises hold or an hf::Error
// out. A broken promise (an index out of range, a value that does not
// survive a round trip) throws FuzzFailure, which libFuzzer reports as a
// crash and the test suite as a failure.
//
// Used twice: tests/fuzz/<name>.cpp wraps one of these as a libFuzzer target
// (clang, .ci/fuzz.sh), and tests/model/reliability/fuzz_replay.cpp replays
// every corpus and regression file through all of them in every build. The
// readers are in targets.cpp, compiled once for all the targets.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace hf::fuzz {

struct FuzzFailure : std::logic_error {
  using std::logic_error::logic_error;
};

void obj(std::string_view bytes);
void ply(std::string_view bytes);
void landmarks_json(std::string_view bytes);
void pts(std::string_view bytes);
void sequence_json(std::string_view bytes);
void model_json(std::string_view bytes);
// The tracks file is also the project file (landmark edits and locks live in
// it): what it parses to must survive writing and reading back.
void tracks_json(std::string_view bytes);
void gltf_import(std::string_view bytes);
// A camera rig's cameras.json (ingest of camera folders).
void cameras_json(std::string_view bytes);
// The parameter track that drives an export (heightface-params): what it
// parses to must survive writing and reading back.
void param_track(std::string_view bytes);
// The keyframe file (heightface-keys): what it parses to must evaluate
// within its keys' range, sample to duration * fps + 1 frames and survive
// writing and reading back.
void keys_json(std::string_view bytes);

// The model folder: a small valid model (16^2, 3 modes, masked fill and Gram
// matrices) is saved once per process into a temporary folder; an input
// replaces one of its files (the first byte picks which, in name order; the
// rest is the content) and the folder is loaded.
struct ModelFolder {
  std::filesystem::path base, work;
  std::vector<std::filesystem::path> files;  // relative to base, sorted
};
const ModelFolder& model_folder_fixture();
void model_folder(std::string_view bytes);

struct Target {
  const char* name;  // tests/fuzz/<name>.cpp, corpus/<name>/, regressions/<name>/
  std::function<void(std::string_view)> read;
};
const std::vector<Target>& targets();

// One input: the reader either succeeds or throws hf::Error (caught); a
// FuzzFailure or any other exception escapes.
void run(const std::function<void(std::string_view)>& read, std::string_view bytes);

}  // namespace hf::fuzz

// The libFuzzer entry point of tests/fuzz/<name>.cpp.
#define HF_FUZZ_TARGET(reader)                                                                    \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {                       \
    hf::fuzz::run(hf::fuzz::reader, std::string_view(reinterpret_cast<const char*>(data), size)); \
    return 0;                                                                                     \
  }
