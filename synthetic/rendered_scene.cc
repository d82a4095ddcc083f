#include "synthetic/rendered_scene.h"

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "synthetic/textured_scene.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Shapes per texture pixel of RenderTexturedScene's default (220 on 640x480),
// kept when textures get other sizes so the density of corners stays the same.
constexpr double kShapesPerTexel = 220.0 / (640.0 * 480.0);
constexpr int kMinTextureSize = 64;
constexpr int kSupersampling = 2;  // per axis

cv::Mat MakeTexture(double width_m, double height_m, double texels_per_metre, uint64_t seed) {
  TexturedSceneOptions options;
  options.width = std::max(kMinTextureSize, static_cast<int>(std::lround(width_m * texels_per_metre)));
  options.height = std::max(kMinTextureSize, static_cast<int>(std::lround(height_m * texels_per_metre)));
  options.num_shapes = std::max(8, static_cast<int>(kShapesPerTexel * options.width * options.height));
  return RenderTexturedScene(options, seed);
}

TexturedRectangle Rectangle(const Eigen::Vector3d& corner, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                            double texels_per_metre, uint64_t seed, double shading) {
  return {corner, u, v, MakeTexture(u.norm(), v.norm(), texels_per_metre, seed), shading};
}

double SampleBilinear(const cv::Mat& texture, double x, double y) {
  x = std::clamp(x, 0.0, texture.cols - 1.0);
  y = std::clamp(y, 0.0, texture.rows - 1.0);
  const int x0 = std::min(static_cast<int>(x), texture.cols - 2), y0 = std::min(static_cast<int>(y), texture.rows - 2);
  const double ax = x - x0, ay = y - y0;
  const uint8_t* r0 = texture.ptr<uint8_t>(y0);
  const uint8_t* r1 = texture.ptr<uint8_t>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

}  // namespace

void BlocksSceneOptions::Check() const {
  SG_CHECK(num_boxes >= 0, "blocks scene: num_boxes must be >= 0");
  SG_CHECK(ground_half_size > max_box_size, "blocks scene: ground_half_size must exceed max_box_size");
  SG_CHECK(wall_height > 0 && texels_per_metre > 0 && max_box_size > 0, "blocks scene: sizes must be positive");
}

void AddBox(const Eigen::Vector3d& base_center, const Eigen::Vector3d& size, double yaw, double shade,
            const std::function<cv::Mat(double width_m, double height_m)>& make_texture, SyntheticScene* scene) {
  const Eigen::Vector3d ex(std::cos(yaw) * size.x(), std::sin(yaw) * size.x(), 0),
      ey(-std::sin(yaw) * size.y(), std::cos(yaw) * size.y(), 0), ez(0, 0, size.z());
  const Eigen::Vector3d base = base_center - ex / 2 - ey / 2;
  auto face = [&](const Eigen::Vector3d& corner, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double s) {
    scene->rectangles.push_back({corner, u, v, make_texture(u.norm(), v.norm()), s});
  };
  face(base + ez, ex, -ez, shade);                   // -y face
  face(base + ex + ez, ey, -ez, 0.9 * shade);        // +x face
  face(base + ex + ey + ez, -ex, -ez, 0.8 * shade);  // +y face
  face(base + ey + ez, -ey, -ez, 0.85 * shade);      // -x face
  face(base + ez, ex, ey, 1.0);                      // top
}

SyntheticScene MakeBlocksScene(const BlocksSceneOptions& options, uint64_t seed) {
  options.Check();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double g = options.ground_half_size;
  const double tpm = options.texels_per_metre;
  SyntheticScene scene;
  uint64_t texture_seed = seed * 1000;
  scene.rectangles.push_back(Rectangle({-g, -g, 0}, {2 * g, 0, 0}, {0, 2 * g, 0}, tpm, ++texture_seed, 0.9));
  scene.rectangles.push_back(
      Rectangle({-g, g, options.wall_height}, {0, -2 * g, 0}, {0, 0, -options.wall_height}, tpm, ++texture_seed, 1.0));
  // Boxes inside the inner half of the ground, yawed, with five visible faces.
  for (int b = 0; b < options.num_boxes; ++b) {
    const double sx = 0.6 + unit(rng) * (options.max_box_size - 0.6);
    const double sy = 0.6 + unit(rng) * (options.max_box_size - 0.6);
    const double sz = 0.5 + unit(rng) * (options.max_box_size - 0.5);
    const double yaw = unit(rng) * M_PI / 2;
    const Eigen::Vector3d c((unit(rng) - 0.5) * g, (unit(rng) - 0.5) * g, 0);
    const double shade = 0.75 + 0.25 * unit(rng);
    AddBox(
        c, Eigen::Vector3d(sx, sy, sz), yaw, shade,
        [&](double w, double h) { return MakeTexture(w, h, tpm, ++texture_seed); }, &scene);
  }
  scene.center = Eigen::Vector3d(0, 0, 0.7);
  scene.extent = 2 * std::sqrt(2.0) * g;
  return scene;
}

Rigid3d LookAt(const Eigen::Vector3d& center_in_world, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - center_in_world).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  SG_CHECK(forward.cross(up).norm() > 1e-6, "LookAt: viewing direction parallel to the up axis");
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d rotation;
  rotation.row(0) = right;
  rotation.row(1) = down;
  rotation.row(2) = forward;
  const Eigen::Quaterniond q(rotation);
  return Rigid3d(q, -(q * center_in_world));
}

