// Which image pairs of a reconstruction become real training pairs: every
// covisible pair scored by its overlap (scene/covisibility.h) and relative
// rotation, then sampled evenly over overlap bins (MegaDepth's protocol on
// sparse points), so the widest pairs that still share geometry are made as
// often as the easy ones. Torch-free.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "scene/covisibility.h"
#include "scene/reconstruction.h"

namespace sceneglue {

enum class RealPairSampling {
  kOverlapBins,  // an equal share from each overlap bin (the default)
  kSpread,       // evenly over the covisible pairs in id order (before 2026-12-25)
};
RealPairSampling ParseRealPairSampling(const std::string& name);
std::vector<std::string> RealPairSamplingNames();

struct RealPairCandidate {
  CovisiblePair pair;
  double overlap = 0;       // ImageOverlap::Pair()
  double rotation_deg = 0;  // angle of cam1_from_cam0
};

std::vector<RealPairCandidate> ScoreCovisiblePairs(const Reconstruction& model,
                                                   const std::vector<CovisiblePair>& pairs);

struct OverlapSamplingOptions {
  // Bin edges, increasing in (0, 1]; pairs below the first edge or above the
  // last are not sampled. Bin i is [edges[i], edges[i + 1]), the last closed.
  std::vector<double> bin_edges = {0.1, 0.3, 0.5, 0.7, 1.0};
  void Check() const;
};

// The bin of `overlap` (-1: outside the bins).
int OverlapBin(double overlap, const OverlapSamplingOptions& options);

// Up to `max_pairs` candidates (0: every candidate inside the bins), the same
// number from each bin where it has them (a bin with fewer gives the rest to
// the others), evenly spread over each bin's candidates in the given order.
// Output in the input's order.
std::vector<RealPairCandidate> SampleByOverlap(const std::vector<RealPairCandidate>& candidates, size_t max_pairs,
                                               const OverlapSamplingOptions& options);

// Evenly spread `count` of `candidates` (all when count is 0 or larger).
std::vector<RealPairCandidate> SpreadCandidates(const std::vector<RealPairCandidate>& candidates, size_t count);

}  // namespace sceneglue
