#!/usr/bin/env bash
# saga dataset / train / plan as a user runs them, including a kill -9 in the middle of training
# and --resume. Usage: learn_test.sh SAGA_EXECUTABLE WORK_DIR
set -euo pipefail
saga=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
small=(--set dataset.map_size_x_m=20 --set dataset.map_size_y_m=20 --set dataset.pose_margin_m=3)
source "$(dirname "$0")/common.sh"  # fail, refused

"$saga" dataset --maps 2 --samples-per-map 40 --seed 3 --out "$work/data" "${small[@]}" > "$work/ds.out" 2> "$work/ds.err"
grep -q "80 samples" "$work/ds.out" || fail "dataset summary: $(cat "$work/ds.out")"
"$saga" dataset --maps 2 --samples-per-map 40 --seed 3 --out "$work/data2" "${small[@]}" > /dev/null 2>&1
cmp -s "$work/data/samples/map_0001.bin" "$work/data2/samples/map_0001.bin" || fail "same seed gave different samples"
if "$saga" dataset --maps 2 --samples-per-map 40 --seed 4 --out "$work/data" "${small[@]}" 2> "$work/err" > /dev/null; then
  fail "a dataset folder of another seed was overwritten"
fi
grep -q "another configuration" "$work/err" || fail "unexpected message: $(cat "$work/err")"

train=(train --arch saga --data "$work/data" --batch 8 --set train.threads=1 --set train.checkpoint_every_steps=3)
"$saga" "${train[@]}" --epochs 2 --out "$work/run" > "$work/train.out" 2> "$work/train.err"
grep -q "model ->" "$work/train.out" || fail "train output: $(cat "$work/train.out")"
for f in model.pt log.csv checkpoint.pt manifest.yaml; do [ -f "$work/run/$f" ] || fail "train did not write $f"; done
head -1 "$work/run/log.csv" | grep -q "^epoch,step,split,samples,loss,traj,score,smoothness,safety,goal,acceleration" \
  || fail "log header: $(head -1 "$work/run/log.csv")"
"$saga" train --arch yopo --data "$work/data" --batch 8 --epochs 1 --out "$work/run_yopo" > /dev/null 2>&1 \
  || fail "yopo training failed"
# The offline measure of the score head on the validation split (8 of 80 samples), one row a model.
"$saga" score --model "$work/run/model.pt,$work/run_yopo/model.pt" --data "$work/data" > "$work/score.out" 2> "$work/err" \
  || fail "score: $(cat "$work/err")"
grep -q "| top-1 | top-3 | mean regret |" "$work/score.out" || fail "score header: $(cat "$work/score.out")"
[ "$(grep -c "/model.pt | 8 | [0-9.]*% | [0-9.]*% | " "$work/score.out")" = 2 ] || fail "score rows: $(cat "$work/score.out")"
grep -q "top1,top3,regret" "$work/run/log.csv" || fail "log.csv has no offline measure: $(head -1 "$work/run/log.csv")"
if "$saga" score --model "$work/none.pt" --data "$work/data" > /dev/null 2> "$work/err"; then fail "score of a missing model"; fi
grep -q "none.pt" "$work/err" || fail "unexpected message: $(cat "$work/err")"
"$saga" train --arch saga-noppe --data "$work/data" --batch 8 --epochs 1 --out "$work/run_noppe" > /dev/null 2>&1 \
  || fail "saga-noppe training failed"
# Fine-tuning: --init starts from a model file, the manifest says which; a YOPO file does not fit SAGA.
"$saga" "${train[@]}" --epochs 1 --out "$work/tuned" --init "$work/run/model.pt" > /dev/null 2> "$work/err" \
  || fail "train --init: $(cat "$work/err")"
grep -q "init_from: .*run/model.pt" "$work/tuned/manifest.yaml" || fail "the manifest does not name the --init model"
if "$saga" "${train[@]}" --epochs 1 --out "$work/tuned2" --init "$work/run_yopo/model.pt" > /dev/null 2> "$work/err"; then
  fail "a YOPO model accepted as --init for SAGA"
fi
grep -q "another architecture" "$work/err" || fail "unexpected message: $(cat "$work/err")"

# The map bank: saga dataset --bank makes it into bank.dir, saga train without --data trains from
# it and reports the held-out measures, saga score without --data measures on its validation maps.
bank=("${small[@]}" --set dataset.z_max_m=4 --set dataset.esdf_above_m=1 --set "bank.dir=$work/bank"
      --set bank.train_maps=4 --set bank.val_maps=2 --set bank.samples_per_map=12 --set bank.maps_per_epoch=4
      --set bank.maps_resident=2 --set bank.samples_per_epoch=48 --set bank.val_samples_per_map=5)
