#!/usr/bin/env bash
# The UAV's saved outputs, to compare two builds of `ftc` byte for byte: `ftc simulate` in
# JSON, CSV and Arrow for every preset, both controllers, both modes, every solver, noise,
# stuck actuators, biases and sensor faults; a small campaign; the reduced benchmark's
# report.json; and the callgrind instruction count of the paper's run.
#
#   benches/uav_outputs.sh DIR [FTC]        (FTC: the binary, default target/release/ftc)
#   diff -r BEFORE AFTER                    (everything but DIR/callgrind.txt must agree; the
#                                            presets of other plants are new files)
#
# CALLGRIND=0 skips the instruction count (valgrind is slow: a minute or two).
set -euo pipefail
out=${1:?usage: benches/uav_outputs.sh DIR [FTC]}
root=$(cd "$(dirname "$0")/.." && pwd)
ftc=${2:-$root/target/release/ftc}
mkdir -p "$out"

# One run in the three formats: NAME then the options of `ftc simulate`.
run() {
    local name=$1
    shift
    "$ftc" simulate "$@" --format json -o "$out/$name.json" 2>"$out/$name.stderr"
    "$ftc" simulate "$@" --format csv -o "$out/$name.csv" 2>/dev/null
    "$ftc" simulate "$@" --format arrow -o "$out/$name.arrows" 2>/dev/null
}

for preset in $("$ftc" presets | awk '{print $1}'); do
    "$ftc" presets "$preset" >"$out/preset-$preset.json"
    run "$preset" --preset "$preset" --output-interval 0.1
    run "$preset-baseline" --preset "$preset" --controller baseline --output-interval 0.1
done
for solver in dopri5 dop853 ros4 rodas3 hochost4; do
    run "paper-$solver" --preset paper --solver "$solver" --output-interval 0.1
done
run paper-sampled-10ms --preset paper-sampled-bounded --mode sampled --comm-step 0.01 --output-interval 0.1

# Noise, stuck actuators, actuator biases and sensor faults, each as a scenario document.
doc() {
    local name=$1 json=$2
    printf '%s\n' "$json" >"$out/$name.scenario.json"
    run "$name" --scenario "$out/$name.scenario.json"
}
doc noise '{"preset": "robust", "output_interval": 0.1, "noise": {"V": {"sd": 0.2, "bias": 0.1}, "gamma": {"sd": 0.00087266}, "chi": {"sd": 0.00087266}, "seed": 7, "rate": 100}}'
doc noise-sampled '{"preset": "robust", "mode": "sampled", "comm_step": 0.01, "output_interval": 0.1, "noise": {"V": {"sd": 0.2}, "gamma": {"sd": 0.00087266}, "chi": {"sd": 0.00087266}, "seed": 3}}'
doc stuck '{"preset": "robust", "output_interval": 0.1, "faults": {"T": {"constant": 1}, "n": {"constant": 1}, "mu": {"constant": 1}}, "actuator_faults": {"T": {"stuck_at": 12}, "mu": {"stuck_at": 25}}}'
doc stuck-sampled '{"preset": "robust", "mode": "sampled", "comm_step": 0.01, "output_interval": 0.1, "actuator_faults": {"n": {"stuck_at": 15}}}'
doc actuator-bias '{"preset": "robust", "output_interval": 0.1, "actuator_faults": {"T": {"bias": {"constant": 2000}}, "mu": {"bias": {"points": [[0, 0], [20, 0], [30, 0.02]]}}}}'
doc sensor-bias '{"preset": "robust", "output_interval": 0.1, "sensor_faults": {"V": {"bias": {"constant": 0.5}}, "gamma": {"bias": {"points": [[0, 0], [20, 0], [40, 0.002]]}}}}'
doc sensor-bias-dopri5 '{"preset": "robust", "solver": "dopri5", "output_interval": 0.1, "sensor_faults": {"chi": {"bias": {"constant": 0.003}}}}'

# A small campaign and the reduced benchmark.
cat >"$out/campaign.spec.json" <<'EOF'
{"scenario": {"preset": "robust", "duration": 30}, "variations": [{"path": "/faults/T", "values": [{"constant": 0.5}, {"constant": 0.8}]}, {"path": "/noise/seed", "values": [1, 2]}], "success": {"max_rms_error": {"chi": 0.0017453}}}
EOF
"$ftc" campaign --spec "$out/campaign.spec.json" --threads 1 --quiet -o "$out/campaign.json"
"$ftc" campaign --spec "$out/campaign.spec.json" --threads 1 --quiet --format csv -o "$out/campaign.csv"
"$ftc" benchmark --reduced --threads 1 --quiet -o "$out/benchmark" >/dev/null
rm -f "$out/benchmark/report.html" "$out/benchmark/report.md"
# The report names the commit it was built from: not part of the comparison.
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); r.pop("commit", None); json.dump(r, open(sys.argv[1], "w"), sort_keys=True)' "$out/benchmark/report.json"

if [[ ${CALLGRIND:-1} != 0 ]]; then
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$ftc" simulate --preset paper --output-interval 1 \
        2>&1 >/dev/null | grep -E 'refs|Collected' >"$out/callgrind.txt"
    cat "$out/callgrind.txt"
fi
