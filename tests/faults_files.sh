#!/bin/sh
# Faults outside the input, on files, disks and inputs (docs/reliability.md
# "Files, disk and inputs"; issue 27): a full disk under every writer,
# endless and huge inputs, one file named twice among the outputs, a
# refused or failed command's outputs, a double SIGINT, crafted HDF5.
# Usage: faults_files.sh MOLDSEG FIXTURES [FINDINGS]. No root needed: a full
# disk is a file-size limit (ulimit -f) with SIGXFSZ ignored, so that a
# write past it fails with EFBIG as on a full disk; a small tmpfs is tried
# as well when the test runs as root and may mount (skipped otherwise).
# Every case prints "ok" or "FAIL"; the exit status is the count of FAILs.
set -u
BIN=$1
FIX=$2
FINDINGS=${3:-$(dirname "$0")/fuzz/findings}
case $BIN in /*) ;; *) BIN=$PWD/$BIN ;; esac
case $FIX in /*) ;; *) FIX=$PWD/$FIX ;; esac
case $FINDINGS in /*) ;; *) FINDINGS=$PWD/$FINDINGS ;; esac
T=$(mktemp -d "${TMPDIR:-/tmp}/faults_files.XXXXXX")
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
fails=0
E="$FIX/plaque_20cm3s"
EXPORT="$E/fill_time.csv $E/velocity.csv $E/frozen.csv"
SCENE="$FIX/scenes/demo.ini"
# a short run (0.05 s of the fill, coarse beads; under a second)
SHORT="--quiet --set geometry.strip_width_mm=0.75 --set filler.diameter_um=250
       --set numerics.scheme=stokes --set numerics.end_time_s=0.05"

# 1 GB of address space for the memory-bound cases; not under
# AddressSanitizer, whose shadow memory alone reserves terabytes of it
vlimit() { ulimit -v 1000000; }
if ldd "$BIN" 2>/dev/null | grep -q libasan; then
    vlimit() { :; }
    echo "note: a sanitizer build: the memory-bound cases run without the 1 GB limit"
fi

ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; fails=$((fails + 1)); }
# $1: what; $2: exit status; $3: the message expected in err (grep -F)
refused() {
    if [ "$2" -ne 0 ] && [ "$2" -lt 128 ] && grep -qF -- "$3" err; then
        ok "$1 (exit $2)"
    else
        fail "$1: exit $2, wanted a refusal (not a crash) with '$3'; stderr:"
        sed 's/^/     /' err | head -5
    fi
}
# nothing left of a failed or refused output: no temporary file, none of
# the named files
left_none() {
    what=$1
    shift
    found=$(ls -A | grep -E '\.tmp\.' || true)
    for f in "$@"; do
        [ -e "$f" ] && found="$found $f"
    done
    if [ -n "$found" ]; then
        fail "$what: left behind:$found"
    else
        ok "$what: nothing left behind"
    fi
}
# with a file-size limit of $1 KiB (SIGXFSZ ignored: writes fail with EFBIG)
full_disk() {
    lim=$1
    shift
    (trap '' XFSZ; ulimit -f "$lim"; "$@") >out 2>err
}

# ---- 1. a full disk under every HDF5 writer, and 8. no partial set ----------
"$BIN" convert $EXPORT -o old.h5 --xdmf old.xmf --quiet >/dev/null 2>&1
cp old.h5 old.h5.copy
cp old.xmf old.xmf.copy
full_disk 100 "$BIN" convert $EXPORT -o old.h5 --xdmf old.xmf --quiet
refused "full disk: convert -o" $? "cannot write"
if cmp -s old.h5 old.h5.copy && cmp -s old.xmf old.xmf.copy; then
    ok "full disk: convert -o: the old cache and sidecar kept"
else
    fail "full disk: convert -o: the old cache or sidecar changed"
fi
rm -f old.h5 old.xmf old.h5.copy old.xmf.copy
left_none "full disk: convert -o" new.h5

for o in "--particles p.h5" "--checkpoint k.h5 --checkpoint-every 0.02" "--content-map m.h5" \
         "--plot q.png"; do
    full_disk 40 "$BIN" run "$SCENE" $SHORT --json j.json --csv j.csv $o
    rc=$?
    want="cannot write"
    [ "$o" = "--plot q.png" ] && want="q.png" # PLplot's own failure, named
    refused "full disk: run $o" $rc "$want"
    left_none "full disk: run --json --csv $o" j.json j.csv p.h5 p.xmf k.h5 m.h5 m.xmf q.png
    rm -f j.json j.csv p.h5 p.xmf k.h5 m.h5 m.xmf q.png ./*.tmp.*
done
# the last output of a set fails after the first ones were written: the JSON
# (10 kB) fits the limit, the content map's file (66 kB) does not
full_disk 30 "$BIN" run "$SCENE" $SHORT --json j.json --content-map m.h5
refused "full disk: run --json (fits) --content-map (does not)" $? "cannot write"
left_none "run --json --content-map, the map failing" j.json m.h5 m.xmf

# a real full file system, when this test may mount one
if [ "$(id -u)" = 0 ] && mkdir tmpfs && mount -t tmpfs -o size=64k tmpfs tmpfs 2>/dev/null; then
    "$BIN" convert $EXPORT -o tmpfs/c.h5 --quiet >out 2>err
    refused "full tmpfs (64 KiB): convert -o" $? "cannot write"
    n=$(ls -A tmpfs | wc -l)
    [ "$n" -eq 0 ] && ok "full tmpfs: nothing left" || fail "full tmpfs: left $(ls -A tmpfs)"
    umount tmpfs
else
    echo "skip full tmpfs (not root, or no mount here)"
fi

# ---- 2. endless, huge and non-regular inputs --------------------------------
# /dev/zero in bounded memory (1 GB of address space), refused at once
(vlimit; timeout -k 5 20 "$BIN" inspect /dev/zero) >out 2>err
refused "inspect /dev/zero under 1 GB of address space" $? "is a device"
mkfifo fifo
timeout -k 5 10 "$BIN" convert fifo -o c.h5 >out 2>err
refused "a FIFO as an export (convert)" $? "is a FIFO"
timeout -k 5 10 "$BIN" inspect fifo >out 2>err
refused "a FIFO to inspect" $? "is a FIFO"
timeout -k 5 10 "$BIN" burnoff fifo >out 2>err
refused "a FIFO as a burnoff sheet" $? "is a FIFO"
timeout -k 5 10 "$BIN" run fifo >out 2>err
refused "a FIFO as a scene" $? "is a FIFO"
timeout -k 5 10 "$BIN" compare fifo >out 2>err
[ $? -ne 124 ] && ok "a FIFO to compare does not block" || fail "a FIFO to compare blocks"
timeout -k 5 10 "$BIN" merge fifo >out 2>err
refused "a FIFO as a shard" $? "is a FIFO"
timeout -k 5 10 "$BIN" burnoff . >out 2>err
refused "a directory as a burnoff sheet" $? "is a directory"
# a file over the stated cap (1 GiB; sparse, no disk used), refused unread
truncate -s 1100M huge.csv
(vlimit; timeout -k 5 20 "$BIN" burnoff huge.csv) >out 2>err
refused "burnoff on a 1.1 GB file" $? "larger than the 1024 MiB"
# binary under the cap: refused after its first 64 KiB, in bounded memory
truncate -s 900M zeros.csv
(vlimit; timeout -k 5 20 "$BIN" inspect zeros.csv) >out 2>err
refused "inspect a 900 MB file of NUL bytes under 1 GB" $? "NUL"
rm -f huge.csv zeros.csv

# ---- 3. one file named twice among the outputs (before any work) ------------
touch exists.json
ln exists.json hard.json
ln -s exists.json sym.json
mkdir sub
for pair in "--json same.json --csv ./same.json" \
            "--json same.json --csv $T/same.json" \
            "--json same.json --csv sub/../same.json" \
            "--json exists.json --csv sym.json" \
            "--json exists.json --csv hard.json" \
            "--json x.h5 --checkpoint ./x.h5" \
            "--json p.h5 --particles ./p.h5" \
            "--json p.xmf --particles p.h5" \
            "--csv m.xmf --content-map ./m.h5" \
            "--plot a.png --map-plot ./a.png"; do
    "$BIN" run "$SCENE" $SHORT $pair >out 2>err
    refused "run $pair" $? "the same file"
done
left_none "run, outputs named twice" same.json x.h5 p.h5 p.xmf m.h5 m.xmf a.png
[ -s exists.json ] && fail "run: exists.json written" || ok "run: exists.json untouched"
"$BIN" sweep "$FIX/campaigns/small.ini" --csv t.csv --json ./t.csv >out 2>err
refused "sweep --csv t.csv --json ./t.csv" $? "the same file"
"$BIN" merge exists.json --csv t.csv --json "$T/t.csv" >out 2>err
refused "merge --csv t.csv --json ABSOLUTE/t.csv" $? "the same file"
"$BIN" burnoff "$FIX/burnoff/plaque_20cm3s.csv" --json b.json --csv ./b.json >out 2>err
refused "burnoff --json b.json --csv ./b.json" $? "the same"
left_none "sweep, merge, burnoff: outputs named twice" t.csv b.json

# ---- 4. a refused convert leaves an existing cache --------------------------
"$BIN" convert $EXPORT -o c.h5 --quiet >/dev/null 2>&1
cp c.h5 c.h5.copy
touch -d '2000-01-01' c.h5
"$BIN" convert $EXPORT -o c.h5 --xdmf ./c.h5 --quiet >out 2>err
refused "convert -o c.h5 --xdmf ./c.h5" $? "is the cache"
if cmp -s c.h5 c.h5.copy && [ -z "$(find c.h5 -newer c.h5.copy)" ]; then
    ok "convert refused: the existing cache is not replaced"
else
    fail "convert refused: the existing cache was replaced"
fi
rm -f c.h5 c.h5.copy

# ---- 9. a long value's reason, a double SIGINT ------------------------------
long=$(printf '%03000d' 0)
"$BIN" run "$SCENE" --dry-run --set "case.name=$long" >out 2>err
refused "--set with a 3,000-character value" $? "longer than 127 characters"
# ten double SIGINTs at different moments of a run writing checkpoints and
# the particles file on two threads: no temporary file left by any
i=0
while [ $i -lt 10 ]; do
    "$BIN" run "$SCENE" $SHORT --set numerics.seeds=2 --set numerics.threads=2 \
        --set numerics.end_time_s=0.3 --checkpoint k.h5 --checkpoint-every 0.001 \
        --particles p.h5 --json j.json >/dev/null 2>&1 &
    pid=$!
    sleep "0.$((i * 7 % 10))"
    kill -INT $pid 2>/dev/null
    kill -INT $pid 2>/dev/null
    wait $pid
    i=$((i + 1))
done
tmps=$(ls -A | grep -E '\.tmp\.' || true)
[ -z "$tmps" ] && ok "ten double SIGINTs: no temporary file left" \
    || fail "double SIGINT left: $tmps"
rm -f k.h5 p.h5 p.xmf j.json

# ---- 11. crafted HDF5 files: no crash inside libhdf5 -------------------------
for f in "$FINDINGS"/*.h5; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    # no crash but 2 GB and seconds in libhdf5 (twice here): not for the suite
    case $name in *-rss.h5) echo "skip $name (memory, not a crash)"; continue ;; esac
    for cmd in "convert --format hdf5 $f -o out.h5" "inspect $f"; do
        timeout -k 5 120 "$BIN" $cmd >out 2>err
        rc=$?
        if [ $rc -ne 0 ] && [ $rc -lt 124 ]; then
            ok "$name: ${cmd%% *} refused (exit $rc)"
        elif [ $rc -eq 0 ] && [ "${cmd%% *}" = inspect ]; then
            ok "$name: inspect ended (exit 0)"
        else
            fail "$name: ${cmd%% *}: exit $rc"
            sed 's/^/     /' err | head -3
        fi
    done
done
f="$FINDINGS/h5-libhdf5-chunk-dim-fpe.h5"
if [ -e "$f" ]; then
    "$BIN" inspect "$f" >out 2>err
    refused "a crash inside libhdf5 named (inspect)" $? \
        "the HDF5 library failed reading this file (damaged or crafted"
fi
rm -f out.h5

echo "$fails failed"
exit $((fails > 125 ? 125 : fails))
