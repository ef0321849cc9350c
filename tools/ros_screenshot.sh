#!/usr/bin/env bash
# An RViz screenshot of objslam_ros's map (docs/ROS.md): a synthetic office
# scene as a bag with its detections topic, played to the node, with RViz
# (apps/ros/rviz/objslam.rviz) in a virtual X display; the window is saved as
# a PNG.
#
#   bash tools/ros_screenshot.sh [BUILD] [OUT.png]     (defaults: build/native, docs/ros_rviz.png)
#
# RViz and Xvfb are installed here, not by tools/setup.sh: they are large and
# only this script needs them (CI does not run it). Everything it starts
# (Xvfb, a ROS master on 127.0.0.1 at a free port, the node, the player, RViz)
# is ended by process id on exit, also on an error.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${1:-$ROOT/build/native}
OUT=${2:-$ROOT/docs/ros_rviz.png}
NODE=$BUILD/ros/objslam_ros/objslam_ros
BAGDET=$BUILD/apps/ros/objslam_ros_bag_detections
OBJSLAM=$BUILD/apps/objslam
for f in "$NODE" "$BAGDET" "$OBJSLAM"; do
  [ -x "$f" ] || { echo "ros_screenshot: $f not built (cmake --build $BUILD --target objslam objslam_ros objslam_ros_bag_detections)"; exit 1; }
done

PKGS=(rviz xvfb x11-apps imagemagick libgl1-mesa-dri)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get -o DPkg::Lock::Timeout=900 install -y -q --no-install-recommends "${missing[@]}"
fi

WORK=$(mktemp -d /tmp/objslam_ros_shot.XXXXXX)
PIDS=()
cleanup() {
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do kill -TERM "${PIDS[i]}" 2> /dev/null || true; done
  sleep 1
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2> /dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

echo "ros_screenshot: the scene and its bag in $WORK"
"$OBJSLAM" synth --scene office --seed 1 --frames 150 --quiet --out "$WORK/ds" --bag "$WORK/ds.bag"
"$BAGDET" "$WORK/ds.bag" "$WORK/ds/detections.csv" "$WORK/det.bag" > /dev/null
rm "$WORK/ds.bag"

PORT=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_IP=127.0.0.1 ROS_HOME=$WORK/ros_home
unset ROS_HOSTNAME
DISP=:$((90 + PORT % 100))
Xvfb "$DISP" -screen 0 1280x800x24 -nolisten tcp > "$WORK/xvfb.log" 2>&1 &
PIDS+=($!)
rosmaster --core -p "$PORT" > "$WORK/master.log" 2>&1 &
PIDS+=($!)
sleep 2
"$NODE" _detections_topic:=/objslam/detections _odom_frame:=world _out_dir:="$WORK/node" > "$WORK/node.log" 2>&1 &
PIDS+=($!)
# Software OpenGL: a virtual display has no GPU.
DISPLAY=$DISP LIBGL_ALWAYS_SOFTWARE=1 rviz -d "$ROOT/apps/ros/rviz/objslam.rviz" > "$WORK/rviz.log" 2>&1 &
PIDS+=($!)
sleep 10
echo "ros_screenshot: playing the bag (5 s at 30 Hz)"
/usr/lib/rosbag/play --wait-for-subscribers -q "$WORK/det.bag" > "$WORK/play.log" 2>&1
sleep 4
# The RViz window (its size is the config's), by /usr/bin/convert: not a convert earlier on PATH.
DISPLAY=$DISP xwd -root -silent | /usr/bin/convert xwd:- -crop 1100x720+0+0 +repage "png:$OUT"
grep "objslam_ros:" "$WORK/node.log" | tail -1 || true
echo "ros_screenshot: wrote $OUT"
