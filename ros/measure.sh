#!/usr/bin/env bash
# The ROS nodes' figures over a 60 s simulated flight (pillar map 7, 2 m/s, then hovering at the
# goal): saga_node's latency from a depth message's arrival to the command's publication
# (median, p95), pinned to one core, and the depth (30 Hz) and odometry (100 Hz) messages it
# received, late (more than 1.5 periods after the one before) or missing against what
# saga_sim_node published. Its own roscore on a free port of 127.0.0.1.
#   ros/measure.sh [BUILD_DIR] [SECONDS]      (BUILD_DIR default build, SECONDS 60)
# SIM_ARGS and NODE_ARGS add ROS parameters to saga_sim_node's and saga_node's command lines, e.g.
#   SIM_ARGS='_set:=sensors.profile=real' NODE_ARGS="_planner:=saga-stereo+check _config:=$PWD/configs/stereo.yaml" ros/measure.sh build 75
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
seconds=${2:-60}
bin="$build/ros/pkg/saga_ros/bin"
[ -x "$bin/saga_node" ] || { echo "measure.sh: $bin/saga_node not built" >&2; exit 1; }
work=$(mktemp -d)
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; sleep 2; rm -rf "$work"; }
trap cleanup EXIT
roscore -p "$port" > "$work/roscore.log" 2>&1 & pids+=($!)
for _ in $(seq 100); do rostopic list > /dev/null 2>&1 && break; sleep 0.1; done
pin_sim=() pin_node=()
if command -v taskset > /dev/null && [ "$(nproc)" -ge 2 ]; then pin_node=(taskset -c 0) pin_sim=(taskset -c 1); fi
"${pin_sim[@]}" "$bin/saga_sim_node" __ns:=/m __name:=sim _seed:=7 _max_speed:=2 ${SIM_ARGS:-} > "$work/sim.log" 2>&1 & sim=$!
pids+=($sim)
"${pin_node[@]}" "$bin/saga_node" __ns:=/m __name:=saga _max_speed:=2 ${NODE_ARGS:-} > "$work/node.log" 2>&1 & node=$!
pids+=($node)
sleep "$seconds"
outcome=$(rostopic echo -n 1 /m/sim_status 2>/dev/null | head -1 | sed 's/data: //')
kill -INT "$sim"; wait "$sim" 2>/dev/null || true
kill -INT "$node"; wait "$node" 2>/dev/null || true
echo "flight: $outcome (after ${seconds} s of topics; pinned: node ${pin_node[*]:-no} sim ${pin_sim[*]:-no})"
grep -o 'published .*' "$work/sim.log" | sed 's/^/saga_sim_node: /'
grep -o 'saga_node: figures.*' "$work/node.log" | tail -1
