#!/usr/bin/env bash
# One generation made by shards: `scripts/shards-bench.sh SHARDS THREADS RUN [fame evolve flags...]`
# creates RUN with no generation (the flags set it up), runs SHARDS shard processes at once,
# each on THREADS rayon threads, then `fame merge RUN --no-gallery`. scripts/bench.sh times
# it under /usr/bin/time beside the one-process generation with the same flags.
set -euo pipefail
shards=$1
threads=$2
run=$3
shift 3
fame=target/release/fame
rm -rf "$run"
"$fame" evolve "$@" -o "$run" --generations 0 --no-gallery > /dev/null
pids=()
for ((k = 0; k < shards; k++)); do
    RAYON_NUM_THREADS=$threads "$fame" evolve --resume "$run" --shards "$shards" --shard "$k" \
        > "$run.shard-$k.txt" &
    pids+=($!)
done
for pid in "${pids[@]}"; do
    wait "$pid"
done
"$fame" merge "$run" --no-gallery
