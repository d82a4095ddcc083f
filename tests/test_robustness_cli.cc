// Bad inputs end with exit code 1 and one line naming the file (and pair,
// image, key or option), never a signal, a hang or a silent wrong result;
// the previous output stays as it was. Each case is a row of docs/ROBUSTNESS.md.
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <sqlite3.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "features/feature_file.h"
#include "features/match_file.h"
#include "scene/camera_models.h"
#include "scene/model_io.h"
#include "storage/h5_file.h"
#include "storage/safetensors.h"
#include "tests/cli_runner.h"
#include "tests/test_cameras.h"
#include "tests/test_paths.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

// Two 64x48 images and their features (`n` random keypoints each).
struct SmallData {
  fs::path dir, images, features;
};
SmallData MakeSmallData(const std::string& name, int n = 20) {
  SmallData d;
  d.dir = testing::ScratchDir(name);
  d.images = d.dir / "images";
  fs::create_directories(d.images / "a");
  d.features = d.dir / "features.h5";
  H5File file(d.features.string(), H5Mode::kCreate);
  for (const std::string image : {"x.png", "y.png", "a/b.png", "a-b.png"}) {
    cv::imwrite((d.images / image).string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(100)));
    ImageFeatures f;
    f.width = 64;
    f.height = 48;
    f.descriptor_dim = 128;
    for (int i = 0; i < n; ++i) {
      f.keypoints.push_back(static_cast<float>(i * 3 % 64));
      f.keypoints.push_back(static_cast<float>(i * 7 % 48));
      f.scores.push_back(0.5f);
      for (int c = 0; c < 128; ++c) f.descriptors.push_back(c == i % 128 ? 1.f : 0.f);
    }
    WriteImageFeatures(file, image, f, {});
  }
  return d;
}

// `match --matcher nn` of the pair list d.dir/pairs with d's features into `out`.
std::string MatchNnCommand(const SmallData& d, const std::string& pairs, const fs::path& out) {
  return "match --matcher nn --pairs " + (d.dir / pairs).string() + " --features " + d.features.string() + " --out " +
         out.string();
}

void ExpectOneLineError(const testing::CommandResult& r, const std::vector<std::string>& needles) {
  EXPECT_EQ(r.exit_code, 1) << r.output;  // 1, not a signal (a signal gives -1 here)
  for (const std::string& needle : needles) EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
}

std::string FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RobustnessCli, MatchIndicesOutOfRangeOrNotIntegerAreErrorsNotCrashes) {
  const SmallData d = MakeSmallData("robust_indices");
  const std::string matches = (d.dir / "m.h5").string();
  {
    H5File file(matches, H5Mode::kCreate);
    std::vector<int32_t> bad(20, -1);
    bad[3] = 1000000000;  // SIGSEGV in viz before
    file.WriteInt32("x.png/y.png", "matches0", {20}, bad.data());
    std::vector<float> as_float(20, -1.f);
    file.WriteFloat("x.png/a-b.png", "matches0", {20}, as_float.data());
  }
  ExpectOneLineError(RunCli("viz matches --images " + d.images.string() + " --features " + d.features.string() +
                            " --matches " + matches + " --pair \"x.png y.png\" --out " + (d.dir / "v.png").string()),
                     {"m.h5", "x.png/y.png", "matches0[3] = 1000000000"});
  std::ofstream(d.dir / "pairs.txt") << "x.png a-b.png\n";
  ExpectOneLineError(RunCli("import --database " + (d.dir / "db.db").string() + " --features " + d.features.string() +
                            " --matches " + matches + " --pairs " + (d.dir / "pairs.txt").string()),
                     {"m.h5", "not an integer dataset"});
}

