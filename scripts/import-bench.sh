#!/usr/bin/env bash
# Times `fame import` on the library's shapes as a new user brings them: every shape of
# data/library exported as OBJ (part names kept; labels, samples and contacts dropped), so the
# import detects contacts, samples, maps part names and predicts the remaining labels. It runs
# this tree's binary and the binary of a baseline commit (default af9827a, before the import
# work) on the same files, one after the other in the same run, both with every core.
#   scripts/import-bench.sh [BASELINE_COMMIT]
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-af9827a}
work=target/import-bench
mkdir -p "$work"
cargo build -q --release -p fame-cli
if [ ! -d "$work/base-src" ]; then
    git worktree add -q --detach "$work/base-src" "$base"
else
    git -C "$work/base-src" checkout -q --detach "$base"
fi
cargo build -q --release -p fame-cli --manifest-path "$work/base-src/Cargo.toml" \
    --target-dir "$work/base-target"
rm -rf "$work/in" && mkdir -p "$work/in"
target/release/fame export --format obj --out "$work/in" data/library/*/*.glb > /dev/null
n=$(ls "$work"/in/*.obj | wc -l)
time_import() { # binary, output folder -> seconds
    rm -rf "$2"
    local start end
    start=$(date +%s.%N)
    "$1" import --out "$2" "$work"/in/*.obj > "$2.log"
    end=$(date +%s.%N)
    echo "$end - $start" | bc
}
old=$(time_import "$work/base-target/release/fame" "$work/out-base")
new=$(time_import target/release/fame "$work/out-new")
printf '%s shapes\n' "$n"
printf 'baseline %s: %.1f s, %.3f s a shape\n' "$base" "$old" "$(echo "$old / $n" | bc -l)"
printf 'this tree:     %.1f s, %.3f s a shape\n' "$new" "$(echo "$new / $n" | bc -l)"
printf 'ratio: %.2fx\n' "$(echo "$old / $new" | bc -l)"
