#!/bin/sh
# A GENERATED burnoff sheet for a fit's known truth (docs/calibration.md,
# "Performance"): the nine cases of fixtures/campaigns/fit_nine.ini (125 um
# beads at 10 / 25 / 40 wt% x 5 / 20 / 80 cm3/s, the stokes scheme, the
# scenes' 0.5 mm strip) run with `moldseg run` at the given key values with
# seed 1001 (not the campaign's 11: the sheet's dice are not the fit's),
# then tools/gen_burnoff --scatter 0.3 --specimens 3 per case. Not
# measurements: every row block says how it was made.
#
# usage: tools/fit/truth_sheet.sh MOLDSEG GEN_BURNOFF OUT.csv KEY=VALUE...
#   e.g. tools/fit/truth_sheet.sh build/src/moldseg build/tools/gen_burnoff \
#        fixtures/burnoff/fit_nine_truth.csv numerics.tearout_hold_c=2 \
#        numerics.theta_shear_rate_1_s=300
set -eu
moldseg="$1"
gen="$2"
out="$3"
shift 3
top=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
extra=""
for kv in "$@"; do extra="$extra --set $kv"; done
rm -f "$out"
append=""
n=0
for rate in 5 20 80; do
    for wt in 10 25 40; do
        n=$((n + 1))
        # shellcheck disable=SC2086
        "$moldseg" run "$top/fixtures/scenes/plaque_${rate}cm3s.ini" --quiet \
            --set numerics.scheme=stokes --set filler.diameter_um=125 \
            --set filler.weight_percent=$wt $extra --set numerics.seed=1001 \
            --json "$tmp/truth.json" >/dev/null
        "$gen" --out "$out" $append --from "$tmp/truth.json" --scatter 0.3 --specimens 3 \
            --seed $((28000 + n)) --mixture "${wt}wt%-125um" --rate "$rate"
        echo "# the rows above: GENERATED (not measured): moldseg run plaque_${rate}cm3s.ini, 125 um, $wt wt%, stokes, 0.5 mm strip, at $* with seed 1001, then tools/gen_burnoff --scatter 0.3 --specimens 3 --seed $((28000 + n))" >> "$out"
        append=--append
    done
done
echo "wrote $out (9 cases)"
