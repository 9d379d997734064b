#!/bin/sh
# The R-50 identification walkthrough: a sweep test flown under the tuned
# controller, the bare-airframe responses, a physical model fitted to them,
# and a design tuned on the fitted model, checked on the true one. Run from
# the repository root after building:
#
#   examples/r50-identification/run.sh        # uses build/aerotune, writes examples/out/r50-identification/
#   AEROTUNE=/path/to/aerotune OUT=/tmp/ident examples/r50-identification/run.sh
#
# The README quotes it; tests/cli/r50_identification_example_test.cpp runs it.
set -eu
AEROTUNE=${AEROTUNE:-build/aerotune}
OUT=${OUT:-examples/out/r50-identification}
SPEC=specs/r50-inner-loop.yaml
mkdir -p "$OUT"

# The reference spec on one model, the file $2 (the spec's own three
# models replaced).
spec_on() {
  awk -v model="$2" '
    /^models:/ { print; print "  - {name: nominal, file: " model "}"; skip = 1; next }
    skip && /^  - / { next }
    { skip = 0; print }' "$SPEC" > "$1"
}
spec_on "$OUT/spec-true.yaml" "$(pwd)/models/r50-hover.yaml"

echo "== 1. The signals: a sweep on each actuator in turn, 0.3-8 Hz, 5 s apart"
"$AEROTUNE" excite schedule --signal sweep --from-hz 0.3 --to-hz 8 --duration 50 \
  --amplitude 0.04 --gap-s 5 --name dlat_sid,dlon_sid,dped_sid,dcol_sid -o "$OUT/sid.csv" --json |
  grep -E '"(duration_s|crest_factor)"' | head -2

echo
echo "== 2. The flight: the reference design on the true model, each signal added at its actuator"
"$AEROTUNE" simulate "$SPEC" --gains tests/fixtures/tune/r50.gains.yaml --model nominal \
  --excitation "$OUT/sid.csv" --points-per-sample 1 -o "$OUT/flight.csv" >/dev/null
head -1 "$OUT/flight.csv" | tr ',' '\n' | grep -cE '.' | sed 's/^/  columns: /'

echo
echo "== 3. The bare-airframe responses by the joint input-output method"
"$AEROTUNE" frf "$OUT/flight.csv" --inputs dlat,dlon,dped,dcol --outputs p,q,r,hdot,phi,theta \
  --instruments dlat_sid,dlon_sid,dped_sid,dcol_sid --from-hz 0.4 --to-hz 7 --points 50 \
  -o "$OUT/frf" | grep -E '^ *(p|q|r|hdot|phi|theta) / (dlat|dlon|dped|dcol) ' |
  awk '($1 == "p" && $3 == "dlat") || ($1 == "q" && $3 == "dlon") || ($1 == "r" && $3 == "dped") || ($1 == "hdot" && $3 == "dcol")'

echo
echo "== 4. The fit: the on-axis R-50 structure, the hold's half-sample lag taken out"
"$AEROTUNE" fit models/r50-hover-on-axis.structure.yaml --frf "$OUT/frf" --hold-s 0.01 \
  -o "$OUT/r50-fitted.yaml" | grep -E '^(parameter|Lb|Ma|tau_f|Zw|Nr|Blat|Alon|Zcol|Nped) |average|^note: frequency'

echo
echo "== 5. Tune the reference spec on the fitted model, and on the true model"
spec_on "$OUT/spec-fitted.yaml" "$(cd "$OUT" && pwd)/r50-fitted.yaml"
"$AEROTUNE" tune "$OUT/spec-fitted.yaml" --starts 1 --quiet -o "$OUT/fitted.gains.yaml" | grep -E '^Final'
"$AEROTUNE" tune "$OUT/spec-true.yaml" --starts 1 --quiet -o "$OUT/true.gains.yaml" | grep -E '^Final'

echo
echo "== 6. Margins of the design tuned on the fitted model: predicted (fitted model), flown (true model)"
"$AEROTUNE" analyze "$OUT/spec-fitted.yaml" --gains "$OUT/fitted.gains.yaml" | sed -n '/^Margins/,/^$/p'
"$AEROTUNE" analyze "$OUT/spec-true.yaml" --gains "$OUT/fitted.gains.yaml" | sed -n '/^Margins/,/^$/p'
echo "== and of the design tuned on the true model"
"$AEROTUNE" analyze "$OUT/spec-true.yaml" --gains "$OUT/true.gains.yaml" | sed -n '/^Margins/,/^$/p'
