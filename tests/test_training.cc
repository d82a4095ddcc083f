// Training: GT of generated pairs, the loss, loss decrease on a tiny overfit
// set, flat resident memory, and resume equivalence.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "matcher/sceneglue_weights.h"
#include "matcher/torch_utils.h"
#include "storage/safetensors.h"
#include "synthetic/textured_scene.h"
#include "test_paths.h"
#include "training/pair_cache.h"
#include "training/real_pair_cache.h"
#include "training/trainer.h"
#include "training/training_loss.h"
#include "training/training_pairs.h"
#include "util/cpu_features.h"
#include "util/error.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

// A folder of rendered photos standing in for a photo collection.
fs::path RenderedPhotoFolder(const std::string& name, int count) {
  const fs::path dir = testing::ScratchDir(name) / "photos";
  fs::create_directories(dir);
  TexturedSceneOptions options;
  options.width = 800;
  options.height = 600;
  for (int i = 0; i < count; ++i)
    cv::imwrite((dir / (std::to_string(i) + ".png")).string(), RenderTexturedScene(options, 100 + i));
  return dir;
}

TEST(TrainingPairs, GroundTruthFollowsItsDefinitionExactly) {
  TexturedSceneOptions scene;
  scene.width = 900;
  scene.height = 500;
  const cv::Mat image = PrepareTrainingImage(RenderTexturedScene(scene, 3), 640, 480);
  ASSERT_EQ(image.size(), cv::Size(640, 480));
  TrainingPairOptions options;
  options.num_keypoints = 256;
  const TrainingPair a = GenerateTrainingPair(image, options, 17);
  const TrainingPair b = GenerateTrainingPair(image, options, 17);
  EXPECT_EQ(a.features0.keypoints, b.features0.keypoints);  // reproducible per seed
  ASSERT_EQ(a.features0.Size(), 256u);
  ASSERT_EQ(a.features1.Size(), 256u);
  size_t matches = 0, dustbins = 0, in_view = 0;
  ASSERT_EQ(a.ground_truth.in_view0.size(), 256u);
  for (size_t i = 0; i < 256; ++i) {
    const cv::Point2d p = ApplyHomography(a.h, {a.features0.keypoints[2 * i], a.features0.keypoints[2 * i + 1]});
    double nearest = 1e9;
    for (size_t j = 0; j < 256; ++j)
      nearest =
          std::min(nearest, std::hypot(p.x - a.features1.keypoints[2 * j], p.y - a.features1.keypoints[2 * j + 1]));
    const int32_t label = a.ground_truth.matches0[i];
    // In view: the keypoint's exact projection lies inside image 1, matched or not.
    const bool inside = p.x >= -0.5 && p.y >= -0.5 && p.x <= 639.5 && p.y <= 479.5;
    EXPECT_EQ(a.ground_truth.in_view0[i], inside) << i;
    in_view += inside;
    if (label >= 0) {
      ++matches;
      // A match is the mutual nearest reprojection within 3 px ...
      const double d = std::hypot(p.x - a.features1.keypoints[2 * label], p.y - a.features1.keypoints[2 * label + 1]);
      EXPECT_LE(d, 3.0);
      EXPECT_DOUBLE_EQ(d, nearest);
      EXPECT_EQ(a.ground_truth.matches1[label], static_cast<int32_t>(i));
    } else if (label == kGtUnmatched) {
      ++dustbins;
      // ... a dustbin has no keypoint within 5 px or projects outside image 1.
      const bool outside = p.x < -0.5 || p.y < -0.5 || p.x > 639.5 || p.y > 479.5;
      EXPECT_TRUE(outside || nearest > 5.0) << i;
    }
  }
  EXPECT_GT(matches, 30u);
  EXPECT_GT(dustbins, 10u);
  EXPECT_GT(in_view, matches) << "unmatched keypoints inside the overlap exist";
}

