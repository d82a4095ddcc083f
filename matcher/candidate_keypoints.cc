#include "matcher/candidate_keypoints.h"

#include <torch/torch.h>

#include <algorithm>
#include <numeric>

#include "util/cpu_features.h"
#include "util/error.h"

namespace sceneglue {

void CandidateSelectionOptions::Check() const {
  SG_CHECK(nn_ratio >= 0 && nn_ratio <= 1, "candidate keypoints: nn ratio must lie in [0, 1] (0: off), got ", nn_ratio);
  SG_CHECK(min_similarity >= -1 && min_similarity <= 1, "candidate keypoints: min similarity must lie in [-1, 1], got ",
           min_similarity);
}

KeptKeypoints KeepHighestScores(const std::vector<float>& scores, size_t budget, double min_score) {
  KeptKeypoints kept;
  kept.full_size = scores.size();
  for (size_t i = 0; i < scores.size(); ++i) {
    if (scores[i] >= min_score) kept.indices.push_back(static_cast<int32_t>(i));
  }
  if (budget > 0 && kept.indices.size() > budget) {
    auto higher = [&](int32_t a, int32_t b) { return scores[a] != scores[b] ? scores[a] > scores[b] : a < b; };
    std::nth_element(kept.indices.begin(), kept.indices.begin() + budget, kept.indices.end(), higher);
    kept.indices.resize(budget);
    std::sort(kept.indices.begin(), kept.indices.end());
  }
  return kept;
}

namespace {

torch::Tensor DescriptorTensor(const ImageFeatures& f) {
  // from_blob does not own the memory: clone so the tensor outlives nothing it should not.
  return torch::from_blob(const_cast<float*>(f.descriptors.data()),
                          {static_cast<int64_t>(f.Size()), static_cast<int64_t>(f.descriptor_dim)}, torch::kFloat32);
}

}  // namespace

CandidateSelection SelectCandidateKeypoints(const ImageFeatures& features0, const ImageFeatures& features1,
                                            const CandidateSelectionOptions& options) {
  options.Check();
  SG_CHECK(features0.descriptor_dim == features1.descriptor_dim, "candidate keypoints: descriptor dimensions ",
           features0.descriptor_dim, " and ", features1.descriptor_dim, " differ");
  const int64_t n0 = static_cast<int64_t>(features0.Size()), n1 = static_cast<int64_t>(features1.Size());
  CandidateSelection selection;
  selection.best_similarity0.assign(n0, -1.0f);
  selection.best_similarity1.assign(n1, -1.0f);
  if (n0 > 0 && n1 > 0) {
    torch::NoGradGuard no_grad;
    const torch::ScalarType dtype = options.bf16 && CpuSupportsBf16() ? torch::kBFloat16 : torch::kFloat32;
    const torch::Tensor d0 = DescriptorTensor(features0).to(dtype);                    // [N0 x D]
    const torch::Tensor d1t = DescriptorTensor(features1).to(dtype).t().contiguous();  // [D x N1]
    // Running top-2 of each column over the tiles ([2 x N1] values, indices), and each row's top-2.
    torch::Tensor column_top = torch::full({2, n1}, -2.0f);
    torch::Tensor column_arg = torch::zeros({2, n1}, torch::kInt64);
    torch::Tensor row_top = torch::empty({n0, 2});
    torch::Tensor row_arg = torch::empty({n0, 2}, torch::kInt64);
    const bool nn = options.nn_ratio > 0;
    for (int64_t start = 0; start < n0; start += kCandidateTileRows) {
      const int64_t end = std::min(n0, start + kCandidateTileRows);
      const torch::Tensor tile = torch::matmul(d0.slice(0, start, end), d1t).to(torch::kFloat32);  // [rows x N1]
      if (!nn) {
        row_top.slice(0, start, end).select(1, 0).copy_(std::get<0>(tile.max(1)));
        column_top[0] = torch::maximum(column_top[0], std::get<0>(tile.max(0)));
        continue;
      }
      const int64_t k = std::min<int64_t>(2, n1);
      auto [rv, ri] = tile.topk(k, 1);  // [rows x k]
      row_top.slice(0, start, end).slice(1, 0, k).copy_(rv);
      row_arg.slice(0, start, end).slice(1, 0, k).copy_(ri);
      if (k < 2) row_top.slice(0, start, end).select(1, 1).fill_(-2.0f);
      const int64_t kc = std::min<int64_t>(2, end - start);
      auto [cv, ci] = tile.topk(kc, 0);  // [kc x N1]
      const torch::Tensor merged_values = torch::cat({column_top, cv});
      const torch::Tensor merged_args = torch::cat({column_arg, ci + start});
      auto [mv, mi] = merged_values.topk(2, 0);
      column_top = mv;
      column_arg = merged_args.gather(0, mi);
    }
    const torch::Tensor best0 = row_top.select(1, 0).contiguous();
    const torch::Tensor best1 = column_top[0].contiguous();
    std::copy(best0.data_ptr<float>(), best0.data_ptr<float>() + n0, selection.best_similarity0.begin());
    std::copy(best1.data_ptr<float>(), best1.data_ptr<float>() + n1, selection.best_similarity1.begin());
    if (nn) {
      // Mutual: i's best j has i as its best. Ratio on distances sqrt(2 - 2 s).
      const torch::Tensor j = row_arg.select(1, 0);
      const torch::Tensor mutual = column_arg[0].index_select(0, j) == torch::arange(n0);
      const torch::Tensor d_best = (2 - 2 * row_top.select(1, 0)).clamp_min(0).sqrt();
      const torch::Tensor d_second = (2 - 2 * row_top.select(1, 1)).clamp_min(0).sqrt();
      const torch::Tensor passed = mutual & (d_best < options.nn_ratio * d_second);
      const torch::Tensor matches = torch::where(passed, j, torch::full_like(j, -1)).to(torch::kInt32).contiguous();
      selection.left_out_matches0.assign(matches.data_ptr<int32_t>(), matches.data_ptr<int32_t>() + n0);
    }
  }
  selection.kept0 = KeepHighestScores(selection.best_similarity0, options.budget, options.min_similarity);
  selection.kept1 = KeepHighestScores(selection.best_similarity1, options.budget, options.min_similarity);
  if (!selection.left_out_matches0.empty()) {
    // Only pairs of two left-out keypoints: a kept keypoint the network left
    // unmatched stays unmatched (measured on sacre_coeur: also adding nn's
    // pairs of one kept and one left-out keypoint raised the reprojection
    // error 0.396 -> 0.421 px for fewer points, docs/BENCHMARKS.md).
    std::vector<char> kept0(n0, 0), kept1(n1, 0);
    for (const int32_t i : selection.kept0.indices) kept0[i] = 1;
    for (const int32_t i : selection.kept1.indices) kept1[i] = 1;
    for (int64_t i = 0; i < n0; ++i) {
      const int32_t j = selection.left_out_matches0[i];
      if (j >= 0 && (kept0[i] || kept1[j])) selection.left_out_matches0[i] = -1;
    }
  }
  return selection;
}

void AddLeftOutMatches(const CandidateSelection& selection, PairMatches& matches) {
  if (selection.left_out_matches0.empty()) return;
  SG_CHECK(matches.matches0.size() == selection.left_out_matches0.size(),
           "candidate keypoints: ", matches.matches0.size(), " matches for a selection over ",
           selection.left_out_matches0.size(), " keypoints");
  // Added where neither keypoint has a match yet (a kept keypoint may have one from the network).
  std::vector<char> taken1(selection.best_similarity1.size(), 0);
  for (const int32_t j : matches.matches0) {
    if (j >= 0) taken1[j] = 1;
  }
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    const int32_t j = selection.left_out_matches0[i];
    if (j < 0 || matches.matches0[i] >= 0 || taken1[j]) continue;
    taken1[j] = 1;
    matches.matches0[i] = j;
    matches.scores0[i] = 0.5f * (1.0f + selection.best_similarity0[i]);  // j is i's nearest neighbour
  }
}

}  // namespace sceneglue
