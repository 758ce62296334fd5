#!/usr/bin/env bash
# view_live_test.sh SWARM_RUN WEB_DIR: a real SITL run (swarm_run --view, node loss 5 -> 4,
# PID, lockstep) watched by the official Foxglove client (@foxglove/ws-protocol) plus a bad, a
# stalled and 17 more clients, 20 in all (WEB_DIR/test/live_client.js): /swarm/scene at
# >= 20 Hz, valid against @foxglove/schemas, drawing 5 then 4 UAVs, reaching every client;
# the run itself must still succeed.
# Exit 77 (ctest: skipped) when node or the npm packages (tools/setup) are missing.
set -uo pipefail
run=$1
web=$2
command -v node >/dev/null 2>&1 || { echo "SKIP: node not found"; exit 77; }
for p in @foxglove/ws-protocol @foxglove/schemas ajv ws; do
  [ -d "$web/node_modules/$p" ] || { echo "SKIP: $web/node_modules/$p missing (run tools/setup)"; exit 77; }
done
dir=$(mktemp -d /tmp/view_live_test.XXXXXX)
port=$((20000 + $$ % 20000))
domain=$((201 + $$ % 30))
node "$web/test/live_client.js" --url "ws://127.0.0.1:$port" --max-s 120 --min-hz 20 --uavs 5,4 --extra 17 \
  > "$dir/client.log" 2>&1 &
client=$!
# node-loss with the loss later (step 600 of 1200): swarm_view's participant discovers the
# simulator's within the first ~0.3 s of a lockstep run that flies ~800 steps per second.
cat > "$dir/node-loss-late.yaml" <<'YAML'
name: node-loss-late
uavs: 5
seed: 7
shape: polygon
radius: 0.3
steps: 1200
waypoints:
  - {pos: [0.0, 0.0, 1.0]}
reach_m: 0.15
events:
  - {step: 600, remove: 3}
YAML
# 20 clients in all; the simulator starts once all of them subscribed to /swarm/scene. The
# bridge under SCHED_OTHER (`--view-sched other`): this test asks for a rate, which the lockstep
# default (idle: only the CPU time the run leaves) does not promise on a busy machine.
"$run" --scenario "$dir/node-loss-late.yaml" --controller pid --no-plots --view --view-port "$port" \
  --view-http-port 0 --view-sched other --view-clients 20 --domain "$domain" --out "$dir/out" > "$dir/run.log" 2>&1
run_rc=$?
wait "$client"
client_rc=$?
cat "$dir/client.log"
grep -h "swarm_view:" "$dir/out/logs/swarm_view.log" | tail -3
if [ $run_rc -ne 0 ]; then
  echo "FAIL: swarm_run --view exited $run_rc:"; tail -5 "$dir/run.log"; exit 1
fi
if [ $client_rc -ne 0 ]; then echo "FAIL: client checks (logs in $dir)"; exit 1; fi
echo "logs: $dir"; rm -rf "$dir"
echo "view_live_test: PASS"
