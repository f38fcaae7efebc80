#!/usr/bin/env bash
# A screenshot of RViz during a simulated flight (sim.launch rviz:=true) under Xvfb, as in the
# README: ros/screenshot.sh OUT.png [SECONDS_INTO_THE_FLIGHT]   (needs rviz, xvfb, x11-apps, imagemagick)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$1
after=${2:-24}
for t in rviz xvfb-run xwd; do command -v "$t" > /dev/null || { echo "screenshot.sh: $t not installed" >&2; exit 1; }; done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
cat > "$work/run.sh" <<INNER
#!/usr/bin/env bash
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOME=$work ROS_IP=127.0.0.1
"$root/scripts/roslaunch.sh" sim.launch -p $port rviz:=true speed:=2 > "$work/launch.log" 2>&1 &
sleep $after
xwd -root -silent > "$work/shot.xwd"
kill -INT %1
wait
INNER
chmod +x "$work/run.sh"
timeout $((after + 60)) xvfb-run -a -s "-screen 0 1400x900x24" "$work/run.sh"
convert "$work/shot.xwd" "$out.tmp.png" && mv "$out.tmp.png" "$out"
echo "screenshot.sh: wrote $out"
