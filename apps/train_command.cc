// `sceneglue train`: self-supervised homography training of SceneGlue on SIFT.
#include <iostream>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "training/trainer.h"
#include "training/training_pairs.h"
#include "util/progress.h"

namespace sceneglue {

void RegisterTrainCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train SceneGlue on random-homography pairs of a photo collection (SIFT)");
  auto o = std::make_shared<TrainerOptions>();
  cmd->add_option("--images", o->image_dirs, "Training photo folders (recursive; repeatable)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out_dir, "Output folder: checkpoints, log.csv, split.txt, model.safetensors")->required();
  cmd->add_option("--width", o->width, "Model width C (0: the descriptor dimension; else a 1x1 input projection)")
      ->capture_default_str();
  cmd->add_option("--layers", o->layers, "Attention blocks")->capture_default_str();
  cmd->add_option("--heads", o->heads, "Attention heads")->capture_default_str();
  cmd->add_option("--attention", o->attention, "parallel (SceneGlue) | serial (ablation: self, then cross)")
      ->check(CLI::IsMember({"parallel", "serial"}))
      ->capture_default_str();
  cmd->add_option("--position-encoder", o->position_encoder,
                  "wave (SceneGlue) | mlp (ablation: SuperGlue keypoint MLP)")
      ->check(CLI::IsMember({"wave", "mlp"}))
      ->capture_default_str();
  cmd->add_flag("--no-visibility{false}", o->visibility_decoder,
                "Ablation: no Visibility Transformer (and no visibility loss)");
  cmd->add_flag("--multi-scale", o->multi_scale,
                "Ablation: SIFT descriptors at 1x/2x/4x/8x the keypoint size, fused by a linear input layer");
  cmd->add_option("--sinkhorn-iterations", o->sinkhorn_iterations, "Sinkhorn iterations")->capture_default_str();
  AddMatchThresholdOption(cmd, o->match_threshold, "Match threshold stored in the weights (used by validation)")
      ->capture_default_str();
  cmd->add_option("--keypoints", o->num_keypoints, "Keypoints per image in the pair cache (the largest budget)")
      ->capture_default_str();
  cmd->add_option("--keypoint-budgets", o->keypoint_budgets,
                  "Per-step keypoint budgets, e.g. 256,512,1024 (default: always --keypoints)")
      ->delimiter(',');
  cmd->add_option("--rendered-share", o->rendered_share,
                  "Share of training pairs rendered from 3D scenes (occlusions, wide baselines); 0: planar only")
      ->capture_default_str();
  AddSamplerOption(cmd, o->sampler, "Training-pair sampler: narrow | broad | rotation | scale");
  cmd->add_option("--init", o->init,
                  "New runs: baseline (starts as optimal transport on descriptor similarities) | random")
      ->check(CLI::IsMember({"baseline", "random"}))
      ->capture_default_str();
  cmd->add_option("--baseline-temperature", o->baseline_temperature, "Baseline init: scores = similarity / T")
      ->capture_default_str();
  cmd->add_option("--baseline-dustbin", o->baseline_dustbin_similarity, "Baseline init: the dustbin's similarity")
      ->capture_default_str();
  cmd->add_option("--cache-pairs", o->cache_pairs, "Training pairs generated once and reused")->capture_default_str();
  cmd->add_option("--pair-cache-dir", o->pair_cache_dir,
                  "Folder where runs share generated pair caches (keyed by images, counts, options and seed); "
                  "default: the run's own folder");
  cmd->add_option("--real-pairs", o->real_pairs,
                  "Labelled real pairs from `sceneglue train-pairs` (repeatable or comma-separated)")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  cmd->add_option("--real-share", o->real_share,
                  "Share of the training pairs taken from --real-pairs (repeated or cut to reach it; 1: real only)")
      ->capture_default_str();
  cmd->add_option("--real-ignored-weight", o->real_ignored_weight,
                  "Real training pairs: keypoints the geometry leaves unlabelled count as unmatched with this weight "
                  "(0: left out of the loss)")
      ->capture_default_str();
  cmd->add_option("--real-val-pairs", o->real_validation_pairs,
                  "Labelled real pairs validated beside the generated ones (never trained on)")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  cmd->add_option("--val-fraction", o->validation_fraction, "Share of images held out")->capture_default_str();
  cmd->add_option("--val-pairs", o->validation_pairs, "Validation pairs")->capture_default_str();
  AddSeedOption(cmd, o->seed, "Seed of everything random");
  cmd->add_option("--order-seed", o->order_seed,
                  "Seed of the batch order and per-step budgets only (-1: --seed); a new order over the same "
                  "cached pairs")
      ->capture_default_str();
  cmd->add_option("--keep-best", o->keep_best,
                  "Keep the weights of the best validation step in --out/best.safetensors: none | val_f1 | real_f1 | "
                  "real_precision")
      ->check(CLI::IsMember({"none", "val_f1", "real_f1", "real_precision"}))
      ->capture_default_str();
  cmd->add_option("--ema-decay", o->ema_decay,
                  "Validate, keep (--keep-best) and write the final model as an exponential moving average of the "
                  "weights with this decay per step (0: off; e.g. 0.99 averages ~100 steps); also "
                  "--out/checkpoint_ema.safetensors")
      ->check(CLI::Range(0.0, 0.9999))
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "Optimisation steps (0: only write the initial model)")->capture_default_str();
  cmd->add_option("--batch-size", o->batch_size, "Pairs per step")->capture_default_str();
  cmd->add_option("--lr", o->learning_rate, "Peak learning rate (AdamW)")->capture_default_str();
  cmd->add_option("--warmup", o->warmup_steps, "Linear warm-up steps, then cosine decay")->capture_default_str();
  cmd->add_option("--weight-decay", o->weight_decay, "AdamW weight decay")->capture_default_str();
  cmd->add_option("--clip", o->clip_norm, "Gradient norm clip")->capture_default_str();
  cmd->add_option("--alpha", o->alpha, "Weight of the visibility loss")->capture_default_str();
  cmd->add_option("--visibility-label", o->visibility_label,
                  "What the visibility decoder learns: match (the keypoint has a GT match) | overlap (it projects "
                  "inside the other image, unoccluded)")
      ->check(CLI::IsMember({"match", "overlap"}))
      ->capture_default_str();
  cmd->add_option("--intermediate-visibility-weight", o->intermediate_visibility_weight,
                  "Also train the visibility estimate after the pruning split (what --prune-visibility decides "
                  "on), with this weight relative to --alpha; 0: off")
      ->capture_default_str();
  AddPrecisionOption(cmd, o->precision);
  AddThreadsOption(cmd, o->threads, "Threads (0: all cores)");
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "Steps between checkpoints")->capture_default_str();
  cmd->add_option("--val-every", o->validate_every, "Steps between validations")->capture_default_str();
  cmd->add_option("--snapshot-every", o->snapshot_every,
                  "Also keep the (averaged) weights every N steps in OUT/snapshots/step_N.safetensors (a multiple of "
                  "--checkpoint-every; 0: none)")
      ->capture_default_str();
  cmd->add_flag("--resume", o->resume, "Continue from the checkpoint in --out");
  cmd->add_option("--init-weights", o->init_weights,
                  "Start from these weights (fine-tuning / continuing a shipped model)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--stop-after", o->stop_after_step, "Checkpoint and stop after this step (train in chunks)");
  cmd->callback([o] {
    const TrainResult r = RunTraining(*o);
    std::cout << "steps " << r.first_step << ".." << r.last_step << " in " << FormatDuration(r.seconds_train)
              << " (data " << FormatDuration(r.seconds_data) << ", " << r.cached_pairs_generated
              << " pairs generated)\n";
    if (!r.rows.empty()) {
      const TrainLogRow& last = r.rows.back();
      std::cout << "last loss " << last.loss << " (feature " << last.loss_feature << ", scene " << last.loss_scene
                << ")";
      if (last.val_precision >= 0) {
        std::cout << "; validation precision " << last.val_precision << ", recall " << last.val_recall << ", F1 "
                  << last.val_f1;
      }
      if (last.val_real_f1 >= 0) {
        std::cout << "; real validation precision " << last.val_real_precision << ", recall " << last.val_real_recall
                  << ", F1 " << last.val_real_f1;
      }
      std::cout << "\n";
    }
    if (r.interrupted)
      std::cout << "stopped at step " << r.last_step << ": checkpoint written; continue with --resume\n";
    else
      std::cout << "weights: " << r.weights_path << "\n";
  });
}

}  // namespace sceneglue
