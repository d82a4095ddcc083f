#include "refine/keypoint_refiner.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "refine/observation_window.h"
#include "util/error.h"
#include "util/parallel_for.h"
#include "util/thread_count.h"

namespace sceneglue {
namespace {

using Interpolator = BicubicInterpolant;

constexpr double kMinPatchStd = 1e-3;  // flatter patches (normalised 0..1 intensities) carry no position
constexpr double kBoundTolerancePx = 1e-3;

// An observation's sample frame: image position p + A u for patch offsets u.
struct PatchFrame {
  Eigen::Vector2d position;
  Eigen::Matrix2d axes;  // spacing * rotation(orientation)
};

double SizeOf(const ImageFeatures& f, int k, const KeypointRefinementOptions& o) {
  return f.scales.empty() ? o.default_size_px : static_cast<double>(f.scales[k]);
}

// The sample spacing of a keypoint's own patch (patch_scale keypoint diameters, clamped).
double OwnSpacing(const ImageFeatures& f, int k, const KeypointRefinementOptions& o) {
  return std::clamp(o.patch_scale * SizeOf(f, k, o) / (o.patch_size - 1), o.min_sample_spacing_px,
                    o.max_sample_spacing_px);
}

PatchFrame FrameOf(const ImageFeatures& f, int k, double spacing) {
  const double angle = f.orientations.empty() ? 0.0 : static_cast<double>(f.orientations[k]);
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return {{f.keypoints[2 * static_cast<size_t>(k)], f.keypoints[2 * static_cast<size_t>(k) + 1]}, spacing * r};
}

// The anchor by `choice`, ties to the first image. The most matches: in a
// sequence or a ring of views the central view, so that no observation is
// aligned across the track's widest baseline (on fountain-P11 the highest
// score picked end views and the widest pairs' keypoints got worse).
size_t AnchorOf(const Track& track, const std::vector<ImageFeatures>& features, AnchorChoice choice) {
  size_t best = 0;
  for (size_t i = 1; i < track.observations.size(); ++i) {
    const TrackObservation& a = track.observations[i];
    const TrackObservation& b = track.observations[best];
    const float sa = features[a.image].scores[a.keypoint], sb = features[b.image].scores[b.keypoint];
    const bool better = choice == AnchorChoice::kMostMatches ? a.degree > b.degree || (a.degree == b.degree && sa > sb)
                                                             : sa > sb || (sa == sb && a.degree > b.degree);
    if (better) best = i;
  }
  return best;
}

// How the patches of one track are sampled: with consistent_scale, every
// observation's spacing and blur are the anchor's times its keypoint's size
// over the anchor's (the scale change between the views), so that all
// patches cover the same surface at the same blur; else each keypoint's own
// spacing and one blur.
struct TrackSampling {
  size_t anchor = 0;
  double anchor_spacing = 1, anchor_size = 1;
  bool consistent_scale = false;

