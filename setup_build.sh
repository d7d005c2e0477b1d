#!/usr/bin/env bash
# Scuttle: install dependencies (Debian packages only), build, and optionally test or demo.
#   ./setup_build.sh         install + build
#   ./setup_build.sh test    install + build + every test (C, sanitizers, fuzzers, Blender)
#   ./setup_build.sh demo    install + build + the demo
#   ./setup_build.sh bench   install + build + benchmarks (not part of test)
#   ./setup_build.sh scenarios  install + build + the scenario suite, updating its open marks
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$(pwd)
MODE=${1:-build}
JOBS=$(nproc)

# debian packages the project needs, installed idempotently
PACKAGES=(build-essential cmake pkg-config clang libclang-rt-14-dev
          libode-dev libembree-dev libxml2-dev libjsmn-dev python3-dev python3-numpy python3-pytest
          blender ogre-1.12-tools)

install_packages() {
    local missing=()
    for p in "${PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    if [ ${#missing[@]} -gt 0 ]; then
        echo "== installing: ${missing[*]}"
        local sudo=""
        [ "$(id -u)" -ne 0 ] && sudo=sudo
        $sudo apt-get update -q
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
    fi
}

# blender must see Debian's python, not a pyenv one that happens to be first on PATH
clean_path() {
    echo "$PATH" | tr ':' '\n' | grep -v -e '\.pyenv' | paste -sd: -
}

build() {
    echo "== building into build/"
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
    cmake --build build -j "$JOBS"
    # make the add-on available to this machine's Blender: link it into the user add-ons folder
    local blender_version addons
    blender_version=$(blender --version 2>/dev/null | sed -n 's/^Blender \([0-9]*\.[0-9]*\).*/\1/p' | head -n 1)
    if [ -n "$blender_version" ]; then
        addons="${XDG_CONFIG_HOME:-$HOME/.config}/blender/$blender_version/scripts/addons"
        mkdir -p "$addons"
        if [ -L "$addons/scuttle" ] || [ ! -e "$addons/scuttle" ]; then
            ln -sfn "$ROOT/addon/scuttle" "$addons/scuttle"
            echo "== add-on linked: $addons/scuttle -> addon/scuttle (blender --addons scuttle)"
        else
            echo "== $addons/scuttle exists and is not a link: left as it is" >&2
        fi
    fi
}

# acceptance tests labelled "open" are not met yet: they run and report, and do not gate
report_open() {
    echo "== open acceptance tests ($1; reported, not gating)"
    ctest --test-dir "$1" -L open --output-on-failure || echo "== open acceptance tests: not met yet"
}

test_c() {
    echo "== C tests"
    ctest --test-dir build --output-on-failure -j "$JOBS" -LE open
    report_open build
}

test_sanitizers() {
    echo "== C tests under ASan + UBSan"
    CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DSCUTTLE_SANITIZE=ON \
        -DSCUTTLE_PYTHON=OFF -DSCUTTLE_FUZZ=ON >/dev/null
    cmake --build build-asan -j "$JOBS"
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp" \
        ctest --test-dir build-asan --output-on-failure -j "$JOBS" -LE open
}

test_fuzz() {
    echo "== fuzzing both loaders (bounded time)"
    local seconds=${SCUTTLE_FUZZ_SECONDS:-60}
    for fuzzer in build-asan/fuzz_*; do
        local name corpus
        name=$(basename "$fuzzer")
        corpus=$(mktemp -d)
        case "$name" in
            fuzz_skeleton) cp rigs/*.skeleton.xml "$corpus"/ ;;
            fuzz_attributes) cp presets/*.json "$corpus"/ ;;
        esac
        "$fuzzer" -max_total_time="$seconds" -max_len=65536 -print_final_stats=0 "$corpus" \
            2> "build-asan/$name.log" || { tail -n 40 "build-asan/$name.log"; return 1; }
        echo "$name: $(grep -o 'Done [0-9]* runs' "build-asan/$name.log" | tail -n 1) without a crash"
        rm -rf "$corpus"
    done
}

test_python() {
    echo "== extension tests (pytest, Debian's python)"
    python3 -m pytest -q tests/python
}

test_blender() {
    echo "== Blender add-on tests (pytest inside blender -b)"
    echo "== open Blender acceptance tests (reported, not gating)"
    blender -b --factory-startup --python-exit-code 1 -P tests/blender/run.py -- -m open ||
        echo "== open Blender acceptance tests: not met yet"
    echo "== Blender add-on tests (gating)"
    blender -b --factory-startup --python-exit-code 1 -P tests/blender/run.py -- -m "not open"
}

demo_blender() {
    echo "== demo: a huntsman climbing the stairs, baked in Blender, contact sheet with Cycles"
    mkdir -p out
    blender -b --factory-startup --python-exit-code 1 -P addon/scuttle/cli.py -- \
        bake --rig huntsman --scene stairs --frames 1-900 --fps 60 --seed 7 \
        --out out/demo.blend --report out/demo.json
    blender -b out/demo.blend --factory-startup --python-exit-code 1 -P addon/scuttle/cli.py -- \
        contact-sheet --frames 1,180,360,540,720,900 --size 320x180 --samples 16 --out out/demo.png
    echo "== demo: tarantula fur, fins only (left) and fins with shells (right), Cycles on the CPU"
    blender -b --factory-startup --python-exit-code 1 -P addon/scuttle/cli.py -- \
        fur --rig tarantula --preset tarantula --out out/fur.blend \
        --render out/fur.png --size 400x300 --samples 32
    echo "== out/demo.blend (open it and press play), out/demo.png, out/demo.json, out/fur.blend, out/fur.png"
}

# everything below uses Debian's toolchain and python (the one Blender runs)
PATH=$(clean_path)
export PATH
install_packages
build
case "$MODE" in
    build) ;;
    test)
        test_c
        test_python
        test_sanitizers
        test_fuzz
        test_blender
        ;;
    demo)
        demo_blender
        ;;
    scenarios)
        # the scenario suite: bake and measure every cell, rewrite its open marks from the
        # results and paste the table into README.md (out/scenarios.md, out/scenarios.json)
        SCUTTLE_SCENARIO_UPDATE=1 blender -b --factory-startup --python-exit-code 1 \
            -P tests/blender/run.py -- -k test_scenarios ||
            echo "== scenario suite: open checks fail (reported in out/scenarios.md)"
        ;;
    bench)
        for b in build/bench_*; do "$b" "$ROOT"; done
        blender -b --factory-startup --python-exit-code 1 -P tests/bench/bench_bake.py
        ;;
    *)
        echo "usage: $0 [test|demo|bench|scenarios]" >&2
        exit 2
        ;;
esac
