#!/usr/bin/env bash
# view_page_test.sh SWARM_RUN WEB_DIR CHROMIUM SCREENSHOT: loads swarm_view's page in headless
# Chromium (puppeteer-core, WEB_DIR/test/page_test.js) during a lockstep SITL run
# (swarm_run --view, 5 UAVs): the page must report 5 UAVs drawn and a rising step count; it
# saves SCREENSHOT. Exit 77 (ctest: skipped) without node or the npm packages (tools/setup).
set -uo pipefail
run=$1
web=$2
chromium=$3
shot=$4
command -v node >/dev/null 2>&1 || { echo "SKIP: node not found"; exit 77; }
[ -d "$web/node_modules/puppeteer-core" ] && [ -f "$web/node_modules/three/build/three.module.js" ] ||
  { echo "SKIP: $web/node_modules lacks puppeteer-core or three (run tools/setup)"; exit 77; }
dir=$(mktemp -d /tmp/view_page_test.XXXXXX)
port=$((20000 + $$ % 20000))
domain=$((201 + $$ % 30))
# A longer formation flight (3000 steps, a few seconds in lockstep) so that the page sees the
# swarm fly while it checks.
cat > "$dir/formation-long.yaml" <<'YAML'
name: formation-long
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 3000
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
YAML
node "$web/test/page_test.js" --chromium "$chromium" --url "http://127.0.0.1:$((port + 1))/" \
  --uavs 5 --screenshot "$shot" > "$dir/page.log" 2>&1 &
page=$!
# The simulator starts once the page subscribed to /swarm/scene.
"$run" --scenario "$dir/formation-long.yaml" --controller pid --no-plots --view \
  --view-port "$port" --view-http-port "$((port + 1))" --view-clients 1 --domain "$domain" \
  --out "$dir/out" > "$dir/run.log" 2>&1
run_rc=$?
wait "$page"
page_rc=$?
cat "$dir/page.log"
if [ $run_rc -ne 0 ]; then
  echo "FAIL: swarm_run --view exited $run_rc (logs in $dir):"; tail -5 "$dir/run.log"; exit 1
fi
if [ $page_rc -ne 0 ]; then echo "FAIL: page checks (logs in $dir)"; exit 1; fi
rm -rf "$dir"
echo "view_page_test: PASS, screenshot $shot"
