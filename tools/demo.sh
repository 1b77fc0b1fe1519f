#!/bin/sh
# The newcomer's run: builds MOTL, starts motld, and feeds it the simulated atrium over the
# sensors' own protocols on localhost: the VLP-16 and odometry over UDP, the Hokuyo UTM-30LX over
# SCIP 2.0 on a pseudo-terminal (build/demo-ttyACM0, as /dev/ttyACM0 on a robot), the Xtion PRO
# LIVE through the real libOpenNI2 and MOTL's OpenNI2 driver plugin (its frames on the socket
# build/demo-xtion.sock). motld learns in the paper's "all" mode (3D LiDAR with 2D LiDAR and
# RGB-D); its statistics lines show people being tracked by the three sensors and the classifier
# learning (state in build/demo-state). Ctrl-C stops both.
#   tools/demo.sh [SECONDS]      (default 300 s of simulated time, sent at real-time pace)
set -eu
cd "$(dirname "$0")/.."
duration="${1:-300}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target motld motl
ready="$(mktemp -u)"
mkdir -p build/demo-state
build/daemon/motld --config config/motld.yaml --set vlp16.bind_address=127.0.0.1 \
  --set vlp16.port=0 --set status.port=0 --set odometry.enabled=true --set odometry.port=0 --set status.log_interval_s=2 \
  --set detection.sensor_x_m=0.1 --set detection.sensor_z_m=0.85 \
  --set hokuyo.enabled=true --set hokuyo.address=serial:build/demo-ttyACM0 \
  --set hokuyo.mount_x_m=0.25 --set hokuyo.mount_z_m=0.3 \
  --set xtion.enabled=true --set "xtion.uri=motl-sim://xtion$(pwd)/build/demo-xtion.sock" --set labels.mode=all \
  --set state_dir=build/demo-state --ready-file "$ready" &
motld=$!
trap 'kill -TERM $motld 2>/dev/null; wait $motld 2>/dev/null' EXIT INT TERM
i=0
while [ ! -s "$ready" ]; do
  i=$((i + 1))
  [ $i -lt 100 ] || { echo "demo: motld did not start" >&2; exit 1; }
  kill -0 $motld 2>/dev/null || { echo "demo: motld exited" >&2; exit 1; }
  sleep 0.1
done
port=$(sed -n 's/^vlp16_port=//p' "$ready")
position_port=$(sed -n 's/^vlp16_position_port=//p' "$ready")
status_port=$(sed -n 's/^status_port=//p' "$ready")
odometry_port=$(sed -n 's/^odometry_port=//p' "$ready")
echo "demo: motld is up; live view at http://127.0.0.1:$status_port/ (status: /status)"
build/tools/motl sim --scene config/scenes/atrium.yaml --seed 1 --duration "$duration" \
  --live "127.0.0.1:$port" --position-port "$position_port" --odom-port "$odometry_port" \
  --hokuyo pty:build/demo-ttyACM0 --xtion-socket "$(pwd)/build/demo-xtion.sock"
echo "demo: simulation finished; stopping motld"
