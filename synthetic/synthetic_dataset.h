// A rendered SfM / localization dataset on disk with exact ground truth:
// mapping views on an orbit, held-out query views between them, the GT model
// (cameras + poses), intrinsics lists and GT query poses.
//
// Layout of `dir`:
//   mapping/NNN.png, query/NNN.png        rendered 8-bit grey images; mapping
//                                          names are relative to mapping/, query
//                                          names ("query/NNN.png") to `dir`
//   gt_model/{cameras,images,points3D}.txt GT of the mapping views (no points)
//   mapping_intrinsics.txt, queries_with_intrinsics.txt   HLoc lists
//   query_poses.txt                        'name qw qx qy qz tx ty tz' (cam_from_world)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "geometry/rigid3d.h"
#include "scene/camera_models.h"
#include "scene/reconstruction.h"
#include "synthetic/rendered_scene.h"

namespace sceneglue {

struct SyntheticDatasetOptions {
  int num_images = 12;
  int num_queries = 0;
  double radius = 9.0;  // metres from the scene centre
  double height = 2.5;  // camera height above the ground
  double query_height = 1.8;
  double height_variation = 0.6;  // +- metres around the orbit heights
  double arc_degrees = 100;       // span of the mapping orbit
  PinholeIntrinsics intrinsics;
  BlocksSceneOptions scene;
  uint64_t seed = 1;

  void Check() const;
};

struct SyntheticDataset {
  std::string root, mapping_dir, query_dir, gt_model_dir;
  std::vector<std::string> mapping_names, query_names;        // relative to their folder
  std::map<std::string, Rigid3d> mapping_poses, query_poses;  // cam_from_world
  Camera camera;                                              // PINHOLE, COLMAP pixel convention
  double extent = 0;                                          // scene diameter, metres
};

SyntheticDataset WriteSyntheticDataset(const SyntheticDatasetOptions& options, const std::string& dir);

}  // namespace sceneglue
