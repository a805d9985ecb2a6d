#!/usr/bin/env bash
# vrc's entry point on a fresh Debian machine: installs what is missing,
# builds, and runs the demo or every test suite.
#
#   ./run.sh demo     build and render procedural volumes into demo-out/
#   ./run.sh test     build and run every suite: C (unit, abi, headers, fuzz
#                     replay, C++/GLM reference, EXR), again under ASan+UBSan,
#                     the threaded ones under TSan, Python and Rust; ends with
#                     "N passed, N failed, N skipped"
#   ./run.sh bench    vrc bench on the CT head of ../shared/data (or procedural)
#   ./run.sh vs-vtk [ARGS]  tests/bench/vs_vtk.py: vrc against VTK's CPU
#                     raycaster in one run (installs vtk into .venv and
#                     Debian's OSMesa; ARGS go to the script, --air 0.15 first)
#   ./run.sh fuzz [TARGET...]  run the fuzz targets (all, or those named, e.g.
#                     nrrd; or FUZZ_TARGETS="a b") under libFuzzer with ASan and
#                     UBSan, FUZZ_SECONDS each (60), FUZZ_JOBS at once (1)
#   ./run.sh deps     only install what is missing
set -euo pipefail
cd "$(dirname "$0")"
root=$PWD
cmd=${1:-help}

log() { printf '\n== %s\n' "$*"; }

have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