TEST(TrainingLoss, IsTheAssignmentNllPlusAlphaTimesVisibilityBce) {
  // One pair, M = N = 2: keypoint 0 <-> 0 match, keypoint 1 of each image unmatched.
  const torch::Tensor z =
      torch::log(torch::tensor({{0.5f, 0.1f, 0.2f}, {0.1f, 0.3f, 0.4f}, {0.2f, 0.25f, 0.f}})).unsqueeze(0);
  const torch::Tensor v0 = torch::tensor({{0.8f, 0.3f}}), v1 = torch::tensor({{0.6f, 0.1f}});
  const torch::Tensor gt0 = torch::tensor({{0, -1}}, torch::kInt64), gt1 = torch::tensor({{0, -1}}, torch::kInt64);
  const LossTerms loss = SceneGlueLoss(z, v0, v1, gt0, gt1, 8.0);
  const double feature = -(std::log(0.5) + std::log(0.4) + std::log(0.25)) / 3.0;
  const double scene = -(std::log(0.8) + std::log(0.7) + std::log(0.6) + std::log(0.9)) / 4.0;
  EXPECT_NEAR(loss.feature.item<double>(), feature, 1e-6);
  EXPECT_NEAR(loss.scene.item<double>(), scene, 1e-6);
  EXPECT_NEAR(loss.total.item<double>(), feature + 8.0 * scene, 1e-5);
  // Ignored keypoints (-2) do not count.
  const LossTerms ignored = SceneGlueLoss(z, v0, v1, torch::tensor({{0, -2}}, torch::kInt64), gt1, 8.0);
  EXPECT_NEAR(ignored.feature.item<double>(), -(std::log(0.5) + std::log(0.25)) / 2.0, 1e-6);
  // The overlap label: the BCE against the in-view targets over every keypoint
  // (an unmatched keypoint inside the overlap is visible); the feature term is unchanged.
  VisibilityTargets overlap;
  overlap.in_view0 = torch::tensor({{1.f, 1.f}});
  overlap.in_view1 = torch::tensor({{1.f, 0.f}});
  const LossTerms by_overlap = SceneGlueLoss(z, v0, v1, torch::tensor({{0, -2}}, torch::kInt64), gt1, 8.0, overlap);
  EXPECT_NEAR(by_overlap.scene.item<double>(), -(std::log(0.8) + std::log(0.3) + std::log(0.6) + std::log(0.9)) / 4.0,
              1e-6);
  EXPECT_NEAR(by_overlap.feature.item<double>(), ignored.feature.item<double>(), 1e-9);
  overlap.in_view1 = torch::tensor({{1.f, 0.f, 1.f}});
  EXPECT_THROW(SceneGlueLoss(z, v0, v1, gt0, gt1, 8.0, overlap), Error);
}

TEST(TrainingLoss, WeaklyUnmatchedKeypointsAddAWeightedDustbinTerm) {
  const torch::Tensor z =
      torch::log(torch::tensor({{0.5f, 0.1f, 0.2f}, {0.1f, 0.3f, 0.4f}, {0.2f, 0.25f, 0.f}})).unsqueeze(0);
  const torch::Tensor v0 = torch::tensor({{0.8f, 0.3f}}), v1 = torch::tensor({{0.6f, 0.1f}});
  const torch::Tensor weak0 = torch::tensor({{int64_t{0}, kGtWeakUnmatched}}, torch::kInt64);
  const torch::Tensor gt1 = torch::tensor({{0, -1}}, torch::kInt64);
  // Weight 0: exactly the ignored label.
  const LossTerms off = SceneGlueLoss(z, v0, v1, weak0, gt1, 8.0, {}, 0.0);
  const LossTerms ignored = SceneGlueLoss(z, v0, v1, torch::tensor({{0, -2}}, torch::kInt64), gt1, 8.0);
  EXPECT_NEAR(off.feature.item<double>(), ignored.feature.item<double>(), 1e-9);
  EXPECT_NEAR(off.scene.item<double>(), ignored.scene.item<double>(), 1e-9);
  // Weight w: keypoint 1 of image 0 adds w * -log P(dustbin) = w * -log 0.4 to a count of 2 + w.
  const double w = 0.25;
  const LossTerms on = SceneGlueLoss(z, v0, v1, weak0, gt1, 8.0, {}, w);
  EXPECT_NEAR(on.feature.item<double>(), -(std::log(0.5) + std::log(0.25) + w * std::log(0.4)) / (2.0 + w), 1e-6);
  // No visibility target for it: the scene term is the ignored one's.
  EXPECT_NEAR(on.scene.item<double>(), ignored.scene.item<double>(), 1e-9);
}

