#include "model/pca/appearance_model.h"

#include <cassert>

namespace hf::pca {

std::vector<int> unmasked_texels(const cv::Mat& mask) {
  assert(mask.type() == CV_8UC1);
  std::vector<int> out;
  for (int y = 0; y < mask.rows; ++y) {
    const uchar* p = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (p[x] == 0) out.push_back(y * mask.cols + x);
  }
  return out;
}

cv::Mat texels_to_image(const float* values, int channels, const std::vector<int>& texels, int size,
                        float fill) {
  cv::Mat img(size, size, CV_32FC(channels), cv::Scalar::all(fill));
  float* base = img.ptr<float>(0);  // continuous: freshly allocated
  for (std::size_t i = 0; i < texels.size(); ++i)
    for (int c = 0; c < channels; ++c)
      base[static_cast<std::size_t>(texels[i]) * channels + c] = values[i * channels + c];
  return img;
}

void image_to_texels(const cv::Mat& image, int channels, const std::vector<int>& texels,
                     float* out) {
  assert(image.type() == CV_32FC(channels));
  const int R = image.cols;
  if (image.isContinuous()) {  // the usual case: no division per texel
    const float* base = image.ptr<float>(0);
    for (std::size_t i = 0; i < texels.size(); ++i) {
      const float* p = base + static_cast<std::size_t>(texels[i]) * channels;
      for (int c = 0; c < channels; ++c) out[i * channels + c] = p[c];
    }
    return;
  }
  for (std::size_t i = 0; i < texels.size(); ++i) {
    const float* p =
        image.ptr<float>(texels[i] / R) + static_cast<std::size_t>(texels[i] % R) * channels;
    for (int c = 0; c < channels; ++c) out[i * channels + c] = p[c];
  }
}

cv::Mat mode_height_image(const AppearanceModel& m, int k) {
  return texels_to_image(m.height_modes.col(k).data(), 1, m.texels, m.image_size());
}
cv::Mat mode_texture_image(const AppearanceModel& m, int k) {
  return texels_to_image(m.texture_modes.col(k).data(), 3, m.texels, m.image_size());
}
cv::Mat mean_height_image(const AppearanceModel& m) {
  return texels_to_image(m.mean_height.data(), 1, m.texels, m.image_size());
}
cv::Mat mean_texture_image(const AppearanceModel& m) {
  return texels_to_image(m.mean_texture.data(), 3, m.texels, m.image_size());
}

}  // namespace hf::pca
