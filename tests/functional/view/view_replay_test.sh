#!/usr/bin/env bash
# view_replay_test.sh SWARM_RUN SWARM_VIEW WEB_DIR [CHROMIUM]: a short real SITL run (swarm_run, node loss
# 4 -> 3, PID, lockstep), then `swarm_view --replay` of its output watched by the official
# Foxglove client (WEB_DIR/test/replay_client.js): pause, seek and play through the protocol's
# parameters must change what is sent, and the scene must hold the positions trajectory.csv
# recorded. With CHROMIUM, the web page's own play/pause and seek slider in headless Chromium
# (WEB_DIR/test/page_test.js --replay). Then bad run folders: a one-line error and a non-zero exit each.
# Exit 77 (ctest: skipped) when node or the npm packages (tools/setup) are missing.
set -uo pipefail
run=$1
view=$2
web=$3
chromium=${4:-}
command -v node >/dev/null 2>&1 || { echo "SKIP: node not found"; exit 77; }
for p in @foxglove/ws-protocol @foxglove/schemas ajv ws; do
  [ -d "$web/node_modules/$p" ] || { echo "SKIP: $web/node_modules/$p missing (run tools/setup)"; exit 77; }
done
dir=$(mktemp -d /tmp/view_replay_test.XXXXXX)
port=$((20000 + $$ % 20000))
domain=$((201 + $$ % 30))
cat > "$dir/short-loss.yaml" <<'YAML'
name: short-loss
uavs: 4
seed: 3
shape: polygon
radius: 0.3
steps: 400
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
events:
  - {step: 200, remove: 1}
YAML
if ! "$run" --scenario "$dir/short-loss.yaml" --controller pid --no-plots --domain "$domain" \
     --out "$dir/out" > "$dir/run.log" 2>&1; then
  echo "FAIL: swarm_run exited non-zero (logs in $dir):"; tail -5 "$dir/run.log"; exit 1
fi
# Seek targets: A after the loss (3 UAVs), then back to B before it (4 UAVs).
a=300; b=120
awk -F, -v a=$a -v b=$b 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
  ($c["step"] == a || $c["step"] == b) && $c["alive"] == 1 {
    print $c["step"], $c["id"], $c["px"], $c["py"], $c["pz"] }' "$dir/out/trajectory.csv" > "$dir/expect.txt"
[ "$(awk -v a=$a '$1 == a' "$dir/expect.txt" | wc -l)" -eq 3 ] && [ "$(awk -v b=$b '$1 == b' "$dir/expect.txt" | wc -l)" -eq 4 ] ||
  { echo "FAIL: the run did not fly 4 then 3 UAVs:"; cat "$dir/expect.txt"; exit 1; }

"$view" --replay "$dir/out" --scenario "$dir/short-loss.yaml" --port "$port" --http-port 0 \
  --max-wall-s 60 > "$dir/view.log" 2>&1 &
viewer=$!
node "$web/test/replay_client.js" --url "ws://127.0.0.1:$port" --expect "$dir/expect.txt" --steps "$a,$b" \
  > "$dir/client.log" 2>&1
client_rc=$?
kill -INT $viewer 2>/dev/null
wait $viewer
view_rc=$?
cat "$dir/client.log"
tail -2 "$dir/view.log"
[ $client_rc -eq 0 ] || { echo "FAIL: replay client checks (logs in $dir)"; exit 1; }
[ $view_rc -eq 0 ] || { echo "FAIL: swarm_view --replay exited $view_rc (logs in $dir)"; exit 1; }

if [ -n "$chromium" ] && [ -d "$web/node_modules/puppeteer-core" ]; then
  "$view" --replay "$dir/out" --scenario "$dir/short-loss.yaml" --port "$port" \
    --http-port "$((port + 1))" --max-wall-s 90 > "$dir/view-page.log" 2>&1 &
  viewer=$!
  node "$web/test/page_test.js" --chromium "$chromium" --url "http://127.0.0.1:$((port + 1))/" \
    --uavs 4 --settle-ms 0 --replay $a > "$dir/page.log" 2>&1
  page_rc=$?
  kill -INT $viewer 2>/dev/null
  wait $viewer
  cat "$dir/page.log"
  [ $page_rc -eq 0 ] || { echo "FAIL: page replay checks (logs in $dir)"; exit 1; }
else
  echo "page replay check skipped (no chromium or puppeteer-core)"
fi

# Bad run folders: each a non-zero exit with one line naming the problem.
bad=0
expect_error() {  # DIR PATTERN
  local out rc
  out=$("$view" --replay "$1" --port 0 --http-port 0 --max-wall-s 5 2>&1 | grep -v "warning: no schema")
  rc=${PIPESTATUS[0]}
  if [ "$rc" -eq 0 ] || [ "$(printf '%s\n' "$out" | wc -l)" -ne 1 ] || ! printf '%s' "$out" | grep -q "$2"; then
    echo "FAIL: --replay $1: exit $rc, expected one line matching '$2', got:"; printf '%s\n' "$out"; bad=1
  else
    echo "bad input ok: $out"
  fi
}
expect_error "$dir/nonexistent" "not a directory"
mkdir -p "$dir/no-error" && cp "$dir/out/trajectory.csv" "$dir/no-error/"
expect_error "$dir/no-error" "swarm_error.csv: missing"
mkdir -p "$dir/corrupt" && cp "$dir/out/swarm_error.csv" "$dir/corrupt/"
head -c 5000 "$dir/out/trajectory.csv" > "$dir/corrupt/trajectory.csv"  # cut mid-row
expect_error "$dir/corrupt" "trajectory.csv"
mkdir -p "$dir/mismatch" && cp "$dir/out/trajectory.csv" "$dir/mismatch/"
head -50 "$dir/out/swarm_error.csv" > "$dir/mismatch/swarm_error.csv"
expect_error "$dir/mismatch" "swarm_error.csv: 49 rows for"
[ $bad -eq 0 ] || exit 1
rm -rf "$dir"
echo "view_replay_test: PASS"
