// Shared points and overlap of a reconstruction's image pairs (scene/covisibility.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "scene/covisibility.h"
#include "test_cameras.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Camera a at the origin looking down +z; camera b shifted by `shift_x` along
// x. 10 x 10 points on the plane z = 10 spanning exactly a's field of view
// (x, y in [-5, 5) -> pixels [0, 100)); a observes all of them, b those in
// its own view, point i also observed by image 3 when i is even.
Reconstruction PlaneScene(double shift_x) {
  Reconstruction model;
  const Camera c = testing::PinholeCamera(1, 100, 100, 100, 100);  // f = 100 px at depth 10: 1 unit = 10 px
  model.cameras[1] = c;
  for (uint32_t id = 1; id <= 3; ++id) {
    ModelImage im;
    im.image_id = id;
    im.name = "im" + std::to_string(id);
    im.camera_id = 1;
    if (id == 2) im.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-shift_x, 0, 0));
    model.images[id] = im;
  }
  uint64_t next = 1;
  for (int r = 0; r < 10; ++r) {
    for (int col = 0; col < 10; ++col) {
      ModelPoint3D p;
      p.xyz = Eigen::Vector3d(-4.5 + col, -4.5 + r, 10);
      const uint64_t id = next++;
      for (uint32_t image_id : {1u, 2u, 3u}) {
        ModelImage& im = model.images[image_id];
        const Eigen::Vector3d x = im.cam_from_world * p.xyz;
        const Eigen::Vector2d px = ProjectToImage(c, x);
        const bool inside = px.x() >= 0 && px.x() <= 100;
        if ((image_id == 2 && !inside) || (image_id == 3 && id % 2 == 1)) continue;
        im.points2D.push_back(px);
        im.point3D_ids.push_back(id);
        p.track.push_back({image_id, static_cast<uint32_t>(im.points2D.size() - 1)});
      }
      model.points3D[id] = p;
    }
  }
  return model;
}

TEST(Covisibility, SharedPointsCountTracksAndRespectTheMinimum) {
  const Reconstruction model = PlaneScene(3.0);  // b sees columns 3..9: 70 points
  const std::vector<CovisiblePair> all = FindCovisiblePairs(model, 1);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].image_id0, 1u);
  EXPECT_EQ(all[0].image_id1, 2u);
  EXPECT_EQ(all[0].num_shared_points, 70);
  EXPECT_EQ(all[1].num_shared_points, 50);  // 1-3: the even points
  EXPECT_EQ(all[2].num_shared_points, 40);  // 2-3: columns 3, 5, 7, 9
  EXPECT_EQ(FindCovisiblePairs(model, 50).size(), 2u);
  EXPECT_THROW(FindCovisiblePairs(model, 0), Error);
}

TEST(Covisibility, OverlapIsTheSmallerShareOfPointsProjectingIntoTheOther) {
  const Reconstruction model = PlaneScene(3.0);
  const ImageOverlap o = ComputeImageOverlap(model, model.images.at(1), model.images.at(2));
  EXPECT_DOUBLE_EQ(o.a_in_b, 0.7);  // a's 100 points, 70 inside b
  EXPECT_DOUBLE_EQ(o.b_in_a, 1.0);  // b's 70 points all inside a
  EXPECT_DOUBLE_EQ(o.Pair(), 0.7);
  // A wider baseline has a smaller overlap.
  const Reconstruction wide = PlaneScene(8.0);
  EXPECT_DOUBLE_EQ(ComputeImageOverlap(wide, wide.images.at(1), wide.images.at(2)).Pair(), 0.2);
  // A camera looking away sees nothing of the other's points.
  Reconstruction away = model;
  away.images.at(2).cam_from_world =
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(ComputeImageOverlap(away, away.images.at(1), away.images.at(2)).a_in_b, 0.0);
}

// Image b observes a nearer wall (each of its points moved halfway towards
// its centre): a's points project inside b but lie behind what b sees there.
TEST(Covisibility, PointsBehindTheSurfaceTheOtherImageSeesAreOccluded) {
  Reconstruction model = PlaneScene(3.0);
  ModelImage& b = model.images.at(2);
  const Eigen::Vector3d centre(3.0, 0, 0);
  uint64_t next = 1000;
  for (uint64_t& id : b.point3D_ids) {
    ModelPoint3D nearer;
    nearer.xyz = centre + 0.5 * (model.points3D.at(id).xyz - centre);
    id = next++;
    model.points3D[id] = nearer;
  }
  const ImageOverlap o = ComputeImageOverlap(model, model.images.at(1), model.images.at(2));
  EXPECT_DOUBLE_EQ(o.a_in_b, 0.0);
  // b's nearer points are in front of a's wall: seen where they project inside
  // a (pixel 20 x' + 50 with x' = 3 + (x - 3) / 2: 4 of b's 7 columns).
  EXPECT_DOUBLE_EQ(o.b_in_a, 4.0 / 7.0);
  // Without b's points nothing counts as seen by b.
  model.images.at(2).point3D_ids.assign(model.images.at(2).point3D_ids.size(), kInvalidPoint3DId);
  EXPECT_DOUBLE_EQ(ComputeImageOverlap(model, model.images.at(1), model.images.at(2)).a_in_b, 0.0);
}

}  // namespace
}  // namespace sceneglue
