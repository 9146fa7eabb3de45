#!/usr/bin/env bash
# Installs the Debian packages the POSE engine builds against, only those missing.
# Idempotent and non-interactive; prints nothing when everything is present.
set -euo pipefail

# One list, grouped by what needs it. Keep in sync with cmake/Dependencies.cmake.
packages=(
  # toolchain
  build-essential cmake pkg-config ccache
  # engine
  libeigen3-dev libtbb-dev libembree-dev robin-map-dev zlib1g-dev libpng-dev
  # simulator: scene files, mesh import, images and the omnidirectional camera model
  libassimp-dev libopencv-dev libopencv-contrib-dev
  # semantic object models: dense clouds (PCL), oriented boxes (CGAL)
  libpcl-dev libcgal-dev
  # command line and configuration
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  # VLM sessions: the OpenAI-compatible client, and loopback test servers
  libcurl4-openssl-dev libcpp-httplib-dev
  # the planning service: gRPC and Protobuf (C++), stubs generated at build time
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  # the Python client (run with /usr/bin/python3) and the benchmark suite's figures
  python3-grpcio python3-protobuf python3-matplotlib
  # tests and benchmarks (OctoMap is a peer in tests and benchmarks only)
  libgtest-dev libgmock-dev libbenchmark-dev liboctomap-dev
  # the Slurm backend's tests: a private single-node cluster (controller, node daemon,
  # sbatch/squeue/scancel and its munge authentication), started and stopped by the tests
  slurmctld slurmd slurm-client munge
  # mission reports: three.js for the 3D view (copied beside report.html); headless Chromium
  # opens the reports in the tests
  libjs-three chromium
)

missing=()
for p in "${packages[@]}"; do
  # dpkg-query prints "install ok installed" only for a fully installed package.
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
# Node.js and npm run the reference MCAP reader in the tests (npm installs it into the build
# folder). Debian's `nodejs` + `npm`, unless a node with npm is already there (a NodeSource
# nodejs bundles npm and conflicts with Debian's npm package).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi
((${#missing[@]} == 0)) && exit 0

echo "pose: installing missing Debian packages: ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "pose: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
# A fresh machine has no package lists yet; update once, quietly.
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "pose: packages installed"
