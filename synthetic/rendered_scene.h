// A metric 3D scene of procedurally textured rectangles (ground, walls,
// boxes), rendered by ray casting from pinhole cameras with known poses:
// exact intrinsics, cam_from_world poses and depth for SfM / localization
// tests and the demo.
//
// Pixel convention of the intrinsics: COLMAP's (pixel (col, row) covers
// [col, col+1) x [row, row+1), its centre is (col+0.5, row+0.5)), so the
// GT cameras go into COLMAP models unchanged.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geometry/rigid3d.h"

namespace sceneglue {

struct TexturedRectangle {
  Eigen::Vector3d corner;  // world coordinates, metres
  Eigen::Vector3d edge_u;  // the two edges from the corner, orthogonal
  Eigen::Vector3d edge_v;
  cv::Mat texture;       // 8-bit grey; column ~ u, row ~ v
  double shading = 1.0;  // constant brightness factor of the face
};

struct BlocksSceneOptions {
  int num_boxes = 5;
  double ground_half_size = 6.0;  // metres
  double wall_height = 4.0;
  double texels_per_metre = 90.0;  // ~ one texel per pixel at the demo's distances
  double max_box_size = 1.8;

  void Check() const;
};

struct SyntheticScene {
  std::vector<TexturedRectangle> rectangles;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the point cameras look at
  double extent = 0;                                 // diameter of the structure, metres
};

// A yawed box standing on z = base_center.z(): four side faces and the top,
// each textured by make_texture(face width, face height) in this order
// (-y, +x, +y, -x, top), sides shaded by `shade` times a per-face factor.
void AddBox(const Eigen::Vector3d& base_center, const Eigen::Vector3d& size, double yaw, double shade,
            const std::function<cv::Mat(double width_m, double height_m)>& make_texture, SyntheticScene* scene);

// Ground (z = 0, world z up), a back wall at x = -ground_half_size and boxes.
SyntheticScene MakeBlocksScene(const BlocksSceneOptions& options, uint64_t seed);

struct PinholeIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 500, fy = 500;
  double cx = 320, cy = 240;  // COLMAP convention: the image centre is (W/2, H/2)
};

// A camera at `center_in_world` looking at `target` with world +z up
// (x right, y down, z forward: COLMAP's camera frame).
Rigid3d LookAt(const Eigen::Vector3d& center_in_world, const Eigen::Vector3d& target);

// `count` cameras on an arc around scene.center: radius, height above the
// ground (varying by +-height_variation so the centres are not coplanar and
// focal length and tilt are not confounded) and the arc's angular span
// (degrees, centred on +x).
std::vector<Rigid3d> OrbitCameras(const SyntheticScene& scene, int count, double radius, double height,
                                  double arc_degrees, double angle_offset_degrees = 0.0, double height_variation = 0.0);

struct RenderedView {
  cv::Mat image;  // CV_8U [H x W]
  cv::Mat depth;  // CV_32F [H x W], z in the camera frame; NaN where no surface
};

// Ray casting with 2x2 supersampling per pixel.
RenderedView RenderView(const SyntheticScene& scene, const PinholeIntrinsics& intrinsics,
                        const Rigid3d& cam_from_world);

// Exact depth (z in the camera frame) of the nearest surface through each
// image point (COLMAP's pixel convention, sub-pixel), NaN where none: ground
// truth without the depth map's pixel quantisation.
std::vector<double> SurfaceDepths(const SyntheticScene& scene, const PinholeIntrinsics& intrinsics,
                                  const Rigid3d& cam_from_world, const std::vector<Eigen::Vector2d>& points);

}  // namespace sceneglue
