# Manifest of models/experiments/yopo-ceiling4.pt: an EXPERIMENT, not a default model. YOPO trained
# exactly like models/experiments/saga-ceiling4.pt (virtual ceiling at 4 m in the safety term,
# 6 epochs), as its baseline.
model: models/experiments/yopo-ceiling4.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch yopo --data data/train --out runs/yopo-ceiling4 --epochs 6 --set cost.ceiling_m=4
  copy: cp runs/yopo-ceiling4/model.pt models/experiments/yopo-ceiling4.pt
  note: Run on this project's development machine (2 cores, otherwise idle); 20 min 5 s wall.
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
  command: ./build/apps/saga/saga train --arch yopo --data /tmp/ds100k --out runs/yopo-ceiling4 --epochs 6 --set cost.ceiling_m=4
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 6
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 33750
  training_seconds: 1205.3748017190001
  threads: 2
  final_train_loss: 4.0687359285354612
  final_val:
    loss: 4.1890767902374266
    score: 0.52075070598125461
    smoothness: 295.05820173339845
    safety: 2.6426055921554568
    goal: 2.9751275016784668
    acceleration: 43.200877484130864
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-ceiling4,yopo-ceiling4 --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/ceiling4
  success_rate: {2: 0.30, 3: 0.32, 4: 0.24, 5: 0.32, 6: 0.14}
  table: results/experiments/ceiling4/table.md