"$saga" dataset --bank --seed 2 "${bank[@]}" > "$work/bank.out" 2> "$work/err" || fail "dataset --bank: $(cat "$work/err")"
grep -q "map bank: 4 training maps in $work/bank/train-seed2, 2 validation maps in $work/bank/val-seed" "$work/bank.out" \
  || fail "dataset --bank summary: $(cat "$work/bank.out")"
"$saga" train --arch saga --batch 8 --epochs 1 --seed 2 --out "$work/run_bank" "${bank[@]}" --set train.threads=1 \
  > "$work/bank_train.out" 2> "$work/err" || fail "train from the bank: $(cat "$work/err")"
grep -q "held out: top-1 .*%, safe choice .*%, collision choice .*% of 10 samples" "$work/bank_train.out" \
  || fail "train from the bank output: $(cat "$work/bank_train.out")"
grep -q "dataset: map bank" "$work/run_bank/manifest.yaml" || fail "the manifest does not name the bank"
"$saga" score --model "$work/run_bank/model.pt" "${bank[@]}" > "$work/score_bank.out" 2> "$work/err" \
  || fail "score on the bank: $(cat "$work/err")"
grep -q "held out: the map bank's 2 validation maps" "$work/score_bank.out" || fail "score header: $(cat "$work/score_bank.out")"
grep -q "| safe choice | collision choice |" "$work/score_bank.out" || fail "score columns: $(cat "$work/score_bank.out")"
[ "$(grep -c "/model.pt | 10 | [0-9.]*% | [0-9.]*% | [0-9.]* | [0-9.]*% | [0-9.]*% |" "$work/score_bank.out")" = 1 ] \
  || fail "score row: $(cat "$work/score_bank.out")"
if "$saga" train --out "$work/run_bank2" "${bank[@]}" --max-samples 10 > /dev/null 2> "$work/err"; then
  fail "--max-samples accepted on the bank"
fi
grep -q "bank.samples_per_epoch" "$work/err" || fail "unexpected message: $(cat "$work/err")"
# Closed-loop states: a round of flights before the second epoch, its states and outcomes on disk,
# the manifest's objective naming it, and refused by name on a dataset.
"$saga" train --arch saga --batch 8 --epochs 2 --seed 2 --out "$work/run_loop" "${bank[@]}" --set train.threads=1 \
  --set closed_loop.share=0.5 --set closed_loop.maps=1 --set 'closed_loop.speeds=[3.0]' \
  --set train.keep_epoch_models=true > /dev/null 2> "$work/err" || fail "closed-loop training: $(cat "$work/err")"
[ -s "$work/run_loop/closed-loop/epoch-001.states" ] || fail "no closed-loop states of epoch 1"
[ -f "$work/run_loop/closed-loop/epoch-000.states" ] && fail "a round before the first epoch"
grep -q "^1,3,1,[0-9]*,[0-9]*,[0-9]*$" "$work/run_loop/closed-loop/rounds.csv" \
  || fail "rounds.csv: $(cat "$work/run_loop/closed-loop/rounds.csv")"
grep -q "closed_loop:" "$work/run_loop/manifest.yaml" || fail "the manifest does not name the closed loop"
[ -s "$work/run_loop/epoch-001.pt" ] && [ -s "$work/run_loop/epoch-002.pt" ] || fail "no epoch models"
"$saga" score --model "$work/run_loop/epoch-001.pt" "${bank[@]}" > /dev/null 2> "$work/err" \
  || fail "an epoch model does not load: $(cat "$work/err")"
# saga select: the kept epoch of the lowest held-out collision choice in log.csv (brute force: awk
# over the last val row of each epoch, ties to the lower loss, then the later epoch), written to
# selection.csv; by flights, identical models tie on successes and the held-out rule decides (its
# unit tests are Selection.*); refusals by name.
"$saga" select --run "$work/run_loop" > "$work/select.out" 2> "$work/err" || fail "select: $(cat "$work/err")"
want=$(awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} $c["split"]=="val"{v[$c["epoch"]+1]=$c["collision_choice"]" "$c["loss"]}
  END{best=0; for(e=1;e in v;e++){split(v[e],x," "); if(!best||x[1]<bc||(x[1]==bc&&x[2]<=bl)){best=e;bc=x[1];bl=x[2]}} printf "epoch-%03d.pt", best}' \
  "$work/run_loop/log.csv")
