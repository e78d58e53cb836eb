#!/bin/sh
# Replays a simulated capture through imucald, serves the live view with `imucalctl web`, and
# runs browser_test.mjs in headless chromium against it. The screenshot is left at
# BUILD_DIR/web-test/live-view.png.
#   run_browser_test.sh BUILD_DIR WEB_DIR
set -eu
build="$1"
web="$2"
chromium="${IMUCAL_CHROMIUM:-/usr/bin/chromium}"
skip() { echo "SKIP: $1"; exit 77; }
[ -x "$chromium" ] || skip "no chromium at $chromium (apt-get install chromium)"
command -v node >/dev/null || skip "node is not installed"
[ -d "$web/node_modules/playwright-core" ] || skip "playwright-core is not installed (npm ci in $web)"
[ -f "$build/web/index.html" ] || skip "the live view is not built (npm ci in $web, then configure again)"

out="$build/web-test"
rm -rf "$out"
mkdir -p "$out"
pids=""
cleanup() { for p in $pids; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT INT TERM

# the paper's experiment with a hard iron to estimate: 400 s of capture, replayed at 20x
"$build/tools/imucal/imucal" sim paper --seed 4 --scale 1.03,0.98,1.05 --bias-radps 0.01,-0.02,0.015 \
  --hard-iron-uT 12,-8,5 -o "$out/capture.csv"
cat > "$out/imucald.json" <<JSON
{"socket": {"path": "$out/imucald.sock", "mode": "0600"}, "state_dir": "$out/state",
 "filter": {"mag_model": "hard_iron"},
 "devices": [{"name": "imu0", "transport": "replay", "path": "$out/capture.csv", "speed": 20}]}
JSON
"$build/src/imucald/imucald" --config "$out/imucald.json" --log-level warn &
pids="$pids $!"
i=0
while [ ! -S "$out/imucald.sock" ]; do
  i=$((i + 1)); [ $i -lt 200 ] || { echo "imucald did not start"; exit 1; }; sleep 0.05
done
"$build/tools/imucalctl/imucalctl" --socket "$out/imucald.sock" web --listen 127.0.0.1:0 > "$out/web.log" &
pids="$pids $!"
i=0
until grep -q "^imucalctl web: http" "$out/web.log"; do
  i=$((i + 1)); [ $i -lt 200 ] || { echo "imucalctl web did not start"; cat "$out/web.log"; exit 1; }; sleep 0.05
done
url="$(sed -n 's/^imucalctl web: //p' "$out/web.log")"
echo "live view at $url"
IMUCAL_CHROMIUM="$chromium" node "$(dirname "$0")/browser_test.mjs" "$url" \
  "$build/tools/imucalctl/imucalctl" "$out/imucald.sock" "$out/live-view.png" "$web"
