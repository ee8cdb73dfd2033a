#!/usr/bin/env bash
# Runs the cargo-fuzz targets of the FAME loaders (see fuzz/README.md).
#
#   fuzz/run.sh                    replay every committed corpus once (a quick regression check)
#   fuzz/run.sh replay [TARGET..]  the same, for some targets
#   fuzz/run.sh fuzz RUNS [TARGET..]  fuzz each target for RUNS executions (or FUZZ_MAX_TIME
#                                  seconds, default 1800, whichever comes first) from its
#                                  corpus (and fuzz/seeds/<target> when present), then
#                                  minimise the corpus
#   fuzz/run.sh cmin [TARGET..]    minimise the corpora in place
#
# The stable toolchain runs cargo-fuzz with RUSTC_BOOTSTRAP=1. Fuzzing runs at nice 19, one
# process per target, without a sanitizer (the project forbids unsafe code; -s none doubles
# the speed). Set FUZZ_SANITIZER=address to fuzz under ASan instead.
set -euo pipefail
cd "$(dirname "$0")"
export RUSTC_BOOTSTRAP=1
SANITIZER="${FUZZ_SANITIZER:-none}"
ALL=(obj glb mjcf stl off pts kb run)

max_len() {
    case "$1" in
        glb|kb|run) echo 65536 ;;
        obj|mjcf) echo 16384 ;;
        *) echo 8192 ;;
    esac
}

flags() {
    echo "-max_len=$(max_len "$1") -rss_limit_mb=2048 -timeout=10 -print_final_stats=1"
}

mode="${1:-replay}"
[ $# -gt 0 ] && shift
case "$mode" in
    replay)
        targets=("${@:-${ALL[@]}}")
        [ $# -eq 0 ] && targets=("${ALL[@]}")
        for t in "${targets[@]}"; do
            echo "== $t: replaying $(ls "corpus/$t" | wc -l) inputs"
            # shellcheck disable=SC2046
            cargo fuzz run -s "$SANITIZER" "$t" "corpus/$t" -- -runs=0 $(flags "$t")
        done
        ;;
    fuzz)
        runs="${1:?fuzz needs a number of executions}"
        shift
        targets=("$@")
        [ $# -eq 0 ] && targets=("${ALL[@]}")
        for t in "${targets[@]}"; do
            mkdir -p "corpus/$t"
            extra=()
            [ -d "seeds/$t" ] && extra=("seeds/$t")
            echo "== $t: fuzzing for $runs executions"
            # shellcheck disable=SC2046
            nice -n 19 cargo fuzz run -s "$SANITIZER" "$t" "corpus/$t" "${extra[@]}" -- \
                -runs="$runs" -max_total_time="${FUZZ_MAX_TIME:-1800}" $(flags "$t") 2>&1 | tee "fuzz-$t.log" | grep -E "^(#[0-9]+ +DONE|stat::|==|INFO: seed)" || true
            nice -n 19 cargo fuzz cmin -s "$SANITIZER" "$t" "corpus/$t" -- $(flags "$t") > /dev/null 2>&1
            echo "== $t: corpus minimised to $(ls "corpus/$t" | wc -l) files"
        done
        ;;
    cmin)
        targets=("$@")
        [ $# -eq 0 ] && targets=("${ALL[@]}")
        for t in "${targets[@]}"; do
            # shellcheck disable=SC2046
            nice -n 19 cargo fuzz cmin -s "$SANITIZER" "$t" "corpus/$t" -- $(flags "$t")
        done
        ;;
    *)
        echo "usage: $0 [replay|fuzz RUNS|cmin] [TARGET..]" >&2
        exit 2
        ;;
esac
