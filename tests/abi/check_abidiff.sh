#!/bin/sh
# Compare the built library's ABI with the committed baseline (abi/libvrc.abi,
# made by `abidw` at a release; see README). Added symbols are fine; any
# other change (a struct's layout, a function's type, a removed symbol) is a
# failure, except a member appended at the end of a versioned options
# struct (abi/growable.suppr), which old callers never see. abidiff reports
# layout changes as "ABI change" (bit 4), not only as "incompatible" (bit 8),
# so both fail. Skips without abigail-tools.
lib="$1"
baseline="$2"
headers="$3"
if ! command -v abidiff >/dev/null 2>&1; then
    echo "abidiff not installed (apt-get install abigail-tools): skipped"
    exit 77
fi
if [ ! -f "$baseline" ]; then
    echo "no ABI baseline at $baseline: skipped"
    exit 77
fi
suppr="$(dirname "$baseline")/growable.suppr"
abidiff --no-added-syms --suppressions "$suppr" --headers-dir2 "$headers" "$baseline" "$lib"
rc=$?
if [ "$rc" -ne 0 ]; then
    echo "the ABI changed against $baseline (abidiff exit $rc): bump the soname or restore the layout"
    exit 1
fi
echo "ABI compatible with $baseline (added symbols aside)"
exit 0
