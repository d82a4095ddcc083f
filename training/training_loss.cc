#include "training/training_loss.h"

#include "util/error.h"

namespace sceneglue {
namespace {

constexpr double kProbabilityEps = 1e-6;

// Mean of `values` over `mask` per pair, then over the batch (pairs with an
// empty mask contribute 0).
torch::Tensor MaskedMean(const torch::Tensor& values, const torch::Tensor& mask) {
  const torch::Tensor m = mask.to(values.dtype());
  return ((values * m).sum(1) / m.sum(1).clamp_min(1.0)).mean();
}

}  // namespace

LossTerms SceneGlueLoss(const torch::Tensor& log_assignment, const torch::Tensor& visibility0,
                        const torch::Tensor& visibility1, const torch::Tensor& gt0, const torch::Tensor& gt1,
                        double alpha, const VisibilityTargets& targets, double weak_unmatched_weight) {
  const int64_t m = gt0.size(1);
  const int64_t n = gt1.size(1);
  const torch::Tensor z = log_assignment.to(torch::kFloat32);
  // Per keypoint of image 0: log P of its GT partner or of the dustbin; same for image 1's dustbin.
  const torch::Tensor matched0 = gt0 >= 0;
  const torch::Tensor unmatched0 = gt0 == -1;
  const torch::Tensor unmatched1 = gt1 == -1;
  const torch::Tensor rows = z.slice(1, 0, m);                                              // [B x M x (N+1)]
  const torch::Tensor match_ll = rows.gather(2, gt0.clamp_min(0).unsqueeze(2)).squeeze(2);  // [B x M]
  const torch::Tensor dustbin0_ll = rows.select(2, n);                                      // [B x M]
  const torch::Tensor dustbin1_ll = z.select(1, m).slice(1, 0, n);                          // [B x N]
  torch::Tensor nll_sum =
      -(match_ll * matched0).sum(1) - (dustbin0_ll * unmatched0).sum(1) - (dustbin1_ll * unmatched1).sum(1);
  torch::Tensor count = (matched0.sum(1) + unmatched0.sum(1) + unmatched1.sum(1)).to(torch::kFloat32);
  if (weak_unmatched_weight > 0) {
    const torch::Tensor weak0 = (gt0 == kGtWeakUnmatched).to(torch::kFloat32);
    const torch::Tensor weak1 = (gt1 == kGtWeakUnmatched).to(torch::kFloat32);
    nll_sum = nll_sum - weak_unmatched_weight * ((dustbin0_ll * weak0).sum(1) + (dustbin1_ll * weak1).sum(1));
    count = count + weak_unmatched_weight * (weak0.sum(1) + weak1.sum(1));
  }
  LossTerms terms;
  terms.feature = (nll_sum / count.clamp_min(1.0)).mean();
  terms.scene = VisibilityLoss(visibility0, visibility1, gt0, gt1, targets);
  terms.total = terms.feature + alpha * terms.scene;
  return terms;
}

torch::Tensor VisibilityLoss(const torch::Tensor& visibility0, const torch::Tensor& visibility1,
                             const torch::Tensor& gt0, const torch::Tensor& gt1, const VisibilityTargets& targets) {
  auto bce = [](const torch::Tensor& p, const torch::Tensor& label) {
    const torch::Tensor q = p.to(torch::kFloat32).clamp(kProbabilityEps, 1.0 - kProbabilityEps);
    return -(label * q.log() + (1 - label) * (1 - q).log());
  };
  if (targets.IsOverlap()) {
    SG_CHECK(targets.in_view0.sizes() == gt0.sizes() && targets.in_view1.sizes() == gt1.sizes(),
             "loss: in-view labels ", targets.in_view0.sizes(), " / ", targets.in_view1.sizes(), " for ground truth ",
             gt0.sizes(), " / ", gt1.sizes());
    return torch::cat({bce(visibility0, targets.in_view0.to(torch::kFloat32)),
                       bce(visibility1, targets.in_view1.to(torch::kFloat32))},
                      1)
        .mean();
  }
  const torch::Tensor valid =
      torch::cat({(gt0 != -2) & (gt0 != kGtWeakUnmatched), (gt1 != -2) & (gt1 != kGtWeakUnmatched)}, 1);
  return MaskedMean(
      torch::cat({bce(visibility0, (gt0 >= 0).to(torch::kFloat32)), bce(visibility1, (gt1 >= 0).to(torch::kFloat32))},
                 1),
      valid);
}

}  // namespace sceneglue
