#!/bin/sh
# `meson install` into a DESTDIR, then the library example (docs/library.md) built
# against the installed library through pkg-config and run on the demo
# scene (a short part of the fill), and the installed program, headers and
# manual page checked. usage: install_test.sh BUILD_DIR SOURCE_DIR
set -eu
build=$1
src=$2
dest=$(mktemp -d)
trap 'rm -rf "$dest"' EXIT
meson install -C "$build" --destdir "$dest" --no-rebuild > "$dest/install.log" 2>&1 ||
    { cat "$dest/install.log"; echo "meson install failed"; exit 1; }
pc=$(find "$dest" -name moldseg.pc | head -1)
[ -n "$pc" ] || { echo "no moldseg.pc installed"; exit 1; }
for f in bin/moldseg include/moldseg/moldseg.h include/moldseg/dem.h share/man/man1/moldseg.1; do
    [ -n "$(find "$dest" -path "*/$f" | head -1)" ] || { echo "not installed: $f"; exit 1; }
done
find "$dest" -name 'libmoldseg.so*' | grep -q . || { echo "no shared library installed"; exit 1; }
find "$dest" -name 'libmoldseg.a' | grep -q . || { echo "no static library installed"; exit 1; }
grep -q '^\.TH MOLDSEG 1' "$(find "$dest" -name moldseg.1 | head -1)" || { echo "moldseg.1 is no man page"; exit 1; }
# pkg-config finds the installed copy: the sysroot prefixes its paths
export PKG_CONFIG_PATH="$(dirname "$pc")" PKG_CONFIG_SYSROOT_DIR="$dest"
cflags=$(pkg-config --cflags moldseg)
libs=$(pkg-config --libs moldseg)
echo "pkg-config: $cflags $libs"
cc -std=c11 -Wall -Werror $cflags "$src/tests/install/library_example.c" $libs -o "$dest/example"
libdir=$(dirname "$(find "$dest" -name 'libmoldseg.so.0' | head -1)")
# the example runs on the installed shared library, not the build tree's
LD_LIBRARY_PATH="$libdir" ldd "$dest/example" | grep -q "$libdir/libmoldseg.so" ||
    { echo "the example does not load the installed libmoldseg.so"; exit 1; }
LD_LIBRARY_PATH="$libdir" "$dest/example" "$src/fixtures/scenes/demo.ini" numerics.end_time_s=0.05 > "$dest/out.txt"
cat "$dest/out.txt"
grep -q "^quarter  x (mm)" "$dest/out.txt" || { echo "no report from the example"; exit 1; }
grep -q "^particles: [1-9]" "$dest/out.txt" || { echo "no beads in the example's run"; exit 1; }
# the example prints what the installed `moldseg run` prints after its
# first line, also for a scene whose keys shape the fields (continuity,
# frozen_sqrt_time off: the library applies them, not the program)
moldseg=$(find "$dest" -path '*/bin/moldseg' | head -1)
sed "s|^file = \.\./|file = $src/fixtures/|" "$src/fixtures/scenes/demo.ini" > "$dest/keys.ini"
printf 'continuity = off\nfrozen_sqrt_time = off\n' >> "$dest/keys.ini"
for scene in "$src/fixtures/scenes/demo.ini" "$dest/keys.ini"; do
    LD_LIBRARY_PATH="$libdir" "$dest/example" "$scene" numerics.end_time_s=0.05 > "$dest/lib.txt"
    "$moldseg" run "$scene" --quiet --set numerics.end_time_s=0.05 | tail -n +2 > "$dest/cli.txt"
    cmp -s "$dest/lib.txt" "$dest/cli.txt" ||
        { diff "$dest/lib.txt" "$dest/cli.txt"; echo "the example and moldseg run differ on $scene"; exit 1; }
done
cmp -s "$dest/out.txt" "$dest/lib.txt" &&
    { echo "continuity and frozen_sqrt_time off changed nothing: the check says nothing"; exit 1; }
# the library example of docs/library.md is this program, verbatim
python3 - "$src/docs/library.md" "$src/tests/install/library_example.c" <<'PY' || { echo "docs/library.md's library example differs from tests/install/library_example.c"; exit 1; }
import sys
readme, code = open(sys.argv[1]).read(), open(sys.argv[2]).read()
sys.exit(0 if "```c\n" + code + "```" in readme else 1)
PY
echo "install test: ok"
