#!/usr/bin/env bash
# `ftc simulate` against the hand-written RK4 loop as whole processes: the paper at 1 ms
# RK4 (`ftc simulate --preset paper --output-interval 1`, JSON to /dev/null) and
# `examples/bare_rk4.rs` (the same closed loop and tracking metrics, `benches/hand_written`),
# both pinned to one core, in pairs (the order alternating), RUNS pairs; prints the medians
# of the wall times, their ratio and the median of the pairs' ratios.
#
#   benches/process_ratio.sh [RUNS]        (default 21; CPU=1 the core, FTC=... BARE=... other binaries)
#
# Without FTC and BARE it first builds both (`cargo build --release -p ftc --bin ftc --example bare_rk4`).
set -euo pipefail
runs=${1:-21}
cpu=${CPU:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ -z ${FTC:-} && -z ${BARE:-} ]]; then
    (cd "$root" && cargo build --quiet --release -p ftc --bin ftc --example bare_rk4)
fi
ftc=${FTC:-$root/target/release/ftc}
bare=${BARE:-$root/target/release/examples/bare_rk4}
ftc_cmd=(taskset -c "$cpu" "$ftc" simulate --preset paper --output-interval 1)
bare_cmd=(taskset -c "$cpu" "$bare")

echo "ftc:  $("${ftc_cmd[@]}" 2>&1 >/dev/null)"
echo "bare: $("${bare_cmd[@]}" 2>&1 >/dev/null)"

# Wall time of one run in seconds (bash's clock: no process started to read it).
time_of() {
    local t0=$EPOCHREALTIME
    "$@" >/dev/null 2>&1
    local t1=$EPOCHREALTIME
    echo "$t1 - $t0" | awk '{ printf "%.6f\n", $1 - $3 }'
}

ftc_times=() bare_times=() ratios=()
for ((i = 0; i < runs; i++)); do
    if ((i % 2 == 0)); then
        f=$(time_of "${ftc_cmd[@]}"); b=$(time_of "${bare_cmd[@]}")
    else
        b=$(time_of "${bare_cmd[@]}"); f=$(time_of "${ftc_cmd[@]}")
    fi
    ftc_times+=("$f") bare_times+=("$b")
    ratios+=("$(awk -v f="$f" -v b="$b" 'BEGIN { printf "%.4f\n", f / b }')")
done

median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
mf=$(median "${ftc_times[@]}")
mb=$(median "${bare_times[@]}")
mr=$(median "${ratios[@]}")
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "pairs: $runs on core $cpu"
echo "ftc simulate median: ${mf} s (min $(printf '%s\n' "${ftc_times[@]}" | sort -g | head -1))"
echo "bare_rk4 median:     ${mb} s (min $(printf '%s\n' "${bare_times[@]}" | sort -g | head -1))"
awk -v f="$mf" -v b="$mb" -v r="$mr" 'BEGIN { printf "ratio of medians: %.3fx; median of paired ratios: %.3fx\n", f / b, r }'
