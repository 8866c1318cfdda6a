#!/bin/sh
# moldseg fit: the identifiability test (docs/calibration.md). Sheets are
# GENERATED from `moldseg run` results at known values of one key and of
# two keys (tools/gen_burnoff: scatter sd 0.3 wt%, 3 specimens; the runs
# with seed 1001, not the campaign's 11, so the sheet's dice are not the
# fit's), on the small campaign fixtures/campaigns/fit_small.ini; `moldseg
# fit` must give back values inside their intervals, and the intervals
# must hold the truth. Then what a fit refuses before any run (exit 2).
#
# usage: fit_identifiability.sh MOLDSEG GEN_BURNOFF SOURCE_ROOT [--write]
#   --write: also (re)write fixtures/burnoff/fit_small_hold2.csv, the
#   campaign's own sheet (the one-key truth), and stop.
set -eu
moldseg="$1"
gen="$2"
src="$3"
write="${4:-}"
tmp=$(mktemp -d)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$tmp"' EXIT
fail=0
campaign="$src/fixtures/campaigns/fit_small.ini"

# The campaign's own settings (its `set =` lines) for moldseg run.
sets=$(sed -n 's/^set = \(.*\)$/--set \1/p' "$campaign")

# sheet FILE SEED NSEEDS KEY=VALUE...: a generated sheet from runs at these
# values, the quarters pooled over NSEEDS seeds from 1001 (one run carries
# the model's own noise, about 0.7-0.9 wt% a quarter here, far above the
# sheet's weighing scatter; NSEEDS runs stand for the model's expectation,
# as a lab sheet stands for the part's)
sheet() {
    out="$1"
    gseed="$2"
    nseeds="$3"
    shift 3
    extra=""
    append=""
    for kv in "$@"; do extra="$extra --set $kv"; done
    pooled="seed 1001"
    [ "$nseeds" -gt 1 ] && pooled="seeds 1001-$((1000 + nseeds)) pooled"
    for rate in 5 20; do
        # shellcheck disable=SC2086
        "$moldseg" run "$src/fixtures/scenes/plaque_${rate}cm3s.ini" $sets $extra \
            --set numerics.seed=1001 --set numerics.seeds="$nseeds" \
            --json "$tmp/truth_$rate.json" >/dev/null 2>&1
        # shellcheck disable=SC2086
        "$gen" --out "$out" $append --from "$tmp/truth_$rate.json" --scatter 0.3 \
            --specimens 3 --seed $((gseed + rate)) --mixture 25wt%-250um --rate "$rate"
        echo "# the rows above: GENERATED (not measured): moldseg run $(basename "$campaign")'s case $rate cm3/s at $* with $pooled, then tools/gen_burnoff --scatter 0.3 --specimens 3 --seed $((gseed + rate))" >> "$out"
        append=--append
    done
}

# campaign_with SHEET: the fixture campaign against SHEET, paths absolute
campaign_with() {
    sed -e "s#\.\./scenes/#$src/fixtures/scenes/#" -e "s#^measured = .*#measured = $1#" \
        "$campaign"
}

if [ "$write" = "--write" ]; then
    rm -f "$src/fixtures/burnoff/fit_small_hold2.csv"
    sheet "$src/fixtures/burnoff/fit_small_hold2.csv" 26000 1 numerics.tearout_hold_c=2
    echo "wrote $src/fixtures/burnoff/fit_small_hold2.csv"
    exit 0
fi

# check JSON KEY=TRUTH...: every value inside its interval, every truth too
check() {
    python3 - "$@" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
truth = dict(kv.split("=") for kv in sys.argv[2:])
bad = 0
for p in r["parameters"]:
    t = float(truth[p["key"]])
    ok = p["low"] <= p["value"] <= p["high"] and p["low"] <= t <= p["high"]
    print("%s: %s = %.4g in [%.4g, %.4g], truth %g" % ("ok" if ok else "FAIL", p["key"],
          p["value"], p["low"], p["high"], t))
    bad |= not ok
if not r["identified"]:
    print("FAIL: not identified"); bad = 1
print("RMSE %.4f wt%%, %d evaluations" % (r["rmse_wt_percent"], r["evaluations"]))
sys.exit(bad)
PY
}