grep -q "chosen (the lowest held-out collision choice): $work/run_loop/$want" "$work/select.out" \
  || fail "select chose otherwise than the log's lowest collision choice ($want): $(cat "$work/select.out")"
[ "$(grep -c ',1$' "$work/run_loop/selection.csv")" = 1 ] && grep -q "^2,epoch-002.pt," "$work/run_loop/selection.csv" \
  || fail "selection.csv: $(cat "$work/run_loop/selection.csv")"
mkdir -p "$work/same"
printf 'epoch,step,split,samples,loss,collision_choice\n0,6,val,10,2.5,0.3\n1,12,val,10,2.4,0.1\n1,12,val,10,2.6,0.2\n2,18,val,10,2.3,0.2\n' \
  > "$work/same/log.csv"
for e in 001 002 003; do cp "$work/run_loop/epoch-001.pt" "$work/same/epoch-$e.pt"; done
"$saga" select --run "$work/same" --by flights --episodes 1 --speeds 3 > "$work/select.out" 2> "$work/err" \
  || fail "select --by flights: $(cat "$work/err")"
grep -q "chosen (the most successes on the selection's maps): $work/same/epoch-003.pt" "$work/select.out" \
  || fail "identical models: epochs 2 and 3 tie on the last rows' collision choice, the lower loss (epoch 3) wins: $(cat "$work/select.out")"
[ "$(grep -c '^[123],epoch-00[123].pt,[0-9.]*,[0-9.]*,1,' "$work/same/selection.csv")" = 3 ] \
  || fail "selection.csv after flights: $(cat "$work/same/selection.csv")"
[ -f "$work/same/select.partial.jsonl" ] && fail "the flights' journal left behind"
if "$saga" select --run "$work/same" --by flights --seed 990 > /dev/null 2> "$work/err"; then fail "select flew the benchmark's maps"; fi
grep -q "the test maps never choose a model" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" select --run "$work/same" --episodes 3 > /dev/null 2> "$work/err"; then fail "--episodes accepted with --by heldout"; fi
grep -q -- "--episodes is for --by flights" "$work/err" || fail "unexpected message: $(cat "$work/err")"
printf 'epoch,step,split,samples,loss,collision_choice\n0,6,val,10,2.5,oops\n' > "$work/same/log.csv"
if "$saga" select --run "$work/same" > /dev/null 2> "$work/err"; then fail "a log with a non-number accepted"; fi
grep -q "log.csv' line 2's collision_choice is 'oops'" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" select --run "$work/run" > /dev/null 2> "$work/err"; then fail "select on a run without epoch models"; fi
grep -q "keep_epoch_models=true" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" "${train[@]}" --epochs 1 --out "$work/run_loop_data" --set closed_loop.share=0.5 > /dev/null 2> "$work/err"; then
  fail "closed-loop training accepted on a dataset"
fi
grep -q "train without --data" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" "${train[@]}" --epochs 1 --out "$work/run_bad_obj" --set cost.score_objective=top1 > /dev/null 2> "$work/err"; then
  fail "an unknown score objective accepted"
fi
grep -q "cost.score_objective must be regression, collision_first or both" "$work/err" || fail "unexpected message: $(cat "$work/err")"

# kill -9 after the first checkpoint, resume, and compare with a run that was never interrupted.
"$saga" "${train[@]}" --epochs 12 --out "$work/full" > /dev/null 2>&1
"$saga" "${train[@]}" --epochs 12 --out "$work/killed" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$work/killed/checkpoint.pt" ] && break
  sleep 0.02
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$work/killed/model.pt" ] && echo "note: training finished before the kill; resume still checked"
"$saga" "${train[@]}" --epochs 12 --out "$work/killed" --resume > /dev/null 2> "$work/resume.err" \
  || fail "resume failed: $(cat "$work/resume.err")"
grep -A7 "final_val" "$work/full/manifest.yaml" > "$work/full.val"
grep -A7 "final_val" "$work/killed/manifest.yaml" > "$work/killed.val"
cmp -s "$work/full.val" "$work/killed.val" || fail "resumed run differs: $(cat "$work/full.val") vs $(cat "$work/killed.val")"
if "$saga" "${train[@]}" --epochs 12 --out "$work/killed" > /dev/null 2> "$work/err"; then fail "retrain over a run folder"; fi
grep -q -- "--resume" "$work/err" || fail "unexpected message: $(cat "$work/err")"

