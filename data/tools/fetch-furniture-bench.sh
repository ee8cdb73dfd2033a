#!/usr/bin/env bash
# Fetches the furniture-bench wheel (PyPI `furniture-bench` 0.1, MIT licence, Copyright (c)
# 2023 CLVR lab @ KAIST), checks its sha256, and extracts it to DEST, the layout
# `fame library build --furniture-bench` reads (DEST/furniture_bench/assets/furniture/mesh/...).
# Only the wheel is downloaded (`pip download --no-deps`); nothing is installed.
#
# Usage: data/tools/fetch-furniture-bench.sh [DEST]   (default: target/sources/furniture-bench)
set -euo pipefail
cd "$(dirname "$0")/../.."
dest="${1:-target/sources/furniture-bench}"
expected=22548e226db880dec3dc4993fbcc40b3bbd81357b2f725d53f2c689ff32df0fc
name=furniture_bench-0.1-py3-none-any.whl
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
wheel=""
for candidate in "/tmp/fb/$name" "/tmp/$name"; do
    if [ -f "$candidate" ]; then wheel="$candidate"; break; fi
done
if [ -z "$wheel" ]; then
    python3 -m pip download --no-deps --only-binary=:all: --dest "$work" furniture-bench==0.1
    wheel="$work/$name"
fi
actual="$(sha256sum "$wheel" | cut -d' ' -f1)"
if [ "$actual" != "$expected" ]; then
    echo "sha256 of $wheel is $actual, expected $expected" >&2
    exit 1
fi
rm -rf "${dest:?}.tmp"
mkdir -p "$dest.tmp"
python3 -m zipfile -e "$wheel" "$dest.tmp"
rm -rf "${dest:?}"
mv "$dest.tmp" "$dest"
echo "extracted to $dest"
