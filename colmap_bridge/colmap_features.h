// Features COLMAP extracted, read from its database into the form our
// matchers take.
//
// Conversion (documented for users): COLMAP 3.8 stores SIFT descriptors as
// uint8 after its default L1-root ("RootSIFT") normalisation, scaled by 512
// and clamped to 255; we divide by 512 and L2-normalise, which gives back the
// unit RootSIFT vectors our extractor produces (up to 8-bit rounding).
// Keypoints move from COLMAP's pixel convention to ours (-0.5). COLMAP keeps
// no detection score, so every keypoint gets `keypoint_score` (default: the
// median score of our RootSIFT keypoints, measured at 0.31-0.37).
#pragma once

#include "colmap_bridge/database.h"
#include "features/image_features.h"

namespace sceneglue {

constexpr float kColmapDescriptorScale = 512.0f;
constexpr float kDefaultColmapKeypointScore = 0.35f;

struct DatabaseFeatureOptions {
  float keypoint_score = kDefaultColmapKeypointScore;
  void Check() const;
};

// A database image's keypoints in our pixel convention (pixel centres at
// integers), scored `score`, with COLMAP's shape as scale and orientation
// (empty when the blob has only x, y); no descriptors.
ImageFeatures FeaturesFromKeypointBlob(const KeypointBlob& keypoints, const Camera& camera, float score);

// The inverse for positions: x, y of `keypoints` from `features` (our
// convention -> COLMAP's); the shape columns stay. Sizes must agree.
void SetKeypointBlobPositions(const ImageFeatures& features, KeypointBlob& keypoints);

// Throws Error naming the database and image when keypoints or descriptors
// are missing or disagree in count, or descriptors are not 128-d.
ImageFeatures ReadDatabaseFeatures(const ColmapDatabase& database, uint32_t image_id, const Camera& camera,
                                   const DatabaseFeatureOptions& options);

// Preconditions of matching a database's SIFT features, each failure one
// Error naming the database: every image has SIFT descriptors of one type
// (4.x types other than SIFT, or a mix of types, are refused: the SIFT model
// cannot match them), and in 3.12+ layouts every image has its frame rows.
void CheckDatabaseIsMatchable(const ColmapDatabase& database);

// Scale and orientation of COLMAP's keypoint rows (2: none, 4: x y scale
// orientation, 6: x y a11 a12 a21 a22) as COLMAP computes them.
void KeypointShape(const KeypointBlob& keypoints, size_t index, float* scale, float* orientation);

}  // namespace sceneglue
