#!/bin/sh
# Install what the build needs (Debian 12), build moldseg, and run the demo
# case on the bundled (generated) plaque export, compared with the bundled
# (generated) burnoff sheet.
set -eu
cd "$(dirname "$0")/.."
SUDO=
[ "$(id -u)" -eq 0 ] || SUDO=sudo
$SUDO apt-get update
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y $(cat tools/debian-packages.txt)
[ -d build ] || meson setup build
meson compile -C build
build/src/moldseg run fixtures/scenes/demo.ini \
    --measured fixtures/burnoff/plaque_20cm3s.csv \
    --json build/demo.json --csv build/demo.csv
echo "results: build/demo.json, build/demo.csv"
