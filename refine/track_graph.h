// Tracks from pairwise matches: union-find over (image, keypoint) nodes.
// A component that holds two keypoints of one image is inconsistent (a wrong
// match somewhere, or a detector's near-duplicate): refinement must never
// merge two features of one image into one point, so it is either dropped or
// split into consistent tracks (SplitInconsistent below).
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
  size_t num_tracks = 0;               // consistent tracks of >= 2 observations
  size_t num_inconsistent_tracks = 0;  // components with two keypoints of one image
  size_t num_split_tracks = 0;         // consistent tracks recovered from them (split_inconsistent)
  size_t num_cut_matches = 0;          // their matches that join two of those tracks
  size_t num_observations = 0;         // in the kept tracks
};

class TrackGraph {
 public:
  // keypoint_counts[i]: keypoints of image i.
  explicit TrackGraph(const std::vector<size_t>& keypoint_counts);

  // keypoint k0 of image i0 matches keypoint k1 of image i1 (i0 != i1).
  void AddMatch(int image0, int keypoint0, int image1, int keypoint1);

  // The consistent tracks, split into pieces of at most `max_track_size`
  // observations (0: no cap); each piece keeps the highest-degree ones
  // together. Deterministic: ordered by their first node. An inconsistent
  // component is dropped, or with `split_inconsistent` split: its matches,
  // the best supported first (most common neighbours of their two keypoints:
  // a correct match closes triangles with the track's other views, a wrong
  // link few), join their keypoints' sets only while no set holds two
  // keypoints of one image; a keypoint's degree is then its matches inside
  // its own set.
  std::vector<Track> Tracks(size_t max_track_size, TrackGraphStats* stats, bool split_inconsistent = false) const;

 private:
  int Find(int node) const;
  int ImageOf(int node) const;
  // Consistent node sets of one inconsistent component (nodes ascending) and
  // each node's degree inside its set; the count of matches between sets.
  std::vector<std::vector<std::pair<int, int>>> SplitInconsistent(
      const std::vector<int>& nodes, const std::vector<std::pair<int, int>>& component_edges,
      size_t* cut_matches) const;
  std::vector<std::pair<int, int>> edges_;  // every match as (node, node)
  std::vector<size_t> offsets_;
  mutable std::vector<int> parent_;
  std::vector<int> degree_;
  size_t num_matches_ = 0;
};

}  // namespace sceneglue
