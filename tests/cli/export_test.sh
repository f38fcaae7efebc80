#!/usr/bin/env bash
# saga export and the ONNX planning path (docs/deployment.md): every shipped model exported,
# accepted by onnx's checker and reproduced by OpenCV's DNN module within 1e-4 on seeded and
# rendered inputs (saga export checks both and says so); saga plan --onnx against --model on
# rendered frames; the benchmark flying onnx:FILE against the LibTorch network on the same maps;
# bad input refused by name.
# Usage: export_test.sh SAGA MODELS_DIR WORK_DIR
set -uo pipefail
saga=$1
models=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/common.sh"  # fail, refused
py=""
for p in "${SAGA_PYTHON:-}" python3 /usr/bin/python3; do
  [ -n "$p" ] && "$p" -c 'import torch, yaml, onnx' > /dev/null 2>&1 && { py=$p; break; }
done
if [ -z "$py" ]; then
  echo "SKIP: no python3 with torch, yaml and onnx (scripts/install_deps.sh installs python3-torch, python3-yaml, python3-onnx)"
  exit 77
fi

for m in saga saga-noppe yopo; do
  timeout 600 "$saga" export --model "$models/$m.pt" --onnx "$work/$m.onnx" > "$work/$m.out" 2> "$work/$m.err" \
    || fail "saga export $m: $(tail -c 800 "$work/$m.err")"
  grep -q "checked by OpenCV's DNN module" "$work/$m.out" || fail "saga export $m said: $(cat "$work/$m.out")"
  echo "$m: $(grep -o 'largest difference.*' "$work/$m.out")"
  "$py" -c 'import onnx, sys; m = onnx.load(sys.argv[1]); onnx.checker.check_model(m); \
meta = {p.key: p.value for p in m.metadata_props}; assert meta["saga_format"] == "saga-onnx", meta; \
assert [i.name for i in m.graph.input] == ["depth", "observation"]; assert [o.name for o in m.graph.output] == ["refinement", "score"]; \
assert m.graph.input[0].type.tensor_type.shape.dim[0].dim_param == "batch"' "$work/$m.onnx" || fail "$m.onnx: checker or layout"
done

# One planning step on rendered frames: the same choice and the scores within 1e-4.
"$saga" map --generator pillars --seed 7 --out "$work/map.yaml" > /dev/null || fail "saga map"
k=0
for pose in -30,0,1.5,0 -10,3,1.5,0.3 5,-2,2,-0.4; do
  k=$((k + 1))
  "$saga" render --map "$work/map.yaml" --pose "$pose" --out "$work/depth$k.png" > /dev/null || fail "saga render"
  for m in saga yopo; do
    args=(--depth "$work/depth$k.png" --state 2,0,0,0,0.5,0 --goal 20,-3,0)
    "$saga" plan --model "$models/$m.pt" "${args[@]}" > "$work/torch.json" || fail "saga plan --model $m"
    "$saga" plan --onnx "$work/$m.onnx" "${args[@]}" > "$work/onnx.json" || fail "saga plan --onnx $m"
    "$py" - "$work/torch.json" "$work/onnx.json" <<'PY' || fail "saga plan --onnx differs from --model ($m, $pose)"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["chosen"] == b["chosen"], (a["chosen"], b["chosen"])
d = max(abs(x["score"] - y["score"]) for x, y in zip(a["candidates"], b["candidates"]))
p = max(abs(u - v) for x, y in zip(a["candidates"], b["candidates"]) for u, v in zip(x["position"], y["position"]))
assert d < 1e-4 and p < 1e-3, (d, p)
PY
  done
done

# The benchmark: onnx:FILE flies the maps the LibTorch network flies, nearly flight for flight.
timeout 600 "$saga" eval --models-dir "$models" --planners "saga,onnx:$work/saga.onnx" --speeds 4 --episodes 10 --seed 1000 \
  --threads 2 --out "$work/eval" > "$work/eval.out" 2> "$work/eval.err" || fail "saga eval onnx: $(tail -c 600 "$work/eval.err")"
"$py" - "$work/eval/episodes.jsonl" <<'PY' || fail "the ONNX network flew otherwise than the LibTorch one"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
ok = {}
for r in rows:
    ok.setdefault(r["planner"].split(":")[0], []).append(r["outcome"] == "success")
t, o = sum(ok["saga"]), sum(ok["onnx"])
print(f"eval, 10 maps at 4 m/s: saga {t}/10, onnx:saga.onnx {o}/10")
assert abs(t - o) <= 1, (t, o)
PY

# Bad input, refused by name.
refused "does not exist" export --model "$work/none.pt" --onnx "$work/x.onnx"
mkdir -p "$work/adir.onnx"
refused "is a folder" export --model "$models/saga.pt" --onnx "$work/adir.onnx"
refused "--opset 9 is out of range" export --model "$models/saga.pt" --onnx "$work/x.onnx" --opset 9
for t in nan -1 0 inf; do
  refused "--tolerance must be a positive number" export --model "$models/saga.pt" --onnx "$work/x.onnx" --tolerance $t
done
[ ! -f "$work/x.onnx" ] || fail "a refused export wrote its file"
refused "saga export --model" plan --onnx "$work/none.onnx" --depth "$work/depth1.png" --goal 10,0,0
head -c 5000 "$work/saga.onnx" > "$work/cut.onnx"
refused "cut.onnx" plan --onnx "$work/cut.onnx" --depth "$work/depth1.png" --goal 10,0,0
refused "give --model FILE.pt or --onnx FILE.onnx" plan --depth "$work/depth1.png" --goal 10,0,0
refused "onnx:FILE needs the file" eval --planners onnx: --episodes 1 --out "$work/e"
refused "saga export --model" eval --planners "onnx:$work/none.onnx" --episodes 1 --out "$work/e"
echo "PASS: export of saga, saga-noppe and yopo; plan and eval through OpenCV's DNN module; refusals"
