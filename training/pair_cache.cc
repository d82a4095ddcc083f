#include "training/pair_cache.h"

#include <atomic>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include "features/sift_extractor.h"
#include "matcher/torch_utils.h"
#include "training/real_pair_cache.h"
#include "training/rendered_training_pairs.h"
#include "util/error.h"
#include "util/parallel_for.h"
#include "util/progress.h"

namespace sceneglue {
namespace {

uint64_t MixSeed(uint64_t seed, uint64_t index) {
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + index + 1;
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  return x;
}

}  // namespace

std::string PairCacheSignature(const std::vector<std::string>& images, int count, const TrainingPairOptions& o,
                               uint64_t seed) {
  std::hash<std::string> hash;
  size_t h = 0;
  for (const auto& image : images) h = h * 31 + hash(image);
  std::string scales;
  for (double factor : o.descriptor_scales) scales += std::to_string(factor) + ",";
  // v2: random top-up keypoints are described at the median detected size
  // (v1 used twice that); v3: the in-view labels; older caches are regenerated.
  // Rendered pairs ("r<share>") only when asked for, so planar caches keep their signature.
  const std::string rendered = o.rendered_share > 0 ? ":r" + std::to_string(o.rendered_share) : "";
  return "v3:" + std::to_string(h) + ":" + std::to_string(count) + ":" + std::to_string(o.num_keypoints) + ":" +
         std::to_string(o.width) + "x" + std::to_string(o.height) + ":" + std::to_string(seed) + ":" + scales +
         (o.sampler == "narrow" ? "" : ":" + o.sampler) + rendered;
}

namespace {

// Pair i is rendered from a 3D scene with probability rendered_share, decided
// by (seed, i) alone so the mix does not depend on the thread schedule.
bool IsRenderedPair(const TrainingPairOptions& o, uint64_t seed, int i) {
  if (o.rendered_share <= 0) return false;
  constexpr uint64_t kRenderedStream = 0x5ce9e3d;  // keeps this draw independent of the pair's own seed
  return static_cast<double>(MixSeed(seed ^ kRenderedStream, i) >> 11) * 0x1.0p-53 < o.rendered_share;
}

// The photos textured onto pair i's scene: its own image and a few others
// spread through the list (a prime stride, so neighbours differ).
std::vector<cv::Mat> RenderedPairPhotos(const std::vector<std::string>& images, int i, const TrainingPairOptions& o) {
  constexpr size_t kStride = 7919;
  std::vector<cv::Mat> photos;
  for (int k = 0; k < kPhotosPerRenderedScene; ++k) {
    const std::string& path = images[(i + k * kStride) % images.size()];
    photos.push_back(PrepareTrainingImage(ReadGrayImage(path), o.width, o.height));
  }
  return photos;
}

std::vector<torch::Tensor*> Fields(PairCache& c) {
  return {&c.keypoints0,   &c.keypoints1, &c.scores0, &c.scores1,  &c.descriptors0,
          &c.descriptors1, &c.gt0,        &c.gt1,     &c.in_view0, &c.in_view1};
}

// Stored as float16 (exact for these values), read back as float32.
bool IsHalfField(const std::string& name) { return name.rfind("descriptors", 0) == 0 || name.rfind("in_view", 0) == 0; }

std::vector<const torch::Tensor*> Fields(const PairCache& c) {
  std::vector<const torch::Tensor*> out;
  for (torch::Tensor* t : Fields(const_cast<PairCache&>(c))) out.push_back(t);
  return out;
}

void ReadFields(const SafetensorsFile& file, PairCache& cache) {
  auto fields = Fields(cache);
  for (size_t i = 0; i < fields.size(); ++i) {
    torch::Tensor t = ToTorch(file.Get(PairCacheFieldNames()[i]));
    *fields[i] = t.scalar_type() == torch::kFloat16 ? t.to(torch::kFloat32) : t;
  }
}

}  // namespace

PairCache BuildPairCache(const std::vector<std::string>& images, int count, const TrainingPairOptions& options,
                         uint64_t seed, int threads, const std::string& cache_path, int* generated, bool quiet) {
  SG_CHECK(!images.empty(), "pair cache: no images");
  SG_CHECK(count > 0, "pair cache: count must be > 0");
  options.Check();
  const std::string signature = PairCacheSignature(images, count, options, seed);
  PairCache cache;
  cache.height = options.height;
  cache.width = options.width;
  *generated = 0;
  if (!cache_path.empty() && std::filesystem::exists(cache_path)) {
    const SafetensorsFile file = SafetensorsFile::Read(cache_path);
    if (file.Metadata().count("signature") && file.MetadataValue("signature") == signature) {
      ReadFields(file, cache);
      return cache;
    }
  }
  const int64_t k = options.num_keypoints,
                d = kSiftDescriptorDim * static_cast<int64_t>(options.descriptor_scales.size());
  for (torch::Tensor* t : {&cache.keypoints0, &cache.keypoints1}) *t = torch::zeros({count, k, 2});
  for (torch::Tensor* t : {&cache.scores0, &cache.scores1}) *t = torch::zeros({count, k});
  for (torch::Tensor* t : {&cache.descriptors0, &cache.descriptors1}) *t = torch::zeros({count, d, k});
  for (torch::Tensor* t : {&cache.gt0, &cache.gt1}) *t = torch::zeros({count, k}, torch::kInt64);
  for (torch::Tensor* t : {&cache.in_view0, &cache.in_view1}) *t = torch::zeros({count, k});

  std::mutex progress_mutex;
  std::unique_ptr<ProgressReporter> progress;
  if (!quiet) progress = std::make_unique<ProgressReporter>("pairs", count, "pairs");
  // Pair i depends on (seed, i) only, so the cache is the same for any thread count.
  ParallelFor(count, std::max(1, threads), [&](size_t index) {
    const int i = static_cast<int>(index);
    const std::string& path = images[i % images.size()];
    const TrainingPair pair =
        IsRenderedPair(options, seed, i)
            ? GenerateRenderedTrainingPair(RenderedPairPhotos(images, i, options), options, MixSeed(seed, i)).pair
            : GenerateTrainingPair(PrepareTrainingImage(ReadGrayImage(path), options.width, options.height), options,
                                   MixSeed(seed, i));
    const ImageFeatures* f[2] = {&pair.features0, &pair.features1};
    const std::vector<int32_t>* gt[2] = {&pair.ground_truth.matches0, &pair.ground_truth.matches1};
    const std::vector<uint8_t>* in_view[2] = {&pair.ground_truth.in_view0, &pair.ground_truth.in_view1};
    torch::Tensor* v[2] = {&cache.in_view0, &cache.in_view1};
    torch::Tensor* kp[2] = {&cache.keypoints0, &cache.keypoints1};
    torch::Tensor* sc[2] = {&cache.scores0, &cache.scores1};
    torch::Tensor* de[2] = {&cache.descriptors0, &cache.descriptors1};
    torch::Tensor* g[2] = {&cache.gt0, &cache.gt1};
    for (int s = 0; s < 2; ++s) {
      SG_CHECK(static_cast<int64_t>(f[s]->Size()) == k, path, ": expected ", k, " keypoints");
      std::memcpy((*kp[s])[i].data_ptr<float>(), f[s]->keypoints.data(), k * 2 * sizeof(float));
      std::memcpy((*sc[s])[i].data_ptr<float>(), f[s]->scores.data(), k * sizeof(float));
      const torch::Tensor desc = torch::from_blob(const_cast<float*>(f[s]->descriptors.data()), {k, d});
      (*de[s])[i].copy_(desc.t());
      auto* gt_out = (*g[s])[i].data_ptr<int64_t>();
      for (int64_t j = 0; j < k; ++j) gt_out[j] = (*gt[s])[j];
      SG_CHECK(static_cast<int64_t>(in_view[s]->size()) == k, path, ": expected ", k, " in-view labels");
      auto* in_view_out = (*v[s])[i].data_ptr<float>();
      for (int64_t j = 0; j < k; ++j) in_view_out[j] = (*in_view[s])[j];
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress->Advance();
    }
  });
  if (progress) progress->Finish();
  *generated = count;
  if (!cache_path.empty()) {
    std::vector<std::pair<std::string, SafeTensor>> tensors;
    auto fields = Fields(cache);
    for (size_t i = 0; i < fields.size(); ++i) {
      // Descriptors as float16 halve the file; RootSIFT values in [0, 1] keep 3 digits.
      const DType dtype = IsHalfField(PairCacheFieldNames()[i]) ? DType::kF16 : DTypeOf(*fields[i]);
      tensors.emplace_back(PairCacheFieldNames()[i], FromTorch(*fields[i], dtype));
    }
    WriteSafetensors(cache_path, tensors, {{"signature", signature}});
  }
  return cache;
}

PairCache ReadPairCacheFile(const std::string& path, int64_t expected_width, int64_t expected_height) {
  const SafetensorsFile file = SafetensorsFile::Read(path);
  for (const char* key : {"width", "height"}) {
    if (!file.Metadata().count(key)) continue;
    const int64_t value = std::stoll(file.MetadataValue(key));
    const int64_t expected = std::string(key) == "width" ? expected_width : expected_height;
    SG_CHECK(value == expected, path, ": pairs in a frame of ", key, " ", value, ", the run's is ", expected);
  }
  PairCache cache;
  cache.width = expected_width;
  cache.height = expected_height;
  ReadFields(file, cache);
  const int64_t p = cache.keypoints0.size(0), k = cache.keypoints0.size(1);
  for (const torch::Tensor* t :
       {&cache.keypoints1, &cache.scores0, &cache.scores1, &cache.gt0, &cache.gt1, &cache.in_view0, &cache.in_view1}) {
    SG_CHECK(t->size(0) == p && t->size(1) == k, path, ": fields disagree in pair or keypoint count");
  }
  SG_CHECK(cache.descriptors0.size(0) == p && cache.descriptors0.size(2) == k &&
               cache.descriptors1.sizes() == cache.descriptors0.sizes(),
           path, ": descriptors disagree with the keypoints");
  for (const torch::Tensor* gt : {&cache.gt0, &cache.gt1}) {
    SG_CHECK(gt->numel() == 0 || (gt->min().item<int64_t>() >= kGtIgnored && gt->max().item<int64_t>() < k), path,
             ": labels outside [-2, ", k, ")");
  }
  return cache;
}

PairCache ConcatPairCaches(const std::vector<const PairCache*>& caches) {
  std::vector<const PairCache*> parts;
  for (const PairCache* c : caches) {
    if (c->Size() > 0) parts.push_back(c);
  }
  if (parts.empty()) return {};
  for (const PairCache* c : parts) {
    SG_CHECK(c->keypoints0.size(1) == parts[0]->keypoints0.size(1) &&
                 c->descriptors0.size(1) == parts[0]->descriptors0.size(1) && c->width == parts[0]->width &&
                 c->height == parts[0]->height,
             "pair cache: pairs of ", c->keypoints0.size(1), " keypoints of dimension ", c->descriptors0.size(1),
             " in ", c->width, "x", c->height, " do not go with ", parts[0]->keypoints0.size(1), " of ",
             parts[0]->descriptors0.size(1), " in ", parts[0]->width, "x", parts[0]->height,
             " (give the same --keypoints)");
  }
  PairCache out;
  out.width = parts[0]->width;
  out.height = parts[0]->height;
  auto fields = Fields(out);
  for (size_t i = 0; i < fields.size(); ++i) {
    std::vector<torch::Tensor> pieces;
    for (const PairCache* c : parts) pieces.push_back(*Fields(*c)[i]);
    *fields[i] = torch::cat(pieces);
  }
  return out;
}

PairCache MixPairCaches(const PairCache& base, const PairCache& extra, double extra_share) {
  SG_CHECK(extra_share >= 0 && extra_share <= 1, "pair cache: the extra share must lie in [0, 1], got ", extra_share);
  if (extra_share == 0 || extra.Size() == 0) return base;
  int64_t extra_count = extra.Size();
  if (extra_share < 1 && base.Size() > 0) {
    extra_count = std::max<int64_t>(1, std::llround(extra_share / (1 - extra_share) * base.Size()));
  }
  const torch::Tensor idx = torch::arange(extra_count, torch::kInt64) % extra.Size();
  PairCache picked;
  picked.width = extra.width;
  picked.height = extra.height;
  auto out = Fields(picked);
  auto in = Fields(extra);
  for (size_t i = 0; i < out.size(); ++i) *out[i] = in[i]->index_select(0, idx);
  if (extra_share == 1) return picked;
  return ConcatPairCaches({&base, &picked});
}

}  // namespace sceneglue