# 1. one key: numerics.tearout_hold_c = 2, two seeds (with one, a left-out
# case's prediction, one run of a chaotic DEM on ~300 beads a quarter,
# jittered its RMSE by a third between the refits below: the roll in one
# implicit step, docs/tearout.md)
sheet "$tmp/one.csv" 26000 1 numerics.tearout_hold_c=2
campaign_with "$tmp/one.csv" | sed "s/^seeds = 1$/seeds = 2/" > "$tmp/one.ini"
# (with leave-one-out, the evaluations' CSV and the plot)
"$moldseg" fit "$tmp/one.ini" --param numerics.tearout_hold_c=0.1:10 --jobs 2 --quiet \
    --holdout loo --json "$tmp/one.json" --csv "$tmp/one_evaluations.csv" \
    --plot "$tmp/one.png" > "$tmp/one.txt"
check "$tmp/one.json" numerics.tearout_hold_c=2 || fail=1
python3 - "$tmp/one.json" "$tmp/one_evaluations.csv" <<'PY' || fail=1
import csv, json, math, sys
r = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
ok = r["holdout"] == "loo-surface" and math.isfinite(r["held_out_rmse_wt_percent"])
ok = ok and all(len(c["held_out_values"]) == 1 for c in r["cases"])
ok = ok and len(rows) == r["evaluations"]
ok = ok and {x["phase"] for x in rows} >= {"search", "interval", "predict"}
print("%s: held out %.4f wt%% beside %.4f in sample; %d evaluations in the CSV" %
      ("ok" if ok else "FAIL", r["held_out_rmse_wt_percent"], r["rmse_wt_percent"], len(rows)))
sys.exit(not ok)
PY
[ -s "$tmp/one.png" ] || { echo "FAIL: no plot"; fail=1; }

# The cheap leave-one-out (--holdout loo: the other cases' response
# surface, then one run of the left-out case) against the exact refits
# (--holdout loo-refit): a refit from the surface within the width of the
# fit's interval of the exact one (in log x: the key is searched on a log
# scale; the two differ by the runs' jitter, the exact refit being the
# best single run of a search: case 5's at 0.27 and 0.79 of the width,
# case 20's at 0.11 and 0.40, in the draws of 2026-12-24's fourth and
# fifth stops; a refit at a bound of the search is 1.7 widths off),
# the held-out RMSEs within two standard errors of a difference of two
# RMSEs over the N held-out quarters, 2 s / sqrt(N), s the fit's own error
# of a quarter (interval_sigma_wt_percent; an RMSE over N quarters of error
# s has a standard error of about s / sqrt(2 N); the two share the sheet,
# so their difference varies less than that and the bound is generous):
# each case's prediction is one run of a chaotic DEM. (The test had 25 % of each other; on the draws of
# 2026-12-25, first seeds 11, 12 and 13, the two differed by 0.26, 0.07
# and 0.21 wt% with s 0.89, 0.81 and 0.67, so that 25 % failed two of
# three; the search's runs by its bounds, where a refit gone wrong would
# predict, have RMSEs of 1.6-2.8 wt%.)
# At least one case from the surface, and fewer runs after the fit than
# the exact refits took.
"$moldseg" fit "$tmp/one.ini" --param numerics.tearout_hold_c=0.1:10 --jobs 2 --quiet \
    --holdout loo-refit --json "$tmp/one_refit.json" --csv "$tmp/one_refit.csv" > /dev/null
python3 - "$tmp/one.json" "$tmp/one_evaluations.csv" "$tmp/one_refit.json" \
    "$tmp/one_refit.csv" <<'PY' || fail=1
import csv, json, math, sys
cheap, exact = json.load(open(sys.argv[1])), json.load(open(sys.argv[3]))
def loo_runs(path):
    return sum(x["phase"] in ("holdout", "predict") for x in csv.DictReader(open(path)))
n_cheap, n_exact = loo_runs(sys.argv[2]), loo_runs(sys.argv[4])
p = exact["parameters"][0]
width = math.log(p["high"] / p["low"])
ok = exact["holdout"] == "loo-refit" and exact["holdout_refits"] == len(exact["cases"])
ok = ok and cheap["holdout_refits"] < len(cheap["cases"])
for c, e in zip(cheap["cases"], exact["cases"]):
    moved = abs(math.log(c["held_out_values"][0] / e["held_out_values"][0]))
    good = c["held_out_from"] == "refit" or moved <= width
    print("%s: case %s: %s %.4g, exact refit %.4g (%.2f of the interval)" %
          ("ok" if good else "FAIL", c["case"], c["held_out_from"], c["held_out_values"][0],
           e["held_out_values"][0], moved / width))
    ok = ok and good
