// The benchmark pipeline scripts end to end on tiny fake datasets in the
// official layouts (Aachen v1.0, v1.1, InLoc), generated from rendered
// scenes with known poses: the submission files have the right format and
// the right poses.
#include <gtest/gtest.h>

#include <iterator>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include <opencv2/imgcodecs.hpp>

#include "colmap_bridge/colmap_runner.h"
#include "localization/inloc_dataset.h"
#include "localization/localization_eval.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "synthetic/synthetic_dataset.h"
#include "tests/cli_runner.h"
#include "tests/colmap_available.h"
#include "tests/test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

using testing::HaveColmap;

SyntheticDatasetOptions Options() {
  SyntheticDatasetOptions options;
  options.num_images = 8;
  options.num_queries = 3;
  options.arc_degrees = 70;
  return options;
}

std::string RunScript(const std::string& script, const fs::path& dataset, const fs::path& out,
                      const std::string& env = "") {
  const auto r = testing::RunShell("SG=" SCENEGLUE_CLI_PATH " MATCHER=nn MAX_KEYPOINTS=1024 NUM_LOC=4 " + env +
                                   " bash " + std::string(SCENEGLUE_SOURCE_DIR) + "/scripts/" + script + " " +
                                   dataset.string() + " " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

// Submission lines are 'basename qw qx qy qz tx ty tz'.
void ExpectSubmission(const fs::path& path, const std::map<std::string, Rigid3d>& gt, const std::string& thresholds) {
  std::ifstream file(path);
  ASSERT_TRUE(file) << path;
  std::string line;
  size_t lines = 0;
  while (std::getline(file, line)) {
    ++lines;
    std::istringstream in(line);
    std::vector<std::string> fields;
    for (std::string f; in >> f;) fields.push_back(f);
    ASSERT_EQ(fields.size(), 8u) << line;
    EXPECT_EQ(fields[0].find('/'), std::string::npos) << "not a basename: " << fields[0];
  }
  EXPECT_EQ(lines, gt.size());
  const LocalizationEvaluation e =
      EvaluateLocalization(ReadPosesFile(path.string()), gt, ParsePoseThresholds(thresholds));
  EXPECT_EQ(e.all.recall[0], 1.0) << "median position error " << e.all.median_position_error;
}

std::map<std::string, Rigid3d> QueryGtByBasename(const SyntheticDataset& data, const std::string& rename_prefix = "") {
  std::map<std::string, Rigid3d> gt;
  for (const auto& [name, pose] : data.query_poses) gt[rename_prefix + fs::path(name).filename().string()] = pose;
  return gt;
}

void Copy(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

// images/images_upright/{db,query/day/nexus5x}/ and the query list.
void WriteAachenImages(const SyntheticDataset& data, const fs::path& root) {
  const fs::path images = root / "images" / "images_upright";
  std::map<std::string, Camera> queries;
  for (const std::string& name : data.mapping_names) Copy(fs::path(data.mapping_dir) / name, images / "db" / name);
  for (const std::string& name : data.query_names) {
    const std::string renamed = "query/day/nexus5x/" + fs::path(name).filename().string();
    Copy(fs::path(data.root) / name, images / renamed);
    queries[renamed] = data.camera;
  }
  fs::create_directories(root / "queries");
  WriteIntrinsicsList((root / "queries" / "day_time_queries_with_intrinsics.txt").string(), queries);
}

TEST(Pipelines, AachenV10FromTheNvmReference) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("pipeline_aachen");
  const SyntheticDataset data = WriteSyntheticDataset(Options(), (dir / "render").string());
  const fs::path root = dir / "aachen";
  WriteAachenImages(data, root);
  fs::create_directories(root / "3D-models");
  std::ofstream nvm(root / "3D-models" / "aachen_cvpr2018_db.nvm");
  nvm << std::setprecision(17) << "NVM_V3\n\n" << data.mapping_names.size() << "\n";
  std::map<std::string, Camera> intrinsics;
  for (const std::string& name : data.mapping_names) {
    const Rigid3d& pose = data.mapping_poses.at(name);
    const auto q = QuaternionToWxyz(pose.rotation);
    const Eigen::Vector3d c = CameraCenterInWorld(pose);
    nvm << "db/" << name << " 500 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << " " << c.x() << " " << c.y()
        << " " << c.z() << " 0 0\n";
    intrinsics["db/" + name] = data.camera;
  }
  nvm << "0\n";
  nvm.close();
  WriteIntrinsicsList((root / "3D-models" / "database_intrinsics.txt").string(), intrinsics);
  const std::string output = RunScript("pipeline_aachen.sh", root, dir / "out");
  EXPECT_NE(output.find("[8/8] localization"), std::string::npos) << output;
  ExpectSubmission(dir / "out" / "Aachen_sift+nn.txt", QueryGtByBasename(data), "aachen");
  // Resumable: a second run redoes nothing and writes the same file.
  const auto read_bytes = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string first_submission = read_bytes(dir / "out" / "Aachen_sift+nn.txt");
  const std::string again = RunScript("pipeline_aachen.sh", root, dir / "out");
  ExpectSubmission(dir / "out" / "Aachen_sift+nn.txt", QueryGtByBasename(data), "aachen");
  EXPECT_EQ(read_bytes(dir / "out" / "Aachen_sift+nn.txt"), first_submission);
  EXPECT_NE(again.find("nothing to extract"), std::string::npos) << again;
  size_t rematched = 0;
  for (size_t at = again.find("matching 0 pairs"); at != std::string::npos;
       at = again.find("matching 0 pairs", at + 1)) {
    ++rematched;
  }
  EXPECT_EQ(rematched, 2u) << "both match steps should find every pair done:\n" << again;
  EXPECT_EQ(again.find("point_triangulator"), std::string::npos) << again;
  EXPECT_EQ(again.find("[1/3] database"), std::string::npos) << "triangulation ran again:\n" << again;
}

TEST(Pipelines, AachenV11FromTheColmapReference) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap binary not in PATH";
  const fs::path dir = testing::ScratchDir("pipeline_aachen11");
  const SyntheticDataset data = WriteSyntheticDataset(Options(), (dir / "render").string());
  const fs::path root = dir / "aachen_v1.1";
  WriteAachenImages(data, root);
  Reconstruction reference = ReadModel(data.gt_model_dir);
  for (auto& [id, image] : reference.images) image.name = "db/" + image.name;
  WriteModel(reference, (root / "3D-models" / "aachen_v_1_1").string(), ModelFormat::kBinary);
  const std::string output = RunScript("pipeline_aachen_v1_1.sh", root, dir / "out");
  EXPECT_NE(output.find("[7/7] localization"), std::string::npos) << output;
  ExpectSubmission(dir / "out" / "Aachen-v1.1_sift+nn.txt", QueryGtByBasename(data), "aachen");
}

TEST(Pipelines, InLocFromCutoutsWithScans) {
  const fs::path dir = testing::ScratchDir("pipeline_inloc");
  const SyntheticDatasetOptions options = Options();
  const SyntheticDataset data = WriteSyntheticDataset(options, (dir / "render").string());
  const SyntheticScene scene = MakeBlocksScene(options.scene, options.seed);
  const fs::path root = dir / "inloc";
  // The scan frame differs from the global one by P_after_GICP.
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  P.topRightCorner<3, 1>() = Eigen::Vector3d(10, -4, 1.5);
  const Eigen::Matrix4d scan_from_global = P.inverse();
  const fs::path alignment = root / "database/alignments/DUC1/transformations/DUC_trans_024.txt";
  fs::create_directories(alignment.parent_path());
  std::ofstream a(alignment);
  a << std::setprecision(17);
  for (int i = 0; i < 7; ++i) a << "header line " << i + 1 << "\n";
  for (int r = 0; r < 4; ++r) a << P(r, 0) << " " << P(r, 1) << " " << P(r, 2) << " " << P(r, 3) << "\n";
  a.close();
  const PinholeIntrinsics& in = options.intrinsics;
  for (size_t i = 0; i < data.mapping_names.size(); ++i) {
    const Rigid3d& pose = data.mapping_poses.at(data.mapping_names[i]);
    const RenderedView view = RenderView(scene, in, pose);
    const std::string name = "database/cutouts/DUC1/024/DUC_cutout_024_" + std::to_string(i) + "_0.jpg";
    fs::create_directories((root / name).parent_path());
    cv::imwrite((root / name).string(), view.image, {cv::IMWRITE_JPEG_QUALITY, 95});
    CutoutXYZ xyz;
    xyz.height = in.height;
    xyz.width = in.width;
    xyz.xyz.resize(static_cast<size_t>(in.height) * in.width * 3);
    const Rigid3d world_from_cam = pose.Inverse();
    for (int r = 0; r < in.height; ++r) {
      for (int c = 0; c < in.width; ++c) {
        const float depth = view.depth.at<float>(r, c);
        const Eigen::Vector3d in_camera((c + 0.5 - in.cx) / in.fx * depth, (r + 0.5 - in.cy) / in.fy * depth, depth);
        const Eigen::Vector3d scan = (scan_from_global * (world_from_cam * in_camera).homogeneous()).head<3>();
        for (int k = 0; k < 3; ++k)
          xyz.xyz[(static_cast<size_t>(r) * in.width + c) * 3 + k] = static_cast<float>(scan[k]);
      }
    }
    WriteCutoutXYZ((root / (name + ".mat")).string(), xyz);
  }
  std::map<std::string, Rigid3d> gt;
  for (size_t i = 0; i < data.query_names.size(); ++i) {
    const std::string name = "IMG_" + std::to_string(1000 + i) + ".JPG";
    fs::create_directories(root / "query" / "iphone7");
    cv::imwrite((root / "query" / "iphone7" / name).string(),
                cv::imread(data.root + "/" + data.query_names[i], cv::IMREAD_GRAYSCALE),
                {cv::IMWRITE_JPEG_QUALITY, 95});
    gt[name] = data.query_poses.at(data.query_names[i]);
  }
  const std::string output = RunScript("pipeline_inloc.sh", root, dir / "out", "QUERY_FOCAL=500");
  EXPECT_NE(output.find("[4/4] localization"), std::string::npos) << output;
  ExpectSubmission(dir / "out" / "InLoc_sift+nn.txt", gt, "inloc");
}

TEST(InlocDataset, ScanAlignmentPathsAndMatRoundTrip) {
  EXPECT_EQ(ScanAlignmentPath("database/cutouts/DUC1/024/DUC_cutout_024_0_0.jpg"),
            "database/alignments/DUC1/transformations/DUC_trans_024.txt");
  EXPECT_EQ(ScanAlignmentPath("database/cutouts/CSE3/120/CSE_cutout_120_30_-30.jpg"),
            "database/alignments/CSE3/transformations/CSE_trans_120.txt");
  EXPECT_THROW(ScanAlignmentPath("x.jpg"), Error);
  const fs::path dir = testing::ScratchDir("inloc_mat");
  CutoutXYZ xyz;
  xyz.height = 3;
  xyz.width = 4;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) xyz.xyz.insert(xyz.xyz.end(), {float(c), float(r), float(10 * r + c)});
  xyz.xyz[(1 * 4 + 2) * 3] = NAN;  // one hole
  WriteCutoutXYZ((dir / "a.mat").string(), xyz);
  const CutoutXYZ back = ReadCutoutXYZ((dir / "a.mat").string());
  ASSERT_EQ(back.height, 3);
  ASSERT_EQ(back.width, 4);
  EXPECT_EQ(back.xyz[(2 * 4 + 3) * 3 + 2], 23.f);
  EXPECT_NEAR(back.Sample(0.5, 0.5)->x(), 0.5, 1e-6);  // bilinear
  EXPECT_NEAR(back.Sample(0.5, 0.5)->z(), 5.5, 1e-6);
  ASSERT_TRUE(back.Sample(1.4, 1.2).has_value());  // a NaN corner: the nearest pixel (row 1, col 1)
  EXPECT_NEAR(back.Sample(1.4, 1.2)->z(), 11.0, 1e-6);
  EXPECT_FALSE(back.Sample(2.0, 1.0).has_value());  // exactly the hole
  EXPECT_FALSE(back.Sample(-1, 0).has_value());
  EXPECT_THROW(ReadCutoutXYZ((dir / "a.mat").string(), "missing"), Error);
}

}  // namespace
}  // namespace sceneglue
