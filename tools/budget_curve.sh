#!/usr/bin/env bash
# The budget curve of `hantun loops --no-tighten` on the 1M-triangle lattice (issue 20):
# wall time, the link phase's time and peak memory for each --memory-budget, as a markdown
# table with each time also as a ratio to the unbounded run. Usage:
#   cargo build --release --workspace && tools/budget_curve.sh [MESH] [BUDGET...]
# A run is stopped after LIMIT seconds (default 600) and shown as "> LIMIT s".
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release
mesh=${1:-/tmp/lat1m.ply}
shift || true
budgets=("$@")
[ ${#budgets[@]} -gt 0 ] || budgets=(none 64M 32M 24M 16M)
limit=${LIMIT:-600}
if [ ! -f "$mesh" ]; then
  "$bin/hantun-gen" lattice --dims 4,4,4 --spacing 40 --thickness 20 -o "$mesh" >/dev/null
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| --memory-budget | wall s | x unbounded | link s | peak resident MiB | peak anonymous MiB | spilled MiB |"
echo "|---|---|---|---|---|---|---|"
base=""
for b in "${budgets[@]}"; do
  args=(loops "$mesh" -o "$work/l.json" --no-tighten --stats -q --work-dir "$work")
  [ "$b" = none ] || args+=(--memory-budget "$b")
  # An unbounded run: a budget far above what the mesh needs.
  [ "$b" = none ] && args+=(--memory-budget 64G)
  if ! timeout "$limit" "$bin/hantun" "${args[@]}" 2>"$work/err"; then
    echo "| $b | > $limit | > $(awk -v l="$limit" -v b="${base:-1}" 'BEGIN{printf "%.1f", l/b}') | | | | |"
    continue
  fi
  total=$(sed -n 's/^hantun: stats: \([0-9.]*\) s,.*/\1/p' "$work/err")
  link=$(sed -n 's/^hantun: stats: link *\([0-9.]*\) s.*/\1/p' "$work/err")
  res=$(sed -n 's/.*peak resident \([0-9]*\) MiB, peak anonymous.*/\1/p' "$work/err")
  anon=$(sed -n 's/.*peak anonymous \([0-9]*\) MiB, budget.*/\1/p' "$work/err")
  spilled=$(sed -n 's/.*spilled \([0-9]*\) MiB.*/\1/p' "$work/err")
  [ -n "$base" ] || base=$total
  ratio=$(awk -v t="$total" -v b="$base" 'BEGIN{printf "%.2f", t/b}')
  echo "| $b | $total | $ratio | $link | $res | $anon | $spilled |"
done
