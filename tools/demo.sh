#!/usr/bin/env bash
# The main job on the bundled mock device. The simulator writes the paper's experiment as a
# MAVLink serial capture (HIGHRES_IMU, which carries the device's clock, so playing it faster
# than real time keeps the physics); `imucal emulate` plays it into a pseudo-terminal at 10×;
# imucald reads that pty through its real serial reader; `imucalctl watch` shows the estimate
# until the capture ends; then the final calibration is printed next to the simulator's truth.
# Before that, the same experiment offline: both methods through `imucal replay`, and plots.
set -euo pipefail
build_dir="${1:-build}"
imucal="$build_dir/tools/imucal/imucal"
imucald="$build_dir/src/imucald/imucald"
imucalctl="$build_dir/tools/imucalctl/imucalctl"
out="$(realpath -m "${IMUCAL_DEMO_DIR:-$build_dir/demo}")"
speed="${IMUCAL_DEMO_SPEED:-10}"
mkdir -p "$out"

scale=1.05,0.95,1.10
bias=0.02,-0.03,0.015
"$imucal" sim paper --scale "$scale" --bias-radps "$bias" --seed 1 \
  -o "$out/paper.csv" --truth "$out/paper-truth.json"
for method in paper robust; do
  echo
  echo "== offline: $method method, scale_bias model =="
  "$imucal" replay "$out/paper.csv" --method "$method" --truth "$out/paper-truth.json" \
    --trace "$out/trace-$method.csv" --quiet
done
"$imucal" plot "$out/trace-robust.csv" --truth "$out/paper-truth.json" -o "$out/robust.png"
"$imucal" plot "$out/trace-paper.csv" --truth "$out/paper-truth.json" -o "$out/paper.png"
echo
echo "plots: $out/robust.png $out/paper.png"

echo
echo "== live: imucald on the mock serial device (${speed}× real time) =="
"$imucal" sim paper --scale "$scale" --bias-radps "$bias" --seed 1 --protocol mavlink \
  -o "$out/paper.mavlink" --truth "$out/paper-truth.json"
cat > "$out/imucald.json" <<JSON
{"socket": {"path": "$out/imucald.sock", "mode": "0600"},
 "state_dir": "$out/state",
 "devices": [{"name": "imu0", "transport": "serial", "path": "$out/tty-imu0",
              "baud": 921600, "protocol": "mavlink"}]}
JSON
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
"$imucald" --config "$out/imucald.json" --log-level warn &
pids+=($!)
for _ in $(seq 100); do [ -S "$out/imucald.sock" ] && break; sleep 0.05; done
"$imucal" emulate "$out/paper.mavlink" --pty "$out/tty-imu0" --speed "$speed" 2>/dev/null &
emulate=$!
pids+=("$emulate")
"$imucalctl" --socket "$out/imucald.sock" watch imu0 --rate 2 &
pids+=($!)
wait "$emulate" || true
sleep 1
kill "${pids[-1]}" 2>/dev/null || true
echo
"$imucalctl" --socket "$out/imucald.sock" --json calibration imu0 > "$out/live-calibration.json"
python3 - "$out/live-calibration.json" "$out/paper-truth.json" <<'PY'
import json, sys
c, t = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
print("imucald after the capture (robust, scale_bias) against the simulator's truth")
print("%-4s %10s %9s %10s %10s | %10s %9s %10s %10s" % (
    "axis", "scale", "±σ", "truth", "error", "bias", "±σ", "truth", "error"))
for i, axis in enumerate("xyz"):
    print("%-4s %10.6f %9.1e %10.6f %+10.2e | %10.6f %9.1e %10.6f %+10.2e" % (
        axis, c["scale"][i], c["scale_sigma"][i], t["scale"][i], c["scale"][i] - t["scale"][i],
        c["bias_radps"][i], c["bias_sigma_radps"][i], t["bias_radps"][i],
        c["bias_radps"][i] - t["bias_radps"][i]))
print("converged: %s   samples: %d   updates: %d" % (c["converged"], c["samples"], c["updates"]))
PY
