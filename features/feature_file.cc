#include "features/feature_file.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace sceneglue {
namespace {
// Beyond any camera: a guard against garbage sizes in a file.
constexpr int kMaxImageSide = 1 << 20;
}  // namespace

void WriteImageFeatures(H5File& file, const std::string& image_name, const ImageFeatures& features,
                        const std::map<std::string, std::string>& attributes) {
  features.Check(image_name);
  const hsize_t n = features.Size();
  const hsize_t d = static_cast<hsize_t>(features.descriptor_dim);
  std::vector<float> transposed(n * d);  // [N x D] -> [D x N]
  for (hsize_t i = 0; i < n; ++i)
    for (hsize_t c = 0; c < d; ++c) transposed[c * n + i] = features.descriptors[i * d + c];
  file.WriteFloat(image_name, "keypoints", {n, 2}, features.keypoints.data());
  file.WriteFloat(image_name, "descriptors", {d, n}, transposed.data());
  file.WriteFloat(image_name, "scores", {n}, features.scores.data());
  const int64_t size[2] = {features.width, features.height};
  file.WriteInt64(image_name, "image_size", {2}, size);
  if (!features.scales.empty()) file.WriteFloat(image_name, "scales", {n}, features.scales.data());
  if (!features.orientations.empty()) file.WriteFloat(image_name, "orientations", {n}, features.orientations.data());
  for (const auto& [key, value] : attributes) file.WriteStringAttribute(image_name, key, value);
}

ImageFeatures ReadImageFeatures(const H5File& file, const std::string& image_name) {
  const std::string where = file.Path() + ": image '" + image_name + "'";
  SG_CHECK(file.Exists(image_name + "/keypoints"), where, " has no features (not extracted?)");
  ImageFeatures f;
  std::vector<hsize_t> shape;
  f.keypoints = file.ReadFloat(image_name + "/keypoints", &shape);
  SG_CHECK(shape.size() == 2 && shape[1] == 2, where, ": keypoints must be [N x 2]");
  const hsize_t n = shape[0];
  const std::vector<float> descriptors = file.ReadFloat(image_name + "/descriptors", &shape);
  SG_CHECK(shape.size() == 2 && shape[1] == n, where, ": descriptors must be [D x ", n, "]");
  const hsize_t d = shape[0];
  f.descriptor_dim = static_cast<int>(d);
  f.descriptors.resize(n * d);
  for (hsize_t c = 0; c < d; ++c)
    for (hsize_t i = 0; i < n; ++i) f.descriptors[i * d + c] = descriptors[c * n + i];
  if (file.Exists(image_name + "/scores")) {
    f.scores = file.ReadFloat(image_name + "/scores", &shape);
    SG_CHECK(f.scores.size() == n, where, ": ", f.scores.size(), " scores for ", n, " keypoints");
  } else {
    f.scores.assign(n, 1.f);  // some extractors store none
  }
  const std::vector<int64_t> size = file.ReadInt64(image_name + "/image_size", &shape);
  SG_CHECK(size.size() == 2, where, ": image_size must hold 2 values (W, H)");
  f.width = static_cast<int>(size[0]);
  f.height = static_cast<int>(size[1]);
  // Finite values only: NaN or infinite keypoints would reach matchers and COLMAP databases.
  for (const auto& [values, what] : {std::pair{&f.keypoints, "keypoints"}, std::pair{&f.descriptors, "descriptors"},
                                     std::pair{&f.scores, "scores"}}) {
    const auto bad = std::find_if(values->begin(), values->end(), [](float v) { return !std::isfinite(v); });
    SG_CHECK(bad == values->end(), where, ": ", what, " hold a non-finite value (", *bad, ") at index ",
             bad - values->begin());
  }
  SG_CHECK(f.width > 0 && f.height > 0 && f.width <= kMaxImageSide && f.height <= kMaxImageSide, where, ": image_size ",
           f.width, "x", f.height, " is not a plausible image size");
  // Keypoints lie in the image (pixel centres at integers: [-0.5, W - 0.5]); a margin of 1% + 2 px
  // allows for coordinates scaled back from a resized image. 1e30 is finite but no keypoint.
  const float margin_x = 0.01f * f.width + 2.f, margin_y = 0.01f * f.height + 2.f;
  for (hsize_t i = 0; i < n; ++i) {
    const float x = f.keypoints[2 * i], y = f.keypoints[2 * i + 1];
    SG_CHECK(x >= -0.5f - margin_x && x <= f.width - 0.5f + margin_x && y >= -0.5f - margin_y &&
                 y <= f.height - 0.5f + margin_y,
             where, ": keypoint ", i, " (", x, ", ", y, ") lies outside the ", f.width, "x", f.height, " image");
  }
  for (const char* optional : {"scales", "orientations"}) {
    if (!file.Exists(image_name + "/" + optional)) continue;
    std::vector<float> values = file.ReadFloat(image_name + "/" + optional, &shape);
    SG_CHECK(values.size() == n, where, ": ", optional, " has ", values.size(), " values for ", n, " keypoints");
    (std::string(optional) == "scales" ? f.scales : f.orientations) = std::move(values);
  }
  f.Check(where);
  return f;
}

FeatureFileReader::FeatureFileReader(const std::string& path) : file_(path, H5Mode::kReadOnly) {}

bool FeatureFileReader::Has(const std::string& image_name) const {
  return file_.Exists(image_name + "/" + kFeatureMarker);
}

}  // namespace sceneglue