a, b = cheap["held_out_rmse_wt_percent"], exact["held_out_rmse_wt_percent"]
tol = 2 * cheap["interval_sigma_wt_percent"] / math.sqrt(cheap["held_out_quarters"])
ok = ok and abs(a - b) <= tol and n_cheap < n_exact
print("%s: held out %.4f wt%% (loo, %d runs after the fit, %d of %d cases refitted) beside "
      "%.4f (loo-refit, %d runs), within %.4f" % ("ok" if ok else "FAIL", a, n_cheap,
      cheap["holdout_refits"], len(cheap["cases"]), b, n_exact, tol))
sys.exit(not ok)
PY

# Ctrl-C: the best point so far written, exit 130
rc=0
"$moldseg" fit "$tmp/one.ini" --param numerics.tearout_hold_c=0.1:10 --jobs 2 \
    --json "$tmp/stopped.json" > /dev/null 2> "$tmp/stopped.err" &
pid=$!
n=0
while ! grep -q "evaluation 3 " "$tmp/stopped.err" && [ $n -lt 600 ]; do
    sleep 0.1
    n=$((n + 1))
done
kill -INT $pid
wait $pid || rc=$?
if [ $rc -eq 130 ] && grep -q '"stopped": *true' "$tmp/stopped.json"; then
    echo "ok: Ctrl-C after 3 evaluations: exit 130, the best point so far written"
else
    echo "FAIL: Ctrl-C: exit $rc, $(cat "$tmp/stopped.err" | tail -2)"
    fail=1
fi

# 2. two keys of two mechanisms: the front's hold on the roll, and theta's
# fall at low shear rates (numerics.theta_shear_rate_1_s = 300: a shallower
# embedding holds below it, more so at 5 cm3/s than at 20). (The two
# tear-out constants together are not: docs/calibration.md.)
sheet "$tmp/two.csv" 27000 6 numerics.tearout_hold_c=2 numerics.theta_shear_rate_1_s=300
# six seeds: their standard error enters s (with one, the simulation's
# own error is known only through the misfit of eight quarters), and
# theta's weak response stands out of the chaos of a new draw: with two
# seeds this fit was identified on one draw of every run's chaos and not
# on the next (the bead arrays' sort, [numerics] sort_every, made a new
# one; docs/calibration.md); with three the theta interval was the whole
# bounds; with four, after the stokes sweeps' far-pushed beads were given
# new pairs without a rebuild (2026-12-24: the sorts fall on other steps,
# a new draw), tearout_hold_c came out 0.80 in [0.35, 1.81], truth 2
# outside; six identified both (1.62 in [0.79, 3.34], theta 162 in [43, 607])
# on that draw. On the draw after the sweeps' new pairs were swept
# (2026-12-25) six did not: against a sheet from one run (seed 1001 alone)
# the fit came out 0.13 in [0.10, 0.81], truth 2 outside, and with first
# seeds 12 and 13 not identified (ten seeds: not identified with 11,
# 0.75 in [0.10, 6.46] with 12); the sheet's one run
# carries the model's own noise of a quarter, which the fit then chases.
# With the sheet pooled over six seeds all three draws hold both truths:
# 1.85 / 1.87 / 1.83 in about [1.25, 2.75], theta 402 / 382 / 380 in about
# [150, 1000].
campaign_with "$tmp/two.csv" | sed "s/^seeds = 1$/seeds = 6/" > "$tmp/two.ini"
"$moldseg" fit "$tmp/two.ini" --param numerics.tearout_hold_c=0.1:10 \
    --param numerics.theta_shear_rate_1_s=30:3000 --jobs 2 --quiet --json "$tmp/two.json" \
    --csv "$tmp/two_evaluations.csv" > "$tmp/two.txt"
check "$tmp/two.json" numerics.tearout_hold_c=2 numerics.theta_shear_rate_1_s=300 || fail=1

