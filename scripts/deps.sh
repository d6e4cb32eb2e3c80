#!/usr/bin/env bash
# Installs what the project needs on Debian 12, and nothing twice:
# Debian packages (apt-get, only the missing ones) and a Python venv in .venv
# (Debian's matplotlib/numpy plus PyPI's lcm and cantools, which Debian does not
# package), and the kernel of the test VM (scripts/vm-kernel.sh). Debian packages ROS 1
# (roscore, roscpp, the message types) for jaco-ros-bridge.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

PKGS=(
  build-essential cmake ninja-build pkg-config git
  libgtest-dev
  libeigen3-dev                    # host-side math, reference models
  libode-dev                       # simulation (double precision)
  liburdfdom-dev                   # robot description for the simulator
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java default-jdk-headless  # telemetry, lcm-spy
  libglib2.0-dev                   # lcm.pc requires glib-2.0.pc (pkg-config lcm)
  libosmesa6-dev libglu1-mesa-dev libpng-dev   # headless rendering
  libinih-dev                      # configuration files
  nlohmann-json3-dev               # JSON lines of the jaco-model tool
  libspnav-dev                     # jaco-pendant --spacemouse (spacenavd client)
  clang-14 libclang-rt-14-dev llvm-14          # libFuzzer, sanitizers
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi qemu-system-arm  # Cortex-M proof
  python3 python3-venv python3-matplotlib python3-numpy   # plotting
  qemu-system-x86                  # the test VM with a CAN-capable kernel (tests/vm)
  busybox-static                   # the test VM's userland and its initramfs (cpio)
  can-utils                        # candump/cansend: the reference for the CAN log format
  ros-core libroscpp-dev libsensor-msgs-dev libdiagnostic-msgs-dev   # jaco-ros-bridge (ROS 1),
  python3-sensor-msgs python3-diagnostic-msgs                      # its roscore test (rospy)
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Python: Debian's matplotlib, PyPI's lcm (1.5.x reads logs of Debian's LCM 1.3)
# and cantools (the CAN profile's DBC file).
if [ ! -x "$here/.venv/bin/python" ] || ! "$here/.venv/bin/python" -c 'import lcm, matplotlib, cantools' 2>/dev/null; then
  # Debian's interpreter: its site-packages hold python3-matplotlib (a python3
  # earlier on PATH, e.g. pyenv, would not see them).
  py=/usr/bin/python3
  [ -x "$py" ] || py=python3
  rm -rf "$here/.venv"
  "$py" -m venv --system-site-packages "$here/.venv"
  "$here/.venv/bin/pip" install -q 'lcm==1.5.*' 'cantools==45.*'
fi

# The test VM's kernel (tests/vm): Debian's generic image, its CAN modules.
"$here/scripts/vm-kernel.sh"