TrainerOptions TinyOptions(const fs::path& photos, const fs::path& out) {
  TrainerOptions o;
  o.image_dirs = {photos.string()};
  o.out_dir = out.string();
  o.layers = 1;
  o.num_keypoints = 128;
  o.cache_pairs = 4;
  o.validation_pairs = 2;
  o.validation_fraction = 0.25;
  o.batch_size = 4;
  o.learning_rate = 1e-3;
  o.warmup_steps = 1;
  o.sinkhorn_iterations = 10;
  o.checkpoint_every = 1000;
  o.validate_every = 1000;
  o.precision = "fp32";
  o.quiet = true;
  // The tests below were written for the original sampler and initialisation.
  o.sampler = "narrow";
  o.init = "random";
  return o;
}

// A real-pairs file as `train-pairs` writes it: `count` pairs of k keypoints
// in a portrait 300x400 image, keypoint j of image 0 matching j of image 1 for
// even j, unmatched for odd j (image 1: ignored).
std::string WriteRealPairsFile(const fs::path& path, int count, int k) {
  std::vector<RealPairLabels> labels(count);
  std::vector<ImageFeatures> features(2);
  for (ImageFeatures& f : features) {
    f.width = 300;
    f.height = 400;
    f.descriptor_dim = 128;
    for (int j = 0; j < k; ++j) {
      f.keypoints.push_back(static_cast<float>(3 * j % 300));
      f.keypoints.push_back(static_cast<float>(7 * j % 400));
      f.scores.push_back(1.0f);
      for (int c = 0; c < 128; ++c) f.descriptors.push_back((c == j % 128) ? 1.0f : 0.0f);
    }
  }
  std::vector<RealPairCacheEntry> entries;
  for (RealPairLabels& l : labels) {
    for (int j = 0; j < k; ++j) {
      l.keypoints0.push_back(j);
      l.keypoints1.push_back(j);
      l.matches0.push_back(j % 2 == 0 ? j : kGtUnmatched);
      l.matches1.push_back(j % 2 == 0 ? j : kGtIgnored);
      l.in_view0.push_back(1);
      l.in_view1.push_back(1);
    }
    entries.push_back({&l, &features[0], &features[1]});
  }
  WriteRealPairCache(path.string(), entries, 640, 480, "test");
  return path.string();
}

TEST(PairCache, RealPairsReadBackInTheCanonicalFrameAndMix) {
  const fs::path dir = testing::ScratchDir("real_pair_cache");
  const std::string file = WriteRealPairsFile(dir / "real.safetensors", 3, 8);
  const PairCache real = ReadPairCacheFile(file, 640, 480);
  ASSERT_EQ(real.Size(), 3);
  EXPECT_EQ(real.gt0[1][2].item<int64_t>(), 2);
  EXPECT_EQ(real.gt0[1][3].item<int64_t>(), kGtUnmatched);
  EXPECT_EQ(real.gt1[1][3].item<int64_t>(), kGtIgnored);
  // Keypoint 5 is (15, 35) in the portrait 300x400 image: a quarter turn
  // makes it (35, 299 - 15) in a 400x300 image, and the frame keeps its
  // normalised position, (k - centre) / long side.
  const float x = real.keypoints0[0][5][0].item<float>(), y = real.keypoints0[0][5][1].item<float>();
  EXPECT_NEAR((x - 320.0) / 640.0, (35 - 200.0) / 400.0, 1e-6);
  EXPECT_NEAR((y - 240.0) / 640.0, (299 - 15 - 150.0) / 400.0, 1e-6);
  EXPECT_EQ(real.descriptors0[0][5 % 128][5].item<float>(), 1.0f);
  EXPECT_THROW(ReadPairCacheFile(file, 512, 512), Error) << "another frame is refused";

  // A quarter of 9 base pairs + 3 real: 3 real pairs (repeated to 3).
  PairCache base = real;
  base = ConcatPairCaches({&real, &real, &real});
  const PairCache mixed = MixPairCaches(base, real, 0.25);
  EXPECT_EQ(mixed.Size(), 12);
  const PairCache more = MixPairCaches(base, real, 0.5);
  EXPECT_EQ(more.Size(), 18) << "the 3 real pairs repeated to 9";
  EXPECT_EQ(MixPairCaches(base, real, 1.0).Size(), 3);
  EXPECT_EQ(MixPairCaches(base, real, 0.0).Size(), 9);
}

