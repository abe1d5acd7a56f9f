#!/usr/bin/env bash
# Installs every Debian 12 package dac needs to build, test, benchmark and plot.
# Shared by the README's two commands and by .ci/run. Run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev              # linear algebra everywhere
  libsimbody-dev             # multibody dynamics (systems/multibody, behind an interface)
  liburdfdom-dev             # URDF parsing
  libtinyxml-dev             # urdfdom's XML parser: the perturbed URDF (multibody)
  libsundials-dev            # CVODE / ARKODE integrators (systems/analysis)
  libgtest-dev libgmock-dev  # tests
  librapidcheck-dev          # property tests
  libbenchmark-dev           # benchmarks (tests/benchmarks)
  libnanoflann-dev           # k-d tree reference for the metaball spatial index
  libassimp-dev              # mesh files (STL/OBJ/PLY) as point clouds
  libcli11-dev               # command lines of the examples
  nlohmann-json3-dev         # JSON configs and summaries
  libyaml-cpp-dev            # YAML configs
  liborocos-kdl-dev          # outside reference in the multibody benchmark
  python3-matplotlib python3-numpy  # plots from the CSV logs; numpy arrays in the Python module
  pybind11-dev python3-dev   # the Python module dac (diagrams/python)
  python3-pytest python3-hypothesis  # its tests (tests/diagrams/python), property tests from Python
  graphviz                   # diagram pictures from DOT
  clang libclang-rt-14-dev   # libFuzzer targets and sanitizer runtimes
  rt-tests                   # cyclictest, the real-time latency baseline
  libcpp-httplib-dev libjs-three  # the browser viewer's server and its three.js
  zlib1g-dev                 # the replay file's deflated payload
  libsodium-dev              # the marker stream's authentication code (crypto_auth) and the viewer token
  chromium                   # the viewer's tests in a headless browser
  openmpi-bin libopenmpi-dev # campaigns across MPI ranks (dac_campaign under mpirun; optional)
  strace                     # the install test: an installed program reads nothing of the source tree
  slurmctld slurmd slurm-client munge  # a one-node Slurm cluster started by a test: srun and sbatch of a campaign
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-deps: all ${#packages[@]} packages present"
