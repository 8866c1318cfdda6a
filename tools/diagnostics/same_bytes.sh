#!/usr/bin/env bash
# Same bytes before and after a refactoring: runs a fixed set of moldseg
# commands (both schemes, both capture rules, tracers, several seeds, two
# threads, a resumed checkpoint, a campaign and its merged shards, the
# particle output) with two builds and compares every result file.
# Lines that name the version ("moldseg_version", and the XDMF sidecars'
# "written by moldseg 0.1.0 (commit)") are left out of the comparison (they
# name the commit, which a refactoring changes).
#
#   tools/diagnostics/same_bytes.sh OLD/moldseg NEW/moldseg [WORKDIR]
#
# Exits 0 when every file is the same, 1 naming the first that differs.
# Takes about two minutes on a 2-core machine (each build's share).
set -u
old=$(realpath "$1") new=$(realpath "$2")
work=${3:-$(mktemp -d)}
mkdir -p "$work" && work=$(realpath "$work")
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top" || exit 2
demo=fixtures/scenes/demo.ini
s5=fixtures/scenes/plaque_5cm3s.ini

cases() { # bin outdir
    local b=$1 o=$2
    mkdir -p "$o"
    "$b" run $demo --quiet --set numerics.end_time_s=0.12 --json "$o/method.json" --csv "$o/method.csv"
    "$b" run $demo --quiet --set numerics.scheme=stokes --json "$o/stokes.json" --csv "$o/stokes.csv" \
        --set numerics.threads=2
    "$b" run $s5 --quiet --set numerics.scheme=stokes --set filler.diameter_um=75 \
        --set geometry.strip_width_mm=0.4 --set numerics.capture=depth --json "$o/depth75.json"
    "$b" run $s5 --quiet --set numerics.scheme=stokes --set filler.diameter_um=75 \
        --set geometry.strip_width_mm=0.4 --json "$o/rate75.json"
    "$b" run $s5 --quiet --set filler.diameter_um=250 --set geometry.strip_width_mm=1 \
        --set numerics.end_time_s=0.4 --set numerics.capture=depth --json "$o/method_depth250.json"
    "$b" run $demo --quiet --set numerics.scheme=stokes --set numerics.tracer=on \
        --set numerics.seeds=3 --json "$o/tracer3.json" --csv "$o/tracer3.csv"
    "$b" run $demo --quiet --set numerics.scheme=stokes --set numerics.seeds=2 --set numerics.threads=1 \
        --measured fixtures/burnoff/plaque_20cm3s.csv --json "$o/seeds2.json"
    # a checkpoint written part-way, then resumed
    "$b" run $demo --quiet --set numerics.scheme=stokes --set numerics.end_time_s=0.3 \
        --checkpoint "$o/ck.h5" --checkpoint-every 0.2 --json "$o/ck_first.json"
    "$b" run $demo --quiet --set numerics.scheme=stokes --resume "$o/ck.h5" --json "$o/resumed.json" \
        2>/dev/null || echo "resume refused (end time differs): expected" >"$o/resumed.note"
    "$b" run $demo --quiet --set numerics.scheme=stokes --set numerics.end_time_s=0.05 \
        --particles "$o/p.h5" --every 0.01 --json "$o/particles_run.json"
    # the whole moldseg_version attribute left out (its header, size and value lines)
    h5dump "$o/p.h5" 2>/dev/null | grep -v '^HDF5 "' |
        awk '/ATTRIBUTE "moldseg_version"/{skip=1} skip&&/^   }$/{skip=0;next} !skip' >"$o/p.h5.txt"
    "$b" sweep fixtures/campaigns/small.ini --quiet --jobs 2 --json "$o/sweep.json" --csv "$o/sweep.csv"
    "$b" sweep fixtures/campaigns/small.ini --quiet --shard 1/2 --out "$o/sh1.json"
    "$b" sweep fixtures/campaigns/small.ini --quiet --shard 2/2 --out "$o/sh2.json"
    "$b" merge "$o/sh1.json" "$o/sh2.json" --json "$o/merged.json" --csv "$o/merged.csv" >/dev/null
    "$b" compare "$o/seeds2.json" fixtures/burnoff/plaque_20cm3s.csv >"$o/compare.txt"
    rm -f "$o/ck.h5" "$o/p.h5"
}

command -v h5dump >/dev/null 2>&1 ||
    echo "note: h5dump not found (Debian hdf5-tools): the particle file p.h5 is not compared" >&2
cases "$old" "$work/old" >"$work/old.log" 2>&1
cases "$new" "$work/new" >"$work/new.log" 2>&1
status=0
for f in "$work"/old/*; do
    n="$work/new/$(basename "$f")"
    version='moldseg_version|written by moldseg '
    if ! diff -q <(grep -v -E "$version" "$f") <(grep -v -E "$version" "$n" 2>/dev/null) >/dev/null; then
        echo "differs: $(basename "$f")"
        status=1
    fi
done
[ "$(ls "$work/old" | wc -l)" = "$(ls "$work/new" | wc -l)" ] || { echo "file sets differ"; status=1; }
[ "$(ls "$work/old" | wc -l)" -gt 10 ] || { echo "too few result files"; status=1; }
[ $status = 0 ] && echo "same bytes: $(ls "$work/old" | wc -l) files ($work)"
exit $status
