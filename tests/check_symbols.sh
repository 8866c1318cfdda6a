#!/bin/sh
# The library exports exactly what its public headers declare MS_API:
# every defined global symbol of libmoldseg with default visibility starts
# with ms_ and is named in include/moldseg/, and the private ones (src/)
# are hidden. Arguments: the static library, the public include folder.
set -u
lib="$1"
inc="$2"
command -v readelf >/dev/null 2>&1 || { echo "readelf not found"; exit 77; }
# readelf -sW: Num Value Size Type Bind Vis Ndx Name
# (symbols of the compiler's own, such as AddressSanitizer's __odr_asan.*,
# start with two underscores and are not ours)
syms() {
    readelf -sW "$lib" | awk -v vis="$1" '$5 == "GLOBAL" && $7 != "UND" && $6 == vis &&
        ($4 == "FUNC" || $4 == "OBJECT") && $8 !~ /^__/ {print $8}' | sort -u
}
exported=$(syms DEFAULT)
hidden=$(syms HIDDEN)
fail=0
n_exp=0
for s in $exported; do
    n_exp=$((n_exp + 1))
    case "$s" in
    ms_bench_*) echo "a benchmark exported (it lives in tools/bench/): $s"; fail=1; continue ;;
    ms_*) ;;
    *) echo "exported without the ms_ prefix: $s"; fail=1; continue ;;
    esac
    if ! grep -Eq "MS_API.*[^a-z_0-9]$s[^a-z_0-9]" "$inc"/moldseg/*.h; then
        echo "exported but not declared MS_API in $inc/moldseg: $s"
        fail=1
    fi
done
n_hid=0
for s in $hidden; do
    n_hid=$((n_hid + 1))
    if grep -Eq "MS_API.*[^a-z_0-9]$s[^a-z_0-9]" "$inc"/moldseg/*.h; then
        echo "declared MS_API but hidden: $s"
        fail=1
    fi
done
# the check must see both kinds, or it says nothing
[ "$n_exp" -gt 20 ] || { echo "only $n_exp exported symbols found"; fail=1; }
[ "$n_hid" -gt 10 ] || { echo "only $n_hid hidden symbols found (is visibility hidden?)"; fail=1; }
for s in ms_dem_pairs_rebuild ms_dem_fountain_map ms_sim_add_particle; do
    echo "$exported" | grep -qx "$s" && { echo "private symbol exported: $s"; fail=1; }
done
echo "$n_exp exported, $n_hid hidden"
exit $fail
