#!/usr/bin/env bash
# The replay page in a real browser (Debian's headless Chromium, WebGL on its software
# rasteriser): a page from saga demo --replay loads without a console error, the time slider puts
# the vehicle where the trace has it at that time (read back from the page), and its screenshot
# matches the reference by a tolerance; saga eval --replay writes a gallery whose links all lead
# to pages, each of a flight that ended as its record says.
# Usage: replay_browser_test.sh SAGA IMAGE_DIFF REFERENCE_PNG WORK_DIR
# Exit 77 (skipped, said why) where no Chromium is installed or the build has no replay page.
# SAGA_UPDATE_REFERENCE=1 writes the screenshot as the new reference instead of comparing.
set -uo pipefail
saga=$1
image_diff=$2
reference=$3
work=$4
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/common.sh"  # fail, refused

chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  echo "SKIP: no Chromium here (scripts/install_deps.sh installs Debian's chromium)"
  exit 77
fi
browser() {  # browser ARGS... URL: one headless run, its own profile, WebGL through SwiftShader
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --no-first-run --hide-scrollbars --user-data-dir="$work/profile" --enable-logging=stderr --v=0 \
    --window-size=1000,640 "$@" 2>> "$work/browser.log"
}

# A flight with collisions avoided and candidates: Ego-planner (in every build) at 4 m/s, map 7.
if ! timeout 300 "$saga" demo --planner ego-planner --seed 7 --speed 4 --out "$work/demo" --replay "$work/replay.html" \
    > "$work/demo.out" 2> "$work/demo.err"; then
  if grep -q "no replay page" "$work/demo.err"; then
    echo "SKIP: $(cat "$work/demo.err")"
    exit 77
  fi
  fail "saga demo --replay failed: $(tail -c 600 "$work/demo.err")"
fi
page=$work/replay.html
bytes=$(stat -c %s "$page")
echo "replay page: $bytes bytes"
[ "$bytes" -lt 5000000 ] || fail "the replay page of a $(grep -o 'after [0-9.]* s' "$work/demo.out") flight is $bytes bytes (bound 5 MB)"

# state URL: the page's read-back (its #saga-state element) after loading URL.
state() {
  browser --dump-dom "$1" > "$work/dom.html" || fail "Chromium could not load $1 (see $work/browser.log)"
  python3 - "$work/dom.html" <<'PY'
import html, json, re, sys
m = re.search(r'<pre id="saga-state">(.*?)</pre>', open(sys.argv[1]).read(), re.S)
print(html.unescape(m.group(1)) if m else '{"ready": false, "errors": ["no #saga-state in the DOM"]}')
PY
}
# expected PAGE T: the trace's last point at or before T, decoded from the page's own data.
expected() {
  python3 - "$1" "$2" <<'PY'
import base64, json, re, struct, sys
text = open(sys.argv[1]).read()
data = json.loads(re.search(r'<script id="saga-replay-data" type="application/json">(.*?)</script>', text, re.S).group(1))
f32 = lambda s: struct.unpack('<%df' % (len(base64.b64decode(s)) // 4), base64.b64decode(s))
t, p = f32(data['path']['t']), f32(data['path']['p'])
i = max(k for k in range(len(t)) if t[k] <= float(sys.argv[2]) + 1e-6)
print(json.dumps({'index': i, 'position': p[3 * i:3 * i + 3], 'end': data['end_time_s'], 'plans': data['plans']['count']}))
PY
}
# check_state STATE EXPECTED: loaded, no error, the vehicle drawn where the trace has it.
check_state() {
  python3 - "$1" "$2" <<'PY' || fail "the page's state: $1 (expected $2)"
import json, sys
s, e = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert s.get('ready') is True, 'not loaded'
assert s['errors'] == [], 'errors: %s' % s['errors']
assert s['index'] == e['index'], 'slider at %s, expected %s' % (s['index'], e['index'])
d = max(abs(a - b) for a, b in zip(s['vehicle'], e['position']))
assert d < 1e-4, 'vehicle at %s, the trace at %s' % (s['vehicle'], e['position'])
assert e['index'] == 0 or s['source'] is not None, 'no plan shown'
PY
}

for t in 0 10 17.5; do
  want=$(expected "$page" "$t")
  got=$(state "file://$page#t=$t")
  check_state "$got" "$want"
  echo "t = $t s: $got"
done
if grep -E "Uncaught|CONSOLE.*(Error|error)" "$work/browser.log" | grep -v "dbus" > "$work/console_errors"; then
  fail "console errors: $(head -c 600 "$work/console_errors")"
fi

# The screenshot at t = 10 s against the reference.
browser --screenshot="$work/shot.png" "file://$page#t=10&follow=1" > /dev/null || fail "no screenshot (see $work/browser.log)"
if [ "${SAGA_UPDATE_REFERENCE:-0}" = 1 ]; then
  cp "$work/shot.png" "$reference"
  echo "reference written: $reference"
else
  "$image_diff" "$work/shot.png" "$reference" 3.0 0.02 "$work/diff.png" \
    || fail "the screenshot $work/shot.png differs from $reference beyond the tolerance (difference: $work/diff.png)"
fi

# saga eval --replay: the gallery and its pages.
timeout 600 "$saga" eval --planners ego-planner --speeds 4 --episodes 2 --seed 1000 --threads 2 --out "$work/eval" \
  --replay all > "$work/eval.out" 2> "$work/eval.err" || fail "saga eval --replay failed: $(tail -c 600 "$work/eval.err")"
index=$work/eval/replays/index.html
[ -f "$index" ] || fail "saga eval --replay wrote no $index"
! grep -q "differs" "$work/eval.err" "$index" || fail "a replayed flight differs from its record: $(grep differs "$work/eval.err")"
links=$(grep -o 'href="[^"]*"' "$index" | sort -u | sed 's/href="//; s/"$//')
[ "$(echo "$links" | wc -l)" -eq 2 ] || fail "the gallery links $(echo "$links" | wc -l) pages, expected 2: $links"
for l in $links; do
  [ -f "$work/eval/replays/$l" ] || fail "the gallery links $l, which is not there"
done
first=$(echo "$links" | head -1)
check_state "$(state "file://$work/eval/replays/$first#t=5")" "$(expected "$work/eval/replays/$first" 5)"
echo "PASS: replay page (t = 0, 10, 17.5 s), screenshot, gallery of $(echo "$links" | wc -l) replays"
