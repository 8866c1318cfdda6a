#!/usr/bin/env python3
"""Pairs of source files that call each other (a loop in the house).

    tools/diagnostics/call_loops.py src/

For every .c file under the folder: the ms_* functions (and const part
tables) it defines, and the ms_* names it uses. Two files that each use
something the other defines are a loop; each is printed with a few of the
names on either side. Exits 1 when there is one, 0 when there is none.
Calls through a part's table (a scheme's hooks, an importer's read) are
not seen: those are the way down that a table gives, not a loop.
"""
import glob
import itertools
import re
import sys


def main(top):
    files = sorted(glob.glob(top + '/**/*.c', recursive=True))
    defs, refs = {}, {}
    for f in files:
        s = re.sub(r'/\*.*?\*/', '', open(f, encoding='utf-8').read(), flags=re.S)
        d = set(re.findall(r'^(?:[a-z_ ]+[ \*]+)?(ms_\w+)\s*\([^;]*?\)\s*\{', s, flags=re.M | re.S))
        d |= set(re.findall(r'^const struct \w+ (ms_\w+) =', s, flags=re.M))
        defs[f] = d
        refs[f] = set(re.findall(r'\b(ms_\w+)\b', s))
    owner = {}
    for f, d in defs.items():
        for x in d:
            owner.setdefault(x, f)
    dep = {f: {owner[x] for x in refs[f] if x in owner and owner[x] != f} for f in files}
    loops = 0
    for a, b in itertools.combinations(files, 2):
        if b in dep[a] and a in dep[b]:
            ab = sorted(x for x in refs[a] if owner.get(x) == b)[:4]
            ba = sorted(x for x in refs[b] if owner.get(x) == a)[:4]
            print(f"loop: {a} uses {', '.join(ab)}; {b} uses {', '.join(ba)}")
            loops += 1
    print(f"{len(files)} files, {loops} loops")
    return 1 if loops else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else 'src'))
