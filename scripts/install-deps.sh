#!/usr/bin/env bash
# Installs the Debian 12 packages swarmex needs to build, test and analyse.
# Idempotent: installs only what is missing, and touches apt only then.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libtbb-dev libspdlog-dev libfmt-dev catch2
  libhdf5-dev hdf5-tools libcli11-dev libtomlplusplus-dev librandom123-dev
  libspng-dev libxxhash-dev libbenchmark-dev
  python3-numpy python3-h5py python3-matplotlib python3-scipy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  sudo=sudo
else
  sudo=
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
