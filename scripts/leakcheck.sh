#!/usr/bin/env bash
# Leak check of the controller FMU: N instantiate / setup / initialise / step / free cycles,
# N FMU-state get / serialize / deserialize / set / free cycles, and N FMI 3.0 cycles
# (instantiate / initialise / step / state serialize round trip / free) in one process
# (controller_fmu/src/bin/robust_cycles.rs) under valgrind memcheck. Fails when any byte is
# definitely lost.
#
#   scripts/leakcheck.sh            short form, N = 2000
#   scripts/leakcheck.sh 300        what scripts/test.sh (and so CI) runs: a few seconds
#   scripts/leakcheck.sh 100000     the long form, N = 10^5 (about half an hour)
#
# Honours CARGO_TARGET_DIR. Prints valgrind's leak summary and a last line
# "leakcheck: N cycles, definitely lost: B bytes in K blocks".
set -euo pipefail
cd "$(dirname "$0")/.."

cycles="${1:-2000}"
if ! [[ "$cycles" =~ ^[0-9]+$ ]]; then
    echo "leakcheck.sh: the cycle count must be a whole number, got '$cycles'" >&2
    exit 2
fi
if ! command -v valgrind >/dev/null; then
    echo "leakcheck.sh: valgrind is not installed (apt-get install valgrind)" >&2
    exit 2
fi

cargo build --release --quiet -p controller_fmu --bin robust_cycles
binary="${CARGO_TARGET_DIR:-target}/release/robust_cycles"
log="$(mktemp -t leakcheck.XXXXXX)"
trap 'rm -f "$log"' EXIT

status=0
valgrind --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=1 \
    --log-file="$log" "$binary" --cycles "$cycles" || status=$?

sed -n '/HEAP SUMMARY/,$p' "$log" | sed 's/^==[0-9]*== //'
lost="$(grep -o 'definitely lost: [0-9,]* bytes in [0-9,]* blocks' "$log" || true)"
if [ -z "$lost" ]; then
    # valgrind prints no LEAK SUMMARY when nothing at all was left allocated.
    grep -q 'All heap blocks were freed' "$log" && lost="definitely lost: 0 bytes in 0 blocks"
fi
echo "leakcheck: $cycles cycles, ${lost:-no leak summary from valgrind (see above)}"
exit "$status"
