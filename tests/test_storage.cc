// HDF5 files in HLoc's layouts, the crash-safe sharded writer, and pair files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "features/feature_cache.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "pairs/pair_file.h"
#include "storage/sharded_h5_writer.h"
#include "test_paths.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

ImageFeatures MakeFeatures(size_t n, int dim, float seed) {
  ImageFeatures f;
  f.descriptor_dim = dim;
  f.width = 640;
  f.height = 480;
  for (size_t i = 0; i < n; ++i) {
    f.keypoints.push_back(seed + i);
    f.keypoints.push_back(seed + 2 * i);
    f.scores.push_back(1.f / (i + 1));
    f.scales.push_back(1.5f);
    f.orientations.push_back(0.25f);
    for (int d = 0; d < dim; ++d) f.descriptors.push_back(seed + i * 100 + d);
  }
  return f;
}

TEST(FeatureFile, RoundTripsWithTheHlocLayout) {
  const auto path = (testing::ScratchDir("feature_file") / "features.h5").string();
  const ImageFeatures f = MakeFeatures(5, 3, 0.5f);
  {
    H5File file(path, H5Mode::kCreate);
    WriteImageFeatures(file, "db/sub/1.jpg", f, {{"extractor", "sift"}});
  }
  const H5File file(path, H5Mode::kReadOnly);
  // Nested groups for subfolders, descriptors stored [D x N], image_size (W, H).
  EXPECT_TRUE(file.Exists("db/sub/1.jpg/keypoints"));
  std::vector<hsize_t> shape;
  const std::vector<float> descriptors = file.ReadFloat("db/sub/1.jpg/descriptors", &shape);
  EXPECT_EQ(shape, (std::vector<hsize_t>{3, 5}));
  EXPECT_FLOAT_EQ(descriptors[1], f.descriptors[3]);  // [d=0, i=1] = feature 1 channel 0
  const std::vector<int64_t> size = file.ReadInt64("db/sub/1.jpg/image_size", &shape);
  EXPECT_EQ(size, (std::vector<int64_t>{640, 480}));
  const ImageFeatures back = ReadImageFeatures(file, "db/sub/1.jpg");
  EXPECT_EQ(back.keypoints, f.keypoints);
  EXPECT_EQ(back.descriptors, f.descriptors);
  EXPECT_EQ(back.scores, f.scores);
  EXPECT_EQ(back.scales, f.scales);
  EXPECT_EQ(file.ReadStringAttribute("db/sub/1.jpg", "extractor"), "sift");
  EXPECT_EQ(file.GroupsContaining(kFeatureMarker), (std::vector<std::string>{"db/sub/1.jpg"}));
  try {
    ReadImageFeatures(file, "db/other.jpg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("db/other.jpg"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("features.h5"), std::string::npos);
  }
}

TEST(FeatureFile, ReadsHlocHalfPrecisionFilesWithoutAttributes) {
  // HLoc's as_half writes every float array as IEEE fp16 and no attributes.
  const auto path = (testing::ScratchDir("feature_file_fp16") / "hloc.h5").string();
  {
    H5File file(path, H5Mode::kCreate);
    file.CreateGroups("query/day/x.jpg");
    const H5Handle half = MakeFloat16Type();
    auto write_half = [&](const std::string& name, std::vector<hsize_t> dims, const std::vector<float>& v) {
      const H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
      const H5Handle d(H5Dcreate2(file.id(), ("query/day/x.jpg/" + name).c_str(), half.get(), space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT));
      ASSERT_GE(H5Dwrite(d.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    };
    write_half("keypoints", {2, 2}, {10.5f, 20.25f, 30.f, 40.f});
    write_half("descriptors", {2, 2}, {0.5f, 0.25f, -0.5f, 1.f});
    write_half("scores", {2}, {0.75f, 0.125f});
    const int64_t size[2] = {1024, 768};
    file.WriteInt64("query/day/x.jpg", "image_size", {2}, size);
  }
  const FeatureFileReader reader(path);
  ASSERT_TRUE(reader.Has("query/day/x.jpg"));
  const ImageFeatures f = reader.Read("query/day/x.jpg");
  EXPECT_EQ(f.keypoints, (std::vector<float>{10.5f, 20.25f, 30.f, 40.f}));
  EXPECT_EQ(f.descriptors, (std::vector<float>{0.5f, -0.5f, 0.25f, 1.f}));  // [D x N] -> [N x D]
  EXPECT_EQ(f.width, 1024);
  EXPECT_TRUE(f.scales.empty());
}

TEST(MatchFile, RoundTripsFlipsAndReadsOldSeparators) {
  const auto path = (testing::ScratchDir("match_file") / "matches.h5").string();
  PairMatches m;
  m.matches0 = {2, -1, 40000, 0};  // index above int16's range
  m.scores0 = {0.9f, 0.f, 0.5f, 0.7f};
  m.visibility0 = {0.9f, 0.1f, 0.8f, 0.7f};
  {
    H5File file(path, H5Mode::kCreate);
    WritePairMatches(file, "a/1.jpg", "b/2.jpg", m);
    // HLoc's older '_' separator layout.
    file.WriteInt32("x.jpg_y.jpg", "matches0", {2}, std::vector<int32_t>{1, -1}.data());
  }
  EXPECT_EQ(PairKey("a/1.jpg", "b/2.jpg"), "a-1.jpg/b-2.jpg");
  const H5File file(path, H5Mode::kReadOnly);
  const auto forward = ReadPairMatches(file, "a/1.jpg", "b/2.jpg", 4, 40001);
  ASSERT_TRUE(forward.has_value());
  EXPECT_EQ(forward->matches0, m.matches0);
  EXPECT_EQ(forward->visibility0, m.visibility0);
  const auto backward = ReadPairMatches(file, "b/2.jpg", "a/1.jpg", 40001, 4);
  ASSERT_TRUE(backward.has_value());
  EXPECT_EQ(backward->matches0[2], 0);
  EXPECT_EQ(backward->matches0[40000], 2);
  EXPECT_EQ(backward->matches0[0], 3);
  EXPECT_FLOAT_EQ(backward->scores0[0], 0.7f);
  EXPECT_EQ(std::count(backward->matches0.begin(), backward->matches0.end(), -1), 40001 - 3);
  EXPECT_EQ(backward->visibility1, m.visibility0);
  const auto old = ReadPairMatches(file, "x.jpg", "y.jpg", 2, 2);
  ASSERT_TRUE(old.has_value());
  EXPECT_EQ(old->matches0, (std::vector<int32_t>{1, -1}));
  EXPECT_FALSE(ReadPairMatches(file, "x.jpg", "z.jpg", 2, 2).has_value());
  EXPECT_THROW(ReadPairMatches(file, "a/1.jpg", "b/2.jpg", 5, 40001), Error);  // wrong keypoint count
}

// Indices that point past the other image, and indices stored as floats or
// 64-bit values that would be truncated, are errors naming the pair and entry.
TEST(MatchFile, OutOfRangeAndNonIntegerIndicesAreRefused) {
  const auto path = (testing::ScratchDir("match_file_bad") / "matches.h5").string();
  {
    H5File file(path, H5Mode::kCreate);
    file.WriteInt32("a.jpg/b.jpg", "matches0", {3}, std::vector<int32_t>{0, 5, -1}.data());             // 5 >= N1 = 5
    file.WriteFloat("c.jpg/d.jpg", "matches0", {2}, std::vector<float>{-1.f, 1.f}.data());              // float indices
    file.WriteInt64("e.jpg/f.jpg", "matches0", {2}, std::vector<int64_t>{(1ll << 32) + 3, -1}.data());  // > int32
    file.WriteInt32("g.jpg/h.jpg", "matches0", {2}, std::vector<int32_t>{-7, 0}.data());                // below -1
  }
  const H5File file(path, H5Mode::kReadOnly);
  auto expect_error = [&](const std::string& a, const std::string& b, const std::string& needle) {
    try {
      ReadPairMatches(file, a, b, a == "a.jpg" ? 3 : 2, 5);
      ADD_FAILURE() << a << " " << b << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("matches.h5"), std::string::npos) << e.what();
    }
  };
  expect_error("a.jpg", "b.jpg", "matches0[1] = 5");
  expect_error("c.jpg", "d.jpg", "not an integer dataset");
  expect_error("e.jpg", "f.jpg", "matches0[0] = 4294967299");
  expect_error("g.jpg", "h.jpg", "matches0[0] = -7");
  // Read in the other order, the check is against image 0's keypoints.
  EXPECT_THROW(ReadPairMatches(file, "b.jpg", "a.jpg", 5, 3), Error);
  EXPECT_TRUE(ReadPairMatches(file, "b.jpg", "a.jpg", 6, 3).has_value());
}

TEST(ShardedWriter, KilledRunsKeepFinishedShardsAndResume) {
  const auto dir = testing::ScratchDir("sharded_writer");
  const std::string out = (dir / "f.h5").string();
  ShardedWriterOptions options;
  options.items_per_shard = 2;
  {
    ShardedH5Writer writer(out, kFeatureMarker, options);
    for (int i = 0; i < 5; ++i) {
      const std::string name = "img" + std::to_string(i);
      WriteImageFeatures(writer.ShardFile(), name, MakeFeatures(3, 2, i), {});
      writer.Committed(name);
    }
    EXPECT_EQ(writer.Finish(), 5u);
  }
  EXPECT_FALSE(fs::exists(out + ".parts"));
  EXPECT_FALSE(fs::exists(out + ".lock"));
  {
    // A "killed" run: items go to shards but Finish() never runs, and a
    // half-written shard is left behind.
    ShardedH5Writer writer(out, kFeatureMarker, options);
    EXPECT_EQ(writer.NumDone(), 5u);
    EXPECT_THROW(ShardedH5Writer(out, kFeatureMarker, options), Error);  // locked
    for (int i = 5; i < 9; ++i) {
      const std::string name = "img" + std::to_string(i);
      WriteImageFeatures(writer.ShardFile(), name, MakeFeatures(3, 2, i), {});
      writer.Committed(name);
    }
    std::ofstream(out + ".parts/shard-000099.h5.partial") << "garbage of a killed write";
  }  // destructor commits the open shard (as a clean exit would); no merge
  EXPECT_EQ(H5File(out, H5Mode::kReadOnly).GroupsContaining(kFeatureMarker).size(), 5u);  // output untouched
  {
    ShardedH5Writer writer(out, kFeatureMarker, options);
    EXPECT_EQ(writer.NumDone(), 9u);
    EXPECT_TRUE(writer.IsDone("img8"));
    EXPECT_EQ(writer.Finish(), 9u);
  }
  const FeatureFileReader reader(out);
  const auto names = reader.ImageNames();
  EXPECT_EQ(names.size(), 9u);
  EXPECT_EQ(reader.Read("img7").keypoints, MakeFeatures(3, 2, 7).keypoints);
  EXPECT_FALSE(fs::exists(out + ".parts"));
}

TEST(PairFile, ParsesCommentsBlankLinesAndNoFinalNewline) {
  const auto dir = testing::ScratchDir("pair_file");
  const auto path = (dir / "pairs.txt").string();
  std::ofstream(path) << "# retrieval\n\na.jpg b.jpg\r\n  q/1.jpg db/2.jpg\nb.jpg a.jpg\nc.jpg c.jpg\na.jpg d.jpg";
  const auto pairs = ReadPairsFile(path);
  ASSERT_EQ(pairs.size(), 5u);
  EXPECT_EQ(pairs[1], ImagePair("q/1.jpg", "db/2.jpg"));
  EXPECT_EQ(pairs[4], ImagePair("a.jpg", "d.jpg"));
  PairCleanupStats stats;
  const auto clean = CleanPairs(pairs, &stats);
  EXPECT_EQ(clean.size(), 3u);
  EXPECT_EQ(stats.self_pairs, 1u);
  EXPECT_EQ(stats.duplicate_pairs, 1u);
  WritePairsFile((dir / "out.txt").string(), clean);
  EXPECT_EQ(ReadPairsFile((dir / "out.txt").string()), clean);

  std::ofstream(dir / "bad.txt") << "a.jpg b.jpg\nlonely.jpg\n";
  try {
    ReadPairsFile((dir / "bad.txt").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:2"), std::string::npos) << e.what();
  }
}

TEST(PairFile, ReadsTheRealHlocRetrievalLists) {
  const auto path = testing::SharedDir() / "data/pairs/inloc/pairs-query-netvlad40-temporal.txt";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const auto pairs = ReadPairsFile(path.string());
  EXPECT_EQ(pairs.size(), 14240u);  // the last line has no newline and still counts
  EXPECT_EQ(pairs.front().first.rfind("query/iphone7/", 0), 0u) << pairs.front().first;
}

TEST(FeatureCache, StaysBoundedAndEvictsTheLeastRecent) {
  size_t loads = 0;
  FeatureCache cache(
      [&](const std::string& name) {
        ++loads;
        return MakeFeatures(1, 1, name.size());
      },
      2);
  cache.Get("a");
  cache.Get("bb");
  cache.Get("a");    // hit, a becomes most recent
  cache.Get("ccc");  // evicts bb
  EXPECT_EQ(cache.Size(), 2u);
  cache.Get("a");
  EXPECT_EQ(loads, 3u);
  cache.Get("bb");  // reload
  EXPECT_EQ(loads, 4u);
}

}  // namespace
}  // namespace sceneglue