TEST(Trainer, RealPairsTrainValidateAndGeneratedCachesAreShared) {
  const fs::path photos = RenderedPhotoFolder("trainer_real_pairs", 4);
  const fs::path dir = photos.parent_path();
  const std::string real = WriteRealPairsFile(dir / "real.safetensors", 4, 128);
  TrainerOptions o = TinyOptions(photos, dir / "run1");
  o.steps = 4;
  o.validate_every = 4;
  o.real_pairs = {real};
  o.real_share = 0.5;
  o.real_validation_pairs = {real};
  o.pair_cache_dir = (dir / "caches").string();
  const TrainResult first = RunTraining(o);
  EXPECT_EQ(first.cached_pairs_generated, o.cache_pairs + o.validation_pairs);
  ASSERT_EQ(first.rows.size(), 4u);
  EXPECT_GE(first.rows.back().val_real_f1, 0.0);
  EXPECT_GE(first.rows.back().val_f1, 0.0);
  o.out_dir = (dir / "run2").string();
  const TrainResult second = RunTraining(o);
  EXPECT_EQ(second.cached_pairs_generated, 0) << "the second run reads the shared caches";
  o.real_share = 0;
  EXPECT_THROW(o.Check(), Error) << "real pairs without a share are refused";
}

TEST(Trainer, LossDecreasesOnATinyOverfitSet) {
  const fs::path photos = RenderedPhotoFolder("trainer_overfit", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 40;
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 40u);
  const double first = (r.rows[0].loss + r.rows[1].loss) / 2, last = (r.rows[38].loss + r.rows[39].loss) / 2;
  EXPECT_LT(last, 0.7 * first) << "first " << first << " last " << last;
  EXPECT_TRUE(fs::exists(r.weights_path));
  EXPECT_TRUE(fs::exists(photos.parent_path() / "run" / "split.txt"));
  EXPECT_TRUE(fs::exists(photos.parent_path() / "run" / "log.csv"));
}

// The test binary links the executables' allocator settings (jemalloc
// without decay, util/jemalloc_config.cc), so this is the memory behaviour a
// `sceneglue train` run has. Each step frees what it allocates; a step's
// activations here are a few MB, so a per-step leak or allocator retention
// of even 1 MB per step (50 MB over steps 10-60) would exceed the 25 MB bound.
TEST(Trainer, ResidentMemoryStaysFlatOverFiftySteps) {
  const fs::path photos = RenderedPhotoFolder("trainer_memory", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 60;
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 60u);
  if (r.rows[0].resident_mb < 0) GTEST_SKIP() << "/proc/self/statm is not available";
  // Step 10 onwards: the first steps allocate Adam moments and warm caches.
  const double growth_mb = r.rows[59].resident_mb - r.rows[9].resident_mb;
  EXPECT_LT(growth_mb, 25.0) << "resident " << r.rows[9].resident_mb << " MB at step 10, " << r.rows[59].resident_mb
                             << " MB at step 60";
}