TEST(RobustnessCli, NonFiniteKeypointsAreRefusedAtTheReader) {
  const SmallData d = MakeSmallData("robust_nan");
  {
    H5File file(d.features.string(), H5Mode::kReadWrite);
    std::vector<float> keypoints(40, 1.f);
    keypoints[5] = std::numeric_limits<float>::quiet_NaN();
    file.WriteFloat("y.png", "keypoints", {20, 2}, keypoints.data());
  }
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  ExpectOneLineError(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5")), {"features.h5", "y.png", "non-finite"});
  EXPECT_FALSE(fs::exists(d.dir / "m.h5"));
}

// A finite but absurd keypoint (1e30) is no keypoint either: refused by the
// reader for `match` and `import` (it was matched by nn and written into the database).
TEST(RobustnessCli, KeypointsOutsideTheImageAreRefusedByMatchAndImport) {
  const SmallData d = MakeSmallData("robust_far_keypoints");
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  ASSERT_EQ(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5")).exit_code, 0);
  {
    H5File file(d.features.string(), H5Mode::kReadWrite);
    std::vector<float> keypoints(40, 1.f);
    keypoints[5] = 1e30f;
    file.WriteFloat("y.png", "keypoints", {20, 2}, keypoints.data());
  }
  ExpectOneLineError(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m2.h5")),
                     {"features.h5", "y.png", "keypoint 2", "outside the 64x48 image"});
  EXPECT_FALSE(fs::exists(d.dir / "m2.h5"));
  ExpectOneLineError(RunCli("import --database " + (d.dir / "database.db").string() + " --features " +
                            d.features.string() + " --matches " + (d.dir / "m.h5").string()),
                     {"features.h5", "y.png", "outside the 64x48 image"});
}

TEST(RobustnessCli, CollidingMatchKeysAreRefusedWithBothPairs) {
  const SmallData d = MakeSmallData("robust_keys");
  std::ofstream(d.dir / "pairs.txt") << "x.png a/b.png\nx.png a-b.png\n";
  ExpectOneLineError(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5")),
                     {"pairs.txt", "x.png a/b.png", "x.png a-b.png", "same matches.h5 key"});
}

TEST(RobustnessCli, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const SmallData d = MakeSmallData("robust_out_in");
  const std::string before = FileBytes(d.features);
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  ExpectOneLineError(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "." / "features.h5")),
                     {"--out", "is also the input --features"});
  EXPECT_EQ(FileBytes(d.features), before);
}

TEST(RobustnessCli, ResumingWithOtherOptionsIsRefusedNamingBoth) {
  const SmallData d = MakeSmallData("robust_resume");
  const std::string out = (d.dir / "f.h5").string();
  const std::string images = (testing::SharedDir() / "data/homography/hpatches_v_churchill").string();
  if (!fs::exists(images)) GTEST_SKIP() << "../shared/data not found";
  std::ofstream(d.dir / "list.txt") << "1.png\n";
  const std::string extract =
      "extract --images " + images + " --image-list " + (d.dir / "list.txt").string() + " --out " + out;
  ASSERT_EQ(RunCli(extract + " --max-keypoints 256").exit_code, 0);
  const std::string before = FileBytes(out);
  ExpectOneLineError(RunCli(extract + " --max-keypoints 1024"), {"f.h5", "other options", "256", "1024"});
  EXPECT_EQ(FileBytes(out), before);
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  const std::string match = "match --pairs " + (d.dir / "pairs.txt").string() + " --features " + d.features.string() +
                            " --out " + (d.dir / "m.h5").string();
  ASSERT_EQ(RunCli(match + " --matcher nn").exit_code, 0);
  ExpectOneLineError(RunCli(match + " --matcher sceneglue"), {"m.h5", "matcher=nn", "matcher=sceneglue"});
}

TEST(RobustnessCli, BadWeightsAreErrorsNamingTheFile) {
  const fs::path dir = testing::ScratchDir("robust_weights");
  const fs::path shipped = fs::path(SCENEGLUE_SOURCE_DIR) / "models" / "sceneglue_sift_round15.safetensors";
  ExpectOneLineError(RunCli("model-info --weights " + dir.string()), {dir.string(), "directory"});
  {
    const SmallData d = MakeSmallData("robust_weights_dir");
    std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
    // Past the CLI's own check (a weights file that becomes a folder): the loader says so.
    ExpectOneLineError(
        RunCli("match --matcher sceneglue --weights " + dir.string() + " --pairs " + (d.dir / "pairs.txt").string() +
               " --features " + d.features.string() + " --out " + (d.dir / "m.h5").string()),
        {dir.string(), "not a weights file"});
  }
  const SafetensorsFile file = SafetensorsFile::Read(shipped.string());
  std::vector<std::pair<std::string, SafeTensor>> tensors;
  for (const std::string& name : file.Names()) tensors.emplace_back(name, file.Get(name));
  for (const auto& [key, value, needle] :
       {std::tuple{"sinkhorn_iterations", 2000000000, "sinkhorn_iterations"}, std::tuple{"depths", 100000, "depths"},
        std::tuple{"embed_dim", 1 << 20, "embed_dim"}}) {
    nlohmann::json config = nlohmann::json::parse(file.MetadataValue("config"));
    if (std::string(key) == "sinkhorn_iterations")
      config[key] = value;
    else
      config[key] = {value, value};
    auto metadata = file.Metadata();
    metadata["config"] = config.dump();
    const fs::path bad = dir / (std::string(key) + ".safetensors");
    WriteSafetensors(bad.string(), tensors, metadata);
    ExpectOneLineError(RunCli("model-info --weights " + bad.string()), {needle, "limit"});
  }
}