apt_install() {
    local missing=()
    for p in "$@"; do have_pkg "$p" || missing+=("$p"); done
    [ ${#missing[@]} -eq 0 ] && return 0
    log "installing Debian packages: ${missing[*]}"
    local sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# What building and the demo need.
deps_build() {
    apt_install gcc libc6-dev meson ninja-build pkg-config libpng-dev libopenexr-dev zlib1g-dev libbz2-dev \
        libcjson-dev libexpat1-dev python3
}

# What the test suites add: C++ and GLM, abidiff, Python (venv), Rust.
deps_test() {
    deps_build
    apt_install g++ libglm-dev abigail-tools binutils
    # headless Chromium for vrc.view's browser tests (Playwright drives it; no browser download)
    apt_install chromium || echo "no chromium: the browser tests will skip"
    # OSMesa: VTK (tests/python/test_vs_vtk.py, ./run.sh vs-vtk) renders offscreen through it
    apt_install libosmesa6
    if ! command -v cargo >/dev/null 2>&1; then apt_install cargo rustc; fi
    deps_python
}

# The Python venv .venv with the test requirements.
deps_python() {
    apt_install python3-venv python3-dev
    local venv=$root/.venv stamp=$root/.venv/.vrc-requirements
    local want
    want=$(cat bindings/python/requirements-test.txt 2>/dev/null || echo "numpy cffi pytest pillow pynrrd SimpleITK")
    if [ ! -x "$venv/bin/python" ]; then
        log "creating the Python venv .venv"
        python3 -m venv "$venv"
    fi
    if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
        log "installing Python packages into .venv"
        "$venv/bin/pip" install -q --upgrade pip
        # shellcheck disable=SC2086
        "$venv/bin/pip" install -q $want
        echo "$want" > "$stamp"
    fi
}

build() { # build DIR [meson options...]
    local dir=$1
    shift
    if [ ! -f "$dir/build.ninja" ]; then
        meson setup "$dir" "$@"
    fi
    ninja -C "$dir"
}

# Totals over every suite, for the closing line.
passed=0
failed=0
skipped=0

count_meson() { # LOGFILE
    local ok fail skip timeout
    ok=$(sed -n 's/^Ok: *\([0-9]*\).*/\1/p' "$1" | tail -1)
    fail=$(sed -n 's/^Fail: *\([0-9]*\).*/\1/p' "$1" | tail -1)
    timeout=$(sed -n 's/^Timeout: *\([0-9]*\).*/\1/p' "$1" | tail -1)
    skip=$(sed -n 's/^Skipped: *\([0-9]*\).*/\1/p' "$1" | tail -1)
    passed=$((passed + ${ok:-0}))
    failed=$((failed + ${fail:-0} + ${timeout:-0}))
    skipped=$((skipped + ${skip:-0}))
    if [ -z "$ok" ]; then failed=$((failed + 1)); fi
}

run_tests() {
    deps_test
    local werror=()
    [ "${CI:-}" = "true" ] && werror=(-Dwerror=true)
    log "building (build/)"
    build build -Dbuildtype=debugoptimized "${werror[@]}"
    rm -f build/pytest-output.txt build/cargo-output.txt
    log "C suites: unit, abi, headers, fuzz replay, cpp (GLM reference), exr"
    meson test -C build --no-rebuild --print-errorlogs 2>&1 | tee build/test-summary.txt || true
    count_meson build/test-summary.txt

    log "the C suites again under AddressSanitizer and UBSan (build-asan/)"
    build build-asan -Db_sanitize=address,undefined -Db_lundef=false -Dbuildtype=debug "${werror[@]}"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        meson test -C build-asan --no-rebuild --print-errorlogs --no-suite abi 2>&1 |
        tee build-asan/test-summary.txt || true
    count_meson build-asan/test-summary.txt

    # The suites that run threads on shared caches: composites, lazy
    # shading (concurrent composites and concurrent saves), the contract.
    log "the concurrent suites under ThreadSanitizer (build-tsan/)"
    local tsan_tests=(test_contract test_method test_concurrent_save test_api test_sampling_race test_progressive test_thread_pool)
    if [ ! -f build-tsan/build.ninja ]; then
        meson setup build-tsan -Db_sanitize=thread -Dbuildtype=debugoptimized -Dglm_tests=disabled "${werror[@]}"
    fi
    ninja -C build-tsan "${tsan_tests[@]/#/tests/}"
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
        meson test -C build-tsan --no-rebuild --print-errorlogs "${tsan_tests[@]}" 2>&1 |
        tee build-tsan/test-summary.txt || true
    count_meson build-tsan/test-summary.txt

    if [ -d bindings/python/tests ]; then
        log "Python (pytest)"
        local out rc=0
        out=$(VRC_LIBRARY="$root/build/lib/libvrc.so" PYTHONPATH="$root/bindings/python" \
            VRC_BUILD_DIR="$root/build" VRC_DATA_DIR="$root/../shared/data" \
            "$root/.venv/bin/python" -m pytest -q -rs -p no:cacheprovider bindings/python/tests \
            $( [ -d tests/python ] && echo tests/python ) 2>&1) || rc=$?
        echo "$out"
        echo "$out" > build/pytest-output.txt
        local p f s
        p=$(echo "$out" | grep -Eo '[0-9]+ passed' | tail -1 | grep -Eo '[0-9]+' || true)
        f=$(echo "$out" | grep -Eo '[0-9]+ (failed|error|errors)' | awk '{s+=$1} END {print s+0}' || true)
        s=$(echo "$out" | grep -Eo '[0-9]+ skipped' | tail -1 | grep -Eo '[0-9]+' || true)
        passed=$((passed + ${p:-0}))
        failed=$((failed + ${f:-0}))
        skipped=$((skipped + ${s:-0}))
        if [ "$rc" -ne 0 ] && [ "${f:-0}" -eq 0 ]; then failed=$((failed + 1)); fi
    fi

    if [ -f bindings/python/pyproject.toml ]; then
        log "Python: pip install ./bindings/python, then use it from outside the tree"
        if "$root/.venv/bin/pip" install -q "$root/bindings/python" &&
            (cd / && "$root/.venv/bin/python" -c '
import numpy as np, vrc
vol = vrc.Volume.phantom("shepp_logan", 32, np.uint8)
cam = vrc.Camera.orbit(vol, azimuth=30, elevation=20, zoom=1.0, width=48, height=48)
img = vrc.Cache.build(vol, cam).composite(vrc.TransferFunction.from_points(opacity=[(0, 0), (1, 0.5)]))
assert img.shape == (48, 48, 4) and img[..., 3].max() > 0.1, img[..., 3].max()
assert "site-packages" in vrc.library_path, vrc.library_path
print("installed package OK:", vrc.library_path)'); then
            passed=$((passed + 1))
        else
            echo "FAILED: pip install ./bindings/python"
            failed=$((failed + 1))
        fi
    fi

    if [ -f bindings/rust/Cargo.toml ]; then
        log "Rust (cargo test)"
        local out rc=0
        # cargo has no skip: a test that skips prints a line starting
        # "vrc-test SKIPPED" and returns; --show-output shows it, and it is
        # counted as skipped instead of passed.
        out=$(cd bindings/rust && VRC_LIB_DIR="$root/build/lib" VRC_INCLUDE_DIR="$root/include" \
            VRC_BUILD_DIR="$root/build" VRC_DATA_DIR="$root/../shared/data" \
            cargo test --offline -- --show-output 2>&1) || rc=$?
        echo "$out"
        echo "$out" > build/cargo-output.txt
        local p f s
        p=$(echo "$out" | sed -n 's/^test result: .*\. \([0-9]*\) passed; \([0-9]*\) failed.*/\1/p' | awk '{s+=$1} END {print s+0}')
        f=$(echo "$out" | sed -n 's/^test result: .*\. \([0-9]*\) passed; \([0-9]*\) failed.*/\2/p' | awk '{s+=$1} END {print s+0}')
        s=$(echo "$out" | grep -c '^vrc-test SKIPPED' || true)
        p=$((p - s))
        skipped=$((skipped + s))
        passed=$((passed + p))
        failed=$((failed + f))
        if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then failed=$((failed + 1)); fi
    fi

    # With the data folder present (as in CI) nothing may skip for its lack.
    # Every such skip prints "SKIP (no data)" (C, C++, the CLI test, pytest
    # reasons) or "vrc-test SKIPPED (no data)" (Rust).
    if [ -d "$root/../shared/data" ]; then
        local nodata
        nodata=$(cat build/meson-logs/testlog.txt build-asan/meson-logs/testlog.txt \
            build/pytest-output.txt build/cargo-output.txt 2>/dev/null | grep -c 'SKIP.* (no data)' || true)
        if [ "$nodata" -gt 0 ]; then
            echo "FAILED: $nodata test(s) skipped for lack of data, but ../shared/data exists:"
            cat build/meson-logs/testlog.txt build-asan/meson-logs/testlog.txt build/pytest-output.txt \
                build/cargo-output.txt 2>/dev/null | grep 'SKIP.* (no data)' | sort | uniq -c
            failed=$((failed + nodata))
        fi
    fi

    echo
    echo "all suites: $passed passed, $failed failed, $skipped skipped"
    echo "$passed passed, $failed failed, $skipped skipped"
    [ "$failed" -eq 0 ]
}

# libFuzzer with ASan+UBSan (build-fuzz/): each target for FUZZ_SECONDS,
# FUZZ_JOBS at a time; new inputs go to build-fuzz/corpus-NAME, crashes to
# build-fuzz/artifacts-NAME/. A name may be partial ("nrrd").
run_fuzz() {
    deps_build
    apt_install clang libclang-rt-14-dev
    log "building the libFuzzer targets (build-fuzz/, clang, ASan+UBSan)"
    CC=clang build build-fuzz -Dfuzzing=true -Dtests=false -Db_sanitize=address,undefined \
        -Db_lundef=false -Dbuildtype=debugoptimized
    local all=() want=() t name sel
    for t in build-fuzz/fuzz/fuzz_*_libfuzzer; do
        name=${t##*/fuzz_}
        all+=("${name%_libfuzzer}")
    done
    [ ${#all[@]} -gt 0 ] || { echo "no libFuzzer targets were built" >&2; return 1; }
    # shellcheck disable=SC2206
    sel=("$@")
    # shellcheck disable=SC2206
    [ ${#sel[@]} -gt 0 ] || sel=(${FUZZ_TARGETS:-})
    if [ ${#sel[@]} -eq 0 ]; then
        want=("${all[@]}")
    else
        for t in "${sel[@]}"; do
            local found=0
            for name in "${all[@]}"; do
                if [ "$name" = "$t" ] || [[ "$name" == *"$t"* ]]; then
                    want+=("$name")
                    found=1
                fi
            done
            [ $found -eq 1 ] || { echo "no fuzz target matches '$t' (targets: ${all[*]})" >&2; return 2; }
        done
    fi
    local secs=${FUZZ_SECONDS:-60} jobs=${FUZZ_JOBS:-1} running=0
    # UBSan findings stop the run like ASan's; a leak is a finding too.
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
    for name in "${want[@]}"; do
        mkdir -p "build-fuzz/corpus-$name" "build-fuzz/artifacts-$name"
        log "fuzzing $name for $secs s (log: build-fuzz/fuzz-$name.log)"
        "build-fuzz/fuzz/fuzz_${name}_libfuzzer" -max_total_time="$secs" -timeout=20 -print_final_stats=1 \
            -artifact_prefix="build-fuzz/artifacts-$name/" \
            "build-fuzz/corpus-$name" "fuzz/corpus/$name" >"build-fuzz/fuzz-$name.log" 2>&1 &
        running=$((running + 1))
        if [ "$running" -ge "$jobs" ]; then
            wait -n || true
            running=$((running - 1))
        fi
    done
    wait || true
    local bad=0 execs cov ft crashes
    echo
    printf '%-18s %10s %8s %8s %s\n' target execs cov ft findings
    for name in "${want[@]}"; do
        execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "build-fuzz/fuzz-$name.log" | tail -1)
        cov=$(grep -Eo 'cov: [0-9]+' "build-fuzz/fuzz-$name.log" | tail -1 | grep -Eo '[0-9]+' || true)
        ft=$(grep -Eo 'ft: [0-9]+' "build-fuzz/fuzz-$name.log" | tail -1 | grep -Eo '[0-9]+' || true)
        crashes=$(find "build-fuzz/artifacts-$name" -type f | wc -l)
        if [ -z "$execs" ] || [ "$crashes" -gt 0 ]; then
            bad=1
            printf '%-18s %10s %8s %8s %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
                "FAILED: $crashes input(s) in build-fuzz/artifacts-$name/; see build-fuzz/fuzz-$name.log"
        else
            printf '%-18s %10s %8s %8s %s\n' "$name" "$execs" "${cov:-?}" "${ft:-?}" none
        fi
    done
    [ "$bad" -eq 0 ]
}

case "$cmd" in
deps)
    deps_test
    ;;
demo)
    deps_build
    build build
    log "vrc demo"
    ./build/cli/vrc demo --out demo-out
    echo
    echo "open demo-out/montage.png"
    ;;
test)
    run_tests
    ;;
bench)
    deps_build
    build build
    data=$root/../shared/data
    if [ -f "$data/cthead_256x256x99_uint8.raw" ]; then
        ./build/cli/vrc bench --volume "$data/cthead_256x256x99_uint8.raw" --dims 256,256,99 --type u8 \
            --spacing 1,1,2 --size 512x512 "${@:2}"
    else
        ./build/cli/vrc bench "${@:2}"
    fi
    ;;
vs-vtk)
    deps_build
    deps_python # vtk among the test requirements
    # VTK renders offscreen through OSMesa (no display, no GPU)
    apt_install libosmesa6
    build build
    log "vs_vtk.py"
    VRC_LIBRARY=$root/build/lib/libvrc.so VTK_DEFAULT_OPENGL_WINDOW=vtkOSOpenGLRenderWindow \
        .venv/bin/python tests/bench/vs_vtk.py --air 0.15 "${@:2}"
    ;;
fuzz)
    run_fuzz "${@:2}"
    ;;
*)
    sed -n '2,17p' "$0"
    exit 2
    ;;
esac
