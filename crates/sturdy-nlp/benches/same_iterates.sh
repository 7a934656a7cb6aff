#!/usr/bin/env bash
# Whether the working tree's solver takes the same path as a revision's (default HEAD), to the
# bit: every iterate of the Hock-Schittkowski set under three option sets (the example
# `hs_iterates`), and every task file's trajectory.csv and result.json (timings left out).
# For changes that must not move an iterate: refactorings, faster code for the same arithmetic.
#
#   crates/sturdy-nlp/benches/same_iterates.sh [REV]
#
# The revision is built in a temporary worktree with its own target folder (a full build); it must
# have examples/hs_iterates.rs (sturdy-nlp), as every revision since the solver's split has.
set -euo pipefail
rev=${1:-HEAD}
root=$(git rev-parse --show-toplevel)
cd "$root"
work=$(mktemp -d)
trap 'git worktree remove --force "$work/base" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
git worktree add --detach -q "$work/base" "$rev"

# run TREE TARGET_DIR NAME: the trace and every task's results of one build, into $work/out-NAME.
run() {
    local tree=$1 target=$2 name=$3 out=$work/out-$3
    mkdir -p "$out"
    (cd "$tree" && CARGO_TARGET_DIR=$target cargo build -q --release -p sturdy-cli &&
        CARGO_TARGET_DIR=$target cargo run -q --release -p sturdy-nlp --example hs_iterates) \
        >"$out/hs.txt"
    for task in tasks/*.ron; do
        local t
        t=$(basename "$task" .ron)
        "$target/release/sturdy" solve "$task" --no-plots --out "$out/$t" >/dev/null 2>&1 || true
        python3 - "$out/$t/result.json" >"$out/$t/result.txt" <<'EOF'
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not k.endswith("_time")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))
EOF
    done
    echo "$name: $(grep -c . "$out/hs.txt") trace lines"
}

run "$work/base" "$work/target" base
run "$root" "${CARGO_TARGET_DIR:-$root/target}" tree

status=0
if cmp -s "$work"/out-{base,tree}/hs.txt; then
    echo "Hock-Schittkowski: the same iterates"
else
    echo "Hock-Schittkowski: the iterates differ; first difference:"
    diff "$work"/out-{base,tree}/hs.txt | head -5 || true
    status=1
fi
for task in tasks/*.ron; do
    t=$(basename "$task" .ron)
    if cmp -s "$work"/out-{base,tree}/"$t"/trajectory.csv &&
        cmp -s "$work"/out-{base,tree}/"$t"/result.txt; then
        echo "$t: the same trajectory and result"
    else
        echo "$t: differs"
        diff "$work"/out-{base,tree}/"$t"/result.txt | head -5 || true
        status=1
    fi
done
exit $status
