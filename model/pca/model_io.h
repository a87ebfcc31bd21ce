#pragma once
// The model folder (docs/model-format.md): model.json plus 16-bit PNG images
// of the mean and of every mode's texture and height, the mask, and the
// training Gram matrices (gram.bin). Written atomically as a whole folder;
// read back with every size checked.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "model/pca/appearance_model.h"

namespace hf::pca {

// A 16-bit PNG of the folder and how to decode it: value = offset + scale * q,
// q the stored 0..65535 sample.
struct ImageRef {
  std::string file;  // relative to the model folder
  double scale = 1.0, offset = 0.0;
};

// model.json parsed and checked, before the images are read.
struct ModelHeader {
  AppearanceModel model;  // everything but the mean/mode texel vectors, mask and texels
  std::string mask_file;
  ImageRef mean_texture, mean_height;
  std::vector<ImageRef> mode_texture, mode_height;  // K each
  std::string gram_file;                            // "" when absent
  std::string masked_fill_file;                     // "" when absent (older folders)
  int masked_fill_texels = 0;                       // T as model.json states it
  geom::SubstituteOptions masked_fill_options;      // those it was prepared with
  int num_texels = 0;                               // M as model.json states it
};

// An extra file saved inside the model folder with the model: an 8-bit image
// (for example mask_edited.png, the mask editor's mask carried to this model),
// encoded by the file's extension, or, when `image` is empty, `bytes` as they
// are (for example tracks.json, the tracks the model was built from).
struct ExtraFile {
  std::string file;  // relative to the model folder
  cv::Mat image;
  std::string bytes;
};

// Writes the model folder `dir` atomically: everything goes into a temporary
// sibling folder, which then replaces `dir` (an existing `dir` is removed
// only after the new one is in place). Throws hf::Error.
// model.masked_fill is written (masked_fill.bin) when it is prepared for the
// model's mask.
void save_model(const std::filesystem::path& dir, const AppearanceModel& model);
// The same with extra files written into the folder before it is swapped in.
void save_model(const std::filesystem::path& dir, const AppearanceModel& model,
                const std::vector<ExtraFile>& extra);

// Reads a model folder; checks the format version, every size and every
// image. Throws hf::Error naming the file and what is wrong. The prepared
// masked fill (masked_fill.bin) is read when model.json names it; a folder
// without it loads with model.masked_fill empty.
AppearanceModel load_model(const std::filesystem::path& dir);

// A model folder read in steps, for viewers that show the mean face before
// the modes are in (the GUI's start): read_model_start reads and checks
// model.json, the mask, the mean images, the Gram matrices and the masked
// fill; `model` is then complete except for height_modes and texture_modes,
// which are left empty (0 x 0; num_modes() is already K). read_model_mode
// decodes mode k's images (texture: 3M floats, BGR interleaved, in the
// order of model.texels; height: M floats) into the caller's buffers; either
// may be null. It is safe to call for different k from several threads.
// load_model(dir) is read_model_start followed by every mode. Both throw
// hf::Error as load_model does.
struct ModelReading {
  std::filesystem::path dir;
  ModelHeader header;     // image references (header.model is moved into `model`)
  AppearanceModel model;  // without mode images
};
ModelReading read_model_start(const std::filesystem::path& dir);
void read_model_mode(const ModelReading& reading, int k, float* texture, float* height);

// Parses model.json text; `name` is used in messages. Throws only hf::Error.
ModelHeader parse_model_json(std::string_view text, const std::filesystem::path& name);

// Quantisation of a float image (any channels) to 16 bits over its range at
// the unmasked texels (mask 0); `symmetric` centres zero at mid-grey (modes).
cv::Mat quantise16(const cv::Mat& image, const cv::Mat& mask, bool symmetric, ImageRef& ref);

}  // namespace hf::pca
