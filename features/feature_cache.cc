#include "features/feature_cache.h"

#include "util/error.h"

namespace sceneglue {

FeatureCache::FeatureCache(Loader loader, size_t capacity) : loader_(std::move(loader)), capacity_(capacity) {
  SG_CHECK(capacity_ > 0, "feature cache: capacity must be > 0");
}

std::shared_ptr<const ImageFeatures> FeatureCache::Get(const std::string& name) {
  auto it = entries_.find(name);
  if (it != entries_.end()) {
    order_.splice(order_.begin(), order_, it->second.position);
    return it->second.features;
  }
  auto features = std::make_shared<const ImageFeatures>(loader_(name));
  ++loads_;
  if (entries_.size() >= capacity_) {
    entries_.erase(order_.back());
    order_.pop_back();
  }
  order_.push_front(name);
  entries_[name] = {features, order_.begin()};
  return features;
}

}  // namespace sceneglue
