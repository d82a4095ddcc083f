// Track-level keypoint refinement from image appearance alone (no
// reconstruction): every observation of a track moves by at most
// max_shift_px so that its intensity patch agrees with the track's anchor
// (by default its most connected observation: most matches, then highest
// detection score; see AnchorChoice).
//
// Patches are sampled in each keypoint's own frame (SIFT scale and
// orientation: the frame its descriptor was computed in, so patches of one
// track see the same surface despite scale and rotation changes; with
// consistent_scale the spacing and the blur scale with the keypoint's size
// over the anchor's), from the image blurred by smoothing_sigma and
// interpolated bicubically; each patch is
// normalised by its mean and standard deviation at the start. Per non-anchor
// observation a 2-D offset, an affine deformation and a gain and bias of the
// normalised intensities (the patch's brightness changes as it moves), with box bounds, solved
// by Levenberg-Marquardt with a Cauchy loss per sample (occlusion or
// specularity in part of a patch does not pull the offset); the anchor is
// fixed, so a track's observations are independent problems. A shift is kept only when the normalised cross-correlation
// with the anchor improves, reaches min_ncc and the offset is not stuck at its bound; otherwise the keypoint stays
// where it was.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <functional>
#include <vector>

#include "features/image_features.h"
#include "refine/track_graph.h"

namespace sceneglue {

// Which observation of a track is the fixed anchor the others align to.
enum class AnchorChoice {
  kMostMatches,   // the most matches, then the highest detection score (in a sequence: the central view)
  kHighestScore,  // the highest detection score, then the most matches (a caller marks its fixed views by score)
};

struct KeypointRefinementOptions {
  AnchorChoice anchor_choice = AnchorChoice::kMostMatches;
  int patch_size = 11;  // samples per side (odd)
  // Samples per side in the coarse pass, spread over the same patch (odd, at
  // most patch_size; 0: patch_size): its blur needs no denser grid.
  int coarse_patch_size = 7;
  double patch_scale = 4.0;  // patch side / keypoint diameter (SIFT's size)
  double min_sample_spacing_px = 0.5;
  double max_sample_spacing_px = 3.0;
  double default_size_px = 8.0;  // diameter when the features carry no scales
  // A track's patches cover the same surface: each observation's sample
  // spacing and blur are the anchor's times its keypoint's size over the
  // anchor's (clamped to [1 / max_scale_ratio, max_scale_ratio]); false: each
  // keypoint's own clamped spacing and one blur for all.
  bool consistent_scale = true;
  double max_scale_ratio = 4.0;
  double max_shift_px = 3.0;  // bound of every coordinate of every offset
  // Each patch may also deform affinely by (I + D), |D_ij| <= this: the local
  // foreshortening between views (0: translation only).
  double max_deformation = 0.3;
  // Each patch's normalised intensities may also change by a gain (1 + g)
  // and a bias b, |g|, |b| <= this (0: mean and spread fixed at the start).
  double max_photometric_change = 0.2;
  // Coarse to fine: first on the images blurred by coarse_smoothing_sigma (a
  // wide basin), then by smoothing_sigma (precision); 0 skips the coarse pass.
  double coarse_smoothing_sigma = 1.5;
  double smoothing_sigma = 0.7;
  double robust_loss_scale = 0.5;  // Cauchy scale on normalised intensity differences
  // Gaussian weight over the patch's samples, sigma in patch half-widths (0: uniform).
  double window_sigma = 0.0;
  int max_iterations = 25;
  size_t max_track_size = 32;  // larger tracks are split (TrackGraph::Tracks)
  // Components with two keypoints of one image: split into consistent tracks
  // by their best-supported matches (TrackGraph::Tracks); false: dropped.
  bool split_inconsistent_tracks = true;
  double min_ncc = 0.5;
  // Tracks whose anchor patch is edge-like (structure-tensor eigenvalue ratio
  // below this) are left alone: along an edge appearance fixes no position.
  double min_cornerness = 0.0;
  int threads = 0;  // 0: all cores

  void Check() const;
};

struct KeypointRefinementStats {
  size_t num_tracks = 0;
  size_t num_observations = 0;  // non-anchor observations considered
  size_t num_moved = 0;         // shifts kept
  size_t num_rejected = 0;      // NCC not better, below min_ncc, or at the bound
  size_t num_skipped = 0;       // patch outside the image, flat, or the anchor's edge-like
  double mean_shift_px = 0, median_shift_px = 0, p95_shift_px = 0, max_shift_px = 0;  // of the kept shifts
  double mean_iterations = 0;  // solver iterations per track (its slowest observation; both passes)
  double peak_window_mb = 0;   // image windows held at once (tracks waiting for their last image)
};

// Image i as 8-bit gray (the size its features were made on); called once per
// image that has observations, in index order.
using GrayImageLoader = std::function<cv::Mat(size_t image)>;

// Moves the keypoints of `features` (pixel centres at integers, as stored)
// in place. `gray_images`: 8-bit gray, in the same order as `features` and
// the tracks' image indices. The stats' shifts are the total of both passes.
KeypointRefinementStats RefineKeypoints(const std::vector<cv::Mat>& gray_images, std::vector<ImageFeatures>& features,
                                        const std::vector<Track>& tracks, const KeypointRefinementOptions& options);

// The same, with the images loaded one at a time: each observation keeps only
// the window of its image that its refinement can read, and a track is
// refined (and its windows dropped) once its last image is loaded, so memory
// follows the tracks that span the current image, not the number of images.
// Order the images so that tracks span few consecutive indices (a sequence,
// or pairs sorted by covisibility) to keep that small.
KeypointRefinementStats RefineKeypoints(size_t num_images, const GrayImageLoader& load_image,
                                        std::vector<ImageFeatures>& features, const std::vector<Track>& tracks,
                                        const KeypointRefinementOptions& options);

}  // namespace sceneglue