std::vector<Rigid3d> OrbitCameras(const SyntheticScene& scene, int count, double radius, double height,
                                  double arc_degrees, double angle_offset_degrees, double height_variation) {
  SG_CHECK(count >= 1 && radius > 0, "orbit cameras: need count >= 1 and radius > 0");
  std::vector<Rigid3d> poses;
  for (int i = 0; i < count; ++i) {
    const double fraction = count == 1 ? 0.5 : static_cast<double>(i) / (count - 1);
    const double angle = (angle_offset_degrees + (fraction - 0.5) * arc_degrees) * M_PI / 180.0;
    const Eigen::Vector3d center =
        scene.center + Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), 0);
    // An irrational step keeps consecutive heights different without a pattern.
    const double z = height + height_variation * std::sin(2.3 * i);
    poses.push_back(LookAt(Eigen::Vector3d(center.x(), center.y(), z), scene.center));
  }
  return poses;
}

namespace {

// Ray casting against every rectangle of a scene from one camera: the
// nearest hit's depth (z in the camera frame) and grey value.
class SceneRayCaster {
 public:
  SceneRayCaster(const SyntheticScene& scene, const PinholeIntrinsics& in, const Rigid3d& cam_from_world)
      : scene_(scene), in_(in) {
    SG_CHECK(in.width > 0 && in.height > 0 && in.fx > 0 && in.fy > 0, "render: bad intrinsics");
    const Rigid3d world_from_cam = cam_from_world.Inverse();
    rotation_ = world_from_cam.rotation.toRotationMatrix();
    origin_ = world_from_cam.translation;
    for (const TexturedRectangle& r : scene.rectangles) {
      prepared_.push_back({r.edge_u.cross(r.edge_v).normalized(), r.corner, r.edge_u / r.edge_u.squaredNorm(),
                           r.edge_v / r.edge_v.squaredNorm()});
    }
  }

  // Image point (px, py) in COLMAP's pixel convention; infinity where nothing
  // is hit (then *value is left unchanged).
  double Trace(double px, double py, double* value) const {
    const Eigen::Vector3d ray = rotation_ * Eigen::Vector3d((px - in_.cx) / in_.fx, (py - in_.cy) / in_.fy, 1.0);
    double best_t = std::numeric_limits<double>::infinity();  // z_cam = t since ray has z_cam = 1
    for (size_t k = 0; k < prepared_.size(); ++k) {
      const Prepared& p = prepared_[k];
      const double denom = p.normal.dot(ray);
      if (std::abs(denom) < 1e-12) continue;
      const double t = p.normal.dot(p.corner - origin_) / denom;
      if (t <= 1e-6 || t >= best_t) continue;
      const Eigen::Vector3d offset = origin_ + t * ray - p.corner;
      const double s = offset.dot(p.u_dir), q = offset.dot(p.v_dir);
      if (s < 0 || s > 1 || q < 0 || q > 1) continue;
      const cv::Mat& texture = scene_.rectangles[k].texture;
      best_t = t;
      *value = scene_.rectangles[k].shading * SampleBilinear(texture, s * (texture.cols - 1), q * (texture.rows - 1));
    }
    return best_t;
  }

 private:
  struct Prepared {
    Eigen::Vector3d normal, corner, u_dir, v_dir;
  };
  const SyntheticScene& scene_;
  PinholeIntrinsics in_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d origin_;
  std::vector<Prepared> prepared_;
};

}  // namespace

RenderedView RenderView(const SyntheticScene& scene, const PinholeIntrinsics& in, const Rigid3d& cam_from_world) {
  const SceneRayCaster caster(scene, in, cam_from_world);
  RenderedView view;
  view.image.create(in.height, in.width, CV_8U);
  view.depth.create(in.height, in.width, CV_32F);
  constexpr double kSkyValue = 128.0;  // flat: no features where nothing is hit
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int row = 0; row < in.height; ++row) {
    for (int col = 0; col < in.width; ++col) {
      double value_sum = 0;
      for (int sy = 0; sy < kSupersampling; ++sy) {
        for (int sx = 0; sx < kSupersampling; ++sx) {
          double value = kSkyValue;
          caster.Trace(col + (sx + 0.5) / kSupersampling, row + (sy + 0.5) / kSupersampling, &value);
          value_sum += value;
        }
      }
      view.image.at<uint8_t>(row, col) = cv::saturate_cast<uint8_t>(value_sum / (kSupersampling * kSupersampling));
      double unused;
      const double depth = caster.Trace(col + 0.5, row + 0.5, &unused);
      view.depth.at<float>(row, col) = std::isfinite(depth) ? static_cast<float>(depth) : nan;
    }
  }
  return view;
}

std::vector<double> SurfaceDepths(const SyntheticScene& scene, const PinholeIntrinsics& intrinsics,
                                  const Rigid3d& cam_from_world, const std::vector<Eigen::Vector2d>& points) {
  const SceneRayCaster caster(scene, intrinsics, cam_from_world);
  std::vector<double> depths(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    double unused;
    const double t = caster.Trace(points[i].x(), points[i].y(), &unused);
    depths[i] = std::isfinite(t) ? t : std::numeric_limits<double>::quiet_NaN();
  }
  return depths;
}

}  // namespace sceneglue
