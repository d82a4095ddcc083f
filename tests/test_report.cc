// The report library's pieces that the browser test (tests/report) cannot
// pin down exactly: encodings, histograms, the page's shape, subsampling and
// per-image statistics on an exact model, and errors that name the input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pipelines/report.h"
#include "report/reconstruction_report.h"
#include "report/report_page.h"
#include "util/error.h"

namespace sceneglue {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(Report, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64Encode(Bytes("")), "");
  EXPECT_EQ(Base64Encode(Bytes("f")), "Zg==");
  EXPECT_EQ(Base64Encode(Bytes("fo")), "Zm8=");
  EXPECT_EQ(Base64Encode(Bytes("foo")), "Zm9v");
  EXPECT_EQ(Base64Encode(Bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(Base64Encode(Bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode(Bytes("foobar")), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode({0xff, 0xfe, 0x00}), "//4A");
}

TEST(Report, DataCannotCloseItsScriptElement) {
  const nlohmann::json data = {{"title", "a </script><script>alert(1)</script>"},
                               {"images", {{{"name", "x</script>.jpg"}}}}};
  const std::string page = RenderReportPage(data);
  // Exactly the page's own two closing tags: the data's were escaped.
  size_t count = 0;
  for (size_t at = page.find("</script>"); at != std::string::npos; at = page.find("</script>", at + 1)) ++count;
  EXPECT_EQ(count, 2u);
  EXPECT_NE(page.find("<title>a &lt;/script&gt;"), std::string::npos);
  // The escaped JSON still parses to the same data.
  const size_t begin = page.find("id=\"report-data\">") + std::string("id=\"report-data\">").size();
  const std::string json = page.substr(begin, page.find("</script>", begin) - begin);
  std::string unescaped = json;
  for (size_t at = unescaped.find("<\\/"); at != std::string::npos; at = unescaped.find("<\\/", at))
    unescaped.erase(at + 1, 1);
  EXPECT_EQ(nlohmann::json::parse(unescaped), data);
  // Offline by construction: no URL to fetch anything from (the SVG
  // namespace name is an identifier, never fetched).
  std::string without_namespace = page;
  const std::string svg_namespace = "http://www.w3.org/2000/svg";
  for (size_t at = without_namespace.find(svg_namespace); at != std::string::npos;
       at = without_namespace.find(svg_namespace)) {
    without_namespace.erase(at, svg_namespace.size());
  }
  EXPECT_EQ(without_namespace.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
}

TEST(Report, HistogramBinsClampAndCount) {
  const nlohmann::json h = MakeHistogram("k", "t", {0.0, 0.5, 1.0, 1.5, 9.0, -3.0}, 4, 0, 2);
  EXPECT_EQ(h["counts"], nlohmann::json({2, 1, 1, 2}));  // -3 clamped into bin 0, 9 into the last
  EXPECT_EQ(h["edges"], nlohmann::json({0.0, 0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(h["total"], 6);
  const nlohmann::json own = MakeHistogram("k", "t", {2.0, 4.0}, 2);
  EXPECT_EQ(own["counts"], nlohmann::json({1, 1}));
}

Reconstruction TwoImageModel(size_t num_points) {
  Reconstruction model;
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelByName("SIMPLE_PINHOLE").id;
  camera.width = 200, camera.height = 100;
  camera.params = {100, 100, 50};
  model.cameras[1] = camera;
  for (uint32_t id : {1u, 2u}) {
    ModelImage image;
    image.image_id = id;
    image.name = "im" + std::to_string(id) + ".png";
    image.camera_id = 1;
    image.cam_from_world.translation = Eigen::Vector3d(id == 1 ? 0.0 : -1.0, 0, 0);
    model.images[id] = image;
  }
  for (uint64_t p = 0; p < num_points; ++p) {
    ModelPoint3D point;
    point.xyz = Eigen::Vector3d(0.01 * static_cast<double>(p % 50), 0.02 * static_cast<double>(p % 7), 5.0);
    point.error = 0.5;
    for (uint32_t id : {1u, 2u}) {
      ModelImage& image = model.images[id];
      const Eigen::Vector2d exact = ProjectToImage(camera, image.cam_from_world * point.xyz);
      // Image 2 observes every point 1 px off in x: its mean error is exactly 1.
      image.points2D.push_back(exact + Eigen::Vector2d(id == 2 ? 1.0 : 0.0, 0.0));
      image.point3D_ids.push_back(p);
      point.track.push_back({id, static_cast<uint32_t>(image.points2D.size() - 1)});
    }
    model.points3D[p] = point;
  }
  return model;
}

TEST(Report, ImageStatsAndSubsampling) {
  const Reconstruction model = TwoImageModel(1000);
  const auto stats = ComputeImageModelStats(model);
  EXPECT_EQ(stats.at("im1.png").observations, 1000u);
  EXPECT_NEAR(stats.at("im1.png").reprojection_error_px, 0.0, 1e-9);
  EXPECT_NEAR(stats.at("im2.png").reprojection_error_px, 1.0, 1e-9);
  ReportLimits limits;
  limits.max_points = 300;
  const nlohmann::json r = DescribeReconstruction(model, stats, limits);
  EXPECT_EQ(r["points"]["total"], 1000);
  const size_t shown = r["points"]["shown"].get<size_t>();
  EXPECT_LE(shown, 300u);
  EXPECT_GE(shown, 250u);
  EXPECT_EQ(r["points"]["xyz"].size(), 3 * shown);
  EXPECT_EQ(r["points"]["rgb"].size(), 3 * shown);
  ASSERT_EQ(r["cameras"].size(), 2u);
  // Camera 2's centre is at x = +1 (cam_from_world translates by -1).
  EXPECT_NEAR(r["cameras"][1]["center"][0].get<double>(), 1.0, 1e-4);
  EXPECT_EQ(r["histograms"][0]["counts"][2], 1000);  // every track has length 2: bin [2, 3)
}

TEST(Report, ErrorsNameTheInput) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sceneglue_test_report_errors";
  std::filesystem::create_directories(dir);
  ReportOptions o;
  o.workspace = dir.string();
  try {
    RunReport(o);
    FAIL() << "an empty folder is not a workspace";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  std::ofstream(dir / "summary.json") << "{ not json";
  try {
    RunReport(o);
    FAIL() << "a broken summary.json must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "report.html"));  // nothing half-written
  ReportOptions none;
  EXPECT_THROW(none.Check(), Error);
  ReportOptions poses_only;
  poses_only.poses = "p.txt";
  EXPECT_THROW(poses_only.Check(), Error);  // needs --reference
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sceneglue
