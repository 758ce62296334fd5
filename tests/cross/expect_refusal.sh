#!/usr/bin/env bash
# expect_refusal.sh RUN_M4 IMAGE.elf "REASON"
# The image embeds a corrupt weight file: it must exit 1 after an INIT line with a
# non-zero rc and REASON, and must not have run a single control step.
set -uo pipefail
log=$("$1" "$2" 60)
rc=$?
echo "$log"
[ $rc -eq 1 ] || { echo "expected exit 1 (refused), got $rc" >&2; exit 1; }
grep -q "^INIT rc=[1-9][0-9]* .*$3" <<<"$log" || { echo "no INIT refusal naming '$3'" >&2; exit 1; }
if grep -q "^STEP" <<<"$log"; then echo "control steps ran on a corrupt file" >&2; exit 1; fi
exit 0
