#!/usr/bin/env bash
# The budget curve of `hantun loops --no-tighten` (issue 20): wall time, the link phase's
# time and the peaks for each --memory-budget, as a markdown table, each time also as a
# ratio to the unbounded run. The unbounded run is made first and again last, and the
# faster of the two is the base: on a shared host the speed drifts. Usage:
#   cargo build --release --workspace && tools/budget_curve.sh [MESH [BUDGET...]]
# (default: the 1M-triangle genus-176 lattice, made if missing; 64M 32M 24M 16M min). The
# budget `min` is the mesh's minimum, as `hantun loops` names it when it refuses a budget
# of one byte (the time of that refusal is printed too). A run is stopped after LIMIT
# seconds (default 600) and shown as "> LIMIT".
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release
mesh=${1:-/tmp/lat1m.ply}
shift || true
budgets=("$@")
[ ${#budgets[@]} -gt 0 ] || budgets=(64M 32M 24M 16M min)
limit=${LIMIT:-600}
if [ ! -f "$mesh" ]; then
  "$bin/hantun-gen" lattice --dims 4,4,4 --spacing 40 --thickness 20 -o "$mesh" >/dev/null
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Prints "total link resident anonymous spilled" of one run, or "timeout".
run() {
  local args=(loops "$mesh" -o "$work/l.json" --no-tighten --stats -q --work-dir "$work")
  # Unbounded: a budget far above what the mesh needs.
  if [ "$1" = none ]; then args+=(--memory-budget 64G); else args+=(--memory-budget "$1"); fi
  if ! timeout "$limit" "$bin/hantun" "${args[@]}" 2>"$work/err"; then
    echo timeout
    return
  fi
  local e=$work/err
  echo "$(sed -n 's/^hantun: stats: \([0-9.]*\) s,.*/\1/p' "$e")" \
    "$(sed -n 's/^hantun: stats: link *\([0-9.]*\) s.*/\1/p' "$e")" \
    "$(sed -n 's/.*peak resident \([0-9]*\) MiB, peak anonymous.*/\1/p' "$e")" \
    "$(sed -n 's/.*peak anonymous \([0-9]*\) MiB, budget.*/\1/p' "$e")" \
    "$(sed -n 's/.*spilled \([0-9]*\) MiB.*/\1/p' "$e")"
}
# The minimum, from the refusal of a budget below it (exit 2).
start=$(date +%s.%N)
set +e
"$bin/hantun" loops "$mesh" -o "$work/l.json" --no-tighten -q --memory-budget 1 2>"$work/err"
code=$?
set -e
refused=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.2f", b - a}')
minimum=$(sed -n 's/.*below the minimum \([^ ]*\) for this mesh.*/\1/p' "$work/err")
echo "--memory-budget 1: exit $code in $refused s: $(cat "$work/err")"
for i in "${!budgets[@]}"; do
  [ "${budgets[$i]}" != min ] || budgets[$i]=$minimum
done
first=$(run none)
rows=()
for b in "${budgets[@]}"; do rows+=("$b $(run "$b")"); done
last=$(run none)
base=$(awk -v a="${first%% *}" -v b="${last%% *}" 'BEGIN{print (a < b ? a : b)}')
echo "| --memory-budget | wall s | x unbounded | link s | peak resident MiB | peak anonymous MiB | spilled MiB |"
echo "|---|---|---|---|---|---|---|"
for r in "none(first) $first" "${rows[@]}" "none(last) $last"; do
  set -- $r
  if [ "$2" = timeout ]; then
    echo "| $1 | > $limit | > $(awk -v l="$limit" -v b="$base" 'BEGIN{printf "%.1f", l/b}') | | | | |"
  else
    echo "| $1 | $2 | $(awk -v t="$2" -v b="$base" 'BEGIN{printf "%.2f", t/b}') | $3 | $4 | $5 | $6 |"
  fi
done
