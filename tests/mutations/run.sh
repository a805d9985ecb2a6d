#!/usr/bin/env bash
# tests/mutations/run.sh - the mutation check (not in CI): plant each bug of
# tests/mutations/mutations.txt in a copy of the tree, one at a time,
# rebuild, run the fast suites and report which test caught it.
#
#   tests/mutations/run.sh [NAME...]     (default: every mutation)
#
# The copy lives in a temporary folder (removed on exit), so a mutation is
# never left in the source. Per mutation: meson's unit, fuzz (corpus
# replay) and cpp (GLM reference) suites, then the pytest files the
# mutation names (default bindings/python/tests/test_render.py, with the
# checkout's .venv when there is one). Prints a table (mutation, file,
# caught by: the first failing tests in the order they finished, or NOT
# CAUGHT / did not apply / build failed) and exits 1 unless every mutation
# was caught. Takes about 15 s per mutation on an idle 2-core machine.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
table=${MUTATIONS_FILE:-$here/mutations.txt}
default_pytest=bindings/python/tests/test_render.py
python=python3
[ -x "$root/.venv/bin/python" ] && python=$root/.venv/bin/python

work=$(mktemp -d /tmp/vrc-mutations.XXXXXX)
trap 'rm -rf "$work"' EXIT INT TERM
src=$work/src
mkdir -p "$src" "$work/pristine"

# The tree as it is (tracked and new files, not the ignored build folders).
(cd "$root" && git ls-files -z -co --exclude-standard | tar --null -T - -cf -) | tar -xf - -C "$src"
echo "== building a copy of the tree in $work"
meson setup "$work/build" "$src" -Dbuildtype=debugoptimized -Ddata_dir="$root/../shared/data" >"$work/setup.log" 2>&1 ||
    { cat "$work/setup.log"; exit 2; }
ninja -C "$work/build" >"$work/ninja.log" 2>&1 || { tail -30 "$work/ninja.log"; exit 2; }

# Runs the suites; prints the first failing test, or nothing when all pass.
run_suites() { # PYTEST_FILES...
    local out first
    out=$(meson test -C "$work/build" --no-rebuild --suite unit --suite fuzz --suite cpp 2>&1 || true)
    first=$(echo "$out" | sed -n 's/^ *[0-9]*\/[0-9]* [^ ]* \/ \([^ ]*\) *\(FAIL\|TIMEOUT\|ERROR\).*/\1/p' |
        awk 'NR <= 3 { printf "%s%s", sep, $0; sep = ", " } END { if (NR > 3) printf " (+%d more)", NR - 3 }')
    if [ -n "$first" ]; then
        echo "meson: $first"
        return
    fi
    if [ $# -gt 0 ] && "$python" -c 'import pytest, numpy, cffi' 2>/dev/null; then
        out=$(cd "$src" && VRC_LIBRARY="$work/build/lib/libvrc.so" PYTHONPATH="$src/bindings/python" \
            VRC_BUILD_DIR="$work/build" VRC_DATA_DIR="$root/../shared/data" \
            "$python" -m pytest -q -x -p no:cacheprovider "$@" 2>&1 || true)
        first=$(echo "$out" | sed -n 's/^FAILED \([^ ]*\).*/\1/p' | head -1)
        [ -z "$first" ] && echo "$out" | grep -q -E '[0-9]+ (failed|error)' && first="pytest (see output)"
        [ -n "$first" ] && echo "pytest: $first"
    fi
    return 0
}

# Apply (or, with --check, only test) a record's find -> replace.
apply() { # FILE FIND REPLACE [--check]
    HERE="$here" "$python" - "$@" <<'EOF'
import os, sys
sys.path.insert(0, os.environ["HERE"])
from check_apply import unescape  # the table's escapes, read as mutations_apply reads them
path, find, repl = sys.argv[1], sys.argv[2], sys.argv[3]
find, repl = unescape(find), unescape(repl)
try:
    text = open(path).read()
except OSError as e:
    print("no such file"); sys.exit(1)
n = text.count(find)
if n != 1:
    print("search string found %d times" % n); sys.exit(1)
if len(sys.argv) < 5:
    open(path, "w").write(text.replace(find, repl))
EOF
}

# The table into parallel arrays, read by check_apply.py (which
# mutations_apply runs too), so that both read it alike.
names=() files=() finds=() repls=() pytests=()
"$python" "$here/check_apply.py" --list "$table" >"$work/records" || exit 2
while IFS= read -r -d '' r_name && IFS= read -r -d '' r_file && IFS= read -r -d '' r_find &&
    IFS= read -r -d '' r_repl && IFS= read -r -d '' r_pytest; do
    names+=("$r_name"); files+=("$r_file"); finds+=("$r_find"); repls+=("$r_repl")
    pytests+=("${r_pytest:-$default_pytest}")
done <"$work/records"

echo "== the unmutated tree must pass"
base=$(run_suites $default_pytest)
if [ -n "$base" ]; then
    echo "the tree fails without any mutation ($base): fix that first" >&2
    exit 2
fi

results=()
bad=0
for i in "${!names[@]}"; do
    name=${names[$i]} file=${files[$i]}
    if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx -- "$name"; then continue; fi
    echo "== $name ($file)"
    if ! why=$(apply "$src/$file" "${finds[$i]}" "${repls[$i]}" --check); then
        results+=("$name|$file|did not apply ($why)")
        bad=1
        continue
    fi
    cp "$src/$file" "$work/pristine/file"
    apply "$src/$file" "${finds[$i]}" "${repls[$i]}" >/dev/null
    if ! ninja -C "$work/build" >"$work/ninja.log" 2>&1; then
        verdict="build failed (re-target it)"
        bad=1
    else
        # shellcheck disable=SC2086
        verdict=$(run_suites ${pytests[$i]})
        if [ -z "$verdict" ]; then
            verdict="NOT CAUGHT"
            bad=1
        fi
    fi
    cp "$work/pristine/file" "$src/$file"
    results+=("$name|$file|$verdict")
    echo "   $verdict"
done
ninja -C "$work/build" >/dev/null 2>&1 || true

echo
printf '%-34s %-22s %s\n' mutation file "caught by"
printf '%-34s %-22s %s\n' -------- ---- ---------
for r in "${results[@]}"; do
    IFS='|' read -r n f v <<<"$r"
    printf '%-34s %-22s %s\n' "$n" "$f" "$v"
done
exit $bad
