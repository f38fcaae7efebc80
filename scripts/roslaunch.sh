#!/usr/bin/env bash
# roslaunch with saga's ROS package (built by scripts/build.sh under BUILD/ros/pkg) on the path:
#   scripts/roslaunch.sh sim.launch [ARG:=VALUE ...]       a simulated flight (starts roscore)
#   scripts/roslaunch.sh vehicle.launch depth:=... odom:=... the planner alone, for a vehicle
# BUILD defaults to build/. ros/README.md documents the topics, parameters and remappings.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
pkg="$build/ros/pkg"
[ -x "$pkg/saga_ros/bin/saga_node" ] || { echo "roslaunch.sh: $pkg/saga_ros/bin/saga_node not built (scripts/build.sh)" >&2; exit 1; }
[ $# -ge 1 ] || { echo "usage: scripts/roslaunch.sh sim.launch|vehicle.launch [ARG:=VALUE ...]" >&2; exit 2; }
export ROS_PACKAGE_PATH="$pkg:${ROS_PACKAGE_PATH:-/usr/share}"
export ROS_IP=${ROS_IP:-127.0.0.1}
export ROS_MASTER_URI=${ROS_MASTER_URI:-http://127.0.0.1:11311}
launch=$1
shift
exec roslaunch saga_ros "$launch" "$@"
