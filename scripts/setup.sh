#!/usr/bin/env bash
# Installs the Debian packages gilnav needs to build, test and run its demo.
# Idempotent: packages already installed are left alone. When not run as root it prints
# the apt-get line instead of running it.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev          # linear algebra
  libyaml-cpp-dev        # configuration files
  libcli11-dev           # command line
  nlohmann-json3-dev     # summary.json / eval --json
  zlib1g-dev             # gzip-compressed RINEX and products
  libboost-math-dev      # chi-square quantiles for innovation gating
  libceres-dev           # Ceres Solver: the factor-graph backend (fgo_ss, fgo_ds)
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev       # Google Benchmark
  libpcl-dev             # Point Cloud Library: the outside reader of the simulator's PCD scans (tests)
  rtklib                 # rnx2rtkp: the reference the benchmarks compare against
  python3-matplotlib python3-numpy  # scripts/plot_errors.py (Debian's /usr/bin/python3)
  gpsd gpsd-clients      # tests: gpsd reads the NMEA tcp: output, gpspipe shows its fixes
  gpsbabel               # tests: reads our KML track
  python3-nmea2          # tests: an independent NMEA 0183 parser (checksums, fields)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: not root; run:"
  echo "  sudo apt-get update && sudo ${cmd[*]}"
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
"${cmd[@]}"
echo "setup: done"