// --visibility-label overlap: the decoder learns the in-view targets (its loss
// falls on a tiny set), and an unknown label is refused.
TEST(Trainer, OverlapVisibilityLabelTrainsTheDecoder) {
  const fs::path photos = RenderedPhotoFolder("trainer_overlap_label", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 16;
  o.visibility_label = "overlap";
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 16u);
  const double first = (r.rows[0].loss_scene + r.rows[1].loss_scene) / 2;
  const double last = (r.rows[14].loss_scene + r.rows[15].loss_scene) / 2;
  EXPECT_LT(last, 0.95 * first) << "scene loss " << first << " -> " << last;  // measured 0.836 -> 0.753
  o.visibility_label = "inside";
  EXPECT_THROW(o.Check(), Error);
}

// --intermediate-visibility-weight w adds alpha * w * the visibility BCE of
// the estimate after the pruning split. With one block the split is after
// that block, so the intermediate estimate is the final one and the logged
// loss is exactly feature + alpha * (1 + w) * scene.
TEST(Trainer, IntermediateVisibilityWeightAddsTheEarlyEstimatesLoss) {
  const fs::path photos = RenderedPhotoFolder("trainer_intermediate_visibility", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  ASSERT_EQ(o.layers, 1);
  o.steps = 3;
  o.visibility_label = "overlap";
  o.intermediate_visibility_weight = 0.5;
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 3u);
  for (const TrainLogRow& row : r.rows) {
    EXPECT_NEAR(row.loss, row.loss_feature + o.alpha * 1.5 * row.loss_scene, 1e-4 * row.loss) << "step " << row.step;
  }
  o.intermediate_visibility_weight = -1;
  EXPECT_THROW(o.Check(), Error);
  o.intermediate_visibility_weight = 1;
  o.visibility_decoder = false;
  EXPECT_THROW(o.Check(), Error);
}

// bf16 training (autocast) validates with the inference path, whose residual
// stream and final projection are float32: the validation must run and score.
TEST(Trainer, Bf16TrainingValidates) {
  if (!CpuSupportsBf16()) GTEST_SKIP() << "no native bf16 on this CPU";
  const fs::path photos = RenderedPhotoFolder("trainer_bf16_validation", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 2;
  o.validate_every = 1;
  o.precision = "bf16";
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 2u);
  for (const TrainLogRow& row : r.rows) {
    EXPECT_GE(row.val_f1, 0.0) << "step " << row.step;
    EXPECT_TRUE(std::isfinite(row.loss)) << "step " << row.step;
  }
}

// The ablation switches reach the network, and without the Visibility
// Transformer the loss is the assignment NLL alone.
TEST(Trainer, AblationSwitchesTrainAndTheirWeightsCarryTheConfig) {
  const fs::path photos = RenderedPhotoFolder("trainer_ablation", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 3;
  o.attention = "serial";
  o.position_encoder = "mlp";
  o.visibility_decoder = false;
  o.multi_scale = true;
  o.width = 64;
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 3u);
  for (const TrainLogRow& row : r.rows) EXPECT_DOUBLE_EQ(row.loss, row.loss_feature);
  const SceneGlueConfig config = ReadSceneGlueConfig(SafetensorsFile::Read(r.weights_path));
  EXPECT_EQ(config.attention, "serial");
  EXPECT_EQ(config.position_encoder, "mlp");
  EXPECT_FALSE(config.visibility_decoder);
  EXPECT_EQ(config.Width(), 64);
  EXPECT_EQ(config.descriptor_dim, 512);  // 4 SIFT scales, fused by the input projection

  TrainerOptions bad = o;
  bad.attention = "sideways";
  EXPECT_THROW(RunTraining(bad), Error);
}

