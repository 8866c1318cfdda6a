#!/bin/sh
# Regenerate every GENERATED fixture under fixtures/ (deterministic).
# usage: tools/make_fixtures.sh [BUILD_DIR]   (default: build)
set -eu
build=${1:-build}
top=$(cd "$(dirname "$0")/.." && pwd)
gen="$build/tools/gen_plaque"
for rate in 5 20 80; do
    "$gen" export --rate "$rate" --out "$top/fixtures/plaque_${rate}cm3s"
done
"$gen" burnoff --out "$top/fixtures/burnoff/demo_25wt_125um_20cm3s.csv" --wt 25 --gradient 1 \
    --scatter 0.3 --specimens 3 --seed 7 --mixture 25wt%-125um --rate 20
echo "fixtures regenerated with $gen"
