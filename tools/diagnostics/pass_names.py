#!/usr/bin/env python3
"""Names for the pass lines of a build with pass_waits.patch: reads its
stderr and prints each `diag pass OFFSET ...` line with the function at
ms_pool_run + OFFSET (from `nm BINARY`); the serial lines as they are.

usage: tools/diagnostics/pass_names.py BINARY < STDERR
"""
import subprocess
import sys

syms, base = {}, None
for line in subprocess.run(["nm", sys.argv[1]], capture_output=True, text=True,
                           check=True).stdout.splitlines():
    f = line.split()
    if len(f) == 3:
        syms[int(f[0], 16)] = f[2]
        if f[2] == "ms_pool_run":
            base = int(f[0], 16)
if base is None:
    sys.exit("pass_names: no ms_pool_run in %s" % sys.argv[1])
for line in sys.stdin:
    f = line.split()
    if f[:2] == ["diag", "pass"]:
        name = syms.get(base + int(f[2]), f[2])
        print("pass %-16s %s" % (name, " ".join(f[5:])))
    elif f[:2] == ["diag", "serial"]:
        print(line.rstrip())
