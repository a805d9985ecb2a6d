#!/usr/bin/env python3
"""The shared library exports exactly the symbols lib/vrc.map lists.

usage: check_symbols.py LIBVRC.so lib/vrc.map
"""
import re
import subprocess
import sys


def exported(lib):
    out = subprocess.run(["nm", "-D", "--defined-only", lib], check=True,
                         capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[1] in "TDBRVW":
            names.add(parts[2].split("@")[0])
    # the version node itself shows up as an absolute symbol
    return {n for n in names if not n.startswith("VRC_")}


def listed(map_path):
    text = re.sub(r"/\*.*?\*/", "", open(map_path).read(), flags=re.S)
    names = set()
    # every version node's global list, up to its local: or its closing brace
    for block in re.findall(r"global:(.*?)(?:local:|})", text, flags=re.S):
        names.update(n.strip() for n in block.split(";") if n.strip())
    return names


def main():
    lib, map_path = sys.argv[1], sys.argv[2]
    have, want = exported(lib), listed(map_path)
    ok = True
    for name in sorted(have - want):
        print(f"exported but not in {map_path}: {name}")
        ok = False
    for name in sorted(want - have):
        print(f"in {map_path} but not exported: {name}")
        ok = False
    bad = sorted(n for n in have if not n.startswith("vrc_"))
    for name in bad:
        print(f"exported symbol outside the vrc_ namespace: {name}")
        ok = False
    print(f"{len(have)} exported symbols, {len(want)} listed: {'OK' if ok else 'MISMATCH'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
