#!/usr/bin/env bash
# Instruction profile of the flight software on the Cortex-M7 (double-precision FPU) target.
#
# 1. `sil fly` flies the default scenario (or the one the overrides make) with the bus trace
#    on, as `xtarget/run.sh` does, into the same place (so the two share their builds).
# 2. `xtarget` is built for `thumbv7em-none-eabihf` with `-C target-cpu=cortex-m7` and the
#    trace embedded.
# 3. QEMU's user-mode emulator replays the flight with `-d in_asm,exec,nochain`: it logs
#    every translation block once and every execution of one. The log goes through a named
#    pipe into `tools target-profile`, which counts the instructions per function, per part
#    of the flight software and per guidance call, and stops after `--calls N` guidance
#    calls (default 1, the first and cold one: about 6 minutes; 0 for the whole flight,
#    about an hour).
# The replay still checks every downlink byte while it runs; when the counter stops early,
# QEMU is stopped too. Instructions are not cycles (docs/xtarget.md, "Instruction profile").
#
# Usage: xtarget/profile.sh [--calls N] [--json] [--set KEY=VALUE ...]
# Needs: the Rust target (`rustup target add thumbv7em-none-eabihf`) and qemu-arm(-static).
set -euo pipefail
cd "$(dirname "$0")/.."

calls=1
json=()
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --calls) calls=${2:?--calls needs a number}; shift 2 ;;
    --json) json=(--json); shift ;;
    --set) sets+=(--set "${2:?--set needs KEY=VALUE}"); shift 2 ;;
    *) echo "xtarget/profile.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
case "$calls" in ''|*[!0-9]*) echo "xtarget/profile.sh: --calls needs a number, got $calls" >&2; exit 2 ;; esac

qemu=""
for c in qemu-arm-static qemu-arm; do
  if command -v "$c" >/dev/null 2>&1; then qemu=$c; break; fi
done
[ -n "$qemu" ] || { echo "xtarget/profile.sh: qemu-arm not found (Debian: apt-get install qemu-user-static)" >&2; exit 1; }

dir=target/xtarget
mkdir -p "$dir"
cargo build --release -q -p sil -p tools
target/release/sil fly --set sim.capture=true "${sets[@]}" --out "$dir/fly" >/dev/null
trace="$(pwd)/$dir/fly/trace.bin"
m7=target/xtarget-cortex-m7
RLV_TRACE="$trace" CARGO_TARGET_DIR=$m7 RUSTFLAGS="-C target-cpu=cortex-m7" \
  cargo build --release -q -p xtarget --target thumbv7em-none-eabihf
bin="$m7/thumbv7em-none-eabihf/release/xtarget"

fifo=$(mktemp -u "${TMPDIR:-/tmp}/rlv-qemu-log.XXXXXX")
mkfifo "$fifo"
trap 'rm -f "$fifo"; [ -n "${qpid:-}" ] && kill "$qpid" 2>/dev/null || true' EXIT
"$qemu" -s 268435456 -d in_asm,exec,nochain -D "$fifo" "$bin" >"$dir/profile-replay.out" 2>/dev/null &
qpid=$!
echo "profiling $bin under $qemu (trace: $trace), up to $calls guidance calls" >&2
target/release/tools target-profile --log "$fifo" --calls "$calls" "${json[@]}"
if [ "$calls" = 0 ]; then
  # The whole flight was read: the replay must have ended and matched every byte.
  wait "$qpid" || { echo "xtarget/profile.sh: the replay failed (exit status $?)" >&2; exit 1; }
  qpid=""
  echo "replay: $(cat "$dir/profile-replay.out")" >&2
fi
