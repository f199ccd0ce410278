#!/usr/bin/env bash
# A broken dependency step (the source download from an unreachable mirror)
# must fail with a message that names the step and says what to do.
set -u
ROOT=$1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
out=$(FLAPFSI_BOOTSTRAP_STEPS=kokkos FLAPFSI_DEPS_DIR="$scratch/deps" \
      FLAPFSI_DEBIAN_MIRROR=http://127.0.0.1:9/debian \
      timeout 120 "$ROOT/scripts/bootstrap" 2>&1)
rc=$?
echo "$out" | tail -n 6
if [ "$rc" -eq 0 ]; then echo "FAIL: bootstrap succeeded with an unreachable mirror"; exit 1; fi
echo "$out" | grep -q "step 'Kokkos source download" || { echo "FAIL: the message does not name the step"; exit 1; }
echo "$out" | grep -q "what to do: check the network" || { echo "FAIL: the message says nothing about what to do"; exit 1; }
[ ! -e "$scratch/deps/kokkos/.flapfsi-stamp" ] || { echo "FAIL: a stamp was written for a failed build"; exit 1; }
echo "1 passed, 0 failed"
