# Manifest of models/experiments/yopo-paper-objective.pt: an EXPERIMENT kept for comparison. It was
# models/yopo.pt until the default objective gained the virtual ceiling (cost.ceiling_m = 4): the
# same pipeline, data and budget, trained on the paper's objective exactly (no ceiling). Its
# flights climb over the pillars out of the region or stall (see evaluation below and the README).
model: models/experiments/yopo-paper-objective.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch yopo --data data/train --out runs/yopo --set cost.ceiling_m=0
  copy: cp runs/yopo/model.pt models/experiments/yopo-paper-objective.pt
  note: >-
    Run on this project's development machine (2 cores, otherwise idle) with the default
    configs/default.yaml; 35 min 5 s wall. Bit-for-bit reproducible with train.threads=1.
architecture_and_training:
  model:
    arch: yopo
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
  command: ./build/apps/saga/saga train --arch yopo --data /tmp/ds100k --out runs/yopo
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 10
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 56250
  training_seconds: 2099.8741808710001
  threads: 2
  final_train_loss: 3.0250300168991089
  final_val:
    loss: 3.0530400875091552
    score: 0.27509828896522526
    smoothness: 220.62384057617189
    safety: 1.9781011352539064
    goal: 2.3019480575561526
    acceleration: 36.898061233520508
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-paper-objective,saga-noppe-paper-objective,yopo-paper-objective --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/paper_objective/main
  success_rate: {2: 0.32, 3: 0.28, 4: 0.28, 5: 0.30, 6: 0.32}
  table: results/experiments/paper_objective/main/table.md
