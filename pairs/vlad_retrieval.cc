#include "pairs/vlad_retrieval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include <opencv2/core.hpp>

#include "util/error.h"

namespace sceneglue {
namespace {

void NormalizeL2(std::vector<float>& v) {
  double norm = 0;
  for (float x : v) norm += static_cast<double>(x) * x;
  norm = std::sqrt(norm);
  if (norm > 0) {
    for (float& x : v) x = static_cast<float>(x / norm);
  }
}

}  // namespace

void VladOptions::Check() const {
  SG_CHECK(num_clusters >= 2, "VLAD: num_clusters must be >= 2, got ", num_clusters);
  SG_CHECK(descriptors_per_image >= 1, "VLAD: descriptors_per_image must be >= 1");
  SG_CHECK(kmeans_iterations >= 1, "VLAD: kmeans_iterations must be >= 1");
}

void RetrievalOptions::Check() const {
  SG_CHECK(num_matched >= 1, "retrieval: num_matched must be >= 1, got ", num_matched);
}

VladIndex BuildVladIndex(const FeatureFileReader& features, const std::vector<std::string>& names,
                         const VladOptions& options) {
  options.Check();
  SG_CHECK(!names.empty(), "VLAD: no images");
  std::mt19937_64 rng(options.seed);
  std::vector<ImageFeatures> all;
  int dim = 0;
  cv::Mat samples;
  for (const std::string& name : names) {
    SG_CHECK(features.Has(name), features.Path(), ": no features for image ", name);
    all.push_back(features.Read(name));
    const ImageFeatures& f = all.back();
    SG_CHECK(dim == 0 || f.descriptor_dim == dim, features.Path(), ": image ", name, " has ", f.descriptor_dim,
             "-d descriptors, others ", dim);
    dim = f.descriptor_dim;
    std::vector<size_t> order(f.Size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    order.resize(std::min<size_t>(order.size(), options.descriptors_per_image));
    for (size_t i : order) samples.push_back(cv::Mat(1, dim, CV_32F, const_cast<float*>(&f.descriptors[i * dim])));
  }
  SG_CHECK(samples.rows >= options.num_clusters, "VLAD: ", samples.rows, " descriptors for ", options.num_clusters,
           " clusters; use fewer clusters");
  cv::setRNGSeed(static_cast<int>(options.seed));
  cv::Mat labels, centers;
  cv::kmeans(samples, options.num_clusters, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, options.kmeans_iterations, 1e-4), 1,
             cv::KMEANS_PP_CENTERS, centers);
  VladIndex index;
  index.names = names;
  const int k = options.num_clusters;
  for (const ImageFeatures& f : all) {
    std::vector<float> vlad(static_cast<size_t>(k) * dim, 0.f);
    for (size_t i = 0; i < f.Size(); ++i) {
      const float* d = &f.descriptors[i * dim];
      int best = 0;
      double best_distance = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const float* center = centers.ptr<float>(c);
        double distance = 0;
        for (int j = 0; j < dim; ++j) distance += (d[j] - center[j]) * (d[j] - center[j]);
        if (distance < best_distance) {
          best_distance = distance;
          best = c;
        }
      }
      const float* center = centers.ptr<float>(best);
      for (int j = 0; j < dim; ++j) vlad[best * dim + j] += d[j] - center[j];
    }
    // Intra-normalisation per cluster, signed square root, then global L2
    // (the usual VLAD recipe against bursty descriptors).
    for (int c = 0; c < k; ++c) {
      std::vector<float> block(vlad.begin() + c * dim, vlad.begin() + (c + 1) * dim);
      NormalizeL2(block);
      std::copy(block.begin(), block.end(), vlad.begin() + c * dim);
    }
    for (float& x : vlad) x = std::copysign(std::sqrt(std::abs(x)), x);
    NormalizeL2(vlad);
    index.descriptors.push_back(std::move(vlad));
  }
  return index;
}

std::vector<ImagePair> RetrievalPairs(const VladIndex& index, const std::vector<std::string>& queries,
                                      const std::vector<std::string>& database, const RetrievalOptions& options) {
  options.Check();
  std::map<std::string, size_t> position;
  for (size_t i = 0; i < index.names.size(); ++i) position[index.names[i]] = i;
  auto find = [&](const std::string& name) {
    const auto it = position.find(name);
    SG_CHECK(it != position.end(), "retrieval: image ", name, " is not in the index");
    return it->second;
  };
  std::vector<ImagePair> pairs;
  for (const std::string& query : queries) {
    const std::vector<float>& q = index.descriptors[find(query)];
    std::vector<std::pair<float, const std::string*>> scored;
    for (const std::string& name : database) {
      if (name == query) continue;
      const std::vector<float>& d = index.descriptors[find(name)];
      float score = 0;
      for (size_t j = 0; j < q.size(); ++j) score += q[j] * d[j];
      scored.emplace_back(score, &name);
    }
    const size_t k = std::min<size_t>(scored.size(), options.num_matched);
    std::partial_sort(scored.begin(), scored.begin() + k, scored.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : *a.second < *b.second;
    });
    for (size_t r = 0; r < k; ++r) pairs.emplace_back(query, *scored[r].second);
  }
  // Keep HLoc's rank order; drop only exact repeats (a retrieved pair stays
  // listed from both sides as HLoc does, the matcher dedupes symmetric pairs).
  return pairs;
}

}  // namespace sceneglue
