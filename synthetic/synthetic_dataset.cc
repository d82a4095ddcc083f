#include "synthetic/synthetic_dataset.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

std::string ImageName(int index) {
  std::ostringstream name;
  name << std::setw(3) << std::setfill('0') << index << ".png";
  return name.str();
}

void WritePng(const cv::Mat& image, const fs::path& path) {
  std::vector<uint8_t> bytes;
  SG_CHECK(cv::imencode(".png", image, bytes), "cannot encode ", path.string());
  WriteFileAtomically(path.string(), bytes);
}

}  // namespace

void SyntheticDatasetOptions::Check() const {
  SG_CHECK(num_images >= 2, "synthetic dataset: num_images must be >= 2");
  SG_CHECK(num_queries >= 0, "synthetic dataset: num_queries must be >= 0");
  SG_CHECK(radius > scene.ground_half_size * 0.5, "synthetic dataset: cameras must stand outside the boxes");
  SG_CHECK(arc_degrees > 0 && arc_degrees < 180, "synthetic dataset: arc_degrees must be in (0, 180)");
  scene.Check();
}

SyntheticDataset WriteSyntheticDataset(const SyntheticDatasetOptions& options, const std::string& dir) {
  options.Check();
  const SyntheticScene scene = MakeBlocksScene(options.scene, options.seed);
  SyntheticDataset dataset;
  dataset.mapping_dir = (fs::path(dir) / "mapping").string();
  dataset.query_dir = (fs::path(dir) / "query").string();
  dataset.gt_model_dir = (fs::path(dir) / "gt_model").string();
  dataset.root = dir;
  dataset.extent = scene.extent;
  fs::create_directories(dataset.mapping_dir);
  fs::create_directories(dataset.query_dir);
  const PinholeIntrinsics& in = options.intrinsics;
  dataset.camera.camera_id = 1;
  dataset.camera.model_id = CameraModelByName("PINHOLE").id;
  dataset.camera.width = in.width;
  dataset.camera.height = in.height;
  dataset.camera.params = {in.fx, in.fy, in.cx, in.cy};
  dataset.camera.prior_focal_length = true;

  Reconstruction gt;
  gt.cameras[1] = dataset.camera;
  std::map<std::string, Camera> mapping_intrinsics, query_intrinsics;
  const std::vector<Rigid3d> mapping = OrbitCameras(scene, options.num_images, options.radius, options.height,
                                                    options.arc_degrees, 0.0, options.height_variation);
  for (int i = 0; i < options.num_images; ++i) {
    const std::string name = ImageName(i);
    WritePng(RenderView(scene, in, mapping[i]).image, fs::path(dataset.mapping_dir) / name);
    dataset.mapping_names.push_back(name);
    dataset.mapping_poses[name] = mapping[i];
    ModelImage image;
    image.image_id = static_cast<uint32_t>(i + 1);
    image.name = name;
    image.camera_id = 1;
    image.cam_from_world = mapping[i];
    gt.images[image.image_id] = image;
    mapping_intrinsics[name] = dataset.camera;
  }
  WriteModel(gt, dataset.gt_model_dir, ModelFormat::kText);
  WriteIntrinsicsList((fs::path(dir) / "mapping_intrinsics.txt").string(), mapping_intrinsics);

  // Queries: a lower orbit, offset by half a mapping step so no query repeats a mapping view.
  if (options.num_queries > 0) {
    const double step = options.arc_degrees / (options.num_images - 1);
    const std::vector<Rigid3d> queries =
        OrbitCameras(scene, options.num_queries, options.radius * 0.9, options.query_height, options.arc_degrees - step,
                     0.0, options.height_variation);
    std::ostringstream poses;
    poses << std::setprecision(17);
    for (int i = 0; i < options.num_queries; ++i) {
      const std::string name = "query/" + ImageName(i);
      WritePng(RenderView(scene, in, queries[i]).image, fs::path(dir) / name);
      dataset.query_names.push_back(name);
      dataset.query_poses[name] = queries[i];
      query_intrinsics[name] = dataset.camera;
      poses << name;
      for (double v : QuaternionToWxyz(queries[i].rotation)) poses << " " << v;
      for (int k = 0; k < 3; ++k) poses << " " << queries[i].translation[k];
      poses << "\n";
    }
    WriteIntrinsicsList((fs::path(dir) / "queries_with_intrinsics.txt").string(), query_intrinsics);
    const std::string text = poses.str();
    WriteTextFileAtomically((fs::path(dir) / "query_poses.txt").string(), text);
  }
  return dataset;
}

}  // namespace sceneglue
