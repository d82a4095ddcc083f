#include "pipelines/reconstruct.h"

#include <filesystem>
#include <utility>

#include "pipelines/option_vocabulary.h"
#include "scene/model_io.h"
#include "util/error.h"

namespace sceneglue {

namespace fs = std::filesystem;

void ReconstructOptions::Check() const {
  SG_CHECK(!database.empty() && !images.empty() && !out.empty(), "reconstruct: database, images and out are required");
}

ReconstructSummary RunReconstruct(const ReconstructOptions& o, const ColmapRunner& colmap) {
  o.Check();
  const fs::path out = o.out;
  const fs::path partial = out.string() + ".partial";
  fs::remove_all(partial);
  fs::create_directories(partial);
  std::vector<std::pair<std::string, std::string>> extra;
  if (!o.refine_intrinsics) {
    extra = {{"Mapper.ba_refine_focal_length", "0"}, {"Mapper.ba_refine_extra_params", "0"}};
  }
  if (o.mapper == MapperKind::kHierarchical) {
    std::vector<std::pair<std::string, std::string>> options = {
        {"database_path", o.database}, {"image_path", o.images}, {"output_path", partial.string()}};
    options.insert(options.end(), extra.begin(), extra.end());
    colmap.Run("hierarchical_mapper", options);
  } else {
    colmap.Map(o.database, o.images, partial.string(), extra);
  }
  SG_CHECK(IsModelDir((partial / "0").string()), "colmap mapper reconstructed no model from ", o.database, " (see ",
           colmap.LogPath(), ")");
  fs::remove_all(out);
  fs::rename(partial, out);  // the models appear complete or not at all
  return ReadReconstructSummary(out.string());
}

ReconstructSummary ReadReconstructSummary(const std::string& out) {
  ReconstructSummary summary;
  size_t best_registered = 0;
  for (size_t k = 0; IsModelDir((fs::path(out) / std::to_string(k)).string()); ++k) {
    const std::string dir = (fs::path(out) / std::to_string(k)).string();
    summary.models.push_back({dir, ComputeModelStatistics(ReadModel(dir))});
    if (summary.models.back().statistics.num_registered_images > best_registered) {
      best_registered = summary.models.back().statistics.num_registered_images;
      summary.best = static_cast<int>(k);
    }
  }
  return summary;
}

}  // namespace sceneglue
