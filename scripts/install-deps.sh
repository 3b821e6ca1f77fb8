#!/usr/bin/env bash
# Installs what dobc needs on a Debian machine (as root, or with sudo): compiler, CMake and Ninja,
# Eigen, SUNDIALS (CVODE), matplotlib (figure rendering) and boost headers (odeint, benchmarks
# only). With DOBC_DEPS_EMBEDDED=1 (scripts/run-tests.sh sets it; the figures do not need it)
# also the Cortex-M4F cross toolchain and QEMU for the embedded check (ctest embedded_qemu_* and
# embedded_arm_headers, registered only when arm-none-eabi-g++ and qemu-system-arm are found:
# docs/embedded.md), and clang for the test header_only_lazy_kernels (its -ftime-trace lists the
# templates a header instantiates; registered only when clang++ is found). Does nothing when
# everything is already installed.
set -euo pipefail
pkgs=(g++ cmake make ninja-build libeigen3-dev libsundials-dev python3 python3-matplotlib libboost-dev)
if [ "${DOBC_DEPS_EMBEDDED:-0}" = 1 ]; then
  pkgs+=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
         clang)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all dependencies present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}"
