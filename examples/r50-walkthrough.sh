#!/bin/sh
# The R-50 walkthrough: from the reference spec to flyable gains and
# firmware code. Run from the repository root after building:
#
#   examples/r50-walkthrough.sh            # uses build/aerotune, writes examples/out/
#   AEROTUNE=/path/to/aerotune OUT=/tmp/r50 examples/r50-walkthrough.sh
#
# The README quotes its output.
set -eu
AEROTUNE=${AEROTUNE:-build/aerotune}
OUT=${OUT:-examples/out}
SPEC=specs/r50-inner-loop.yaml
mkdir -p "$OUT"

echo "== 1. Tune: one gain set for the nominal, soft- and stiff-rotor models"
"$AEROTUNE" tune "$SPEC" -o "$OUT/r50.gains.yaml"

echo
echo "== 2. Analyze the written gains: the same goal values, and the margins"
"$AEROTUNE" analyze "$SPEC" --gains "$OUT/r50.gains.yaml" | sed -n '/^Margins/,/^$/p'

echo "== 3. Fly the source's 15 deg roll doublet on the soft-rotor model (hybrid simulation)"
"$AEROTUNE" simulate "$SPEC" --gains "$OUT/r50.gains.yaml" --model soft-rotor \
  --manoeuvre doublet --axis roll --amplitude-deg 15 -o "$OUT/doublet.csv" --json |
  grep -E '"(t90_s|overshoot_pct|peak_actuator|time_saturated_s)"' | head -4

echo
echo "== 4. Sweep each command filter outward until a 30 deg step saturates an actuator"
"$AEROTUNE" sweep "$SPEC" -o "$OUT/sweep.csv" --gains-out "$OUT/r50-swept.gains.yaml"

echo
echo "== 5. Check the swept gains on all three models"
"$AEROTUNE" analyze "$SPEC" --gains "$OUT/r50-swept.gains.yaml" | sed -n '/^Goals/,$p' |
  awk 'NR <= 2 || /FAIL/ {print} END {print "  (" NR - 2 " goal rows; FAIL rows listed above, if any)"}'

echo
echo "== 6. Export: the C header and the verified C controller for the firmware"
"$AEROTUNE" export "$OUT/r50-swept.gains.yaml" --spec "$SPEC" --c-header "$OUT/aerotune_gains.h" \
  --c-source "$OUT"
ls "$OUT"