# A budget: --max-steps stops at a checkpoint with exit code 75 and the command to continue;
# that command, run until it exits 0, ends on the uninterrupted run's validation.
rc=0
"$saga" "${train[@]}" --epochs 12 --out "$work/budget" --max-steps 40 > "$work/budget.out" 2> "$work/err" || rc=$?
[ "$rc" -eq 75 ] || fail "--max-steps: exit code $rc, expected 75: $(cat "$work/err")"
grep -q "stopped at a checkpoint" "$work/budget.out" || fail "--max-steps output: $(cat "$work/budget.out")"
grep -q -- "--max-steps 40 --resume" "$work/budget.out" || fail "no command to continue: $(cat "$work/budget.out")"
[ -f "$work/budget/model.pt" ] && fail "a stopped run wrote its model file"
resume_until_done "${train[@]}" --epochs 12 --out "$work/budget" --max-steps 40 --resume
grep -A7 "final_val" "$work/budget/manifest.yaml" > "$work/budget.val"
cmp -s "$work/full.val" "$work/budget.val" || fail "budgeted run differs: $(cat "$work/full.val") vs $(cat "$work/budget.val")"

# One planning step on a rendered depth image.
"$saga" map --seed 7 --out "$work/map.yaml" > /dev/null
"$saga" render --map "$work/map.yaml" --pose -35,0,1.5,0 --out "$work/depth.png" > /dev/null
"$saga" plan --model "$work/run/model.pt" --depth "$work/depth.png" --state 2,0,0,0,0,0 --goal 20,0,0 --speed 3 \
  > "$work/plan.json" 2> "$work/plan.err" || fail "plan: $(cat "$work/plan.err")"
for key in '"chosen"' '"candidates"' '"coefficients_increasing_powers"' '"latency_ms"' '"score"'; do
  grep -q "$key" "$work/plan.json" || fail "plan JSON lacks $key"
done
[ "$(grep -c '"anchor"' "$work/plan.json")" -eq 15 ] || fail "plan JSON must list 15 candidates"
grep -q '"speed_mps": 3' "$work/plan.json" || fail "speed not applied"
grep -q '"chosen_source": "lattice"' "$work/plan.json" || fail "plain plan must choose a lattice candidate"
# As flown: the same network through the depth check and the arrival stop.
"$saga" plan --model "$work/run/model.pt" --depth "$work/depth.png" --state 2,0,0,0,0,0 --goal 20,0,0 --speed 3 \
  --as-flown > "$work/flown.json" 2> "$work/plan.err" || fail "plan --as-flown: $(cat "$work/plan.err")"
grep -q '"planner": "saga+check' "$work/flown.json" || fail "plan --as-flown did not fly the check: $(head -3 "$work/flown.json")"
grep -Eq '"chosen_source": "(lattice|escape|brake)"' "$work/flown.json" || fail "plan --as-flown names no choice"
[ "$(grep -c '"row"' "$work/flown.json")" -eq 15 ] || fail "plan --as-flown must list the 15 lattice candidates"
if grep -qi 'nan\|inf' "$work/flown.json"; then fail "plan --as-flown wrote a number JSON cannot hold"; fi
if "$saga" plan --model "$work/run/model.pt" --depth "$work/depth.png" --goal 20,0,0 --as-flown \
  --set check.clearance_m=-1 > /dev/null 2> "$work/err"; then
  fail "a negative check.clearance_m accepted"
fi
grep -q "check.clearance_m" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" plan --model "$work/none.pt" --depth "$work/depth.png" --goal 20,0,0 2> "$work/err" > /dev/null; then
  fail "missing model accepted"
fi
grep -q "saga train" "$work/err" || fail "missing-model message should name the command: $(cat "$work/err")"
if "$saga" plan --model "$work/run/model.pt" --depth "$work/depth.png" --goal 0,0,0 2> "$work/err" > /dev/null; then
  fail "goal at the vehicle accepted"
fi
grep -q "goal is at the vehicle" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" plan --model "$work/run/model.pt" --depth "$work/map.yaml" --goal 5,0,0 2> "$work/err" > /dev/null; then
  fail "a YAML file accepted as depth"
fi
# The benchmark over the tiny models, whole and in two shards merged.
mkdir -p "$work/models"
cp "$work/run/model.pt" "$work/models/saga.pt"
cp "$work/run_yopo/model.pt" "$work/models/yopo.pt"
ev=(eval --planners saga,yopo --speeds 2,4 --episodes 2 --seed 1000 --models-dir "$work/models" --set episode.ideal_tracking=true)
"$saga" "${ev[@]}" --out "$work/eval" > "$work/eval.out" 2> /dev/null || fail "eval failed"
for f in episodes.jsonl results.csv table.md success_rate.png trajectories_2.png trajectories_4.png command.txt config.yaml; do
  [ -f "$work/eval/$f" ] || fail "eval did not write $f"
