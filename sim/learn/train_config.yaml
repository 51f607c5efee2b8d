# Training config of the learned grasp-quality model (sim/learn/train.py).
# The shipped model's run (docs/learned-model.md): ~790 views of 256x256 (~650 for
# training) and ~7000 labels, about 12 min on two threads (0.0115 s per 128^2 crop and
# 0.05 s per whole 256^2 view, forward+backward, one thread, L=K=16).
# Every key is optional (defaults in train.py); unknown keys are errors.
seed: 1
threads: 2                      # torch.set_num_threads

input:                          # the contract: C++ reads these from the sidecar
  scale: 0.05                   # metres per normalised unit
  clip: 4.0                     # |x| <= clip; unknown pixels = +clip

split:
  val_scene_modulo: 5           # scene % 5 == 4 -> validation scenes
  val_scene_remainder: 4
  heldout_objects: [mug, hex_block, user_YcbPear]   # targets never trained on (one per 10 objects)
  heldout_exclude_views: false  # true: scenes (units) aiming at one are kept out of training entirely
  unknown_scene_views: drop     # units with no labels and no -<scene> name: drop | train

model:
  init_final_bias: -2.0         # logit bias of the last conv at start (sigmoid 0.12)
  channels: [8, 16, 16, 16, 16] # output channels of the five hidden convs (the last: head features)

pretrain:                       # distil analytic.npy / 255
  epochs: 40
  batch_size: 8
  crop: 128                     # random 4-aligned crops (0 = whole views); no flips/rotations
  crops_per_view: 2
  lr: 0.002                     # Adam, cosine to lr_final
  lr_final: 0.0001
  weight_decay: 0.0
  zero_weight: 0.05             # weight of cells with analytic == 0 (C++ keeps them 0 anyway)
  grad_clip: 5.0
  augment: true                 # inputs with the augment: section's artefacts (targets clean)

augment:                        # sensor and re-projection artefacts (train.augment_depth)
  probability: 0.7              # share of the views augmented each epoch
  sigma_0: 0.0005               # noise sigma_0 + sigma_2 d^2 [m] (the simulator's noise model)
  sigma_2: 0.002
  edge_threshold: 0.01          # a depth jump [m] ...
  edge_dropout: 0.5             # ... drops its pixels with this probability
  shadow_radius: 3              # far side of a jump dropped over 0..3 px (occlusion shadows)
  random_dropout: 0.002         # any pixel

finetune:                       # BCE at labelled cells + distill_weight x distillation
  epochs: 10
  batch_size: 4
  crop: 0                       # whole views, as at inference
  lr: 0.0005
  lr_final: 0.00003
  weight_decay: 0.0
  distill_weight: 0.1
  zero_weight: 0.05
  class_balance: none           # none (output stays a success probability) | balanced
  max_pos_weight: 5.0           # bound of the positive weight with balanced
  grad_clip: 5.0
  freeze_layers: 0              # first N convs kept as distilled (0 = train all)
  select: last                  # weights kept: last epoch | best_val_auc (epoch with the best
                                # validation-scene ROC-AUC; held-out objects stay unseen)
  combine: replace              # replace: the network is the quality | residual: it learns a
                                # logit correction of the analytic quality (zero head at start)
  residual_l2: 0.1              # residual: weight of the mean squared correction (feasible bins)

validate:
  top_fractions: [0.1, 0.2]     # precision of the top 10% / 20% by score
  min_rows: 30                  # per-source breakdown needs this many rows
  min_per_class: 5              # ... and this many of each class
  bootstrap: 200                # resamples for the ROC-AUC 95% interval

export:
  stem: gads-fcq                # OUTDIR/gads-fcq.onnx, .yaml, .reference_{input,output}.npy
  opset: 11
  reference_size: 64            # reference input 1x1x64x64
  model: pretrain               # weights exported: finetune | pretrain (distilled only); pretrain:
                                # on 2026-12-23 fine-tuning overfit (validation AUC 0.67 vs 0.73)
  calibrate: true               # sidecar calibration: quantile map of the network's qualities
                                # onto the analytic model's (training views' feasible bins)
  combine: mean                 # sidecar network.combine: replace (the calibrated network is
                                # the quality) | mean ((1 - w) analytic + w calibrated network)
  mean_weight: 0.5              # w of combine: mean (0.5: validation-scene AUC 0.751 against
                                # 0.739 at 0.25 and 0.749 at 0.75; 2026-12-24)

quick:                          # --quick: a <= 30 s smoke run on a few views (ctest)
  pretrain:
    epochs: 10
    batch_size: 4
    crop: 32
    crops_per_view: 1
  finetune:
    epochs: 5
    batch_size: 2
  validate:
    min_rows: 4
    min_per_class: 1
    bootstrap: 20
