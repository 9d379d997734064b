#!/bin/sh
# The quadrotor attitude example: tune, analyze, fly a 30 deg roll step on
# the continuous model, export the C controller. Run from the repository
# root after building:
#
#   examples/quadrotor-attitude/run.sh      # uses build/aerotune, writes examples/quadrotor-attitude/out/
#   AEROTUNE=/path/to/aerotune OUT=/tmp/quad examples/quadrotor-attitude/run.sh
#
# The README quotes its output.
set -eu
AEROTUNE=${AEROTUNE:-build/aerotune}
DIR=examples/quadrotor-attitude
OUT=${OUT:-$DIR/out}
SPEC=$DIR/quadrotor-attitude-spec.yaml
mkdir -p "$OUT"

echo "== 1. Tune the roll and pitch loops (250 Hz)"
"$AEROTUNE" tune "$SPEC" -o "$OUT/quadrotor.gains.yaml" | sed -n '/^Goals/,$p'

echo
echo "== 2. Analyze the written gains: margins at each actuator"
"$AEROTUNE" analyze "$SPEC" --gains "$OUT/quadrotor.gains.yaml" | sed -n '/^Margins/,/^$/p'

echo "== 3. Fly a 30 deg roll step on the continuous model (hybrid simulation)"
"$AEROTUNE" simulate "$SPEC" --gains "$OUT/quadrotor.gains.yaml" --manoeuvre step --axis roll \
  --amplitude-deg 30 -o "$OUT/roll-step.csv" --json |
  grep -E '"(t90_s|overshoot_pct|peak_actuator|time_saturated_s)"' | head -4

echo
echo "== 4. Export the C header and the verified C controller"
"$AEROTUNE" export "$OUT/quadrotor.gains.yaml" --spec "$SPEC" --prefix quad \
  --c-header "$OUT/quad_gains.h" --c-source "$OUT"
ls "$OUT"
