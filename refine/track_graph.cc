#include "refine/track_graph.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <unordered_map>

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
  edges_.emplace_back(a, b);
  const int ra = Find(a), rb = Find(b);
  if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
}

int TrackGraph::ImageOf(int node) const {
  return static_cast<int>(std::upper_bound(offsets_.begin(), offsets_.end(), static_cast<size_t>(node)) -
                          offsets_.begin()) -
         1;
}

std::vector<std::vector<std::pair<int, int>>> TrackGraph::SplitInconsistent(
    const std::vector<int>& nodes, const std::vector<std::pair<int, int>>& component_edges, size_t* cut_matches) const {
  // Local indices, the component's matches and each node's neighbours.
  std::unordered_map<int, int> local;
  for (size_t i = 0; i < nodes.size(); ++i) local[nodes[i]] = static_cast<int>(i);
  std::vector<std::pair<int, int>> edges;
  for (const auto& [a, b] : component_edges) edges.emplace_back(local.at(a), local.at(b));
  std::vector<std::vector<int>> neighbours(nodes.size());
  for (const auto& [a, b] : edges) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  for (auto& n : neighbours) std::sort(n.begin(), n.end());
  std::vector<int> support(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto& na = neighbours[edges[e].first];
    const auto& nb = neighbours[edges[e].second];
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    support[e] = static_cast<int>(common.size());
  }
  std::vector<size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return support[x] > support[y]; });
  // Union-find over the component; each root keeps its set's images (sorted).
  std::vector<int> parent(nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int>> images(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) images[i] = {ImageOf(nodes[i])};
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const size_t e : order) {
    int ra = find(edges[e].first), rb = find(edges[e].second);
    if (ra == rb) continue;
    std::vector<int> merged;
    std::set_union(images[ra].begin(), images[ra].end(), images[rb].begin(), images[rb].end(),
                   std::back_inserter(merged));
    if (merged.size() != images[ra].size() + images[rb].size()) continue;  // an image twice
    if (ra > rb) std::swap(ra, rb);
    parent[rb] = ra;
    images[ra] = std::move(merged);
    images[rb].clear();
  }
  std::vector<int> degree(nodes.size(), 0);
  size_t cut = 0;
  for (const auto& [a, b] : edges) {
    if (find(a) != find(b)) {
      ++cut;
      continue;
    }
    ++degree[a];
    ++degree[b];
  }
  std::map<int, std::vector<std::pair<int, int>>> sets;  // root -> (node, degree), nodes ascending
  for (size_t i = 0; i < nodes.size(); ++i) sets[find(static_cast<int>(i))].emplace_back(nodes[i], degree[i]);
  std::vector<std::vector<std::pair<int, int>>> result;
  for (auto& [root, members] : sets) {
    if (members.size() >= 2) result.push_back(std::move(members));
  }
  if (cut_matches) *cut_matches += cut;
  return result;
}

std::vector<Track> TrackGraph::Tracks(size_t max_track_size, TrackGraphStats* stats, bool split_inconsistent) const {
  std::map<int, std::vector<int>> components;  // root -> nodes, ascending
  for (size_t node = 0; node < parent_.size(); ++node) {
    if (degree_[node] > 0) components[Find(static_cast<int>(node))].push_back(static_cast<int>(node));
  }
  TrackGraphStats s;
  s.num_matches = num_matches_;
  std::vector<Track> tracks;
  // Pieces of at most max_track_size, the best-connected observations first.
  const auto add_track = [&](std::vector<TrackObservation> obs) {
    if (obs.size() < 2) return;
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
  };
  // Nodes ascending are grouped by image: a component is inconsistent where two neighbours share one.
  const auto holds_an_image_twice = [&](const std::vector<int>& nodes) {
    for (size_t i = 1; i < nodes.size(); ++i) {
      if (ImageOf(nodes[i]) == ImageOf(nodes[i - 1])) return true;
    }
    return false;
  };
  const auto observation = [&](int node, int degree) {
    const int image = ImageOf(node);
    return TrackObservation{image, node - static_cast<int>(offsets_[image]), degree};
  };
  // The matches of each inconsistent component, bucketed once.
  std::map<int, std::vector<std::pair<int, int>>> component_edges;
  for (const auto& [root, nodes] : components) {
    if (holds_an_image_twice(nodes)) component_edges[root];
  }
  if (split_inconsistent) {
    for (const auto& e : edges_) {
      const auto it = component_edges.find(Find(e.first));
      if (it != component_edges.end()) it->second.push_back(e);
    }
  }
  for (const auto& [root, nodes] : components) {
    if (!component_edges.count(root)) {
      std::vector<TrackObservation> obs;
      for (int node : nodes) obs.push_back(observation(node, degree_[node]));
      add_track(std::move(obs));
      continue;
    }
    ++s.num_inconsistent_tracks;
    if (!split_inconsistent) continue;
    for (const auto& members : SplitInconsistent(nodes, component_edges.at(root), &s.num_cut_matches)) {
      std::vector<TrackObservation> piece;
      for (const auto& [node, degree] : members) piece.push_back(observation(node, degree));
      ++s.num_split_tracks;
      add_track(std::move(piece));
    }
  }
  s.num_tracks = tracks.size();
  if (stats) *stats = s;
  return tracks;
}

}  // namespace sceneglue
