// `sceneglue pairs` as a function: an HLoc pair file from images, features or a model.
#pragma once

#include <cstddef>
#include <string>
#include <vector>
#include "pairs/pair_file.h"
#include "pairs/vlad_retrieval.h"
#include "pipelines/option_vocabulary.h"

namespace sceneglue {

struct PairsOptions {
  PairMethod method = PairMethod::kExhaustive;
  std::string images, image_list, ref_list, model, features, out;
  int num_matched = 10;
  int clusters = VladOptions{}.num_clusters;
  int loop_closure = 0;  // sequential: also the top-k VLAD neighbours of each image
  double max_angle = 30;
  bool quadratic = false;

  void Check() const;
};

// Returns the pairs written.
std::vector<ImagePair> RunPairs(const PairsOptions& o);

}  // namespace sceneglue
