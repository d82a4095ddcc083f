#include "training/real_pair_cache.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstring>

#include "storage/safetensors.h"
#include "util/error.h"

namespace sceneglue {
namespace {

template <typename T>
SafeTensor MakeTensor(DType dtype, std::vector<int64_t> shape, const std::vector<T>& values) {
  SafeTensor t;
  t.dtype = dtype;
  t.shape = std::move(shape);
  t.data.resize(values.size() * sizeof(T));
  std::memcpy(t.data.data(), values.data(), t.data.size());
  return t;
}

SafeTensor HalfTensor(std::vector<int64_t> shape, const std::vector<float>& values) {
  std::vector<uint16_t> bits(values.size());
  for (size_t i = 0; i < values.size(); ++i) bits[i] = cv::float16_t(values[i]).bits();
  return MakeTensor(DType::kF16, std::move(shape), bits);
}

}  // namespace

const std::vector<std::string>& PairCacheFieldNames() {
  static const std::vector<std::string> names = {"keypoints0",   "keypoints1", "scores0", "scores1",  "descriptors0",
                                                 "descriptors1", "gt0",        "gt1",     "in_view0", "in_view1"};
  return names;
}

void ToCanonicalFrame(float x, float y, int image_width, int image_height, int width, int height, float* out_x,
                      float* out_y) {
  double u = x, v = y, w = image_width, h = image_height;
  if ((image_height > image_width) != (height > width)) {
    // A quarter turn (SIFT descriptors are orientation-normalised, so the
    // turned image has the same descriptors): (x, y) -> (y, W - 1 - x).
    u = y;
    v = image_width - 1 - x;
    std::swap(w, h);
  }
  const double s = std::min(width / w, height / h);
  *out_x = static_cast<float>((u - w / 2.0) * s + width / 2.0);
  *out_y = static_cast<float>((v - h / 2.0) * s + height / 2.0);
}

void WriteRealPairCache(const std::string& path, const std::vector<RealPairCacheEntry>& entries, int width, int height,
                        const std::string& signature) {
  SG_CHECK(!entries.empty(), path, ": no real pairs to write");
  SG_CHECK(width > 0 && height > 0, path, ": bad canonical frame ", width, "x", height);
  const int64_t p = static_cast<int64_t>(entries.size());
  const int64_t k = static_cast<int64_t>(entries[0].labels->keypoints0.size());
  const int64_t d = entries[0].features0->descriptor_dim;
  std::vector<float> keypoints[2], scores[2], descriptors[2], in_view[2];
  std::vector<int64_t> gt[2];
  for (int s = 0; s < 2; ++s) {
    keypoints[s].reserve(p * k * 2);
    descriptors[s].assign(p * d * k, 0.0f);
  }
  for (int64_t e = 0; e < p; ++e) {
    const RealPairLabels& labels = *entries[e].labels;
    const ImageFeatures* f[2] = {entries[e].features0, entries[e].features1};
    const std::vector<int>* kept[2] = {&labels.keypoints0, &labels.keypoints1};
    const std::vector<int32_t>* matches[2] = {&labels.matches0, &labels.matches1};
    const std::vector<uint8_t>* visible[2] = {&labels.in_view0, &labels.in_view1};
    for (int s = 0; s < 2; ++s) {
      SG_CHECK(static_cast<int64_t>(kept[s]->size()) == k && f[s]->descriptor_dim == d, path, ": pair ", labels.name0,
               " ", labels.name1, " has ", kept[s]->size(), " keypoints of dimension ", f[s]->descriptor_dim,
               ", the others ", k, " of ", d);
      for (int64_t j = 0; j < k; ++j) {
        const int i = (*kept[s])[j];
        float x, y;
        ToCanonicalFrame(f[s]->keypoints[2 * i], f[s]->keypoints[2 * i + 1], f[s]->width, f[s]->height, width, height,
                         &x, &y);
        keypoints[s].push_back(x);
        keypoints[s].push_back(y);
        scores[s].push_back(f[s]->scores[i]);
        // [D x K] per pair: channel-first, as the network takes them.
        for (int64_t c = 0; c < d; ++c) descriptors[s][(e * d + c) * k + j] = f[s]->descriptors[i * d + c];
        gt[s].push_back((*matches[s])[j]);
        in_view[s].push_back((*visible[s])[j]);
      }
    }
  }
  const auto& names = PairCacheFieldNames();
  std::vector<std::pair<std::string, SafeTensor>> tensors;
  for (int s = 0; s < 2; ++s) tensors.emplace_back(names[0 + s], MakeTensor(DType::kF32, {p, k, 2}, keypoints[s]));
  for (int s = 0; s < 2; ++s) tensors.emplace_back(names[2 + s], MakeTensor(DType::kF32, {p, k}, scores[s]));
  for (int s = 0; s < 2; ++s) tensors.emplace_back(names[4 + s], HalfTensor({p, d, k}, descriptors[s]));
  for (int s = 0; s < 2; ++s) tensors.emplace_back(names[6 + s], MakeTensor(DType::kI64, {p, k}, gt[s]));
  for (int s = 0; s < 2; ++s) tensors.emplace_back(names[8 + s], HalfTensor({p, k}, in_view[s]));
  WriteSafetensors(path, tensors,
                   {{"signature", signature},
                    {"width", std::to_string(width)},
                    {"height", std::to_string(height)},
                    {"kind", "real"}});
}

}  // namespace sceneglue
