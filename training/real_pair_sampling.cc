#include "training/real_pair_sampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/error.h"

namespace sceneglue {
namespace {

struct SamplingName {
  RealPairSampling value;
  const char* name;
};
constexpr SamplingName kSamplingNames[] = {{RealPairSampling::kOverlapBins, "overlap"},
                                           {RealPairSampling::kSpread, "spread"}};

double RotationAngleDeg(const Rigid3d& cam1_from_cam0) {
  return cam1_from_cam0.rotation.angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI;
}

// `count` evenly spread indices of [0, size).
std::vector<size_t> SpreadIndices(size_t size, size_t count) {
  std::vector<size_t> out;
  if (count == 0 || count >= size) {
    out.resize(size);
    std::iota(out.begin(), out.end(), 0);
    return out;
  }
  for (size_t i = 0; i < count; ++i) out.push_back(i * size / count);
  return out;
}

}  // namespace

RealPairSampling ParseRealPairSampling(const std::string& name) {
  for (const SamplingName& s : kSamplingNames) {
    if (name == s.name) return s.value;
  }
  std::string known;
  for (const std::string& n : RealPairSamplingNames()) known += (known.empty() ? "" : ", ") + n;
  SG_THROW("unknown real-pair sampling '", name, "' (known: ", known, ")");
}

std::vector<std::string> RealPairSamplingNames() {
  std::vector<std::string> names;
  for (const SamplingName& s : kSamplingNames) names.push_back(s.name);
  return names;
}

void OverlapSamplingOptions::Check() const {
  SG_CHECK(bin_edges.size() >= 2, "real pairs: --overlap-bins needs at least two edges");
  for (size_t i = 0; i < bin_edges.size(); ++i) {
    SG_CHECK(bin_edges[i] >= 0 && bin_edges[i] <= 1, "real pairs: overlap bin edge ", bin_edges[i],
             " is outside [0, 1]");
    SG_CHECK(i == 0 || bin_edges[i] > bin_edges[i - 1], "real pairs: overlap bin edges must increase, got ",
             bin_edges[i - 1], " then ", bin_edges[i]);
  }
}

std::vector<RealPairCandidate> ScoreCovisiblePairs(const Reconstruction& model,
                                                   const std::vector<CovisiblePair>& pairs) {
  std::vector<RealPairCandidate> out;
  out.reserve(pairs.size());
  for (const CovisiblePair& p : pairs) {
    const ModelImage& a = model.images.at(p.image_id0);
    const ModelImage& b = model.images.at(p.image_id1);
    out.push_back(
        {p, ComputeImageOverlap(model, a, b).Pair(), RotationAngleDeg(b.cam_from_world * a.cam_from_world.Inverse())});
  }
  return out;
}

int OverlapBin(double overlap, const OverlapSamplingOptions& options) {
  const std::vector<double>& edges = options.bin_edges;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    const bool last = b + 2 == edges.size();
    if (overlap >= edges[b] && (overlap < edges[b + 1] || (last && overlap <= edges[b + 1]))) {
      return static_cast<int>(b);
    }
  }
  return -1;
}

std::vector<RealPairCandidate> SampleByOverlap(const std::vector<RealPairCandidate>& candidates, size_t max_pairs,
                                               const OverlapSamplingOptions& options) {
  options.Check();
  const size_t num_bins = options.bin_edges.size() - 1;
  std::vector<std::vector<size_t>> bins(num_bins);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const int b = OverlapBin(candidates[i].overlap, options);
    if (b >= 0) bins[static_cast<size_t>(b)].push_back(i);
  }
  // Quotas: water-filling from the smallest bin up.
  std::vector<size_t> quota(num_bins, 0);
  size_t total = 0;
  for (const auto& bin : bins) total += bin.size();
  size_t remaining = max_pairs == 0 ? total : std::min(max_pairs, total);
  std::vector<size_t> order(num_bins);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bins[a].size() < bins[b].size(); });
  for (size_t k = 0; k < num_bins; ++k) {
    const size_t b = order[k];
    const size_t share = remaining / (num_bins - k) + (remaining % (num_bins - k) ? 1 : 0);
    quota[b] = std::min(bins[b].size(), share);
    remaining -= quota[b];
  }
  std::vector<size_t> chosen;
  for (size_t b = 0; b < num_bins; ++b) {
    for (size_t i : SpreadIndices(bins[b].size(), quota[b])) chosen.push_back(bins[b][i]);
  }
  std::sort(chosen.begin(), chosen.end());
  std::vector<RealPairCandidate> out;
  for (size_t i : chosen) out.push_back(candidates[i]);
  return out;
}

std::vector<RealPairCandidate> SpreadCandidates(const std::vector<RealPairCandidate>& candidates, size_t count) {
  std::vector<RealPairCandidate> out;
  for (size_t i : SpreadIndices(candidates.size(), count)) out.push_back(candidates[i]);
  return out;
}

}  // namespace sceneglue
