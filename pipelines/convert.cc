#include "pipelines/convert.h"

#include <iostream>

#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "scene/nerf_transforms.h"
#include "scene/nvm_reader.h"
#include "scene/strecha_cameras.h"
#include "util/error.h"

namespace sceneglue {
namespace {

ModelStatistics WriteConverted(const Reconstruction& model, const ConvertOptions& o) {
  WriteModel(model, o.out, o.format == "txt" ? ModelFormat::kText : ModelFormat::kBinary);
  const ModelStatistics s = ComputeModelStatistics(model);
  std::cout << "wrote " << o.out << ": " << s.num_registered_images << " images, " << s.num_points3D << " points\n";
  return s;
}

}  // namespace

void ConvertOptions::Check() const {
  SG_CHECK(!input.empty() && !out.empty(), "convert: an input and --out are required");
  SG_CHECK(format == "bin" || format == "txt", "convert: unknown --format '", format, "' (bin | txt)");
}

ModelStatistics RunConvertNvm(const ConvertOptions& o) {
  o.Check();
  SG_CHECK(!o.intrinsics.empty(), "convert nvm: --intrinsics is required");
  return WriteConverted(ReadNvmModel(o.input, ReadIntrinsicsList(o.intrinsics)), o);
}

ModelStatistics RunConvertStrecha(const ConvertOptions& o) {
  o.Check();
  return WriteConverted(StrechaToModel(ReadStrechaCameras(o.input)), o);
}

ModelStatistics RunConvertNerf(const ConvertOptions& o) {
  o.Check();
  return WriteConverted(ReadNerfTransforms(o.input, o.image_root), o);
}

}  // namespace sceneglue
