# Manifest of models/experiments/saga-ceiling4.pt: an EXPERIMENT, not a default model. SAGA trained
# with one change to the paper's objective, a virtual ceiling at 4 m counted in the safety term
# (cost.ceiling_m=4), and 6 epochs instead of 10 (it had to fit the session). Everything else is
# the default pipeline on the same dataset as models/saga.pt. It is not what `saga demo` or the
# default benchmark fly; it is here because it shows which way the objective should move.
model: models/experiments/saga-ceiling4.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga --data data/train --out runs/saga-ceiling4 --epochs 6 --set cost.ceiling_m=4
  copy: cp runs/saga-ceiling4/model.pt models/experiments/saga-ceiling4.pt
  note: >-
    Run on this project's development machine (2 cores) with configs/default.yaml plus the
    --set above; 24 min 57 s wall, with a diagnostic evaluation sharing the cores part of the time.
architecture_and_training:
  model:
    arch: saga
    backbone: compact
    input_height: 96
    input_width: 160
    hidden_dim: 256
    heads: 8
    modulation_hidden: 128
    yopo_feature_dim: 64
    yopo_hidden: 256
    max_depth_m: 20
    goal_scale_m: 10
    seed: 0
  lattice:
    rows: 3
    cols: 5
    yaw_span_deg: 90
    pitch_span_deg: 60
    refine_yaw_deg: 15
    refine_pitch_deg: 15
    radius_m: 5
  limits:
    max_speed_mps: 6
    max_accel_mps2: 6
  command: ./build/apps/saga/saga train --arch saga --data /tmp/ds100k --out runs/saga-ceiling4 --epochs 6 --set cost.ceiling_m=4
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 6
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 33750
  training_seconds: 1497.4977972950001
  threads: 2
  final_train_loss: 3.5659451675415039
  final_val:
    loss: 3.6680280380249024
    score: 0.2285156174659729
    smoothness: 304.54895686035155
    safety: 2.4307953224182128
    goal: 2.7245028871536254
    acceleration: 45.012058816528324
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-ceiling4,yopo-ceiling4 --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/ceiling4
  protocol: the default benchmark (the same 50 maps per speed as results/main)
  success_rate: {2: 0.18, 3: 0.30, 4: 0.18, 5: 0.26, 6: 0.20}
  compare: models/saga.pt (paper objective, 10 epochs) 0/0/2/8/10%, models/yopo.pt 32/28/28/30/32%, yopo-ceiling4 30/32/24/32/14%
  table: results/experiments/ceiling4/table.md
