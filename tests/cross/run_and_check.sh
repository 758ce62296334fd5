#!/usr/bin/env bash
# run_and_check.sh RUN_M4 IMAGE.elf QW_TOOL FILE.qw OUT_PREFIX [qw_tool check options]
# Runs the image under QEMU (exit 0 required), then has the host replay the same inputs
# and compare every command (qw_tool check). Keeps OUT_PREFIX.log / OUT_PREFIX.check.
set -uo pipefail
run_m4=$1 elf=$2 qw_tool=$3 qw=$4 out=$5
shift 5
"$run_m4" "$elf" 60 > "$out.log"
rc=$?
if [ $rc -ne 0 ]; then
  echo "firmware exited $rc (1: init/self-test refused, 3: fault, 124: timeout); log:" >&2
  tail -5 "$out.log" >&2
  exit 1
fi
"$qw_tool" check --qw "$qw" --log "$out.log" "$@" | tee "$out.check"
exit "${PIPESTATUS[0]}"
