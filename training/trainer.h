// The SceneGlue trainer (torch-free interface; the work happens in matcher/).
//
// Self-supervised homography training on SIFT features: loss = NLL of the
// optimal-transport assignment over GT matches and dustbins + alpha * BCE of
// the visibility probabilities (label: has a GT match, or lies inside the overlap). AdamW
// with linear warm-up and cosine decay, gradient clipping, bf16 autocast with
// float32 master weights where the CPU supports it. Every random choice
// derives from (seed, step), so `resume` continues the exact same run.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sceneglue {

struct TrainerOptions {
  std::vector<std::string> image_dirs;  // folders of training photos (recursive)
  std::string out_dir;                  // checkpoints, log.csv, split.txt, model.safetensors

  // Model (official config keys). descriptor_dim = 128 (SIFT), 512 with multi_scale.
  int width = 0;  // model width C; 0: 128 (a 1x1 input projection maps descriptors to C when they differ)
  int layers = 4;
  int heads = 4;
  int sinkhorn_iterations = 20;
  double match_threshold = 0.2;  // config value the weights carry (and validation uses)
  // Ablation switches (model config keys of the same names).
  std::string attention = "parallel";     // parallel | serial
  std::string position_encoder = "wave";  // wave | mlp
  bool visibility_decoder = true;         // false also drops the visibility loss (alpha = 0)
  bool multi_scale = false;               // SIFT at 1x/2x/4x/8x the keypoint size, fused by the input projection

  // Data.
  std::string sampler = "broad";  // training-pair sampler preset: narrow | broad (training/training_pairs.h)
  // Share of cached pairs rendered from 3D scenes textured with the training
  // photos (training/rendered_training_pairs.h); the rest are homographies.
  double rendered_share = 0.0;
  int num_keypoints = 512;  // keypoints per image in the cache (the largest budget)
  // Per-step keypoint budgets: each step trains on the strongest `budget`
  // keypoints of every cached pair, the budget drawn from this list by
  // (seed, step); empty: always num_keypoints. Each must be <= num_keypoints.
  std::vector<int> keypoint_budgets;
  int cache_pairs = 2000;  // training pairs generated once and reused every epoch
  // Folder shared by runs for the generated caches, keyed by their signature
  // (images, counts, options, seed); empty: the run's own folder.
  std::string pair_cache_dir;
  // Labelled real pairs (`sceneglue train-pairs` files), concatenated, and the
  // share of the training pairs they make (repeated or cut to reach it; 1:
  // real pairs only). Their keypoint count must equal num_keypoints.
  std::vector<std::string> real_pairs;
  double real_share = 0.0;
  // > 0: the real training pairs' ignored keypoints count as unmatched with
  // this weight in the assignment loss (training_loss.h, kGtWeakUnmatched).
  double real_ignored_weight = 0.0;
  // Real pairs validated beside the generated validation pairs (never trained
  // on); predictions on ignored keypoints are not counted.
  std::vector<std::string> real_validation_pairs;
  double validation_fraction = 0.1;
  int validation_pairs = 100;
  uint64_t seed = 0;
  // Seed of the batch order and the per-step keypoint budgets only; -1: `seed`.
  // A new order over the same (shared, cached) pairs without regenerating them.
  int64_t order_seed = -1;

  // Optimisation.
  int steps = 10000;
  int batch_size = 8;
  double learning_rate = 1e-4;
  int warmup_steps = 500;
  double weight_decay = 0.01;
  double clip_norm = 1.0;
  double alpha = 8.0;  // weight of the visibility loss
  // What the visibility decoder learns (training/training_loss.h
  // VisibilityTargets): "match" (the keypoint has a GT match) or "overlap" (it
  // projects inside the other image unoccluded).
  std::string visibility_label = "match";
  // > 0: the visibility loss also on the decoder's estimate after the pruning
  // split (matcher/visibility_pruning.h), with this weight relative to alpha,
  // so the estimate that visibility-guided pruning decides on is trained.
  double intermediate_visibility_weight = 0.0;
  std::string precision = "auto";  // auto | fp32 | bf16 (autocast; fp32 master weights)
  int threads = 0;                 // 0: all cores

  int checkpoint_every = 500;
  int validate_every = 500;
  // > 0 (a multiple of checkpoint_every): also keep the weights every this
  // many steps as out_dir/snapshots/step_<N>.safetensors (the averaged ones
  // with ema_decay), for a learning curve measured after the run.
  int snapshot_every = 0;
  bool resume = false;
  std::string init_weights;  // start a new run from these weights (e.g. the shipped model)
  // How a new run without init_weights starts: "baseline" (the untrained
  // network equals optimal transport on descriptor similarities,
  // matcher/baseline_init.h) or "random" (PyTorch's default initialisation).
  std::string init = "baseline";
  double baseline_temperature = 0.02;
  double baseline_dustbin_similarity = 0.85;
  // Validation score whose best value keeps the weights in `out_dir/best.safetensors`
  // (float32, meta step and score; best.json beside it): none | val_f1 | real_f1 |
  // real_precision (the real ones need real_validation_pairs). Runs pass
  // through states they do not keep (docs/TRAINING.md, rounds 9-12).
  std::string keep_best = "none";
  // > 0: validation, --keep-best, the final model and OUT/checkpoint_ema.safetensors use an
  // exponential moving average of the weights with this decay per step
  // (training/parameter_average.h); the optimiser keeps training the raw weights.
  double ema_decay = 0;
  int stop_after_step = 0;  // > 0: checkpoint and stop once this step is done (train in chunks)
  bool quiet = false;       // no progress bar (tests)

  void Check() const;
};

struct TrainLogRow {
  int step = 0;
  double loss = 0, loss_feature = 0, loss_scene = 0, learning_rate = 0, pairs_per_second = 0;
  double resident_mb = -1;  // process resident memory after the step (flat in a healthy run)
  // Set on validation steps (else negative).
  double val_precision = -1, val_recall = -1, val_f1 = -1;
  double val_real_precision = -1, val_real_recall = -1, val_real_f1 = -1;  // when real validation pairs are given
};

struct TrainResult {
  int first_step = 0, last_step = 0;
  std::vector<TrainLogRow> rows;  // this call's steps
  double seconds_data = 0, seconds_train = 0;
  int cached_pairs_generated = 0;  // 0 when the cache was read back from disk
  bool interrupted = false;        // stopped by SIGINT / SIGTERM (a checkpoint was written)
  std::string weights_path;
};

// Trains (or resumes) until options.steps; writes `out_dir/model.safetensors`
// (float16 weights + config) at the end and checkpoints along the way.
TrainResult RunTraining(const TrainerOptions& options);

}  // namespace sceneglue