// A NaN or Inf weight would make every score NaN (zero matches, exit 0):
// the loader refuses it, naming the file, the tensor and the index.
TEST(RobustnessCli, NonFiniteWeightsAreRefusedNamingTheTensor) {
  const SmallData d = MakeSmallData("robust_nan_weights");
  const SafetensorsFile shipped =
      SafetensorsFile::Read(std::string(SCENEGLUE_SOURCE_DIR) + "/models/sceneglue_sift_round15.safetensors");
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  std::string victim;
  for (const std::string& name : shipped.Names()) {
    if (victim.empty() && shipped.Get(name).dtype == DType::kF32 && shipped.Get(name).NumElements() >= 2) victim = name;
  }
  ASSERT_FALSE(victim.empty());
  for (const char* bad : {"nan", "inf"}) {
    std::vector<std::pair<std::string, SafeTensor>> tensors;
    for (const std::string& name : shipped.Names()) {
      SafeTensor t = shipped.Get(name);
      if (name == victim) {
        // float32 NaN 0x7fc00000, +Inf 0x7f800000 (little-endian), at element 1.
        t.data[4] = t.data[5] = 0x00;
        t.data[6] = std::string(bad) == "nan" ? 0xc0 : 0x80;
        t.data[7] = 0x7f;
      }
      tensors.emplace_back(name, std::move(t));
    }
    const fs::path weights = d.dir / (std::string(bad) + ".safetensors");
    WriteSafetensors(weights.string(), tensors, shipped.Metadata());
    const fs::path out = d.dir / (std::string(bad) + "_m.h5");
    ExpectOneLineError(
        RunCli("match --matcher sceneglue --weights " + weights.string() + " --pairs " +
               (d.dir / "pairs.txt").string() + " --features " + d.features.string() + " --out " + out.string()),
        {weights.filename().string(), victim, "non-finite", bad, "flat index 1"});
    EXPECT_FALSE(fs::exists(out));
  }
}

