// features.h5 in HLoc's layout: one group per image path (nested groups for
// subfolders) with `keypoints` [N x 2], `descriptors` [D x N], `scores` [N]
// and `image_size` [2] = original (W, H); we add `scales` / `orientations`
// [N] when known and string attributes (extractor name and options). Files
// written by HLoc (fp16 data, no attributes) read the same way.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "features/image_features.h"
#include "storage/h5_file.h"

namespace sceneglue {

constexpr const char* kFeatureMarker = "keypoints";

void WriteImageFeatures(H5File& file, const std::string& image_name, const ImageFeatures& features,
                        const std::map<std::string, std::string>& attributes);

// Throws Error naming the file and image when absent or inconsistent.
ImageFeatures ReadImageFeatures(const H5File& file, const std::string& image_name);

class FeatureFileReader {
 public:
  explicit FeatureFileReader(const std::string& path);
  bool Has(const std::string& image_name) const;
  ImageFeatures Read(const std::string& image_name) const { return ReadImageFeatures(file_, image_name); }
  std::vector<std::string> ImageNames() const { return file_.GroupsContaining(kFeatureMarker); }
  const std::string& Path() const { return file_.Path(); }

 private:
  H5File file_;
};

}  // namespace sceneglue
