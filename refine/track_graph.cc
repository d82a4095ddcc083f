#include "refine/track_graph.h"

#include <algorithm>
#include <map>

#include "util/error.h"

namespace sceneglue {

TrackGraph::TrackGraph(const std::vector<size_t>& keypoint_counts) {
  offsets_.push_back(0);
  for (size_t n : keypoint_counts) offsets_.push_back(offsets_.back() + n);
  parent_.resize(offsets_.back());
  for (size_t i = 0; i < parent_.size(); ++i) parent_[i] = static_cast<int>(i);
  degree_.assign(offsets_.back(), 0);
}

int TrackGraph::Find(int node) const {
  while (parent_[node] != node) {
    parent_[node] = parent_[parent_[node]];  // path halving
    node = parent_[node];
  }
  return node;
}

void TrackGraph::AddMatch(int image0, int keypoint0, int image1, int keypoint1) {
  const int images = static_cast<int>(offsets_.size()) - 1;
  SG_CHECK(image0 >= 0 && image0 < images && image1 >= 0 && image1 < images && image0 != image1,
           "track graph: bad image pair ", image0, " ", image1);
  SG_CHECK(keypoint0 >= 0 && static_cast<size_t>(keypoint0) < offsets_[image0 + 1] - offsets_[image0] &&
               keypoint1 >= 0 && static_cast<size_t>(keypoint1) < offsets_[image1 + 1] - offsets_[image1],
           "track graph: keypoint out of range in the match of images ", image0, " and ", image1);
  const int a = static_cast<int>(offsets_[image0]) + keypoint0;
  const int b = static_cast<int>(offsets_[image1]) + keypoint1;
  ++degree_[a];
  ++degree_[b];
  ++num_matches_;
  const int ra = Find(a), rb = Find(b);
  if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
}

std::vector<Track> TrackGraph::Tracks(size_t max_track_size, TrackGraphStats* stats) const {
  std::map<int, std::vector<int>> components;  // root -> nodes, ascending
  for (size_t node = 0; node < parent_.size(); ++node) {
    if (degree_[node] > 0) components[Find(static_cast<int>(node))].push_back(static_cast<int>(node));
  }
  TrackGraphStats s;
  s.num_matches = num_matches_;
  std::vector<Track> tracks;
  for (const auto& [root, nodes] : components) {
    std::vector<TrackObservation> obs;
    bool consistent = true;
    for (int node : nodes) {
      const int image = static_cast<int>(std::upper_bound(offsets_.begin(), offsets_.end(), static_cast<size_t>(node)) -
                                         offsets_.begin()) - 1;
      if (!obs.empty() && obs.back().image == image) consistent = false;
      obs.push_back({image, node - static_cast<int>(offsets_[image]), degree_[node]});
    }
    if (!consistent) {
      ++s.num_inconsistent_tracks;
      continue;
    }
    if (obs.size() < 2) continue;
    // Pieces of at most max_track_size, the best-connected observations first.
    std::stable_sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.degree > b.degree; });
    const size_t piece = max_track_size > 0 ? max_track_size : obs.size();
    for (size_t start = 0; start < obs.size(); start += piece) {
      Track t;
      t.observations.assign(obs.begin() + start, obs.begin() + std::min(obs.size(), start + piece));
      if (t.observations.size() < 2) continue;
      std::sort(t.observations.begin(), t.observations.end(),
                [](const auto& a, const auto& b) { return a.image < b.image; });
      s.num_observations += t.observations.size();
      tracks.push_back(std::move(t));
    }
  }
  s.num_tracks = tracks.size();
  if (stats) *stats = s;
  return tracks;
}

}  // namespace sceneglue