done
[ "$(wc -l < "$work/eval/episodes.jsonl")" -eq 8 ] || fail "eval: expected 8 episode lines"
grep -q "| Velocity | Metric | saga | yopo |" "$work/eval/table.md" || fail "table header: $(head -1 "$work/eval/table.md")"
# The folder says how it was made: the command line and the configuration with every --set.
grep -q -- "--set episode.ideal_tracking=true" "$work/eval/command.txt" || fail "command.txt: $(cat "$work/eval/command.txt")"
grep -A40 "^episode:" "$work/eval/config.yaml" | grep -q "ideal_tracking: true" || fail "config.yaml lacks the --set override"
"$saga" "${ev[@]}" --shard 0/2 --out "$work/shard0" > /dev/null 2>&1 || fail "shard 0"
"$saga" "${ev[@]}" --shard 1/2 --out "$work/shard1" > /dev/null 2>&1 || fail "shard 1"
"$saga" eval merge --out "$work/merged" "$work/shard0" "$work/shard1" > /dev/null 2>&1 || fail "merge"
# Everything but the measured planning latency is deterministic.
cmp -s <(cut -d, -f1-10 "$work/eval/results.csv") <(cut -d, -f1-10 "$work/merged/results.csv") || fail "merged shards differ from the whole run"
if "$saga" eval merge --out "$work/merged2" "$work/shard0" "$work/shard0" > /dev/null 2> "$work/err"; then
  fail "merging a shard twice was accepted"
fi
# A shard of another benchmark (other maps) is refused by what differs.
"$saga" eval --planners saga,yopo --speeds 2,4 --episodes 2 --seed 2000 --models-dir "$work/models" \
  --set episode.ideal_tracking=true --shard 1/2 --out "$work/shard1_other" > /dev/null 2>&1 || fail "shard of seed 2000"
if "$saga" eval merge --out "$work/merged3" "$work/shard0" "$work/shard1_other" > /dev/null 2> "$work/err"; then
  fail "merging shards of two benchmarks was accepted"
fi
grep -q "seed=2000" "$work/err" || fail "merge refusal does not name the seed: $(cat "$work/err")"
# Planner sets flown apart on the same maps join: the same results as one run of both; a planner
# in two of the sets is refused.
one=(--speeds 2,4 --episodes 2 --seed 1000 --models-dir "$work/models" --set episode.ideal_tracking=true)
"$saga" eval --planners saga "${one[@]}" --out "$work/only_saga" > /dev/null 2>&1 || fail "eval saga alone"
"$saga" eval --planners yopo "${one[@]}" --out "$work/only_yopo" > /dev/null 2>&1 || fail "eval yopo alone"
"$saga" eval merge --out "$work/joined" "$work/only_saga" "$work/only_yopo" > /dev/null 2> "$work/err" \
  || fail "joining planner sets: $(cat "$work/err")"
cmp -s <(cut -d, -f1-10 "$work/eval/results.csv") <(cut -d, -f1-10 "$work/joined/results.csv") || fail "joined sets differ from the whole run"
if "$saga" eval merge --out "$work/joined2" "$work/only_saga" "$work/eval" > /dev/null 2> "$work/err"; then
  fail "a planner in two joined sets was accepted"
fi
grep -q "appears in two shards" "$work/err" || fail "join refusal: $(cat "$work/err")"
# The diagnostic planners: the expert and a model's candidates ranked on the true map.
"$saga" eval --planners expert,saga+oracle --speeds 4 --episodes 1 --seed 1000 --models-dir "$work/models" \
  --set episode.ideal_tracking=true --set episode.timeout_factor=0.2 --out "$work/diag" > /dev/null 2>&1 || fail "expert/oracle eval"
grep -q "| Velocity | Metric | expert | saga+oracle |" "$work/diag/table.md" || fail "diagnostic table: $(head -1 "$work/diag/table.md")"
if "$saga" eval --planners nothere --out "$work/x" --models-dir "$work/models" > /dev/null 2> "$work/err"; then
  fail "a missing model was accepted"
fi
grep -q "nothere.pt" "$work/err" || fail "missing-model message: $(cat "$work/err")"
echo "learn cli: all checks passed"
