#!/usr/bin/env bash
# Browser test of the demo page: builds it, installs headless Chromium
# (Debian's chromium-headless-shell) and Playwright for Python when they are
# missing, and runs demo/test_page.py against the native `arealight query`.
# Artefacts: target/web-test/screenshot.png and results.json.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/web-test
mkdir -p "$out"

echo "== demo: headless Chromium"
chromium=""
for candidate in chromium-headless-shell chromium; do
    if command -v "$candidate" >/dev/null 2>&1; then chromium=$(command -v "$candidate"); break; fi
done
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
if [ -z "$chromium" ]; then
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium-headless-shell >/dev/null
    chromium=$(command -v chromium-headless-shell)
fi
echo "using $chromium"

echo "== demo: Playwright for Python"
venv="$out/venv"
if ! "$venv/bin/python" -c "import playwright" >/dev/null 2>&1; then
    rm -rf "$venv"
    if ! python3 -m venv "$venv"; then
        # Debian's python3 ships venv separately.
        rm -rf "$venv"
        $sudo apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
        python3 -m venv "$venv"
    fi
    "$venv/bin/pip" install -q "playwright>=1.40,<2"
fi

echo "== demo: build"
bash demo/build.sh
cargo build -p arealight-cli --locked
# With AREALIGHT_WEB_NO_FMA=1, also the command line built without FMA (the
# default build targets x86-64-v3), to tell the two causes of last-bit
# differences apart (demo/test_page.py). Off by default: a second full
# build of the command line. Own target directory: other RUSTFLAGS.
no_fma=()
if [ "${AREALIGHT_WEB_NO_FMA:-0}" = 1 ]; then
    RUSTFLAGS="-C target-cpu=x86-64" CARGO_TARGET_DIR="$out/no-fma" \
        cargo build -p arealight-cli --locked
    no_fma=(--cli-no-fma "$out/no-fma/debug/arealight")
fi
cargo build -p arealight-web --release --example frame_time --locked

echo "== demo: browser test"
"$venv/bin/python" demo/test_page.py \
    --site demo/site \
    --chromium "$chromium" \
    --cli target/debug/arealight \
    "${no_fma[@]}" \
    --native-frame target/release/examples/frame_time \
    --out "$out" "$@"
