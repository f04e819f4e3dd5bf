#!/usr/bin/env bash
# Builds the browser app into web/dist/ (index.html, quadplan.js, quadplan_bg.wasm).
#
#   bash web/build.sh          # build
#   bash web/build.sh --serve  # build, then serve web/dist on http://127.0.0.1:8080
#
# Installs its own tools on a fresh machine: the wasm32 target (rustup) and
# wasm-bindgen-cli at the version in Cargo.lock; wasm-opt is used when present.
set -euo pipefail
cd "$(dirname "$0")/.."

rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [[ "$have" != "$want" ]]; then
  echo "installing wasm-bindgen-cli $want" >&2
  cargo install wasm-bindgen-cli --version "$want"
fi

cargo build --release --target wasm32-unknown-unknown --no-default-features --features app --bin quadplan
rm -rf web/dist.tmp
mkdir -p web/dist.tmp
wasm-bindgen target/wasm32-unknown-unknown/release/quadplan.wasm \
  --out-dir web/dist.tmp --out-name quadplan --target web --no-typescript
# wasm-opt shrinks the module by about a sixth; versions before 116 (Debian
# bookworm ships 108) mis-handle reference types and break it, so they are skipped.
opt="no wasm-opt"
opt_version=$(wasm-opt --version 2>/dev/null | awk '{print $3}' || true)
if [[ -n "$opt_version" && "$opt_version" -ge 116 ]]; then
  wasm-opt -Os --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types \
    web/dist.tmp/quadplan_bg.wasm -o web/dist.tmp/quadplan_bg.opt.wasm
  mv web/dist.tmp/quadplan_bg.opt.wasm web/dist.tmp/quadplan_bg.wasm
  opt="after wasm-opt $opt_version -Os"
elif [[ -n "$opt_version" ]]; then
  opt="wasm-opt $opt_version is too old (< 116), not used"
fi
cp web/index.html web/dist.tmp/
rm -rf web/dist
mv web/dist.tmp web/dist
size=$(stat -c %s web/dist/quadplan_bg.wasm)
echo "web/dist: quadplan_bg.wasm $((size / 1024)) KiB ($opt)"

if [[ "${1:-}" == "--serve" ]]; then
  echo "serving http://127.0.0.1:8080" >&2
  exec python3 -m http.server 8080 --bind 127.0.0.1 --directory web/dist
fi
