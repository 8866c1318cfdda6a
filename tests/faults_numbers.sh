#!/bin/sh
# Faults outside the input, the numbers and messages half (issue 27; the
# table in docs/reliability.md "Numbers, messages and interface"): a saved
# result's RMSE error, standard output that cannot be written, the exit
# codes, impossible numbers in edited results, shards and sheets, messages
# that name the reason, machine output on standard output kept clean.
# Each check runs a command and looks at its exit code and its messages.
#
#   tests/faults_numbers.sh MOLDSEG FIXTURES
set -u
m=$1
fx=$2
command -v python3 >/dev/null 2>&1 || { echo "python3 not found"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0

# expect NAME RC PATTERN CMD...: CMD exits RC, its stderr has PATTERN
# (fixed text; empty: not looked at)
expect() {
    name=$1 rc=$2 pat=$3
    shift 3
    "$@" >"$work/out" 2>"$work/err"
    got=$?
    if [ "$got" != "$rc" ]; then
        echo "FAIL $name: exit $got, expected $rc"
        sed 's/^/    /' "$work/err" | head -5
        fail=1
        return 1
    fi
    if [ -n "$pat" ] && ! grep -qF -- "$pat" "$work/err"; then
        echo "FAIL $name: stderr lacks '$pat'"
        sed 's/^/    /' "$work/err" | head -5
        fail=1
        return 1
    fi
    echo "ok   $name"
}
# lacks NAME FILE PATTERN: FILE (out or err of the last command) has no PATTERN
lacks() {
    if grep -qE -- "$3" "$work/$2"; then
        echo "FAIL $1: $2 has '$3'"
        grep -E -- "$3" "$work/$2" | head -3 | sed 's/^/    /'
        fail=1
    else
        echo "ok   $1"
    fi
}
has() {
    if grep -qF -- "$3" "$work/$2"; then
        echo "ok   $1"
    else
        echo "FAIL $1: $2 lacks '$3'"
        head -5 "$work/$2" | sed 's/^/    /'
        fail=1
    fi
}

scene=$fx/scenes/plaque_20cm3s.ini
sheet=$fx/burnoff/plaque_20cm3s.csv
# a short case (about a second): stokes, 250 um, 25 wt%, the sheet's group
short="$scene --quiet --set numerics.scheme=stokes --set geometry.strip_width_mm=0.75
       --set filler.diameter_um=250 --set filler.weight_percent=25 --set case.mixture=25wt%-250um"

# ---- 5: compare on a saved multi-seed result gives run --measured's RMSE and error
# shellcheck disable=SC2086
expect "run two seeds" 0 "" "$m" run $short --set numerics.seeds=2 --measured "$sheet" \
    --json "$work/r2.json" --csv "$work/r2.csv"
grep '^RMSE' "$work/out" >"$work/rmse_run"
cp "$work/out" "$work/run2.out"
expect "compare the saved result" 0 "" "$m" compare "$work/r2.json" "$sheet"
grep '^RMSE' "$work/out" >"$work/rmse_cmp"
if cmp -s "$work/rmse_run" "$work/rmse_cmp" && ! grep -q '+- 0.0000' "$work/rmse_cmp"; then
    echo "ok   compare's RMSE +- is run --measured's"
else
    echo "FAIL compare's RMSE line: '$(cat "$work/rmse_cmp")', run's: '$(cat "$work/rmse_run")'"
    fail=1
fi
# ---- 12: the CSV has the standard errors with seeds > 1; the stokes overlap has its place
if head -1 "$work/r2.csv" | grep -q '^bin,x_start_mm,x_end_mm,wt_percent,wt_se_percent,'; then
    echo "ok   CSV wt_se_percent with 2 seeds"
else
    echo "FAIL CSV header: $(head -1 "$work/r2.csv")"
    fail=1
fi
python3 - "$work/r2.csv" "$work/r2.json" <<'EOF' || fail=1
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1])))
res = json.load(open(sys.argv[2]))
# (two seeds may give one quarter the same count: an error of 0 there, so
# the check asks the JSON's value in every quarter and one above 0)
ses = []
for q in range(4):
    se = float(rows[1 + q][4])
    want = res["quarters"][q]["wt_se_percent"]
    if not (se >= 0 and abs(se - want) < 1e-6):
        sys.exit("FAIL CSV quarter %d: wt_se_percent %g, the JSON's %g" % (q + 1, se, want))
    ses.append(se)
