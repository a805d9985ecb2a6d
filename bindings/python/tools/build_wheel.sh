#!/usr/bin/env bash
# Build the wheel users install: py3-none-<platform> (cffi ABI mode needs no
# particular Python), then, where auditwheel and patchelf >= 0.14.5 are
# available (pip install auditwheel patchelf), a manylinux wheel with libvrc's
# shared libraries (libpng, OpenEXRCore, cJSON, ...) bundled in vrc.libs/.
#
#   bindings/python/tools/build_wheel.sh [OUT_DIR]    (default dist/)
#
# The manylinux tag is the glibc of the build machine (Debian 12:
# manylinux_2_34); build inside a manylinux image for an older one.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-dist}
python=${PYTHON:-python3}
mkdir -p "$out/raw"
"$python" -m pip wheel --no-deps -w "$out/raw" "$here"
wheel=$(ls -t "$out"/raw/vrc-*.whl | head -1)
case "$wheel" in
*-py3-none-*) ;;
*) echo "build_wheel: $wheel is not tagged py3-none-<platform>" >&2; exit 1 ;;
esac
if command -v auditwheel >/dev/null 2>&1; then
    auditwheel repair -w "$out" "$wheel"
else
    echo "build_wheel: no auditwheel; the platform wheel is $wheel (its libraries not bundled)"
fi
