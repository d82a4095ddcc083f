// Image retrieval without downloaded weights: VLAD over the local
// descriptors already extracted (RootSIFT), with a vocabulary learned by
// k-means from the given images, then cosine top-k (HLoc's
// pairs_from_retrieval with a classical global descriptor).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/feature_file.h"
#include "pairs/pair_file.h"

namespace sceneglue {

struct VladOptions {
  int num_clusters = 64;
  int descriptors_per_image = 300;  // sampled per image for the vocabulary
  int kmeans_iterations = 25;
  uint64_t seed = 0;
  void Check() const;
};

struct VladIndex {
  std::vector<std::string> names;
  std::vector<std::vector<float>> descriptors;  // [num_images][num_clusters * D], unit L2
};

// Learns the vocabulary from `names` and describes every image.
VladIndex BuildVladIndex(const FeatureFileReader& features, const std::vector<std::string>& names,
                         const VladOptions& options);

struct RetrievalOptions {
  int num_matched = 10;
  void Check() const;
};

// For each query, the `num_matched` most similar database images (never the
// query itself), in rank order: HLoc pair-file order.
std::vector<ImagePair> RetrievalPairs(const VladIndex& index, const std::vector<std::string>& queries,
                                      const std::vector<std::string>& database, const RetrievalOptions& options);

}  // namespace sceneglue
