#!/usr/bin/env bash
# campaign_mpi.sh — one campaign under `mpirun -n 2` (two ranks of one run at a time, rank 0
# computing too) against the same campaign on the local engine with 2 worker threads, in
# alternating rounds so both see the same background load. Prints each side's median wall time
# (the whole process: start-up, spec, runs, outputs) and the ratio mpi / local (target <= 1.05),
# and what a side costs with nothing to run (--resume of its finished campaign: the launch,
# MPI_Init and MPI_Finalize, the spec, the journal and the outputs), which gives the ratio of the
# runs alone.
#
#   tests/benchmarks/campaign_mpi.sh [--rounds N] [--points P] [--spec FILE] [--bin PATH]
#
# Default spec: 2P LWR phantom runs of 6 s (P = 32: 64; the approach, the engage and the push),
# P Latin-hypercube points × 2 seeds, written to a
# temporary folder. Needs OpenMPI's mpirun (Debian: openmpi-bin) and a dac_campaign built with MPI.
set -euo pipefail

rounds=3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="${here}/../../build/release/bin/dac_campaign"
spec=""
points=32
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --spec) spec="$2"; shift 2 ;;
    --points) points="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    *) echo "usage: $0 [--rounds N] [--points P] [--spec FILE] [--bin PATH]" >&2; exit 2 ;;
  esac
done
[[ -x "$bin" ]] || { echo "$0: $bin not found: build the target dac_campaign" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "$0: mpirun not found (Debian: openmpi-bin)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if [[ -z "$spec" ]]; then
  spec="$tmp/bench.yaml"
  cat > "$spec" <<EOF
name: bench
scenario: lwr_phantom
base: {run: {duration: 6.0}}
parameters:
  sensor.latency: {range: [0.0, 0.05]}
  sensor.noise_sigma: {range: [0.0, 0.001]}
  hand.max_force: {range: [10, 30]}
design: {type: latin_hypercube, points: ${points}}
seeds: 2
seed: 5
metrics: [min_clearance_m, first_engage_s, max_abs_torque_nm]
EOF
fi
# As root in a container: allowed; no core binding (rank 0's dispatcher and worker threads); the
# ob1 messaging layer (MPI_Init skips probing the high-speed network layers: 0.2 s less);
# TCP over loopback.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=(mpirun -n 2 --oversubscribe --bind-to none --mca pml ob1 --mca btl self,tcp --mca btl_tcp_if_include lo
     --mca oob_tcp_if_include lo)

seconds() {  # runs "$@" quietly, prints its wall time in seconds
  local start end
  start=$(date +%s.%N)
  "$@" > "$tmp/out.txt" 2>&1 || { cat "$tmp/out.txt" >&2; echo "$0: failed: $*" >&2; exit 1; }
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f\n", b - a }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

runs=$("$bin" "$spec" --dry-run | sed -n 's/.* = \([0-9]*\) runs.*/\1/p')
: > "$tmp/local.txt"
: > "$tmp/mpi.txt"
: > "$tmp/local_fixed.txt"
: > "$tmp/mpi_fixed.txt"
for ((r = 0; r < rounds; r++)); do
  seconds "$bin" "$spec" --no-plots --force --workers 2 --out "$tmp/local" >> "$tmp/local.txt"
  seconds "${mpi[@]}" "$bin" "$spec" --no-plots --force --out "$tmp/mpi" >> "$tmp/mpi.txt"
  seconds "$bin" "$spec" --no-plots --resume --workers 2 --out "$tmp/local" >> "$tmp/local_fixed.txt"
  seconds "${mpi[@]}" "$bin" "$spec" --no-plots --resume --out "$tmp/mpi" >> "$tmp/mpi_fixed.txt"
done
name=$(sed -n 's/^name: *//p' "$spec" | head -1)
same=yes  # the two tables, without the last column (wall_time_s)
cmp -s <(awk -F, -v OFS=, '{ NF--; print }' "$tmp/local/$name.csv") \
       <(awk -F, -v OFS=, '{ NF--; print }' "$tmp/mpi/$name.csv") || same=NO
local_s=$(median < "$tmp/local.txt")
mpi_s=$(median < "$tmp/mpi.txt")
ratio=$(awk -v a="$mpi_s" -v b="$local_s" 'BEGIN { printf "%.3f", a / b }')
verdict=$(awk -v r="$ratio" 'BEGIN { print (r <= 1.05) ? "met" : "NOT met" }')
echo "campaign of ${runs} runs ($(basename "$spec")), ${rounds} alternating rounds, median wall time:"
echo "  local engine, 2 workers: ${local_s} s   ($(tr '\n' ' ' < "$tmp/local.txt")s)"
echo "  mpirun -n 2:             ${mpi_s} s   ($(tr '\n' ' ' < "$tmp/mpi.txt")s)"
local_fixed=$(median < "$tmp/local_fixed.txt")
mpi_fixed=$(median < "$tmp/mpi_fixed.txt")
runs_ratio=$(awk -v a="$mpi_s" -v b="$local_s" -v c="$mpi_fixed" -v d="$local_fixed" \
             'BEGIN { printf "%.3f", (a - c) / (b - d) }')
echo "  nothing to run (--resume of the finished campaign): local ${local_fixed} s, mpirun ${mpi_fixed} s"
echo "  the runs alone (total minus nothing-to-run): ratio mpi / local = ${runs_ratio}"
echo "  same table row for row (without wall_time_s): ${same}"
echo "  ratio mpi / local = ${ratio} (target <= 1.05: ${verdict})"
