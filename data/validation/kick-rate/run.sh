#!/bin/bash
# The kick-rate study: six validate runs of the reference pair at phi = 0.24 (plans in plans/), 5 minutes each
# on two replicas. Run from the repository root: bash data/validation/kick-rate/run.sh [BINARY]
set -e
bin=${1:-./target/release/grancasimir}
for sch in per-disk global; do
  for k in 0.5 1 2; do
    "$bin" validate --plan data/validation/kick-rate/plans/$sch-$k.toml \
      --out data/validation/kick-rate/$sch-$k > /dev/null
  done
done
