#!/usr/bin/env python3
"""Every record of tests/mutations/mutations.txt still applies: its find
string occurs exactly once in its file. The mutation check itself
(tests/mutations/run.sh) builds and tests each mutation and is not in CI;
this is, so that a record left behind by a change of the code it targets
fails at once instead of silently planting nothing.

usage: check_apply.py MUTATIONS_TXT SOURCE_ROOT
       check_apply.py --list MUTATIONS_TXT   (for tests/mutations/run.sh: each
           record's name, file, find, replace and pytest files, as written,
           each field ended by a NUL byte; the one reader of the table)
"""
import os
import sys


def records(path):
    rec = {}
    for line in open(path, encoding="utf-8").read().split("\n") + [""]:
        if line.startswith("#"):
            continue
        if not line.strip():
            if rec:
                yield rec
            rec = {}
            continue
        key, sep, value = line.partition(": ")
        if not sep:
            raise SystemExit(f"{path}: cannot read line: {line}")
        rec[key] = value


def unescape(s):
    return s.replace("\\\\", "\0").replace("\\n", "\n").replace("\0", "\\")


def list_records(table):
    out = sys.stdout.buffer
    for rec in records(table):
        for key in ("name", "file", "find", "replace", "pytest"):
            out.write(rec.get(key, "").encode("utf-8") + b"\0")
    return 0


def main():
    if sys.argv[1] == "--list":
        return list_records(sys.argv[2])
    table, root = sys.argv[1], sys.argv[2]
    bad = n = 0
    names = set()
    for rec in records(table):
        n += 1
        name = rec.get("name", "?")
        missing = [k for k in ("name", "file", "find", "replace") if k not in rec]
        if missing:
            print(f"{name}: no {', '.join(missing)}")
            bad += 1
            continue
        if name in names:
            print(f"{name}: named twice")
            bad += 1
        names.add(name)
        path = os.path.join(root, rec["file"])
        try:
            text = open(path, encoding="utf-8").read()
        except OSError as e:
            print(f"{name}: {rec['file']}: {e.strerror}")
            bad += 1
            continue
        count = text.count(unescape(rec["find"]))
        if count != 1:
            print(f"{name}: its find string occurs {count} times in {rec['file']} (re-target it at the code "
                  "as it is now, keeping the bug it plants)")
            bad += 1
    print(f"{n} mutations, {bad} that do not apply")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
