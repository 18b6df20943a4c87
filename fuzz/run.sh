#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 60) and prints a summary.
# Needs cargo-fuzz (cargo install cargo-fuzz). On a stable toolchain the
# sanitizer flags are enabled with RUSTC_BOOTSTRAP=1.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-60}
export RUSTC_BOOTSTRAP=1
root=..
seed() {
    local target=$1; shift
    mkdir -p "corpus/$target"
    for f in "$@"; do
        [ -f "$f" ] && cp -n "$f" "corpus/$target/$(basename "$f")" 2>/dev/null || true
    done
}
seed spec_parser "$root"/specs/*.spec "$root"/grammar/examples/*/*.spec "$root"/tests/bad_input/*.spec
seed json_instance "$root"/tests/data/instances/worlds/*.json "$root"/tests/bad_input/json-*.json
seed ltl_parser
if [ -z "$(ls corpus/ltl_parser)" ]; then
    n=0
    while IFS= read -r line; do n=$((n + 1)); printf '%s' "$line" > "corpus/ltl_parser/dac-$n"; done < "$root"/tests/data/ltl/dac-patterns-no-next.txt
fi
seed run_report "$root"/tests/bad_input/run-*.json
seed certificate
status=0
for target in spec_parser ltl_parser json_instance run_report certificate; do
    echo "== $target ($seconds s)"
    # A crash in one target does not stop the others; it is reported at the end.
    if ! cargo fuzz run "$target" "corpus/$target" -- -max_total_time="$seconds" -max_len=65536 > "fuzz-$target.log" 2>&1; then
        status=1
        echo "CRASH in $target: see fuzz/fuzz-$target.log and fuzz/artifacts/$target/"
    fi
    grep -E "Done [0-9]+ runs|panicked at" "fuzz-$target.log" | tail -2
done
exit $status