  TrackSampling(const Track& track, const std::vector<ImageFeatures>& features, const KeypointRefinementOptions& o)
      : anchor(AnchorOf(track, features, o.anchor_choice)), consistent_scale(o.consistent_scale) {
    const TrackObservation& a = track.observations[anchor];
    anchor_spacing = OwnSpacing(features[a.image], a.keypoint, o);
    anchor_size = SizeOf(features[a.image], a.keypoint, o);
  }
  // Observation `obs`'s scale relative to the anchor (1 without consistent_scale).
  double Ratio(const TrackObservation& obs, const std::vector<ImageFeatures>& features,
               const KeypointRefinementOptions& o) const {
    if (!consistent_scale) return 1.0;
    return std::clamp(SizeOf(features[obs.image], obs.keypoint, o) / anchor_size, 1.0 / o.max_scale_ratio,
                      o.max_scale_ratio);
  }
  double Spacing(const TrackObservation& obs, const std::vector<ImageFeatures>& features,
                 const KeypointRefinementOptions& o) const {
    return consistent_scale ? anchor_spacing * Ratio(obs, features, o)
                            : OwnSpacing(features[obs.image], obs.keypoint, o);
  }
};

// Per patch sample, the weight of its residual: a Gaussian over the patch
// (sigma in patch half-widths) or 1 (window_sigma 0). The periphery sees the
// most parallax and foreshortening between views; the centre fixes the keypoint.
std::vector<double> SampleWeights(const std::vector<Eigen::Vector2d>& u, int patch_size, double window_sigma) {
  std::vector<double> w(u.size(), 1.0);
  if (window_sigma <= 0) return w;
  const double sigma = window_sigma * std::max(1, patch_size / 2);
  for (size_t k = 0; k < u.size(); ++k) w[k] = std::exp(-u[k].squaredNorm() / (2 * sigma * sigma));
  return w;
}

// The samples of a patch_size x patch_size grid in units of the fine
// pass's sample spacing: `samples` per side spread over the same side (a
// coarser grid of the same patch when samples < patch_size).
std::vector<Eigen::Vector2d> PatchOffsets(int patch_size, int samples) {
  std::vector<Eigen::Vector2d> u;
  const int h = samples / 2;
  const double step = static_cast<double>(patch_size / 2) / std::max(1, h);
  for (int y = -h; y <= h; ++y) {
    for (int x = -h; x <= h; ++x) u.emplace_back(step * x, step * y);
  }
  return u;
}

// One pass's sample grid and the window over it.
struct PassGrid {
  double sigma;  // blur, before the track's scale ratio
  std::vector<Eigen::Vector2d> u;
  std::vector<double> weights;
};

// The patch lies inside the image with the interpolator's border and the bound.
bool PatchInside(const cv::Size& image, const PatchFrame& frame, const std::vector<Eigen::Vector2d>& u, double margin) {
  for (const Eigen::Vector2d& o : u) {
    const Eigen::Vector2d p = frame.position + frame.axes * o;
    if (p.x() < margin || p.y() < margin || p.x() > image.width - 1 - margin || p.y() > image.height - 1 - margin) {
      return false;
    }
  }
  return true;
}

// The interpolant at the patch's samples p + shift + A u_k: values, and the
// row / column derivatives where asked for.
void EvaluatePatch(const Interpolator& interp, const PatchFrame& frame, const Eigen::Vector2d& shift,
                   const std::vector<Eigen::Vector2d>& u, std::vector<double>* f, std::vector<double>* dfdr,
                   std::vector<double>* dfdc) {
  const int n = static_cast<int>(u.size());
  std::vector<double> rows(n), cols(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = frame.position + shift + frame.axes * u[k];
    rows[k] = p.y(), cols[k] = p.x();
  }
  f->resize(n), dfdr->resize(n), dfdc->resize(n);
  interp.EvaluateMany(rows.data(), cols.data(), n, f->data(), dfdr->data(), dfdc->data());
}

std::vector<double> SamplePatch(const Interpolator& interp, const PatchFrame& frame, const Eigen::Vector2d& shift,
                                const std::vector<Eigen::Vector2d>& u) {
  std::vector<double> v, dr, dc;
  EvaluatePatch(interp, frame, shift, u, &v, &dr, &dc);
  return v;
}

// Smaller / larger eigenvalue of the patch's structure tensor (sum of g g^T):
// near 0 along an edge, where a shift along the edge changes nothing.
double Cornerness(const Interpolator& interp, const PatchFrame& frame, const std::vector<Eigen::Vector2d>& u) {
  std::vector<double> f, dr, dc;
  EvaluatePatch(interp, frame, {0, 0}, u, &f, &dr, &dc);
  Eigen::Matrix2d tensor = Eigen::Matrix2d::Zero();
  for (size_t k = 0; k < u.size(); ++k) {
    const Eigen::Vector2d g(dc[k], dr[k]);
    tensor += g * g.transpose();
  }
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(tensor).eigenvalues();
  return ev(1) > 0 ? ev(0) / ev(1) : 0.0;
}

void MeanStd(const std::vector<double>& v, double* mean, double* stddev) {
  double s = 0, s2 = 0;
  for (double x : v) s += x, s2 += x * x;
  *mean = s / v.size();
  *stddev = std::sqrt(std::max(0.0, s2 / v.size() - *mean * *mean));
}

double Ncc(const std::vector<double>& a, const std::vector<double>& b) {
  double ma, sa, mb, sb;
  MeanStd(a, &ma, &sa);
  MeanStd(b, &mb, &sb);
  if (sa < kMinPatchStd || sb < kMinPatchStd) return -1;
  double c = 0;
  for (size_t k = 0; k < a.size(); ++k) c += (a[k] - ma) * (b[k] - mb);
  return c / (a.size() * sa * sb);
}

// One free observation's patch against the anchor's normalised values
// (target). Parameters: the offset (2) and the deformation D (4, row-major):
// sample k = p + offset + (I + D) a_k, a_k = A u_k its offset in the starting
// frame, so foreshortening between the views does not bias the offset; with
// kPhotometric also a gain g and a bias b of the normalised patch,
// (1 + g) n_k + b, so that a brightness change under the moving patch (its
// mean and spread were fixed at the start) does not pull the offset either.
struct PatchProblem {
  const Interpolator* interp;
  Eigen::Vector2d position;        // the keypoint at zero offset
  std::vector<Eigen::Vector2d> a;  // A u_k
  double mean, inv_std;            // of the starting patch
  const std::vector<double>* target;
  double loss_scale;                          // Cauchy: rho(s) = c^2 log(1 + s / c^2) of s = r^2
  const std::vector<double>* sample_weights;  // the window over the patch (SampleWeights)
  bool uniform_weights = false;               // every sample weight is 1
};
constexpr int kGeometricParameters = 6;
constexpr int kPhotometricParameters = 8;  // + gain, bias
template <int N>
using PatchParameters = Eigen::Matrix<double, N, 1>;

// The robust cost at `x` and the iteratively-reweighted Gauss-Newton system
// there (weights rho'(r^2)), analytic from the bicubic interpolant's
// derivatives: one pass, as the interpolant gives value and derivatives together.
template <int N>
double EvaluatePatchProblem(const PatchProblem& q, const PatchParameters<N>& x, Eigen::Matrix<double, N, N>* hessian,
                            PatchParameters<N>* gradient) {
  constexpr bool kPhotometric = N == kPhotometricParameters;
  const double c2 = q.loss_scale * q.loss_scale;
  const int n = static_cast<int>(q.a.size());
  // The samples' positions, then the interpolant at all of them in one call.
  thread_local std::vector<double> rows, cols, f, dfdr, dfdc;
  rows.resize(n), cols.resize(n), f.resize(n), dfdr.resize(n), dfdc.resize(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = q.a[k];
    cols[k] = q.position.x() + x(0) + (1 + x(2)) * a.x() + x(3) * a.y();
    rows[k] = q.position.y() + x(1) + x(4) * a.x() + (1 + x(5)) * a.y();
  }
  q.interp->EvaluateMany(rows.data(), cols.data(), n, f.data(), dfdr.data(), dfdc.data());
  // The Cauchy cost sum_k window_k c^2 log(1 + r_k^2 / c^2); with a uniform
  // window as the log of products of 8 terms (each <= 1 + r^2 / c^2, far
  // from overflow): one log per 8 samples (log1p was ~17% of the refinement).
  const bool uniform = q.uniform_weights;
  const double inv_c2 = 1.0 / c2;
  const double gain = kPhotometric ? 1 + x(N - 2) : 1.0;
  const double bias = kPhotometric ? x(N - 1) : 0.0;
  double cost = 0, product = 1;
  int in_product = 0;
  // Per sample its Jacobian row (offset, deformation[, gain, bias]), weight
  // rho' and residual; then the system as dot products over the samples
  // (Eigen's vectorised reductions; a scalar outer product per sample was as
  // slow as the interpolation).
  thread_local Eigen::Matrix<double, Eigen::Dynamic, N> jacobian, weighted;  // [n x N]
  thread_local Eigen::VectorXd weighted_residual;                            // [n]
  jacobian.resize(n, N), weighted.resize(n, N), weighted_residual.resize(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = q.a[k];
    const double normalised = (f[k] - q.mean) * q.inv_std;
    const double r = gain * normalised + bias - (*q.target)[k];
    const double window = (*q.sample_weights)[k];
    const double s = 1.0 + r * r * inv_c2;
    if (uniform) {
      product *= s;
      if (++in_product == 8) cost += std::log(product), product = 1, in_product = 0;
    } else {
      cost += window * c2 * std::log1p(r * r * inv_c2);
    }
    const double w = window / s;
    const double gc = gain * dfdc[k] * q.inv_std, gr = gain * dfdr[k] * q.inv_std;
    if constexpr (kPhotometric) {
      jacobian.row(k) << gc, gr, gc * a.x(), gc * a.y(), gr * a.x(), gr * a.y(), normalised, 1.0;
    } else {
      jacobian.row(k) << gc, gr, gc * a.x(), gc * a.y(), gr * a.x(), gr * a.y();
    }
    weighted.row(k) = w * jacobian.row(k);
    weighted_residual(k) = w * r;
  }
  for (int row = 0; row < N; ++row) {
    for (int col = 0; col <= row; ++col) {
      (*hessian)(row, col) = (*hessian)(col, row) = weighted.col(row).dot(jacobian.col(col));
    }
  }
  *gradient = jacobian.transpose() * weighted_residual;
  if (uniform) cost = c2 * (cost + std::log(product));
  return cost;
}

// Levenberg-Marquardt with the parameters projected into their box after each
// step (the bounds are simple: per coordinate). The observations of a track
// are independent given its fixed anchor, so each is its own 6- (or 8-)
// parameter problem: the dense solve of a whole track cost ~O(track^3) and
// ~90% of the refinement time in Ceres' generic machinery (docs/BENCHMARKS.md).
template <int N>
int SolvePatchProblem(const PatchProblem& q, const PatchParameters<N>& lower, const PatchParameters<N>& upper,
                      int max_iterations, PatchParameters<N>* x) {
  constexpr double kInitialDamping = 1e-4, kMaxDamping = 1e12, kFunctionTolerance = 1e-4, kStepTolerance = 1e-8;
  double damping = kInitialDamping;
  Eigen::Matrix<double, N, N> hessian, candidate_hessian;
  PatchParameters<N> gradient, candidate_gradient;
  double cost = EvaluatePatchProblem(q, *x, &hessian, &gradient);
  int iterations = 0;
  while (iterations < max_iterations) {
    ++iterations;
    Eigen::Matrix<double, N, N> damped = hessian;
    damped.diagonal() += damping * hessian.diagonal().cwiseMax(1e-9);
    const PatchParameters<N> candidate = (*x - damped.ldlt().solve(gradient)).cwiseMax(lower).cwiseMin(upper);
    const double step = (candidate - *x).norm();
    // The system at the candidate comes with its cost: kept if the step is taken.
    const double candidate_cost = EvaluatePatchProblem(q, candidate, &candidate_hessian, &candidate_gradient);
    if (candidate_cost < cost) {
      const double decrease = cost - candidate_cost;
      *x = candidate;
      hessian = candidate_hessian;
      gradient = candidate_gradient;
      damping = std::max(damping / 3, 1e-12);
      if (decrease <= kFunctionTolerance * cost || step <= kStepTolerance * (x->norm() + kStepTolerance)) break;
      cost = candidate_cost;
    } else {
      damping *= 4;
      if (damping > kMaxDamping || step <= kStepTolerance * (x->norm() + kStepTolerance)) break;
    }
  }
  return iterations;
}

// Solves one observation's offset and deformation (x: 6 entries in, 6 out),
// with the gain and bias as two more parameters where max_photometric_change > 0.
int SolveObservation(const PatchProblem& q, const Eigen::Vector2d& offset_lower, const Eigen::Vector2d& offset_upper,
                     const KeypointRefinementOptions& o, PatchParameters<kGeometricParameters>* x) {
  auto solve = [&](auto n) {
    constexpr int N = decltype(n)::value;
    PatchParameters<N> lower, upper, y = PatchParameters<N>::Zero();
    y.template head<kGeometricParameters>() = *x;
    lower.template head<2>() = offset_lower;
    upper.template head<2>() = offset_upper;
    lower.template segment<4>(2).setConstant(-o.max_deformation);
    upper.template segment<4>(2).setConstant(o.max_deformation);
    if constexpr (N == kPhotometricParameters) {
      lower.template tail<2>().setConstant(-o.max_photometric_change);
      upper.template tail<2>().setConstant(o.max_photometric_change);
    }
    const int iterations = SolvePatchProblem<N>(q, lower, upper, o.max_iterations, &y);
    *x = y.template head<kGeometricParameters>();
    return iterations;
  };
  if (o.max_photometric_change > 0) return solve(std::integral_constant<int, kPhotometricParameters>());
  return solve(std::integral_constant<int, kGeometricParameters>());
}

struct TrackResult {
  std::vector<std::pair<int, Eigen::Vector2d>> shifts;  // observation index -> kept shift
  size_t considered = 0, rejected = 0, skipped = 0;
  int iterations = 0;
};

// `origin`: the keypoints before any pass; offsets are bounded so that the
// total shift from there stays within max_shift_px per coordinate.
// `views[i]`: observation i's blurred window; `origin[i]`: its keypoint before any pass.
TrackResult RefineTrack(const Track& track, const TrackSampling& sampling, const std::vector<BlurredWindow>& views,
                        const std::vector<ImageFeatures>& features, const std::vector<Eigen::Vector2d>& origin,
                        const std::vector<Eigen::Vector2d>& u, const std::vector<double>& sample_weights,
                        const KeypointRefinementOptions& o) {
  TrackResult r;
  const bool uniform_weights =
      std::all_of(sample_weights.begin(), sample_weights.end(), [](double w) { return w == 1.0; });
  const size_t anchor = sampling.anchor;
  const TrackObservation& a = track.observations[anchor];
  const PatchFrame anchor_frame = FrameOf(features[a.image], a.keypoint, sampling.anchor_spacing);
  r.considered = track.observations.size() - 1;
  const Interpolator& anchor_interp = views[anchor].Interpolator();
  if (!PatchInside(views[anchor].ImageSize(), anchor_frame, u, 2.0)) {
    r.skipped = r.considered;
    return r;
  }
  const std::vector<double> anchor_patch = SamplePatch(anchor_interp, anchor_frame, {0, 0}, u);
  double anchor_mean, anchor_std;
  MeanStd(anchor_patch, &anchor_mean, &anchor_std);
  if (anchor_std < kMinPatchStd || Cornerness(anchor_interp, anchor_frame, u) < o.min_cornerness) {
    r.skipped = r.considered;
    return r;
  }
  struct Free {
    size_t index;
    PatchFrame frame;
    Eigen::Vector2d lower, upper;  // bounds of the offset
    std::vector<double> start_patch;
    PatchParameters<kGeometricParameters> x = PatchParameters<kGeometricParameters>::Zero();  // offset, deformation
  };
  std::vector<double> anchor_target(u.size());
  for (size_t k = 0; k < u.size(); ++k) anchor_target[k] = (anchor_patch[k] - anchor_mean) / anchor_std;
  std::vector<Free> free;
  free.reserve(track.observations.size());
  for (size_t i = 0; i < track.observations.size(); ++i) {
    if (i == anchor) continue;
    const TrackObservation& obs = track.observations[i];
    const PatchFrame frame = FrameOf(features[obs.image], obs.keypoint, sampling.Spacing(obs, features, o));
    const Interpolator& interp = views[i].Interpolator();
    if (!PatchInside(views[i].ImageSize(), frame, u, 2.0 + o.max_shift_px)) {
      ++r.skipped;
      continue;
    }
    std::vector<double> patch = SamplePatch(interp, frame, {0, 0}, u);
    double mean, stddev;
    MeanStd(patch, &mean, &stddev);
    if (stddev < kMinPatchStd) {
      ++r.skipped;
      continue;
    }
    const Eigen::Vector2d moved = frame.position - origin[i];
    const Eigen::Vector2d bound = Eigen::Vector2d::Constant(o.max_shift_px);
    free.push_back({i, frame, -bound - moved, bound - moved, std::move(patch)});
    Free& f = free.back();
    PatchProblem problem{&interp,         frame.position, {}, mean, 1.0 / stddev, &anchor_target, o.robust_loss_scale,
                         &sample_weights, uniform_weights};
    problem.a.reserve(u.size());
    for (const Eigen::Vector2d& uk : u) problem.a.push_back(frame.axes * uk);
    r.iterations =
        std::max(r.iterations, SolveObservation(problem, f.lower.cwiseMin(0.0), f.upper.cwiseMax(0.0), o, &f.x));
  }
  if (free.empty()) return r;
  for (const Free& f : free) {
    const Eigen::Vector2d shift(f.x(0), f.x(1));
    bool at_bound = false;
    for (int c = 0; c < 2; ++c) {
      at_bound = at_bound || shift(c) - f.lower(c) < kBoundTolerancePx || f.upper(c) - shift(c) < kBoundTolerancePx;
    }
    const double before = Ncc(anchor_patch, f.start_patch);
    PatchFrame deformed = f.frame;
    Eigen::Matrix2d d;
    d << 1 + f.x(2), f.x(3), f.x(4), 1 + f.x(5);
    deformed.axes = d * f.frame.axes;
    const double after = Ncc(anchor_patch, SamplePatch(views[f.index].Interpolator(), deformed, shift, u));
    if (at_bound || after < before || after < o.min_ncc) {
      ++r.rejected;
      continue;
    }
    r.shifts.emplace_back(static_cast<int>(f.index), shift);
  }
  return r;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// num_moved and the shift distribution of `stats` from the kept shifts (pixels).
void SetShiftStats(const std::vector<double>& shifts, KeypointRefinementStats* stats) {
  stats->num_moved = shifts.size();
  stats->mean_shift_px = stats->median_shift_px = stats->p95_shift_px = stats->max_shift_px = 0;
  if (shifts.empty()) return;
  double sum = 0;
  for (double s : shifts) sum += s;
  stats->mean_shift_px = sum / shifts.size();
  stats->median_shift_px = Percentile(shifts, 0.5);
  stats->p95_shift_px = Percentile(shifts, 0.95);
  stats->max_shift_px = *std::max_element(shifts.begin(), shifts.end());
}

}  // namespace

void KeypointRefinementOptions::Check() const {
  SG_CHECK(patch_size >= 3 && patch_size % 2 == 1, "refine: --patch-size must be odd and >= 3, got ", patch_size);
  SG_CHECK(coarse_patch_size == 0 ||
               (coarse_patch_size >= 3 && coarse_patch_size % 2 == 1 && coarse_patch_size <= patch_size),
           "refine: --coarse-patch-size must be 0 or odd, >= 3 and <= --patch-size, got ", coarse_patch_size);
  SG_CHECK(patch_scale > 0 && min_sample_spacing_px > 0 && max_sample_spacing_px >= min_sample_spacing_px,
           "refine: invalid patch scale / sample spacing");
  SG_CHECK(default_size_px > 0, "refine: the default keypoint size must be > 0");
  SG_CHECK(max_scale_ratio >= 1, "refine: the largest scale ratio must be >= 1, got ", max_scale_ratio);
  SG_CHECK(max_shift_px > 0, "refine: --max-shift must be > 0, got ", max_shift_px);
  SG_CHECK(max_deformation >= 0 && max_deformation < 1, "refine: --max-deformation must lie in [0, 1), got ",
           max_deformation);
  SG_CHECK(max_photometric_change >= 0 && max_photometric_change < 1,
           "refine: --max-photometric-change must lie in [0, 1), got ", max_photometric_change);
  SG_CHECK(smoothing_sigma >= 0, "refine: the smoothing sigma must be >= 0");
  SG_CHECK(robust_loss_scale > 0, "refine: the robust loss scale must be > 0");
  SG_CHECK(window_sigma >= 0, "refine: --window-sigma must be >= 0 (0: uniform), got ", window_sigma);
  SG_CHECK(max_iterations >= 1, "refine: need >= 1 iteration");
  SG_CHECK(min_cornerness >= 0 && min_cornerness <= 1, "refine: --min-cornerness must lie in [0, 1]");
  SG_CHECK(min_ncc >= -1 && min_ncc <= 1, "refine: --min-ncc must lie in [-1, 1], got ", min_ncc);
}

namespace {

// How far from its keypoint before any pass an observation's samples can
// reach: the offset bound (both coordinates), the patch at the largest
// deformation ((1 + 2 d) bounds the deformed axes' norm), and 1 px of slack.
double WindowRadius(double spacing, const KeypointRefinementOptions& o) {
  const double patch_reach = std::sqrt(2.0) * (o.patch_size / 2) * spacing;  // the patch's corner
  return std::sqrt(2.0) * o.max_shift_px + (1 + 2 * o.max_deformation) * patch_reach + 1.0;
}

Eigen::Vector2d PositionOf(const ImageFeatures& f, int k) {
  return {f.keypoints[2 * static_cast<size_t>(k)], f.keypoints[2 * static_cast<size_t>(k) + 1]};
}

// One track's state between the loading of its first and its last image.
struct PendingTrack {
  std::vector<ObservationWindow> windows;  // per observation
  size_t Bytes() const {
    size_t bytes = 0;
    for (const ObservationWindow& w : windows) bytes += w.Bytes();
    return bytes;
  }
};

// What the stats need of one track (its last pass's counts), kept for all tracks.
struct TrackOutcome {
  uint32_t considered = 0, rejected = 0, skipped = 0;
  int iterations = 0;  // over both passes
};

// Both passes of one track (coarse blur, then fine): the kept shifts are
// applied to `features` after each pass (the track owns its keypoints).
TrackOutcome RefineTrackPasses(const Track& track, const TrackSampling& sampling, const PendingTrack& pending,
                               std::vector<ImageFeatures>& features, const std::vector<PassGrid>& passes,
                               const KeypointRefinementOptions& o) {
  std::vector<Eigen::Vector2d> origin;
  for (const TrackObservation& obs : track.observations)
    origin.push_back(PositionOf(features[obs.image], obs.keypoint));
  TrackOutcome outcome;
  for (const PassGrid& grid : passes) {
    std::vector<BlurredWindow> views;
    views.reserve(track.observations.size());
    for (size_t i = 0; i < track.observations.size(); ++i) {
      views.emplace_back(pending.windows[i], grid.sigma * sampling.Ratio(track.observations[i], features, o));
    }
    const TrackResult pass = RefineTrack(track, sampling, views, features, origin, grid.u, grid.weights, o);
    outcome.considered = static_cast<uint32_t>(pass.considered);
    outcome.rejected = static_cast<uint32_t>(pass.rejected);
    outcome.skipped = static_cast<uint32_t>(pass.skipped);
    outcome.iterations += pass.iterations;
    for (const auto& [index, shift] : pass.shifts) {
      const TrackObservation& obs = track.observations[index];
      float* kp = &features[obs.image].keypoints[2 * static_cast<size_t>(obs.keypoint)];
      kp[0] += static_cast<float>(shift.x());
      kp[1] += static_cast<float>(shift.y());
    }
  }
  return outcome;
}

}  // namespace

KeypointRefinementStats RefineKeypoints(size_t num_images, const GrayImageLoader& load_image,
                                        std::vector<ImageFeatures>& features, const std::vector<Track>& tracks,
                                        const KeypointRefinementOptions& o) {
  o.Check();
  SG_CHECK(num_images == features.size(), "refine: ", num_images, " images for ", features.size(), " feature sets");
  // Which observations each image serves, and the image after which each track is complete.
  std::vector<std::vector<std::pair<size_t, size_t>>> served(num_images);  // image -> (track, observation)
  std::vector<std::vector<size_t>> completed(num_images);                  // image -> tracks complete after it
  for (size_t t = 0; t < tracks.size(); ++t) {
    int last = -1;
    for (size_t i = 0; i < tracks[t].observations.size(); ++i) {
      const TrackObservation& obs = tracks[t].observations[i];
      SG_CHECK(obs.image >= 0 && static_cast<size_t>(obs.image) < num_images && obs.keypoint >= 0 &&
                   static_cast<size_t>(obs.keypoint) < features[obs.image].Size(),
               "refine: track ", t, " observes keypoint ", obs.keypoint, " of image ", obs.image,
               ", which is not there");
      served[obs.image].emplace_back(t, i);
      last = std::max(last, obs.image);
    }
    if (last >= 0) completed[last].push_back(t);
  }
  const std::vector<ImageFeatures> start_positions = [&] {
    std::vector<ImageFeatures> positions(features.size());
    for (size_t i = 0; i < features.size(); ++i) positions[i].keypoints = features[i].keypoints;
    return positions;
  }();
  const double max_sigma = std::max(o.coarse_smoothing_sigma, o.smoothing_sigma);
  // Coarse (a wide basin, a sparser grid suffices at its blur), then fine.
  std::vector<PassGrid> passes;
  if (o.coarse_smoothing_sigma > 0) {  // 0: no coarse pass
    const int samples = o.coarse_patch_size > 0 ? o.coarse_patch_size : o.patch_size;
    passes.push_back({o.coarse_smoothing_sigma, PatchOffsets(o.patch_size, samples), {}});
  }
  passes.push_back({o.smoothing_sigma, PatchOffsets(o.patch_size, o.patch_size), {}});
  for (PassGrid& grid : passes) grid.weights = SampleWeights(grid.u, o.patch_size, o.window_sigma);
  const int threads = ResolveThreadCount(o.threads).threads;
  // Anchor, spacing and scale ratios depend on the keypoints' scores, sizes
  // and degrees, which refinement does not change: once per track.
  std::vector<TrackSampling> samplings;
  samplings.reserve(tracks.size());
  for (const Track& track : tracks) samplings.emplace_back(track, features, o);
  std::vector<PendingTrack> pending(tracks.size());
  std::vector<TrackOutcome> outcomes(tracks.size());
  size_t held_bytes = 0, peak_bytes = 0;
  for (size_t image = 0; image < num_images; ++image) {
    if (served[image].empty()) continue;
    // One image in memory at a time: its observations' windows are cut, then it goes.
    {
      const cv::Mat gray = load_image(image);
      SG_CHECK(gray.type() == CV_8UC1 && !gray.empty(), "refine: image ", image, " must be 8-bit gray");
      const ImageFeatures& f = features[image];
      SG_CHECK(f.width <= 0 || (f.width == gray.cols && f.height == gray.rows), "refine: image ", image, " is ",
               gray.cols, "x", gray.rows, " but its features were made on ", f.width, "x", f.height);
      for (const auto& [t, i] : served[image]) {
        PendingTrack& p = pending[t];
        if (p.windows.empty()) p.windows.resize(tracks[t].observations.size());
        const TrackObservation& obs = tracks[t].observations[i];
        const Eigen::Vector2d centre = PositionOf(f, obs.keypoint);
        const TrackSampling& sampling = samplings[t];
        p.windows[i] =
            CutObservationWindow(gray, centre.x(), centre.y(), WindowRadius(sampling.Spacing(obs, features, o), o),
                                 max_sigma * sampling.Ratio(obs, features, o));
        held_bytes += p.windows[i].Bytes();
      }
    }
    peak_bytes = std::max(peak_bytes, held_bytes);
    // Tracks complete with this image are independent: in parallel, then their windows go.
    const std::vector<size_t>& ready = completed[image];
    ParallelFor(ready.size(), threads, [&](size_t r) {
      const size_t t = ready[r];
      outcomes[t] = RefineTrackPasses(tracks[t], samplings[t], pending[t], features, passes, o);
    });
    for (const size_t t : ready) {
      held_bytes -= pending[t].Bytes();
      pending[t] = PendingTrack();
    }
  }

  KeypointRefinementStats stats;
  stats.num_tracks = tracks.size();
  double iterations = 0;
  for (const TrackOutcome& outcome : outcomes) {
    stats.num_observations += outcome.considered;
    stats.num_rejected += outcome.rejected;
    stats.num_skipped += outcome.skipped;
    iterations += outcome.iterations;
  }
  stats.mean_iterations = tracks.empty() ? 0 : iterations / tracks.size();
  stats.peak_window_mb = static_cast<double>(peak_bytes) / (1 << 20);
  // Shifts over both passes, per observation that moved at all.
  std::vector<double> shifts;
  for (size_t i = 0; i < features.size(); ++i) {
    for (size_t k = 0; k < features[i].Size(); ++k) {
      const double d = std::hypot(features[i].keypoints[2 * k] - start_positions[i].keypoints[2 * k],
                                  features[i].keypoints[2 * k + 1] - start_positions[i].keypoints[2 * k + 1]);
      if (d > 0) shifts.push_back(d);
    }
  }
  SetShiftStats(shifts, &stats);
  return stats;
}

KeypointRefinementStats RefineKeypoints(const std::vector<cv::Mat>& gray_images, std::vector<ImageFeatures>& features,
                                        const std::vector<Track>& tracks, const KeypointRefinementOptions& options) {
  return RefineKeypoints(
      gray_images.size(), [&](size_t image) { return gray_images[image]; }, features, tracks, options);
}

}  // namespace sceneglue
