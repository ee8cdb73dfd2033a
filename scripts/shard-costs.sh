#!/usr/bin/env bash
# The costs a sharded generation is made of, for docs/scaling.md: one uncapped generation of
# large17 with sitting and leaning required (the bench's), measured one thread at a time:
#   - one process (`fame evolve`), one thread;
#   - one shard over all the crossovers, one thread (what sharding costs: every valid
#     offspring scored, the fragment written);
#   - an empty shard (start-up and planning: the fixed cost of every shard);
#   - the merge alone (reading the fragment, selection, ranking, writing the offspring);
#   - the fragment's size per valid offspring;
#   - then on two cores: one process on two threads, and 2 or 8 shards run two at a time
#     (`xargs -P 2`, one thread each) with the merge.
# Run it on an idle machine: `scripts/shard-costs.sh [DIR]` (default target/bench/shard-costs).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/bench/shard-costs}
fame=target/release/fame
cargo build -q --release -p fame-cli
rm -rf "$out"
mkdir -p "$out"
flags=(large17 --labels sitting,leaning --max-offspring 1000000)
seconds() { /usr/bin/time -f '%e' -o "$out/t" "$@" > /dev/null; cat "$out/t"; }
export RAYON_NUM_THREADS=1
one=$(seconds "$fame" evolve "${flags[@]}" -o "$out/one" --generations 1 --no-gallery)
"$fame" evolve "${flags[@]}" -o "$out/sharded" --generations 0 --no-gallery > /dev/null
empty=$(seconds "$fame" evolve --resume "$out/sharded" --shards 100000 --shard 0)
rm -rf "$out/sharded/shards"
shard=$(seconds "$fame" evolve --resume "$out/sharded" --shards 1 --shard 0)
fragment=$(stat -c %s "$out/sharded/shards/gen-001/000-of-001.json")
merge=$(seconds "$fame" merge "$out/sharded" --no-gallery)
diff -r "$out/one" "$out/sharded" > /dev/null && same=yes || same=no
unset RAYON_NUM_THREADS
two=$(seconds "$fame" evolve "${flags[@]}" -o "$out/two" --generations 1 --no-gallery)
sharded_on_two() {
    "$fame" evolve "${flags[@]}" -o "$out/s$1" --generations 0 --no-gallery > /dev/null
    seq 0 $(($1 - 1)) | RAYON_NUM_THREADS=1 xargs -P 2 -I{} \
        "$fame" evolve --resume "$out/s$1" --shards "$1" --shard {} > /dev/null
    "$fame" merge "$out/s$1" --no-gallery > /dev/null
}
export -f sharded_on_two
export fame out
flags_line="${flags[*]}"
s2=$(FLAGS="$flags_line" seconds bash -c 'flags=($FLAGS); sharded_on_two 2')
s8=$(FLAGS="$flags_line" seconds bash -c 'flags=($FLAGS); sharded_on_two 8')
read -r crossovers valid < <(python3 -c "
import json, sys
c = json.load(open('$out/one/run.json'))['generations'][0]['counts']
print(c['generated'], c['kept'] + c['duplicate'])")
python3 - "$one" "$shard" "$empty" "$merge" "$fragment" "$crossovers" "$valid" "$same" "$two" "$s2" "$s8" <<'PY'
import sys
one, shard, empty, merge = map(float, sys.argv[1:5])
fragment, crossovers, valid = map(int, sys.argv[5:8])
same = sys.argv[8]
two, s2, s8 = map(float, sys.argv[9:12])
print(f"| generation | large17, sitting + leaning, uncapped: {crossovers} crossovers, {valid} valid |")
print("| --- | --- |")
print(f"| one process, one thread | {one:.2f} s |")
print(f"| one shard of all the crossovers, one thread | {shard:.2f} s ({shard / one:.2f}× one process) |")
print(f"| an empty shard (start-up and planning) | {empty:.2f} s |")
print(f"| the merge (read, select, rank, write the offspring) | {merge:.2f} s |")
print(f"| per crossover in a shard, one thread | {1000 * (shard - empty) / crossovers:.2f} ms |")
print(f"| fragment | {fragment / 1e6:.2f} MB, {fragment / max(valid, 1) / 1e3:.1f} kB per valid offspring |")
print(f"| merged run byte-identical to the one process's | {same} |")
print(f"| two cores: one process, two threads | {two:.2f} s |")
print(f"| two cores: 2 shards, two at a time, one thread each, and the merge | {s2:.2f} s ({two / s2:.2f}× one process) |")
print(f"| two cores: 8 shards, two at a time, one thread each, and the merge | {s8:.2f} s ({two / s8:.2f}× one process) |")
PY
