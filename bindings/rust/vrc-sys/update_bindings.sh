#!/bin/sh
# Regenerates the raw declarations with bindgen, for comparison with the
# hand-written src/bindings.rs (which stays the checked-in source: build.rs
# verifies it against the headers on every build, see build.rs).
#
#   ./update_bindings.sh            # writes target/bindings.generated.rs
#   ./update_bindings.sh FILE       # writes FILE (e.g. src/bindings.rs)
#
# Needs the bindgen CLI (Debian: apt-get install bindgen; or
# cargo install bindgen-cli) and libclang. The version constants come from
# the generated version.h and stay in OUT_DIR/version.rs: they are blocked.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
out=${1:-"$here/../target/bindings.generated.rs"}
if ! command -v bindgen >/dev/null 2>&1; then
    echo "update_bindings.sh: bindgen is not installed (apt-get install bindgen, or cargo install bindgen-cli)" >&2
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/vrc"
# version.h from version.h.in, as Meson would make it.
sed -e 's/@VRC_VERSION_MAJOR@/0/; s/@VRC_VERSION_MINOR@/0/; s/@VRC_VERSION_PATCH@/0/' \
    -e 's/@VRC_VERSION@/0.0.0/; s/@VRC_ABI_VERSION@/0/' \
    "$root/include/vrc/version.h.in" > "$tmp/vrc/version.h"
{
    for h in "$root"/include/vrc/*.h; do
        echo "#include \"vrc/$(basename "$h")\""
    done
} > "$tmp/wrapper.h"
mkdir -p "$(dirname "$out")"
bindgen "$tmp/wrapper.h" \
    --allowlist-function 'vrc_.*' \
    --allowlist-type 'vrc_.*' \
    --allowlist-var 'VRC_.*' \
    --blocklist-item 'VRC_VERSION_.*' \
    --blocklist-item 'VRC_ABI_VERSION' \
    --no-layout-tests --no-prepend-enum-name \
    --no-doc-comments \
    --use-core --ctypes-prefix '::std::os::raw' \
    -o "$out" \
    -- -I"$root/include" -I"$root/include/vrc" -I"$tmp" -I"$tmp/vrc"
echo "wrote $out"
