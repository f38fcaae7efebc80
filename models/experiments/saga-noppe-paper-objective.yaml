# Manifest of models/experiments/saga-noppe-paper-objective.pt: an EXPERIMENT kept for comparison. It was
# models/saga-noppe.pt until the default objective gained the virtual ceiling (cost.ceiling_m = 4): the
# same pipeline, data and budget, trained on the paper's objective exactly (no ceiling). Its
# flights climb over the pillars out of the region or stall (see evaluation below and the README).
model: models/experiments/saga-noppe-paper-objective.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga-noppe --data data/train --out runs/saga-noppe --set cost.ceiling_m=0
  copy: cp runs/saga-noppe/model.pt models/experiments/saga-noppe-paper-objective.pt
  note: >-
    Run on this project's development machine (2 cores) with the then-default configs/default.yaml (cost.ceiling_m = 0, which --set now asks for);
    45 min 20 s wall, with light other work on the machine part of the time. Bit-for-bit
    reproducible with train.threads=1; with 2 threads the reduction order can differ.
architecture_and_training:
  model:
    arch: saga-noppe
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
  command: ./build/apps/saga/saga train --arch saga-noppe --data /tmp/ds100k --out runs/saga-noppe
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 10
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 56250
  training_seconds: 2720.3724243319998
  threads: 2
  final_train_loss: 2.9088870859146119
  final_val:
    loss: 2.9198067829132079
    score: 0.15139986093044283
    smoothness: 240.36776623535158
    safety: 1.9144477132797242
    goal: 2.4469512109756471
    acceleration: 38.405139947509767
dataset_map_seeds_note: >-
  The training maps are 60 x 60 m pillar and forest maps whose generator seeds (listed above) are
  derived by SplitMix64 from dataset seed 1; the benchmark flies pillar maps of seeds 1000-1049.
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-paper-objective,saga-noppe-paper-objective,yopo-paper-objective --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/paper_objective/main
  protocol: docs/benchmark.md pillars benchmark, SO3 controller, planning from the reference state at 30 Hz
  success_rate: {2: 0.02, 3: 0.02, 4: 0.02, 5: 0.06, 6: 0.06}
  table: results/experiments/paper_objective/main/table.md
