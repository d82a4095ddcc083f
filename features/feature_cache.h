// A bounded least-recently-used cache of per-image features, so matching many
// pairs keeps memory independent of the pair count.
#pragma once

#include <functional>
#include <list>
#include <memory>
#include <string>
#include <unordered_map>

#include "features/image_features.h"

namespace sceneglue {

class FeatureCache {
 public:
  using Loader = std::function<ImageFeatures(const std::string&)>;
  FeatureCache(Loader loader, size_t capacity);

  std::shared_ptr<const ImageFeatures> Get(const std::string& name);
  size_t Size() const { return entries_.size(); }
  size_t Loads() const { return loads_; }

 private:
  Loader loader_;
  size_t capacity_;
  size_t loads_ = 0;
  std::list<std::string> order_;  // most recent first
  struct Entry {
    std::shared_ptr<const ImageFeatures> features;
    std::list<std::string>::iterator position;
  };
  std::unordered_map<std::string, Entry> entries_;
};

}  // namespace sceneglue
