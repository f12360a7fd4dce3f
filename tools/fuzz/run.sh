#!/usr/bin/env bash
# Runs every fuzz target for SECONDS (default 600) on stable Rust, seeded with the corpus of
# bad files (tests/corpus) and small good meshes. Needs cargo-fuzz: `cargo install cargo-fuzz`.
#   tools/fuzz/run.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(read_ply read_off read_obj read_stl read_any); fi
for t in "${targets[@]}"; do
    corpus=${FUZZ_CORPUS:-/tmp/hantun-fuzz}/$t
    mkdir -p "$corpus"
    cp tests/corpus/* "$corpus"/ 2>/dev/null || true
    cp tools/fuzz/seeds/* "$corpus"/ 2>/dev/null || true
    echo "== $t for $secs s"
    cargo fuzz run --fuzz-dir tools/fuzz --sanitizer none "$t" "$corpus" -- \
        -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 -max_len=65536 2>&1 | tail -n 4
done