TEST(Trainer, ResumeContinuesTheSameLossCurve) {
  const fs::path photos = RenderedPhotoFolder("trainer_resume", 4);
  TrainerOptions straight = TinyOptions(photos, photos.parent_path() / "straight");
  straight.steps = 6;
  const TrainResult a = RunTraining(straight);

  TrainerOptions split = TinyOptions(photos, photos.parent_path() / "split");
  split.steps = 6;
  split.stop_after_step = 3;  // as a kill after step 3's checkpoint would
  const TrainResult first = RunTraining(split);
  EXPECT_TRUE(first.interrupted);
  split.stop_after_step = 0;
  split.resume = true;
  const TrainResult b = RunTraining(split);
  EXPECT_EQ(b.first_step, 3);
  EXPECT_EQ(b.cached_pairs_generated, 0);  // the pair cache was read back
  ASSERT_EQ(b.rows.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    // Same data order, weights, Adam moments and schedule: the only freedom
    // left is float summation order, identical on the same machine and thread
    // count, so the losses agree to float32 rounding.
    EXPECT_NEAR(b.rows[i].loss, a.rows[3 + i].loss, 1e-5 * std::abs(a.rows[3 + i].loss)) << "step " << 3 + i;
  }
}

// --keep-best keeps the weights of the best validation step: best.json names
// the step whose logged score is the maximum, and best.safetensors holds
// weights that differ from the final ones (the run went on training).
// --order-seed reorders the batches over the same cached pairs.
TEST(Trainer, KeepBestKeepsTheBestValidationStepAndOrderSeedReordersBatches) {
  const fs::path photos = RenderedPhotoFolder("trainer_keep_best", 4);
  const fs::path dir = photos.parent_path();
  TrainerOptions o = TinyOptions(photos, dir / "run");
  o.steps = 8;
  o.validate_every = 2;
  o.keep_best = "val_f1";
  o.pair_cache_dir = (dir / "caches").string();
  const TrainResult r = RunTraining(o);
  int best_step = 0;
  double best = -1;
  for (const TrainLogRow& row : r.rows) {
    if (row.val_f1 > best) best = row.val_f1, best_step = row.step + 1;
  }
  std::ifstream in(dir / "run" / "best.json");
  ASSERT_TRUE(in) << "best.json written";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"step\":" + std::to_string(best_step)), std::string::npos) << text.str();
  const SafetensorsFile kept = SafetensorsFile::Read((dir / "run" / "best.safetensors").string());
  EXPECT_EQ(kept.Metadata().at("step"), std::to_string(best_step));
  EXPECT_EQ(kept.Metadata().at("keep_best"), "val_f1");

  o.keep_best = "real_f1";
  EXPECT_THROW(o.Check(), Error) << "a real score without real validation pairs is refused";
  o.keep_best = "val_f1";

  // Same seed, other order seed: same cached pairs (nothing generated), other
  // batches (2 of the 4 cached pairs per step, so the order shows in the loss).
  TrainerOptions reordered = o;
  reordered.steps = 1;
  reordered.batch_size = 2;
  reordered.keep_best = "none";
  auto first_loss = [&](int64_t order_seed, const std::string& name) {
    reordered.order_seed = order_seed;
    reordered.out_dir = (dir / name).string();
    const TrainResult t = RunTraining(reordered);
    EXPECT_EQ(t.cached_pairs_generated, 0) << name;
    return t.rows.at(0).loss;
  };
  const double default_order = first_loss(-1, "default_order");
  const double same_order = first_loss(static_cast<int64_t>(o.seed), "same_order");
  double other_order = default_order;
  for (int64_t s = 1; s <= 4 && std::abs(other_order - default_order) <= 1e-4 * std::abs(default_order); ++s) {
    other_order = first_loss(static_cast<int64_t>(o.seed) + s, "other_order" + std::to_string(s));
  }
  EXPECT_NEAR(same_order, default_order, 1e-5 * std::abs(default_order)) << "order seed = seed: the same run";
  EXPECT_GT(std::abs(other_order - default_order), 1e-4 * std::abs(default_order)) << "another first batch";
}