// An image row naming a camera that is not in the database (a hand-edited or
// half-copied database) is refused by `colmap-match` and by `import` alike
// (it was `map::at`, and `import` kept it), and the database stays as it was.
TEST(RobustnessCli, ImagesWhoseCameraIsMissingAreRefusedByColmapMatchAndImport) {
  const SmallData d = MakeSmallData("robust_missing_camera");
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  ASSERT_EQ(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5")).exit_code, 0);
  const fs::path db = d.dir / "database.db";
  const std::string import = "import --database " + db.string() + " --features " + d.features.string() + " --matches " +
                             (d.dir / "m.h5").string() + " --pairs " + (d.dir / "pairs.txt").string();
  ASSERT_EQ(RunCli(import).exit_code, 0);
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(raw, "DELETE FROM cameras WHERE camera_id = (SELECT camera_id FROM images WHERE name = 'y.png');",
                     nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(raw);
  }
  const std::string before = FileBytes(db);
  ExpectOneLineError(RunCli("colmap-match --database_path " + db.string() + " --exhaustive --matcher nn"),
                     {db.string(), "y.png", "not in the cameras table"});
  EXPECT_EQ(FileBytes(db), before);
  ExpectOneLineError(RunCli(import), {db.string(), "y.png", "not in the cameras table"});
  EXPECT_EQ(FileBytes(db), before);
}

TEST(RobustnessCli, ListsWithAByteOrderMarkAndCrlfReadNormally) {
  const SmallData d = MakeSmallData("robust_bom");
  std::ofstream(d.dir / "pairs.txt", std::ios::binary) << "\xEF\xBB\xBFx.png y.png\r\n";
  const auto r = RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const H5File m((d.dir / "m.h5").string(), H5Mode::kReadOnly);
  EXPECT_TRUE(ReadPairMatches(m, "x.png", "y.png", 20, 20).has_value());
}

// HLoc datasets link image folders: names keep the link names, and a
// symlink loop is listed once instead of aborting the extraction.
TEST(RobustnessCli, SymlinkedFoldersKeepTheirNamesAndLoopsAreSkipped) {
  const fs::path dir = testing::ScratchDir("robust_symlinks");
  fs::create_directories(dir / "store" / "real");
  cv::imwrite((dir / "store" / "real" / "1.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(90)));
  fs::create_directories(dir / "images");
  fs::create_directory_symlink(dir / "store" / "real", dir / "images" / "db");
  fs::create_directory_symlink(dir / "images", dir / "store" / "real" / "loop");  // a cycle
  const auto r =
      RunCli("extract --images " + (dir / "images").string() + "/ --max-keypoints 16 --out " + (dir / "f.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const FeatureFileReader features((dir / "f.h5").string());
  EXPECT_EQ(features.ImageNames(), std::vector<std::string>{"db/1.png"});
}

// Query intrinsics must describe the image whose keypoints features.h5 holds,
// with positive focal lengths: a wrong size, a negative focal length (a
// flipped pose) and focal 0 are errors naming the query, and no result is written.
TEST(RobustnessCli, LocalizeRefusesIntrinsicsThatDoNotFitTheQueryImage) {
  const SmallData d = MakeSmallData("robust_intrinsics");
  Reconstruction reference;
  reference.cameras[1] = testing::PinholeCamera(1, 64, 48, 50, 50);
  ModelImage image;
  image.image_id = 1;
  image.camera_id = 1;
  image.name = "y.png";
  for (int i = 0; i < 20; ++i) {
    image.points2D.emplace_back(i * 3 % 64, i * 7 % 48);
    image.point3D_ids.push_back(kInvalidPoint3DId);
  }
  reference.images[1] = image;
  const fs::path model = d.dir / "model";
  fs::create_directories(model);
  WriteModel(reference, model.string(), ModelFormat::kBinary);
  std::ofstream(d.dir / "pairs.txt") << "x.png y.png\n";
  ASSERT_EQ(RunCli(MatchNnCommand(d, "pairs.txt", d.dir / "m.h5")).exit_code, 0);
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"x.png PINHOLE 640 480 500 500 320 240", {"x.png", "640x480", "64x48"}},
      {"x.png PINHOLE 64 48 -50 50 32 24", {"x.png", "positive focal"}},
      {"x.png SIMPLE_PINHOLE 64 48 0 32 24", {"x.png", "positive focal"}},
  };
  for (const auto& [line, needles] : cases) {
    std::ofstream(d.dir / "queries.txt") << line << "\n";
    const fs::path out = d.dir / "poses.txt";
    ExpectOneLineError(
        RunCli("localize --reference " + model.string() + " --queries " + (d.dir / "queries.txt").string() +
               " --pairs " + (d.dir / "pairs.txt").string() + " --features " + d.features.string() + " --matches " +
               (d.dir / "m.h5").string() + " --out " + out.string()),
        needles);
    EXPECT_FALSE(fs::exists(out)) << line;
  }
}

// A full disk (a real one: a small tmpfs, not ulimit -f's SIGXFSZ) ends
// `match` with exit code 1 naming the output and the cause; the previous
// output stays byte-identical and nothing half-written is left beside it.
TEST(RobustnessCli, MatchOnAFullDiskFailsCleanlyAndKeepsThePreviousOutput) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root (CI runs as root)";
  const SmallData d = MakeSmallData("robust_disk_full", 600);
  const fs::path disk = d.dir / "disk";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=256k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs at " << disk << ": " << std::strerror(errno);
  }
  struct Unmount {
    fs::path path;
    ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
  } unmount{disk};
  const fs::path out = disk / "m.h5";
  std::ofstream(d.dir / "one.txt") << "x.png y.png\n";
  std::ofstream(d.dir / "three.txt") << "x.png y.png\nx.png a/b.png\ny.png a/b.png\n";
  auto match = [&](const char* pairs) { return RunCli(MatchNnCommand(d, pairs, out)); };
  ASSERT_EQ(match("one.txt").exit_code, 0);
  const std::string before = FileBytes(out);
  // Fill the disk, then free two pages: too little for three pairs' matches.
  {
    std::ofstream filler(disk / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), block.size()) && filler.flush()) {
    }
  }
  fs::resize_file(disk / "filler", fs::file_size(disk / "filler") - 8192);
  const auto r = match("three.txt");
  ExpectOneLineError(r, {out.string(), "No space left on device"});
  EXPECT_EQ(FileBytes(out), before);
  std::vector<std::string> left;
  for (const auto& entry : fs::recursive_directory_iterator(disk)) left.push_back(entry.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"filler", "m.h5", "m.h5.items"}));
}

}  // namespace
}  // namespace sceneglue
