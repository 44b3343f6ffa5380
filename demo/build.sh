#!/usr/bin/env bash
# Builds the demo page into demo/site/: index.html, arealight.js and the
# kernel compiled to WebAssembly (arealight_web.wasm). Serve that folder
# with any static server, e.g.
#   bash demo/build.sh && python3 -m http.server -d demo/site
set -euo pipefail
cd "$(dirname "$0")/.."
target=wasm32-unknown-unknown
if ! command -v rustup >/dev/null 2>&1; then
    echo "demo/build.sh: rustup not found; install the $target target for your toolchain" >&2
elif ! rustup target list --installed | grep -qx "$target"; then
    rustup target add "$target"
fi
# No debug info in the page's module (the release profile keeps line tables
# for native profiling).
CARGO_PROFILE_RELEASE_DEBUG=false CARGO_PROFILE_RELEASE_STRIP=debuginfo \
    cargo build -p arealight-web --target "$target" --release --locked
# Assemble next to the old site, then swap: never a half-written site.
tmp=$(mktemp -d demo/.site.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cp demo/index.html demo/arealight.js "$tmp/"
cp "target/$target/release/arealight_web.wasm" "$tmp/"
chmod 755 "$tmp"
rm -rf demo/.site.old
if [ -d demo/site ]; then mv demo/site demo/.site.old; fi
mv "$tmp" demo/site
rm -rf demo/.site.old
echo "demo/build.sh: built demo/site ($(du -sh demo/site | cut -f1)); serve it with: python3 -m http.server -d demo/site"
