// Tracks from pairwise matches: union-find over (image, keypoint) nodes.
// A component that holds two keypoints of one image is inconsistent (a wrong
// match somewhere): it is dropped, so refinement never merges two features of
// one image into one point.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sceneglue {

struct TrackObservation {
  int image = 0;     // index into the image list the graph was built over
  int keypoint = 0;  // index into that image's keypoints
  int degree = 0;    // matches this observation takes part in
};

struct Track {
  std::vector<TrackObservation> observations;  // >= 2, one per image, sorted by image
};

struct TrackGraphStats {
  size_t num_matches = 0;
  size_t num_tracks = 0;                // consistent tracks of >= 2 observations
  size_t num_inconsistent_tracks = 0;   // dropped: two keypoints of one image
  size_t num_observations = 0;          // in the kept tracks
};

class TrackGraph {
 public:
  // keypoint_counts[i]: keypoints of image i.
  explicit TrackGraph(const std::vector<size_t>& keypoint_counts);

  // keypoint k0 of image i0 matches keypoint k1 of image i1 (i0 != i1).
  void AddMatch(int image0, int keypoint0, int image1, int keypoint1);

  // The consistent tracks, split into pieces of at most `max_track_size`
  // observations (0: no cap); each piece keeps the highest-degree ones
  // together. Deterministic: ordered by their first node.
  std::vector<Track> Tracks(size_t max_track_size, TrackGraphStats* stats) const;

 private:
  int Find(int node) const;
  std::vector<size_t> offsets_;
  mutable std::vector<int> parent_;
  std::vector<int> degree_;
  size_t num_matches_ = 0;
};

}  // namespace sceneglue
