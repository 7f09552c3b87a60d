#!/usr/bin/env bash
# Flies every submarine scenario of models/scenarios/ twice on the current plant, natively:
# with the depth controller of this tree, and with the fixed depth PI the project had before
# the speed schedule (gains 0.5 per metre and 0.05 per metre second, no schedule, the
# integral everywhere), and prints a Markdown table of the metrics of summary.json side by
# side (docs/depth_control.md quotes it).
#
#   scripts/depth-law-baseline.sh [OUT_DIR]
#
# The fixed PI is this tree with the schedule's factors set to 1, the integration band made
# infinite (its closing-in rule then never applies) and the defaults of that time: the law
# of the commit before the schedule, written in the current code's terms (the integral kept as
# its contribution to the command instead of in metre seconds, the same arithmetic). It is
# built from a temporary git worktree of HEAD (commit your changes first) into the same
# target directory (only the workspace crates rebuild; this tree's harness is built again
# after it).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-$root/out/depth-law-baseline}"
target="${CARGO_TARGET_DIR:-$root/target}"
mkdir -p "$out"
tree="$(mktemp -d)/baseline"
cleanup() { git -C "$root" worktree remove --force "$tree" 2>/dev/null || true; }
trap cleanup EXIT
git worktree add --detach --quiet "$tree" HEAD

# The fixed PI: each edit must apply exactly once.
edit() { # file, perl substitution
    local file="$tree/$1"
    perl -0pi -e "$2 or die \"$1: pattern not found\n\"" "$file"
}
edit controller_fmu/src/control/depth.rs 's/pub const INTEGRATION_BAND: f64 = [0-9.]+;/pub const INTEGRATION_BAND: f64 = f64::INFINITY;/'
edit controller_fmu/src/control/depth.rs 's/\(r \* r \* r, \(r \* r\)\.min\(1\.0\)\)/(r * 0.0 + 1.0, 1.0)/'
edit controller_fmu/src/control/params.rs 's/depth_kp: 0\.2,/depth_kp: 0.5,/'
edit controller_fmu/src/control/params.rs 's/depth_ki: 0\.02,/depth_ki: 0.05,/'

# The path of the harness executable a `cargo build` in directory $1 produced.
build() {
    (cd "$1" && CARGO_TARGET_DIR="$target" cargo build --release -q -p harness --bin harness \
        --message-format=json) |
        python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable"):
        print(m["executable"])'
}
echo "building the fixed-PI harness (in $tree)" >&2
cp "$(build "$tree")" "$out/harness-fixed-pi"
# Cargo gives both trees' workspace crates the same artifacts: with the worktree gone (its
# files were the sources of record) and the edited files touched, this tree's crates are
# rebuilt, and target/ holds this tree's build again afterwards.
cleanup
touch controller_fmu/src/control/depth.rs controller_fmu/src/control/params.rs
echo "building this tree's harness" >&2
cp "$(build "$root")" "$out/harness-current"

for scenario in models/scenarios/*.toml; do
    grep -q '^plant = "submarine"' "$scenario" || continue
    name="$(basename "$scenario" .toml)"
    for law in fixed-pi current; do
        "$out/harness-$law" run "$scenario" --controller native --quiet --out "$out/$name/$law"
    done
done

python3 - "$out" <<'EOF'
import json, os, sys
out = sys.argv[1]
cols = [
    ("depth_error_max_m", "depth max (m)", 3),
    ("depth_error_rms_m", "depth rms (m)", 4),
    ("order_parameter_final", "order final", 3),
    ("radius_mean_last_quarter_m", "radius (m)", 3),
    ("center_spread_last_quarter_m", "spread (m)", 3),
    ("collisions", "contacts", 0),
]
def cell(v, digits):
    if v is None:
        return "-"
    return str(v) if digits == 0 else f"{v:.{digits}f}"
print("| scenario | " + " | ".join(c[1] for c in cols) + " |")
print("|---|" + "---|" * len(cols))
for name in sorted(os.listdir(out)):
    runs = [os.path.join(out, name, law, "summary.json") for law in ("fixed-pi", "current")]
    if not all(os.path.exists(r) for r in runs):
        continue
    m = [json.load(open(r))["metrics"] for r in runs]
    cells = []
    for key, _, digits in cols:
        a, b = cell(m[0].get(key), digits), cell(m[1].get(key), digits)
        cells.append(a if a == b else f"{a} -> {b}")
    print(f"| {name} | " + " | ".join(cells) + " |")
EOF
