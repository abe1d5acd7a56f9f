#!/usr/bin/env bash
# run_on_one_machine.sh — the deployment on one machine, over loopback UDP: the emulated KRC
# (dac_krc_emulator), the marker stream of a phantom (dac_marker_sender) and the real-time
# controller (dac_lwr_deploy), as three processes. The emulator has no operator, so the phantom
# surface rises (--rise) into the resting tool: the constraint engages and the tool rides on the
# moving surface (1 cm at 0.45 Hz).
#
#   examples/lwr_deploy/run_on_one_machine.sh [OUT_DIR] [DURATION_S] [-- extra dac_lwr_deploy options]
#
# Defaults: OUT_DIR = out/lwr_deploy, DURATION_S = 15, FRI cycle $CYCLE_MS = 1 (ms; 2, 5 or 10
# on a host that stalls for milliseconds). Binaries from $DAC_BIN (default
# build/release/bin). Ports: FRI 127.0.0.1:$FRI_PORT (49938), markers $MARKER_PORT (49950).
# Extra emulator faults: EMULATOR_ARGS="--drop-rate 0.02" (see dac_krc_emulator --help); extra
# sender options: SENDER_ARGS="--drop-after 8". Leaves in OUT_DIR: lwr_deploy.{csv,safety.csv,
# summary.json,config.json,dot}, the plots and the diagram, and the three processes' output
# (krc_emulator.log, marker_sender.log, lwr_deploy.log). Exit status: dac_lwr_deploy's.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-out/lwr_deploy}"
duration="${2:-15}"
shift $(( $# >= 2 ? 2 : $# )) || true
[[ "${1:-}" == "--" ]] && shift
bin="${DAC_BIN:-$root/build/release/bin}"
fri_port="${FRI_PORT:-49938}"
marker_port="${MARKER_PORT:-49950}"
for exe in dac_krc_emulator dac_marker_sender dac_lwr_deploy; do
  [[ -x "$bin/$exe" ]] || { echo "run_on_one_machine.sh: $bin/$exe is missing (cmake --build build/release --target $exe)" >&2; exit 1; }
done
mkdir -p "$out"
# The marker stream is authenticated (secure by default): a fresh key shared by the sender and the
# controller, private to this user (dac_lwr_deploy and dac_marker_sender refuse a key others can
# read). Everything binds loopback only.
key="$out/marker.key"
(umask 077 && head -c 32 /dev/urandom > "$key")
chmod 600 "$key"

# The scenario of diagrams/lwr_phantom.cpp: tool at rest at (x0, 0, 0.457), the phantom's
# patch centred at (x0, 0, 0.39), its constraint surface about 5 cm below the tool.
x0=-0.5640705413095696
q0="0,0.5,0,-1.4,0,1.2,0"
tail_s=$(( ${duration%.*} + 3 ))

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT INT TERM

# 1. The controller first: it binds its ports and waits for the KRC (--startup-timeout). On a
#    desktop or a shared VM the emulator itself stalls for milliseconds now and then: an FRI
#    timeout of 200 cycles (TIMEOUT_CYCLES) instead of the real KRC's 3 keeps such a stall from
#    ending the run (the stalls still show in the FRI statistics).
"$bin/dac_lwr_deploy" --fri-bind 127.0.0.1 --fri-port "$fri_port" --krc-address 127.0.0.1 \
  --marker-bind 127.0.0.1 --marker-port "$marker_port" --marker-key "$key" \
  --marker-clock synchronised \
  --duration "$duration" --out "$out" --cycle-ms "${CYCLE_MS:-1}" --startup-timeout 10 --timeout-cycles "${TIMEOUT_CYCLES:-200}" "$@" > "$out/lwr_deploy.log" 2>&1 &
deploy=$!
pids+=("$deploy")
sleep 1
# 2. The markers: the patch rises 6 cm over 3 s from t = 1 s, and moves 1 cm at 0.45 Hz. Each
#    frame is stamped with its capture time on CLOCK_REALTIME (one machine: one clock) and sent
#    $MARKER_DELAY s later (default 0.05: a tracker's lag, which the controller compensates).
"$bin/dac_marker_sender" --key "$key" --remote "127.0.0.1:$marker_port" --bind 127.0.0.1:0 \
  --clock realtime --delay "${MARKER_DELAY:-0.05}" --rate 100 --duration "$tail_s" \
  --centre "$x0,0,0.39" --rise 0.06 --rise-start 1 --rise-time 3 ${SENDER_ARGS:-} \
  > "$out/marker_sender.log" 2>&1 &
pids+=("$!")
# 3. The KRC: the LWR with its rotor inertia estimate, as the simulated experiments model it.
"$bin/dac_krc_emulator" --remote "127.0.0.1:$fri_port" --bind 127.0.0.1:0 --cycle-ms "${CYCLE_MS:-1}" --duration "$tail_s" \
  --q0 "$q0" --armature-estimate ${EMULATOR_ARGS:-} > "$out/krc_emulator.log" 2>&1 &
pids+=("$!")

status=0
wait "$deploy" || status=$?
cleanup
wait 2>/dev/null || true
trap - EXIT
echo "dac_lwr_deploy exited with $status; outputs in $out:"
ls "$out"
grep -E "^(executor|fri|markers|log):|safety transitions|^  t=" "$out/lwr_deploy.log" || true
grep -E "^stats" "$out/krc_emulator.log" || true
exit "$status"