// --ema-decay: the averaged weights follow shadow <- d shadow + (1 - d) p
// exactly, across a stop and resume, and are what the final model holds; the
// checkpoint keeps the raw weights the optimiser trains. Parameters and float
// buffers (BatchNorm statistics) alike.
TEST(Trainer, EmaAveragesTheWeightsAcrossAResumeAndIsTheFinalModel) {
  const fs::path photos = RenderedPhotoFolder("trainer_ema", 4);
  const fs::path dir = photos.parent_path();
  auto read = [](const fs::path& file) {
    std::map<std::string, torch::Tensor> out;
    const SafetensorsFile f = SafetensorsFile::Read(file.string());
    for (const std::string& name : f.Names()) {
      const torch::Tensor t = ToTorch(f.Get(name));
      if (t.is_floating_point()) out[name] = t.to(torch::kFloat64);  // not BatchNorm's step count
    }
    return out;
  };
  TrainerOptions initial = TinyOptions(photos, dir / "init");
  initial.steps = 0;  // writes the initial weights (float16)
  RunTraining(initial);
  TrainerOptions o = TinyOptions(photos, dir / "run");
  o.steps = 2;
  o.ema_decay = 0.5;
  o.init_weights = (dir / "init" / "model.safetensors").string();  // w0 exactly
  o.stop_after_step = 1;
  o.checkpoint_every = 1;
  o.snapshot_every = 1;
  ASSERT_TRUE(RunTraining(o).interrupted);
  const auto w0 = read(dir / "init" / "model.safetensors");
  const auto w1 = read(dir / "run" / "checkpoint.safetensors");
  const auto e1 = read(dir / "run" / "checkpoint_ema.safetensors");
  o.stop_after_step = 0;
  o.resume = true;
  RunTraining(o);
  const auto w2 = read(dir / "run" / "checkpoint.safetensors");
  const auto final_model = read(dir / "run" / "model.safetensors");  // float16
  size_t compared = 0;
  double moved = 0;
  for (const auto& [name, raw1] : w1) {
    if (!w0.count(name) || !final_model.count(name)) continue;
    const torch::Tensor expected1 = 0.5 * w0.at(name) + 0.5 * raw1;
    EXPECT_LE((e1.at(name) - expected1).abs().max().item<double>(), 1e-6 * (raw1.abs().max().item<double>() + 1))
        << name;
    const torch::Tensor expected2 = 0.5 * e1.at(name) + 0.5 * w2.at(name);
    EXPECT_LE((final_model.at(name) - expected2).abs().max().item<double>(),
              1e-3 * (expected2.abs().max().item<double>() + 1e-3))
        << name;
    moved = std::max(moved, (w2.at(name) - expected2).abs().max().item<double>());
    ++compared;
  }
  EXPECT_GT(compared, 10u);
  EXPECT_GT(moved, 1e-4) << "the raw weights differ from their average (the test can tell them apart)";
  // --snapshot-every kept the averaged weights of steps 1 and 2.
  const auto s1 = read(dir / "run" / "snapshots" / "step_1.safetensors");
  const auto s2 = read(dir / "run" / "snapshots" / "step_2.safetensors");
  const auto e2 = read(dir / "run" / "checkpoint_ema.safetensors");
  for (const auto& [name, t] : e1) EXPECT_TRUE(torch::equal(s1.at(name), t)) << name;
  for (const auto& [name, t] : e2) EXPECT_TRUE(torch::equal(s2.at(name), t)) << name;
  TrainerOptions bad = o;
  bad.checkpoint_every = 2;
  bad.snapshot_every = 3;
  EXPECT_THROW(bad.Check(), Error);
  o.ema_decay = 1.0;
  EXPECT_THROW(o.Check(), Error);
}