# 2b. the same fit against the sheet from one run (seed 1001 alone, above):
# the search's best lies by the truths (2.22, 252 on the draw of
# 2026-12-25), but the surfaces fitted around it put their minimum beyond
# the runs they were fitted to, twice, and until 2026-12-25 the fit
# reported that extrapolation as identified (0.13 in [0.10, 0.81], truth 2
# outside, its own run at 1.16 wt% against the search's best 0.61). A fit
# must now be identified with both truths inside, or not identified with
# its reason and the search's best point (the least RMSE of its runs).
sheet "$tmp/two1.csv" 27000 1 numerics.tearout_hold_c=2 numerics.theta_shear_rate_1_s=300
campaign_with "$tmp/two1.csv" | sed "s/^seeds = 1$/seeds = 6/" > "$tmp/two1.ini"
"$moldseg" fit "$tmp/two1.ini" --param numerics.tearout_hold_c=0.1:10 \
    --param numerics.theta_shear_rate_1_s=30:3000 --jobs 2 --quiet --json "$tmp/two1.json" \
    --csv "$tmp/two1_evaluations.csv" > "$tmp/two1.txt"
python3 - "$tmp/two1.json" "$tmp/two1_evaluations.csv" <<'PY' || fail=1
import csv, json, sys
r = json.load(open(sys.argv[1]))
runs = [float(x["rmse_wt_percent"]) for x in csv.DictReader(open(sys.argv[2]))  # (6 decimals)
        if x["phase"] == "search"]
truth = {"numerics.tearout_hold_c": 2.0, "numerics.theta_shear_rate_1_s": 300.0}
if r["identified"]:
    ok = all(p["low"] <= truth[p["key"]] <= p["high"] for p in r["parameters"])
    what = "identified, the truths %s" % ("inside" if ok else "OUTSIDE")
else:
    ok = bool(r["not_identified_because"]) and abs(r["rmse_wt_percent"] - min(runs)) < 1e-5
    what = "not identified (%s), at the search's best %.4f wt%% (least of its runs %.4f)" % (
        r["not_identified_because"], r["rmse_wt_percent"], min(runs))
print("%s: one-run sheet: %s; %s" % ("ok" if ok else "FAIL", what, ", ".join(
    "%s = %.4g" % (p["key"], p["value"]) for p in r["parameters"])))
sys.exit(not ok)
PY

# 3. refused before any run, exit 2, nothing written
refuse() {
    what="$1"
    shift
    rc=0
    "$moldseg" fit "$@" --json "$tmp/refused.json" > /dev/null 2> "$tmp/err.txt" || rc=$?
    if [ "$rc" -ne 2 ] || [ -e "$tmp/refused.json" ] || grep -q "evaluation" "$tmp/err.txt"; then
        echo "FAIL: $what: exit $rc (want 2, nothing run or written): $(cat "$tmp/err.txt")"
        fail=1
    else
        echo "ok: $what refused: $(cat "$tmp/err.txt")"
    fi
}
refuse "a key that is not a real number" "$tmp/one.ini" --param numerics.seeds=1:3
refuse "a text key" "$tmp/one.ini" --param numerics.scheme=1:3
refuse "no such key" "$tmp/one.ini" --param numerics.hold=1:3
refuse "bounds reversed" "$tmp/one.ini" --param numerics.tearout_hold_c=10:0.1
refuse "bounds outside the key's range" "$tmp/one.ini" --param numerics.tearout_hold_c=0:10
refuse "theta past 2 radii" "$tmp/one.ini" --param numerics.theta=0.5:2.5
refuse "bounds not numbers" "$tmp/one.ini" --param numerics.tearout_hold_c=a:b
refuse "the same key twice" "$tmp/one.ini" --param numerics.tearout_hold_c=0.1:10 \
    --param numerics.tearout_hold_c=1:2
# a case without a measurement: the 80 cm3/s case has no sheet
{ campaign_with "$tmp/one.csv" | sed -e '/^measured = /d' \
      -e "s#^5 = scene=\(.*\)#5 = scene=\1, measured=$tmp/one.csv#"; } > "$tmp/unmeasured.ini"
refuse "a case without a measurement" "$tmp/unmeasured.ini" --param numerics.tearout_hold_c=0.1:10
# fewer quarters than parameters: a sheet of one specimen of one quarter
{ sed -n '1,/^sample;/p' "$tmp/one.csv"; grep -m1 ';1;.*;5;' "$tmp/one.csv"; } > "$tmp/q1.csv"
{ campaign_with "$tmp/q1.csv" | sed -e '/^20 = /d'; } > "$tmp/q1.ini"
refuse "fewer quarters than parameters" "$tmp/q1.ini" --param numerics.tearout_hold_c=0.1:10 \
    --param numerics.tearout_melt_c=0.1:10
exit $fail
