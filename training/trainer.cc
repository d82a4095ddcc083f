#include "training/trainer.h"

#include <ATen/autocast_mode.h>
#include <torch/torch.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "eval/homography_ground_truth.h"
#include "features/image_list.h"
#include "matcher/baseline_init.h"
#include "matcher/optimal_transport.h"
#include "matcher/precision.h"
#include "matcher/sceneglue_weights.h"
#include "matcher/state_dict_io.h"
#include "training/pair_cache.h"
#include "training/parameter_average.h"
#include "training/training_loss.h"
#include "util/error.h"
#include "util/process_memory.h"
#include "util/progress.h"
#include "util/statistics.h"
#include "util/thread_count.h"

namespace sceneglue {
namespace fs = std::filesystem;
namespace {

constexpr double kGroupTokenInitStd = 0.02;
constexpr double kPi = 3.14159265358979323846;
std::atomic<bool> g_stop_requested{false};

extern "C" void RequestStop(int) { g_stop_requested = true; }

// Installs SIGINT/SIGTERM handlers for the scope; restores the old ones after.
class StopSignalScope {
 public:
  StopSignalScope() {
    g_stop_requested = false;
    old_int_ = std::signal(SIGINT, RequestStop);
    old_term_ = std::signal(SIGTERM, RequestStop);
  }
  ~StopSignalScope() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

double LearningRate(const TrainerOptions& o, int step) {
  if (step < o.warmup_steps) return o.learning_rate * (step + 1) / o.warmup_steps;
  const double progress = static_cast<double>(step - o.warmup_steps) / std::max(1, o.steps - o.warmup_steps);
  return o.learning_rate * 0.5 * (1.0 + std::cos(kPi * std::min(1.0, progress)));
}

// Indices of the batch at `step`: epochs over the cache, each in its own
// seeded order, so any step's batch is known without replaying earlier ones.
torch::Tensor BatchIndices(int64_t cache_size, int batch_size, int step, uint64_t seed) {
  std::vector<int64_t> indices;
  int64_t current_epoch = -1;
  std::vector<int64_t> order;
  for (int b = 0; b < batch_size; ++b) {
    const int64_t global = static_cast<int64_t>(step) * batch_size + b;
    const int64_t epoch = global / cache_size;
    if (epoch != current_epoch) {
      order.resize(cache_size);
      std::iota(order.begin(), order.end(), 0);
      std::mt19937_64 rng(seed * 1000003ull + epoch);
      std::shuffle(order.begin(), order.end(), rng);
      current_epoch = epoch;
    }
    indices.push_back(order[global % cache_size]);
  }
  return torch::tensor(indices, torch::kInt64);
}

uint64_t OrderSeed(const TrainerOptions& o) { return o.order_seed >= 0 ? static_cast<uint64_t>(o.order_seed) : o.seed; }

// The keypoint budget of a step, drawn from the list by (order seed, step).
int StepKeypointBudget(const TrainerOptions& o, int step) {
  if (o.keypoint_budgets.empty()) return o.num_keypoints;
  std::mt19937_64 rng(OrderSeed(o) * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(step) * 2654435761ull + 17);
  return o.keypoint_budgets[rng() % o.keypoint_budgets.size()];
}

// A batch of cached pairs restricted to the strongest `budget` keypoints per
// image (cached keypoints are sorted strongest first, so this is what an
// extraction with that budget gives). A GT match whose partner falls outside
// the budget becomes "ignored": it may have another partner within 5 px, so
// "unmatched" could be wrong.
struct Batch {
  MatchInput input;
  torch::Tensor gt0, gt1;        // [B x budget]
  VisibilityTargets visibility;  // the overlap label's targets (undefined for the match label)
};

torch::Tensor RestrictGroundTruth(const torch::Tensor& gt, int64_t budget) {
  const torch::Tensor kept = gt.slice(1, 0, budget);
  return torch::where(kept >= budget, torch::full({}, static_cast<int64_t>(kGtIgnored), kept.options()), kept);
}

Batch MakeBatch(const PairCache& c, const torch::Tensor& idx, int64_t budget, bool overlap_label) {
  const int64_t k = std::min<int64_t>(budget, c.keypoints0.size(1));
  Batch b;
  MatchInput& input = b.input;
  input.keypoints0 = c.keypoints0.index_select(0, idx).slice(1, 0, k);
  input.keypoints1 = c.keypoints1.index_select(0, idx).slice(1, 0, k);
  input.scores0 = c.scores0.index_select(0, idx).slice(1, 0, k);
  input.scores1 = c.scores1.index_select(0, idx).slice(1, 0, k);
  input.descriptors0 = c.descriptors0.index_select(0, idx).slice(2, 0, k);
  input.descriptors1 = c.descriptors1.index_select(0, idx).slice(2, 0, k);
  input.height0 = input.height1 = c.height;
  input.width0 = input.width1 = c.width;
  b.gt0 = RestrictGroundTruth(c.gt0.index_select(0, idx), k);
  b.gt1 = RestrictGroundTruth(c.gt1.index_select(0, idx), k);
  if (overlap_label) {
    b.visibility.in_view0 = c.in_view0.index_select(0, idx).slice(1, 0, k);
    b.visibility.in_view1 = c.in_view1.index_select(0, idx).slice(1, 0, k);
  }
  return b;
}

MatchInput BatchInput(const PairCache& c, const torch::Tensor& idx) {
  return MakeBatch(c, idx, c.keypoints0.size(1), /*overlap_label=*/false).input;
}

struct Validation {
  double precision = 0, recall = 0, f1 = 0;
};

// Mutual matches above the config threshold against the exact GT matches;
// `skip_ignored`: predictions on ignored keypoints (real labels) do not count.
Validation Validate(SceneGlueModel& model, const PairCache& val, int batch_size, bool bf16, bool skip_ignored) {
  model->eval();
  torch::NoGradGuard no_grad;
  int64_t predicted = 0, correct = 0, gt_total = 0;
  for (int64_t start = 0; start < val.Size(); start += batch_size) {
    const torch::Tensor idx = torch::arange(start, std::min<int64_t>(start + batch_size, val.Size()));
    at::autocast::set_cpu_enabled(bf16);
    const MatchOutput out = model->forward(BatchInput(val, idx));
    at::autocast::set_cpu_enabled(false);
    const torch::Tensor gt = val.gt0.index_select(0, idx);
    torch::Tensor valid = out.matches0 >= 0;
    if (skip_ignored) valid = valid & (gt != kGtIgnored);
    predicted += valid.sum().item<int64_t>();
    correct += (valid & (out.matches0 == gt)).sum().item<int64_t>();
    gt_total += (gt >= 0).sum().item<int64_t>();
  }
  model->train();
  Validation v;
  v.precision = predicted ? static_cast<double>(correct) / predicted : 0.0;
  v.recall = gt_total ? static_cast<double>(correct) / gt_total : 0.0;
  v.f1 = F1Score(v.precision, v.recall);
  return v;
}

std::vector<double> DescriptorScales(const TrainerOptions& o) {
  return o.multi_scale ? kMultiScaleDescriptorFactors : std::vector<double>{1.0};
}

// --width 0 means the SIFT descriptor's own width.
int ModelWidth(const TrainerOptions& o) { return o.width > 0 ? o.width : kSiftDescriptorDim; }

SceneGlueConfig ModelConfig(const TrainerOptions& o) {
  SceneGlueConfig config;
  config.descriptor_dim = kSiftDescriptorDim * static_cast<int>(DescriptorScales(o).size());
  config.embed_dim = {ModelWidth(o), ModelWidth(o)};
  config.depths = {o.layers};
  config.num_heads = {o.heads};
  config.sinkhorn_iterations = o.sinkhorn_iterations;
  config.match_threshold = o.match_threshold;
  config.attention = o.attention;
  config.position_encoder = o.position_encoder;
  config.visibility_decoder = o.visibility_decoder;
  config.Check();
  return config;
}

struct Paths {
  std::string checkpoint, optimizer, state, log, split, train_cache, val_cache, model, best, best_state, ema;
};

Paths MakePaths(const std::string& dir) {
  return {dir + "/checkpoint.safetensors",
          dir + "/checkpoint_optimizer.pt",
          dir + "/checkpoint.json",
          dir + "/log.csv",
          dir + "/split.txt",
          dir + "/train_pairs.safetensors",
          dir + "/val_pairs.safetensors",
          dir + "/model.safetensors",
          dir + "/best.safetensors",
          dir + "/best.json",
          dir + "/checkpoint_ema.safetensors"};
}

void SaveCheckpoint(const Paths& paths, SceneGlueModel& model, torch::optim::AdamW& optimizer, int next_step,
                    ParameterAverage* average) {
  SaveSceneGlueModel(model, paths.checkpoint, DType::kF32, {{"step", std::to_string(next_step)}});
  if (average != nullptr) {
    const SwappedParameters averaged(average, *model);
    SaveSceneGlueModel(model, paths.ema, DType::kF32, {{"step", std::to_string(next_step)}, {"ema", "1"}});
  }
  torch::save(optimizer, paths.optimizer + ".tmp");
  fs::rename(paths.optimizer + ".tmp", paths.optimizer);
  std::ofstream(paths.state + ".tmp") << nlohmann::json{{"next_step", next_step}}.dump() << "\n";
  fs::rename(paths.state + ".tmp", paths.state);
}

// The --keep-best score of a validation row (higher is better).
double KeepBestScore(const std::string& metric, const TrainLogRow& row) {
  if (metric == "val_f1") return row.val_f1;
  if (metric == "real_f1") return row.val_real_f1;
  return row.val_real_precision;  // real_precision
}

// The best score kept so far by an earlier process of this run (resume), or -inf.
double ReadKeptBestScore(const Paths& paths, const std::string& metric) {
  if (!fs::exists(paths.best_state)) return -std::numeric_limits<double>::infinity();
  std::ifstream in(paths.best_state);
  const nlohmann::json state = nlohmann::json::parse(in);
  SG_CHECK(state.at("metric").get<std::string>() == metric, paths.best_state, ": kept by --keep-best ",
           state.at("metric").get<std::string>(), ", this run asks for ", metric);
  return state.at("score").get<double>();
}

void SaveBest(const Paths& paths, SceneGlueModel& model, const std::string& metric, double score, int step) {
  SaveSceneGlueModel(model, paths.best, DType::kF32,
                     {{"step", std::to_string(step)}, {"keep_best", metric}, {"score", std::to_string(score)}});
  std::ofstream(paths.best_state + ".tmp")
      << nlohmann::json{{"metric", metric}, {"score", score}, {"step", step}}.dump() << "\n";
  fs::rename(paths.best_state + ".tmp", paths.best_state);
}

// The generated cache's file: the run's own, or one per signature in the shared folder.
std::string CachePath(const TrainerOptions& o, const std::string& run_path, const std::vector<std::string>& images,
                      int count, const TrainingPairOptions& pair_options, uint64_t seed) {
  if (o.pair_cache_dir.empty()) return run_path;
  fs::create_directories(o.pair_cache_dir);
  const size_t key = std::hash<std::string>{}(PairCacheSignature(images, count, pair_options, seed));
  std::ostringstream name;
  name << o.pair_cache_dir << "/pairs-" << std::hex << std::setw(16) << std::setfill('0') << key << ".safetensors";
  return name.str();
}

PairCache ReadRealPairs(const std::vector<std::string>& files, const TrainingPairOptions& pair_options) {
  std::vector<PairCache> caches;
  for (const std::string& file : files) {
    caches.push_back(ReadPairCacheFile(file, pair_options.width, pair_options.height));
    SG_CHECK(caches.back().keypoints0.size(1) == pair_options.num_keypoints, file, ": ",
             caches.back().keypoints0.size(1), " keypoints per image, the run uses --keypoints ",
             pair_options.num_keypoints);
  }
  std::vector<const PairCache*> parts;
  for (const PairCache& c : caches) parts.push_back(&c);
  return ConcatPairCaches(parts);
}

}  // namespace

void TrainerOptions::Check() const {
  SG_CHECK(!image_dirs.empty(), "train: give at least one --images folder");
  SG_CHECK(!out_dir.empty(), "train: --out is required");
  SG_CHECK(width >= 0, "train: --width must be >= 0 (0: the descriptor dimension), got ", width);
  SG_CHECK(layers >= 1 && heads >= 1 && ModelWidth(*this) % heads == 0,
           "train: need layers >= 1 and heads dividing the width ", ModelWidth(*this));
  SG_CHECK(num_keypoints > 0 && cache_pairs > 0 && validation_pairs > 0,
           "train: keypoints and pair counts must be > 0");
  SG_CHECK(steps >= 0 && batch_size > 0, "train: steps must be >= 0 (0: write the initial model) and batch size > 0");
  SG_CHECK(learning_rate > 0 && warmup_steps >= 1 && weight_decay >= 0 && clip_norm > 0 && alpha >= 0,
           "train: invalid optimisation settings");
  SG_CHECK(checkpoint_every > 0 && validate_every > 0, "train: checkpoint/validation intervals must be > 0");
  SG_CHECK(snapshot_every >= 0 && (snapshot_every == 0 || snapshot_every % checkpoint_every == 0),
           "train: --snapshot-every must be 0 or a multiple of --checkpoint-every (", checkpoint_every, "), got ",
           snapshot_every);
  for (int budget : keypoint_budgets) {
    SG_CHECK(budget > 0 && budget <= num_keypoints, "train: keypoint budget ", budget, " must lie in [1, --keypoints ",
             num_keypoints, "]");
  }
  SG_CHECK(order_seed >= -1, "train: --order-seed must be >= 0 (or -1: --seed), got ", order_seed);
  SG_CHECK(ema_decay >= 0 && ema_decay < 1, "train: --ema-decay must lie in [0, 1) (0: off), got ", ema_decay);
  SG_CHECK(keep_best == "none" || keep_best == "val_f1" || keep_best == "real_f1" || keep_best == "real_precision",
           "train: --keep-best must be none, val_f1, real_f1 or real_precision, got '", keep_best, "'");
  SG_CHECK(keep_best.rfind("real_", 0) != 0 || !real_validation_pairs.empty(), "train: --keep-best ", keep_best,
           " needs --real-val-pairs");
  SG_CHECK(init == "baseline" || init == "random", "train: --init must be baseline or random, got '", init, "'");
  BaselineInitOptions{baseline_temperature, baseline_dustbin_similarity}.Check();
  TrainingPairPreset(sampler);  // rejects unknown sampler names
  SG_CHECK(visibility_label == "match" || visibility_label == "overlap",
           "train: --visibility-label must be match or overlap, got '", visibility_label, "'");
  SG_CHECK(intermediate_visibility_weight >= 0, "train: --intermediate-visibility-weight must be >= 0, got ",
           intermediate_visibility_weight);
  SG_CHECK(intermediate_visibility_weight == 0 || visibility_decoder,
           "train: --intermediate-visibility-weight needs the visibility decoder");
  SG_CHECK(rendered_share >= 0 && rendered_share <= 1, "train: --rendered-share must lie in [0, 1], got ",
           rendered_share);
  SG_CHECK(real_share >= 0 && real_share <= 1, "train: --real-share must lie in [0, 1], got ", real_share);
  SG_CHECK(real_ignored_weight >= 0 && real_ignored_weight <= 1,
           "train: --real-ignored-weight must lie in [0, 1], got ", real_ignored_weight);
  SG_CHECK(real_share == 0 || !real_pairs.empty(), "train: --real-share ", real_share, " needs --real-pairs files");
  SG_CHECK(real_pairs.empty() || real_share > 0, "train: --real-pairs given but --real-share is 0");
  for (const auto* files : {&real_pairs, &real_validation_pairs}) {
    for (const std::string& file : *files) SG_CHECK(fs::exists(file), "train: real pairs file not found: ", file);
  }
  ParsePrecision(precision);
  ModelConfig(*this);  // rejects unknown attention / position-encoder names and bad widths
}

TrainResult RunTraining(const TrainerOptions& o) {
  o.Check();
  fs::create_directories(o.out_dir);
  const Paths paths = MakePaths(o.out_dir);
  const int threads = ResolveThreadCount(o.threads).threads;
  torch::set_num_threads(threads);
  TrainResult result;

  std::vector<std::string> images;
  for (const std::string& dir : o.image_dirs) {
    for (const std::string& name : ListImages(dir)) images.push_back(dir + "/" + name);
  }
  const ImageSplit split = SplitImages(images, o.validation_fraction, o.seed);
  SG_CHECK(!split.train.empty() && !split.validation.empty(),
           "train: need images for both the train and validation split");
  WriteImageSplit(paths.split, split);

  if (o.steps == 0) {
    // Only the initial model (e.g. the descriptor baseline, to evaluate it).
    torch::manual_seed(o.seed);
    SceneGlueModel initial(ModelConfig(o));
    if (o.init == "baseline")
      InitializeAsDescriptorBaseline(*initial, {o.baseline_temperature, o.baseline_dustbin_similarity});
    initial->eval();
    SaveSceneGlueModel(initial, paths.model, DType::kF32, {{"steps", "0"}, {"init", o.init}});
    result.weights_path = paths.model;
    return result;
  }
  TrainingPairOptions pair_options = TrainingPairPreset(o.sampler);
  pair_options.num_keypoints = o.num_keypoints;
  pair_options.rendered_share = o.rendered_share;
  pair_options.descriptor_scales = DescriptorScales(o);
  ProgressReporter data_timer("data", 1, "caches");
  int generated = 0;
  const PairCache generated_train =
      o.real_share >= 1
          ? PairCache{}
          : BuildPairCache(split.train, o.cache_pairs, pair_options, o.seed, threads,
                           CachePath(o, paths.train_cache, split.train, o.cache_pairs, pair_options, o.seed),
                           &generated, o.quiet);
  result.cached_pairs_generated = generated;
  PairCache real_train = ReadRealPairs(o.real_pairs, pair_options);
  if (o.real_ignored_weight > 0 && real_train.Size() > 0) {
    const torch::Tensor weak = torch::full({}, kGtWeakUnmatched, real_train.gt0.options());
    real_train.gt0 = torch::where(real_train.gt0 == kGtIgnored, weak, real_train.gt0);
    real_train.gt1 = torch::where(real_train.gt1 == kGtIgnored, weak, real_train.gt1);
  }
  const PairCache train = MixPairCaches(generated_train, real_train, o.real_share);
  SG_CHECK(train.Size() > 0, "train: no training pairs");
  const PairCache val =
      BuildPairCache(split.validation, o.validation_pairs, pair_options, o.seed + 1, threads,
                     CachePath(o, paths.val_cache, split.validation, o.validation_pairs, pair_options, o.seed + 1),
                     &generated, o.quiet);
  const PairCache real_val = ReadRealPairs(o.real_validation_pairs, pair_options);
  result.cached_pairs_generated += generated;
  result.seconds_data = data_timer.ElapsedSeconds();

  torch::manual_seed(o.seed);
  SceneGlueModel model(ModelConfig(o));
  {
    torch::NoGradGuard no_grad;
    // Distinct scene tokens: equal ones would stay equal forever.
    for (auto& item : model->named_parameters()) {
      if (item.key() == "gnn.PF.group_token") item.value().normal_(0.0, kGroupTokenInitStd);
    }
  }
  if (o.init == "baseline" && o.init_weights.empty()) {
    InitializeAsDescriptorBaseline(*model, {o.baseline_temperature, o.baseline_dustbin_similarity});
  }
  torch::optim::AdamW optimizer(model->parameters(),
                                torch::optim::AdamWOptions(o.learning_rate).weight_decay(o.weight_decay));
  int step = 0;
  if (!o.init_weights.empty()) {
    const SafetensorsFile init = SafetensorsFile::Read(o.init_weights);
    const SceneGlueConfig init_config = ReadSceneGlueConfig(init);
    const SceneGlueConfig wanted = ModelConfig(o);
    SG_CHECK(init_config.SameArchitecture(wanted), o.init_weights, ": its architecture (", init_config.ToJson(),
             ") differs from the requested one (", wanted.ToJson(), ")");
    LoadStateDictStrict(*model, init);
  }
  std::unique_ptr<ParameterAverage> average;
  if (o.ema_decay > 0) {
    // A resumed run continues its average (saved beside each checkpoint); a new one starts it here.
    const bool resumed_average = o.resume && fs::exists(paths.state);
    if (resumed_average) {
      SG_CHECK(fs::exists(paths.ema), paths.ema, ": missing, but --ema-decay ", o.ema_decay,
               " resumes a run: was it started without --ema-decay?");
      LoadStateDictStrict(*model, SafetensorsFile::Read(paths.ema));
    }
    average = std::make_unique<ParameterAverage>(*model);
  }
  if (o.resume && fs::exists(paths.state)) {
    LoadStateDictStrict(*model, SafetensorsFile::Read(paths.checkpoint));
    torch::load(optimizer, paths.optimizer);
    std::ifstream state(paths.state);
    step = nlohmann::json::parse(state).at("next_step").get<int>();
  }
  result.first_step = step;
  model->train();
  model->SetIntermediateVisibility(o.intermediate_visibility_weight > 0);
  // Without the decoder the visibility outputs are constant: no loss on them.
  const double alpha = o.visibility_decoder ? o.alpha : 0.0;
  const bool bf16 = ResolvePrecision(ParsePrecision(o.precision)) == Precision::kBFloat16;
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);

