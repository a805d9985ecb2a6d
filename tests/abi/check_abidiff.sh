#!/bin/sh
# Compare the built library's ABI with the committed baseline (abi/libvrc.abi,
# made by `make abi-baseline` at a release). Added symbols are fine; an
# incompatible change (abidiff's bit 8) fails. Skips without abigail-tools.
lib="$1"
baseline="$2"
if ! command -v abidiff >/dev/null 2>&1; then
    echo "abidiff not installed (apt-get install abigail-tools): skipped"
    exit 77
fi
if [ ! -f "$baseline" ]; then
    echo "no ABI baseline at $baseline: skipped"
    exit 77
fi
abidiff --headers-dir2 "$3" "$baseline" "$lib"
rc=$?
if [ $((rc & 8)) -ne 0 ] || [ $((rc & 1)) -ne 0 ] || [ $((rc & 2)) -ne 0 ]; then
    echo "incompatible ABI change against $baseline (abidiff exit $rc)"
    exit 1
fi
echo "ABI compatible with $baseline (abidiff exit $rc)"
exit 0