// The broad sampler changes images and geometry more than the narrow one but
// its GT still follows H exactly, and its pairs are reproducible per seed.
TEST(TrainingPairs, BroadSamplerIsReproducibleAndItsGroundTruthFollowsH) {
  TexturedSceneOptions scene;
  scene.width = 900;
  scene.height = 700;
  const cv::Mat image = PrepareTrainingImage(RenderTexturedScene(scene, 5), 640, 480);
  TrainingPairOptions options = TrainingPairPreset("broad");
  options.num_keypoints = 256;
  EXPECT_EQ(options.sampler, "broad");
  EXPECT_GT(options.homography.max_rotation_deg, TrainingPairOptions{}.homography.max_rotation_deg);
  EXPECT_THROW(TrainingPairPreset("wide"), Error);
  size_t gt_matches = 0;
  double max_rotation = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const TrainingPair a = GenerateTrainingPair(image, options, seed);
    const TrainingPair b = GenerateTrainingPair(image, options, seed);
    ASSERT_EQ(a.features1.keypoints, b.features1.keypoints) << "seed " << seed;
    max_rotation = std::max(max_rotation, std::abs(std::atan2(a.h(1, 0), a.h(0, 0))) * 180 / CV_PI);
    for (size_t i = 0; i < a.features0.Size(); ++i) {
      const int32_t j = a.ground_truth.matches0[i];
      if (j < 0) continue;
      ++gt_matches;
      const cv::Point2d p = ApplyHomography(a.h, {a.features0.keypoints[2 * i], a.features0.keypoints[2 * i + 1]});
      EXPECT_LE(std::hypot(p.x - a.features1.keypoints[2 * j], p.y - a.features1.keypoints[2 * j + 1]), 3.0);
    }
  }
  EXPECT_GT(gt_matches, 12u * 20u);  // the broad changes still leave matchable pairs
  EXPECT_GT(max_rotation, 25.0);     // beyond the narrow sampler's range in 12 draws
  TrainingPairOptions bad = options;
  bad.photometric.jpeg_min_quality = 0;
  EXPECT_THROW(bad.Check(), Error);
}

// Keypoint budgets train on the strongest keypoints of each cached pair;
// budgets beyond the cache's keypoints are rejected.
TEST(Trainer, KeypointBudgetsAndTheBroadSamplerTrain) {
  const fs::path photos = RenderedPhotoFolder("trainer_budgets", 4);
  TrainerOptions o = TinyOptions(photos, photos.parent_path() / "run");
  o.steps = 4;
  o.sampler = "broad";
  o.keypoint_budgets = {32, 64, 128};
  const TrainResult r = RunTraining(o);
  ASSERT_EQ(r.rows.size(), 4u);
  for (const TrainLogRow& row : r.rows) EXPECT_TRUE(std::isfinite(row.loss));
  TrainerOptions bad = o;
  bad.keypoint_budgets = {256};
  EXPECT_THROW(bad.Check(), Error);
  bad.keypoint_budgets = {};
  bad.sampler = "wide";
  EXPECT_THROW(bad.Check(), Error);
}

// A new run with the baseline initialisation starts as optimal transport on
// descriptor similarities: its first validation equals that of weights set
// by hand to the same baseline, and it is far above a random start.
TEST(Trainer, BaselineInitialisationStartsAboveRandom) {
  const fs::path photos = RenderedPhotoFolder("trainer_baseline", 4);
  TrainerOptions base = TinyOptions(photos, photos.parent_path() / "baseline");
  base.steps = 1;
  base.learning_rate = 1e-9;  // one negligible step: the validation sees the initial model
  base.init = "baseline";
  TrainerOptions random = base;
  random.out_dir = (photos.parent_path() / "random").string();
  random.init = "random";
  const TrainResult b = RunTraining(base);
  const TrainResult r = RunTraining(random);
  ASSERT_EQ(b.rows.size(), 1u);
  EXPECT_GT(b.rows[0].val_f1, 0.5);
  EXPECT_GT(b.rows[0].val_f1, r.rows[0].val_f1 + 0.2)
      << "baseline " << b.rows[0].val_f1 << " random " << r.rows[0].val_f1;
  EXPECT_LT(b.rows[0].loss, r.rows[0].loss);
}

}  // namespace
}  // namespace sceneglue