if not max(ses) > 0:
    sys.exit("FAIL CSV: no quarter has a standard error above 0")
print("ok   CSV standard errors are the JSON's")
EOF
lacks "stokes overlap place tracked" run2.out 'largest overlap [0-9.]+ % of d at t = 0 s, x = 0 mm'
has "stokes overlap has its place" run2.out "largest overlap"
# shellcheck disable=SC2086
expect "run one seed" 0 "" "$m" run $short --set numerics.end_time_s=0.2 --csv "$work/r1.csv"
if head -1 "$work/r1.csv" | grep -q '^bin,x_start_mm,x_end_mm,wt_percent,particles,captured$'; then
    echo "ok   CSV of one seed keeps its columns"
else
    echo "FAIL CSV header of one seed: $(head -1 "$work/r1.csv")"
    fail=1
fi

# ---- 6 and 8: standard output that cannot be written: exit 74, said on stderr
if [ -w /dev/full ]; then
    full() { # NAME CMD...: CMD with stdout on /dev/full
        name=$1
        shift
        "$@" >/dev/full 2>"$work/err"
        got=$?
        if [ "$got" = 74 ] && grep -qF "standard output: cannot write" "$work/err"; then
            echo "ok   $name > /dev/full: 74"
        else
            echo "FAIL $name > /dev/full: exit $got"
            sed 's/^/    /' "$work/err" | head -3
            fail=1
        fi
    }
    # shellcheck disable=SC2086
    full "run" "$m" run $short --set numerics.end_time_s=0.05
    full "run --dry-run" "$m" run "$fx/scenes/demo.ini" --dry-run
    full "man" "$m" man
    full "burnoff" "$m" burnoff "$sheet"
    full "inspect" "$m" inspect "$fx/plaque_20cm3s/fill_time.csv"
    full "sweep --dry-run" "$m" sweep "$fx/campaigns/small.ini" --dry-run
    full "--help" "$m" --help
    full "run --help" "$m" run --help
    full "--version" "$m" --version
else
    echo "skip /dev/full: not writable here"
fi
# a full disk (a file size limit; SIGXFSZ ignored, so the write fails with EFBIG)
# shellcheck disable=SC2086
(trap '' XFSZ; ulimit -f 4; "$m" run $short --set numerics.end_time_s=0.05 \
    --json "$work/big.json" >/dev/null 2>"$work/err"; echo $? >"$work/rc")
if [ "$(cat "$work/rc")" = 74 ] && grep -qF "cannot write" "$work/err" && [ ! -e "$work/big.json" ] &&
    [ -z "$(find "$work" -name 'big.json.tmp*')" ]; then
    echo "ok   a full disk: 74, nothing left"
else
    echo "FAIL a full disk: exit $(cat "$work/rc")"
    sed 's/^/    /' "$work/err" | head -3
    fail=1
fi
expect "a missing scene is bad input" 2 "No such file or directory" "$m" run "$work/none.ini"
expect "a missing --resume is bad input" 2 "--resume $work/none.h5: cannot open: No such file" \
    "$m" run "$fx/scenes/demo.ini" --resume "$work/none.h5"
"$m" man >"$work/out" 2>/dev/null
has "man page: exit status 74" out "EX_IOERR"

# ---- 7: impossible numbers in edited results, shards and sheets
edit() { # IN OUT PYTHON-STATEMENT (on the parsed document d), written as JSON
    python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
exec(sys.argv[3])
s = json.dumps(d, indent=1, allow_nan=True)
open(sys.argv[2], "w").write(s)' "$1" "$2" "$3" || { echo "FAIL the edit '$3'"; fail=1; }
}
edit "$work/r2.json" "$work/neg.json" 'd["quarters"][1]["wt_percent"] = -5'
expect "compare: wt% -5" 2 "quarters[1]: 'wt_percent' = -5 is not a filler content" \
    "$m" compare "$work/neg.json" "$sheet"
