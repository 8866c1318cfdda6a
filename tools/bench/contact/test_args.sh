#!/bin/sh
# bench_contact refuses bad options by name (exit 2) before it runs the
# scene, and its help names the scene. Argument: the program.
set -u
prog="$1"
fail=0
refuses() {
    want="$1"
    shift
    err=$("$prog" "$@" 2>&1 >/dev/null)
    rc=$?
    if [ "$rc" -ne 2 ]; then
        echo "bench_contact $*: exit $rc, expected 2"
        fail=1
    fi
    case "$err" in
    *"bench_contact: $want"*) ;;
    *) echo "bench_contact $*: said '$err', expected '$want'"; fail=1 ;;
    esac
}
refuses "--threads needs 1 or 2" --threads 3
refuses "--steps needs a positive whole number" --steps 0
refuses "--skin-um needs a length in um, above 0" --skin-um wide
refuses "--skin-um needs a length in um, above 0" --skin-um 0
refuses "takes no arguments" everything
refuses "unknown option" --no-simd=yes
out=$("$prog" --help) || { echo "--help failed"; fail=1; }
case "$out" in
*"75 um beads on a 105 um simple cubic lattice"*"not a flow run"*) ;;
*) echo "--help does not describe the scene: $out"; fail=1 ;;
esac
exit $fail
