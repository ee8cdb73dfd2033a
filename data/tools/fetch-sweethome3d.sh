#!/usr/bin/env bash
# Fetches the Sweet Home 3D furniture libraries that the shape library uses, from Debian's
# package `sweethome3d-furniture` 1.8-1, checks its sha256, and extracts the libraries as
# <DEST>/<Library>/<path inside the .sh3f> — the layout `fame library build --sweethome`
# reads. KatorLegaz is not extracted: it is reserved for independent evaluation.
#
# Usage: data/tools/fetch-sweethome3d.sh [DEST]   (default: target/sources/sweethome3d)
set -euo pipefail
cd "$(dirname "$0")/../.."
dest="${1:-target/sources/sweethome3d}"
expected=3ccb90c63f9525e887a767b9cd5c8b6933b8b6b2973a615a5359ee68a2118668
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
deb="$(ls /tmp/sweethome3d-furniture_1.8-1_all.deb 2>/dev/null || true)"
if [ -z "$deb" ]; then
    (cd "$work" && apt-get download sweethome3d-furniture=1.8-1)
    deb="$work/sweethome3d-furniture_1.8-1_all.deb"
fi
actual="$(sha256sum "$deb" | cut -d' ' -f1)"
if [ "$actual" != "$expected" ]; then
    echo "sha256 of $deb is $actual, expected $expected" >&2
    exit 1
fi
dpkg-deb -x "$deb" "$work/deb"
mkdir -p "$dest"
for library in BlendSwap-CC-0 BlendSwap-CC-BY Scopia; do
    rm -rf "${dest:?}/$library.tmp"
    mkdir -p "$dest/$library.tmp"
    python3 -m zipfile -e "$work/deb/usr/share/sweethome3d/furniture/$library.sh3f" "$dest/$library.tmp"
    rm -rf "${dest:?}/$library"
    mv "$dest/$library.tmp" "$dest/$library"
done
echo "extracted to $dest"
