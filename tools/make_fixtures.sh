#!/bin/sh
# Regenerate every GENERATED fixture under fixtures/ (deterministic):
#   1. the plaque exports at 5, 20, 80 cm3/s from the thermal filling model,
#      as CSV, Moldflow-style XML + Patran mesh, and the HDF5 cache;
#   2. a burnoff sheet per rate with the nine mixtures (10/25/40 wt% x
#      75/125/250 um), three specimens a quarter, from moldseg runs of each
#      case (seed 101) plus simulated weighing (tools/gen_burnoff);
#   3. the .xlsx copies of two sheets (fixtures/README.md): tools/xlsx_sheet
#      (libxlsxwriter) and LibreOffice's CSV import, each when available.
# usage: tools/make_fixtures.sh [BUILD_DIR]     (default: build; ~15 min on 2 cores)
set -eu
build=${1:-build}
top=$(cd "$(dirname "$0")/.." && pwd)
fix="$top/fixtures"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for rate in 5 20 80; do
    dir="$fix/plaque_${rate}cm3s"
    "$build/tools/thermal_fill" --rate "$rate" --out "$dir"
    "$build/src/moldseg" convert "$dir/fill_time.csv" "$dir/velocity.csv" "$dir/frozen.csv" \
        --note "GENERATED fixture: tools/thermal_fill --rate $rate (2.5-D thermal filling model, see the CSV headers for every parameter), converted by moldseg convert; not a simulator export, not measured" \
        -o "$dir/plaque.h5" > /dev/null
done
# the 20 cm3/s export in two foreign simulators' layouts ([export] columns)
for layout in long-semicolon wide-tab; do
    "$top/tools/foreign_csv" --layout "$layout" "$fix/plaque_20cm3s" \
        "$fix/foreign/plaque_20cm3s_$(echo "$layout" | tr - _)" > /dev/null
done

sheet_for_rate() {
    rate=$1
    sheet="$work/plaque_${rate}cm3s.csv"
    append=
    seed=0
    for wt in 10 25 40; do
        for d in 75 125 250; do
            # the strip: 3 to 4 bead diameters, enough beads, bounded cost
            case $d in 75) strip=0.25 ;; 125) strip=0.5 ;; *) strip=0.75 ;; esac
            mix="${wt}wt%-${d}um"
            "$build/src/moldseg" run "$fix/scenes/plaque_${rate}cm3s.ini" --quiet \
                --set filler.weight_percent=$wt --set filler.diameter_um=$d \
                --set geometry.strip_width_mm=$strip --set numerics.seed=101 \
                --json "$work/r_${rate}_${wt}_${d}.json" > /dev/null
            seed=$((seed + 1))
            "$build/tools/gen_burnoff" --from "$work/r_${rate}_${wt}_${d}.json" --out "$sheet" \
                $append --mixture "$mix" --rate "$rate" --scatter 0.3 --specimens 3 \
                --seed $((1000 * rate + seed))
            append=--append
        done
    done
    mv "$sheet" "$fix/burnoff/plaque_${rate}cm3s.csv"
}

mkdir -p "$fix/burnoff"
sheet_for_rate 5 &
p5=$!
sheet_for_rate 20 &
p20=$!
sheet_for_rate 80 &
p80=$!
wait $p5
wait $p20
wait $p80

# 3. the workbooks, from the sheets just written (paths relative to the top:
#    xlsx_sheet keeps its input's path in the title row)
build_abs=$(cd "$build" && pwd)
cd "$top"
if [ -x "$build_abs/tools/xlsx_sheet" ]; then
    "$build_abs/tools/xlsx_sheet" fixtures/burnoff/plaque_20cm3s.csv \
        fixtures/burnoff/plaque_20cm3s_xlsxwriter.xlsx
else
    echo "no $build/tools/xlsx_sheet (libxlsxwriter-dev missing): plaque_20cm3s_xlsxwriter.xlsx kept"
fi
if command -v soffice > /dev/null; then
    mkdir -p "$work/lohome" "$work/lo"
    HOME="$work/lohome" soffice --headless --infilter="CSV:59,34,76,1,,1031" --convert-to xlsx \
        --outdir "$work/lo" fixtures/burnoff/plaque_5cm3s.csv > /dev/null 2>&1
    cp "$work/lo/plaque_5cm3s.xlsx" fixtures/burnoff/plaque_5cm3s_libreoffice.xlsx
else
    echo "no soffice (LibreOffice): plaque_5cm3s_libreoffice.xlsx kept"
fi
echo "fixtures regenerated with $build"