edit "$work/r2.json" "$work/huge.json" 'd["quarters"][2]["wt_percent"] = 1e308'
expect "compare: wt% 1e308" 2 "'wt_percent' = 1e+308" "$m" compare "$work/huge.json" "$sheet"
edit "$work/r2.json" "$work/nan.json" 'd["quarters"][0]["wt_percent"] = float("nan")'
expect "compare: wt% NaN" 2 "quarters[0]: 'wt_percent' = nan is not a number" "$m" compare "$work/nan.json" "$sheet"
edit "$work/r2.json" "$work/emb.json" 'd["end_minus_begin_wt_percent"] += 3'
expect "compare: end - begin not q4 - q1" 2 "is not quarter 4 - quarter 1" \
    "$m" compare "$work/emb.json" "$sheet"

cat >"$work/tiny.ini" <<EOF
[campaign]
name = tiny
scene = $scene
seed = 11
seeds = 1
set = numerics.scheme=stokes
set = geometry.strip_width_mm=0.75
[axis filler]
25 = filler.diameter_um=250, filler.weight_percent=25
40 = filler.diameter_um=250, filler.weight_percent=40
EOF
expect "shard 1/2" 0 "" "$m" sweep "$work/tiny.ini" --shard 1/2 --out "$work/a1.json" --quiet
expect "shard 2/2" 0 "" "$m" sweep "$work/tiny.ini" --shard 2/2 --out "$work/a2.json" --quiet
expect "merge the shards" 0 "" "$m" merge "$work/a1.json" "$work/a2.json"
edit "$work/a1.json" "$work/b1.json" 'd["jobs"][0]["wt_percent"][0] = -5'
expect "merge: wt% -5" 2 "job 0 (case '25', seed 11): 'wt_percent'[0] = -5" \
    "$m" merge "$work/b1.json" "$work/a2.json"
edit "$work/a1.json" "$work/b1.json" 'd["jobs"][0]["wt_percent"][3] = 1e308'
expect "merge: wt% 1e308" 2 "'wt_percent'[3] = 1e+308" "$m" merge "$work/b1.json" "$work/a2.json"
edit "$work/a1.json" "$work/b1.json" 'd["jobs"][0]["wt_percent"][1] = float("nan")'
expect "merge: wt% NaN" 2 "job 0 (case '25', seed 11): 'wt_percent'[1] = nan is not a number" "$m" merge "$work/b1.json" "$work/a2.json"
edit "$work/a1.json" "$work/b1.json" 'd["jobs"][0]["end_minus_begin_wt_percent"] += 1'
expect "merge: end - begin not q4 - q1" 2 "is not quarter 4 - quarter 1" \
    "$m" merge "$work/b1.json" "$work/a2.json"
edit "$work/a2.json" "$work/b2.json" 'd["cases"][0]["weight_percent"] = 30'
expect "merge: shards disagree on a case" 2 "case '25' differs" \
    "$m" merge "$work/a1.json" "$work/b2.json"
expect "merge: the other order too" 2 "case '25' differs" \
    "$m" merge "$work/b2.json" "$work/a1.json"

head -8 "$sheet" >"$work/dup.csv"
sed -n 7p "$sheet" >>"$work/dup.csv"
expect "burnoff: a duplicated row" 2 "dup.csv:9: repeats the weighings of row 7" \
    "$m" burnoff "$work/dup.csv"
head -8 "$sheet" >"$work/dup2.csv"
sed -n 7p "$sheet" | sed 's/;22,5599;/;22,5600;/' >>"$work/dup2.csv"
expect "burnoff: a specimen twice" 2 "dup2.csv:9: the same specimen as row 7" \
    "$m" burnoff "$work/dup2.csv"
head -6 "$sheet" >"$work/heavy.csv"
sed -n 7p "$sheet" | sed 's/;25,7509;/;1e308;/' >>"$work/heavy.csv"
expect "burnoff: m_sample_cup 1e308" 2 "heavy.csv:7: m_sample_cup 1e+308 g is more than" \
    "$m" burnoff "$work/heavy.csv"

