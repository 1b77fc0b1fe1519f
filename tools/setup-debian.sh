#!/bin/sh
# Installs exactly what MOTL needs to build and test on Debian 12, with apt-get. Idempotent:
# packages already present are left as they are.
set -eu
PACKAGES="build-essential cmake pkg-config ccache
  libeigen3-dev libboost-dev libpcap-dev libyaml-cpp-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libpcl-dev libsvm-dev libcairo2-dev libcli11-dev libopenni2-dev
  librosbag-storage-dev librcpputils-dev librcutils-dev libament-index-cpp-dev libroscpp-core-dev
  libnav-msgs-dev libboost-filesystem-dev python3-rosbag python3-roslz4 python3-genpy python3-nav-msgs python3-sensor-msgs
  python3-geometry-msgs
  dpkg-dev systemd python3-prometheus-client python3-jsonschema chromium fonts-dejavu-core
  clang libclang-rt-14-dev"
missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "setup-debian: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup-debian: installing$missing"
$SUDO apt-get update -qq
# shellcheck disable=SC2086
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
