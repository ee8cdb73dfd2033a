#!/usr/bin/env bash
# Writes docs/benchmarks.md and docs/benchmarks.json: every speed figure that README.md and
# docs/ cite, measured in one run on this machine, each with the command that measured it.
#
#   scripts/bench.sh             # everything (about half an hour on 2 cores)
#   scripts/bench.sh --no-run    # only rewrite the page from the last run's results
#
# It runs the criterion benches (cargo bench), the LFD comparison with Chen's program
# (fame-lfd's `baseline` example; needs ../shared/tools/lfd-baseline, which it builds with
# `setup --fixed` when ../shared is present), the generation scaling example (fame-evolve's
# `scaling`) and the paper-size generation and the demo under /usr/bin/time. Run it on an
# idle machine: every figure is a wall time. Results go to target/bench/ first; the two
# files in docs/ are written to temporary names, then renamed.
set -euo pipefail
cd "$(dirname "$0")/.."

out=target/bench
mkdir -p "$out"
run=1
if [ "${1:-}" = "--no-run" ]; then run=0; fi
shared="${FAME_SHARED:-$(pwd)/../shared}"
tool="$shared/tools/lfd-baseline/lfd-baseline"

step() { printf '\n=== %s ===\n' "$*" >&2; }

# `timed NAME CMD...`: runs CMD, records wall seconds and peak RSS (KiB) in $out/NAME.time.
timed() {
    local name=$1
    shift
    /usr/bin/time -f '%e %M' -o "$out/$name.time" "$@"
}

if [ "$run" = 1 ]; then
    step "release builds"
    cargo build --locked --release -p fame-cli
    cargo build --locked --release -p fame-examples --example unconstrained
    cargo build --locked --release -p fame-lfd --example baseline
    cargo build --locked --release -p fame-evolve --example scaling
    cargo build --locked --release -p fame-examples --example groups

    step "criterion benches"
    rm -rf target/criterion
    cargo bench --locked -p fame-lfd --bench lfd
    cargo bench --locked -p fame-func --bench partial
    cargo bench --locked -p fame-evolve --bench generation

    step "LFD against Chen's program"
    rm -f "$out/lfd-baseline.json"
    if [ -x "$tool" ]; then
        "$tool" setup --fixed >&2
        target/release/examples/baseline "$out/lfd-compare" "$out/lfd-baseline.json" \
            | tee "$out/lfd-baseline.txt"
    else
        echo "no $tool: the LFD rows against Chen's program are left out" >&2
    fi

    step "generation scaling"
    target/release/examples/scaling --json "$out/scaling.json" | tee "$out/scaling.txt"

    step "paper-size generation and the demo"
    rm -rf "$out/paper-size" "$out/demo"
    timed paper-size target/release/examples/unconstrained --max-offspring 80 --generations 1 \
        --out "$out/paper-size" > "$out/paper-size.txt"
    timed demo target/release/fame demo -o "$out/demo" > "$out/demo.txt"

    step "one uncapped generation (peak memory)"
    rm -rf "$out/uncapped"
    timed uncapped target/release/fame evolve mixed4 -o "$out/uncapped" --generations 1 \
        --max-offspring 1000000 --no-gallery > "$out/uncapped.txt"
    rm -rf "$out/large17-uncapped"
    timed large17-uncapped target/release/fame evolve large17 --labels sitting,leaning \
        -o "$out/large17-uncapped" --generations 1 --max-offspring 1000000 --no-gallery \
        > "$out/large17-uncapped.txt"

    step "sharded generations (large17, two labels, uncapped)"
    large17=(large17 --labels sitting,leaning --max-offspring 1000000)
    timed large17-shards-2x1 scripts/shards-bench.sh 2 1 "$out/large17-shards-2x1" "${large17[@]}" \
        > "$out/large17-shards-2x1.txt"
    timed large17-shards-1x2 scripts/shards-bench.sh 1 2 "$out/large17-shards-1x2" "${large17[@]}" \
        > "$out/large17-shards-1x2.txt"

    step "part-group pools"
    target/release/examples/groups | tee "$out/groups.txt"
fi

step "docs/benchmarks.md"
python3 scripts/bench_page.py "$out" docs/benchmarks.md docs/benchmarks.json