# ---- 10: messages that say why
expect "inspect a directory" 2 "$work: is a directory; an input must be a regular file" "$m" inspect "$work"
expect "burnoff a directory" 2 "$work: is a directory; an input must be a regular file" "$m" burnoff "$work"
expect "convert a directory" 2 "$work: is a directory; an input must be a regular file" "$m" convert "$work" -o "$work/c.h5"
expect "run a directory" 2 "the scene file $work: is a directory; an input must be a regular file" "$m" run "$work"
if [ "$(id -u)" != 0 ]; then
    cp "$fx/plaque_20cm3s/fill_time.xml" "$work/locked.xml"
    chmod 000 "$work/locked.xml"
    expect "an unreadable file: the reason" 2 "locked.xml: cannot open: Permission denied" \
        "$m" inspect "$work/locked.xml"
else
    echo "skip unreadable file: root reads it anyway"
fi
head -c 4096 "$fx/plaque_20cm3s/plaque.h5" >"$work/cut.h5"
expect "a truncated HDF5 file" 2 "truncated (4096 bytes of the" "$m" inspect "$work/cut.h5"
head -c 3000 "$fx/burnoff/plaque_20cm3s_xlsxwriter.xlsx" >"$work/cut.xlsx"
expect "a truncated .xlsx" 2 "truncated or damaged" "$m" burnoff "$work/cut.xlsx"
python3 - "$fx/burnoff/plaque_20cm3s_xlsxwriter.xlsx" "$work/rows.xlsx" <<'EOF'
import sys, zipfile
src, dst = zipfile.ZipFile(sys.argv[1]), zipfile.ZipFile(sys.argv[2], "w")
for i in src.infolist():
    b = src.read(i.filename)
    if i.filename == "xl/worksheets/sheet1.xml":
        b = b.replace(b'<row r="2"', b'<row r="2000000"', 1)
    dst.writestr(i, b)
dst.close()
EOF
expect "a row number past the last" 2 "row number '2000000' is past the last row" \
    "$m" burnoff "$work/rows.xlsx"
head -c 300 "$work/r2.json" >"$work/cut.json"
expect "a truncated JSON" 2 "cut.json: not a whole JSON file: truncated" \
    "$m" compare "$work/cut.json" "$sheet"
lacks "no json-c internals" err "json_tokener|continue"
expect "an option without its argument" 2 "option --json needs an argument" "$m" run --json
lacks "said once" err "unknown option|requires an argument"
expect "an unknown option" 2 "unknown option '--frobnicate'" "$m" run --frobnicate
# a campaign's job stopped by SIGINT: "seed N:" once
"$m" sweep "$fx/campaigns/small.ini" --jobs 1 --json "$work/sw.json" >/dev/null 2>"$work/err" &
pid=$!
n=0
while [ $n -lt 600 ] && ! grep -q "done (case" "$work/err"; do
    sleep 0.1
    n=$((n + 1))
done
kill -INT $pid 2>/dev/null
wait $pid
rc=$?
if [ $rc = 130 ] && grep -q "stopped" "$work/err"; then
    lacks "a stopped job: its seed once" err "seed [0-9]+: seed [0-9]+"
else
    echo "skip stopped job: the campaign ended first (exit $rc)"
fi

# ---- 12: the interface
expect "--help" 0 "" "$m" --help
has "--help lists man" out "  man "
expect "man --help" 0 "" "$m" man --help
has "man --help is its usage" out "usage: moldseg man"
lacks "man --help is not the page" out '^\.TH'
expect "convert --help" 0 "" "$m" convert --help
has "convert --map names temperature" out "shear_rate, viscosity or temperature"
# shellcheck disable=SC2086
expect "run --json -" 0 "" "$m" run $short --set numerics.end_time_s=0.05 --json -
if python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$work/out" 2>/dev/null; then
    echo "ok   run --json -: standard output is the JSON alone"
else
    echo "FAIL run --json -: standard output is not JSON: $(head -c 80 "$work/out")"
    fail=1
fi
has "run --json -: the table on stderr" err "quarter  x (mm)"
expect "merge --csv -" 0 "" "$m" merge "$work/a1.json" "$work/a2.json" --csv -
if head -1 "$work/out" | grep -q '^case,'; then
    echo "ok   merge --csv -: standard output is the CSV alone"
else
    echo "FAIL merge --csv -: $(head -1 "$work/out")"
    fail=1
fi
expect "run --dry-run" 0 "" "$m" run "$fx/scenes/demo.ini" --dry-run
has "the estimate's wording" out "likely high, as those steps carry fewer beads"

exit $fail