  std::ofstream log(paths.log, step > 0 ? std::ios::app : std::ios::trunc);
  if (step == 0) {
    log << "step,loss,loss_feature,loss_scene,lr,pairs_per_s,val_precision,val_recall,val_f1,resident_mb,"
           "val_real_precision,val_real_recall,val_real_f1\n";
  }
  // A new run ignores a best.json left in --out by an earlier one; a resumed run keeps its best.
  const double best_score_init = o.keep_best != "none" && step > 0 ? ReadKeptBestScore(paths, o.keep_best)
                                                                   : -std::numeric_limits<double>::infinity();
  double best_score = best_score_init;
  StopSignalScope signals;
  std::unique_ptr<ProgressReporter> progress;
  if (!o.quiet) progress = std::make_unique<ProgressReporter>("train", o.steps - step, "steps");
  const auto train_start = std::chrono::steady_clock::now();
  for (; step < o.steps; ++step) {
    const auto step_start = std::chrono::steady_clock::now();
    for (auto& group : optimizer.param_groups()) group.options().set_lr(LearningRate(o, step));
    const torch::Tensor idx = BatchIndices(train.Size(), o.batch_size, step, OrderSeed(o));
    const Batch batch = MakeBatch(train, idx, StepKeypointBudget(o, step), o.visibility_label == "overlap");
    at::autocast::set_cpu_enabled(bf16);
    const MatchOutput out = model->forward(batch.input);
    at::autocast::set_cpu_enabled(false);
    at::autocast::clear_cache();
    const LossTerms loss = SceneGlueLoss(out.log_assignment, out.visibility0, out.visibility1, batch.gt0, batch.gt1,
                                         alpha, batch.visibility, o.real_ignored_weight);
    torch::Tensor total = loss.total;
    if (o.intermediate_visibility_weight > 0) {
      total = total + alpha * o.intermediate_visibility_weight *
                          VisibilityLoss(out.intermediate_visibility0, out.intermediate_visibility1, batch.gt0,
                                         batch.gt1, batch.visibility);
    }
    optimizer.zero_grad();
    total.backward();
    torch::nn::utils::clip_grad_norm_(model->parameters(), o.clip_norm);
    optimizer.step();
    if (average) average->Update(*model, o.ema_decay);

    TrainLogRow row;
    row.step = step;
    row.loss = total.item<double>();  // with the intermediate visibility term
    row.loss_feature = loss.feature.item<double>();
    row.loss_scene = loss.scene.item<double>();
    row.learning_rate = LearningRate(o, step);
    row.pairs_per_second =
        o.batch_size / std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
    row.resident_mb = static_cast<double>(ResidentMemoryBytes()) / (1 << 20);
    const bool last = step + 1 == o.steps;
    if ((step + 1) % o.validate_every == 0 || last) {
      const SwappedParameters averaged(average.get(), *model);  // validate and keep the average, if any
      const Validation v = Validate(model, val, o.batch_size, bf16, /*skip_ignored=*/false);
      row.val_precision = v.precision;
      row.val_recall = v.recall;
      row.val_f1 = v.f1;
      if (real_val.Size() > 0) {
        const Validation r = Validate(model, real_val, o.batch_size, bf16, /*skip_ignored=*/true);
        row.val_real_precision = r.precision;
        row.val_real_recall = r.recall;
        row.val_real_f1 = r.f1;
      }
      if (!o.quiet) {
        std::cerr << "\n[train] step " << step + 1 << ": loss " << row.loss << ", val precision " << v.precision
                  << ", recall " << v.recall << ", F1 " << v.f1;
        if (real_val.Size() > 0)
          std::cerr << "; real val precision " << row.val_real_precision << ", F1 " << row.val_real_f1;
        std::cerr << "\n";
      }
      if (o.keep_best != "none" && KeepBestScore(o.keep_best, row) > best_score) {
        best_score = KeepBestScore(o.keep_best, row);
        SaveBest(paths, model, o.keep_best, best_score, step + 1);
      }
    }
    log << row.step << "," << row.loss << "," << row.loss_feature << "," << row.loss_scene << "," << row.learning_rate
        << "," << row.pairs_per_second << "," << row.val_precision << "," << row.val_recall << "," << row.val_f1 << ","
        << row.resident_mb << "," << row.val_real_precision << "," << row.val_real_recall << "," << row.val_real_f1
        << "\n";
    log.flush();
    result.rows.push_back(row);
    if (progress) progress->Advance();
    const bool stop = g_stop_requested || (o.stop_after_step > 0 && step + 1 >= o.stop_after_step && !last);
    if ((step + 1) % o.checkpoint_every == 0 || last || stop) {
      SaveCheckpoint(paths, model, optimizer, step + 1, average.get());
      if (o.snapshot_every > 0 && (step + 1) % o.snapshot_every == 0) {
        const fs::path snapshots = fs::path(o.out_dir) / "snapshots";
        fs::create_directories(snapshots);
        const fs::path target = snapshots / ("step_" + std::to_string(step + 1) + ".safetensors");
        fs::copy_file(average ? paths.ema : paths.checkpoint, target.string() + ".tmp",
                      fs::copy_options::overwrite_existing);
        fs::rename(target.string() + ".tmp", target);
      }
    }
    if (stop) {
      result.interrupted = true;
      ++step;
      break;
    }
  }
  if (progress) progress->Finish();
  result.last_step = step;
  result.seconds_train = std::chrono::duration<double>(std::chrono::steady_clock::now() - train_start).count();
  if (!result.interrupted) {
    if (average) average->Swap(*model);  // the final model is the average
    model->eval();
    SaveSceneGlueModel(model, paths.model, DType::kF16, {{"steps", std::to_string(step)}});
    result.weights_path = paths.model;
  }
  return result;
}

}  // namespace sceneglue
