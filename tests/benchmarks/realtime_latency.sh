#!/usr/bin/env bash
# realtime_latency.sh — the RealtimeExecutor's wake-up latency against cyclictest in the same run:
# 1 kHz, the same SCHED_FIFO priority, mlockall, /dev/cpu_dma_latency held at 0 for both (as
# cyclictest does by itself). The two never run at once (on 2 cores they would disturb each
# other); they alternate in rounds of --round seconds, so both see the same background load, and
# each tool's rounds are summed into one histogram. Compare the ratio, never the absolute numbers
# (tests/README.md: a shared VM without a real-time kernel).
#
#   tests/benchmarks/realtime_latency.sh [--seconds N] [--round R] [--priority P] [--bin PATH]
#
# N seconds per tool in total (default 10), rounds of R seconds (default 2). Needs root (or
# CAP_SYS_NICE + CAP_IPC_LOCK) and rt-tests' cyclictest. The cyclictest command per round is
#   cyclictest -m -p P -i 1000 -l 1000·R -q -h 10000
# (cyclictest 2.x has no -n: clock_nanosleep is its only mode; -p because without it cyclictest
# runs SCHED_OTHER; -h 10000 because on this VM the p99 can exceed 1 ms). dac_realtime_latency
# writes the same 1 µs-bin histogram format, and one awk script reads both: p99 is the upper edge
# of the bin holding the 99th percentile (±1 µs), max the largest sample. Sample counts differ:
# cyclictest samples every interval; the executor skips the deadlines an overrun ran past (counted
# as skipped), so it samples fewer, late, intervals.
set -euo pipefail

seconds=10
round=2
priority=80
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="${here}/../../build/release/bin/dac_realtime_latency"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --round) round="$2"; shift 2 ;;
    --priority) priority="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    *) echo "usage: $0 [--seconds N] [--round R] [--priority P] [--bin PATH]" >&2; exit 2 ;;
  esac
done
[[ -x "$bin" ]] || { echo "$0: $bin not found: build the target dac_realtime_latency" >&2; exit 2; }
command -v cyclictest >/dev/null || { echo "$0: cyclictest not found (Debian: rt-tests)" >&2; exit 2; }
rounds=$(( (seconds + round - 1) / round ))
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

skipped=0
fifo=true
for ((r = 0; r < rounds; r++)); do
  dma_fd=""
  if [[ -w /dev/cpu_dma_latency ]]; then
    exec {dma_fd}>/dev/cpu_dma_latency
    printf '\0\0\0\0' >&"$dma_fd"
  fi
  "$bin" --duration "$round" --period-us 1000 --priority "$priority" --realtime best-effort \
    --json --histogram "$tmp/dac.$r.txt" > "$tmp/dac.$r.json"
  [[ -n "$dma_fd" ]] && exec {dma_fd}>&-
  skipped=$((skipped + $(sed -n 's/.*"skipped_deadlines": \([0-9]*\).*/\1/p' "$tmp/dac.$r.json")))
  grep -q '"sched_fifo": true' "$tmp/dac.$r.json" || fifo=false
  cyclictest -m -p "$priority" -i 1000 -l $((round * 1000)) -q -h 10000 > "$tmp/ct.$r.txt"
done

# Sums the histograms given; prints "p50 p99 max samples overflow".
summarize() {
  awk '
    /^# Max Latencies:/ { v = $4 + 0; if (v > max) max = v }
    /^# Histogram Overflows:/ { overflow += $4 + 0 }
    /^[0-9]+ [0-9]+$/ { b = $1 + 0; count[b] += $2 + 0; total += $2 + 0; if (b > top) top = b }
    END {
      total += overflow
      p50 = max; p99 = max; c = 0; got50 = 0; got99 = 0
      for (b = 0; b <= top; b++) {
        c += count[b]
        if (!got50 && c >= int(0.50 * total + 0.999999)) { p50 = b + 1; got50 = 1 }
        if (!got99 && c >= int(0.99 * total + 0.999999)) { p99 = b + 1; got99 = 1 }
      }
      if (p50 > max + 1) p50 = max + 1
      if (p99 > max + 1) p99 = max + 1
      printf "%d %d %d %d %d\n", p50, p99, max, total, overflow
    }' "$@"
}
read -r d50 d99 dmax dn dover < <(summarize "$tmp"/dac.*.txt)
read -r c50 c99 cmax cn cover < <(summarize "$tmp"/ct.*.txt)
ratio="$(awk -v a="$d99" -v b="$c99" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "inf" }')"
verdict="$(awk -v r="$ratio" 'BEGIN { print (r != "inf" && r <= 1.2) ? "met" : "NOT met" }')"

echo "wake-up latency at 1 kHz, SCHED_FIFO ${priority}: ${rounds} alternating rounds of ${round} s per tool"
echo "  (executor got SCHED_FIFO in every round: ${fifo})"
printf '  %-22s %7s %7s %8s %9s\n' "" "p50 µs" "p99 µs" "max µs" "samples"
printf '  %-22s %7s %7s %8s %9s   (skipped deadlines %s, >10 ms %s)\n' \
  "dac RealtimeExecutor" "$d50" "$d99" "$dmax" "$dn" "$skipped" "$dover"
printf '  %-22s %7s %7s %8s %9s   (>10 ms %s)\n' "cyclictest" "$c50" "$c99" "$cmax" "$cn" "$cover"
echo "  p99 ratio executor / cyclictest = ${ratio} (target <= 1.2: ${verdict})"
