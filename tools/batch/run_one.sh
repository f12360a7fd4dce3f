#!/usr/bin/env bash
# One mesh of a batch: `run_one.sh MESH OUT [hantun loops options...]`.
# Writes OUT/NAME.json (the loops, with --stats), OUT/logs/NAME.log (hantun's stderr) and
# OUT/NAME.exit (hantun's exit code, a tab, the mesh path), where NAME is the file name
# without .gz and its extension; exits with hantun's code. The hantun binary is $HANTUN,
# else `hantun` on PATH. Meshes of one batch need distinct names.
set -u
if [ $# -lt 2 ]; then
    echo "usage: run_one.sh MESH OUT [hantun loops options...]" >&2
    exit 64
fi
mesh=$1
out=$2
shift 2
name=$(basename "$mesh")
name=${name%.gz}
name=${name%.*}
mkdir -p "$out/logs"
# --stats adds seconds and peak memory to the JSON for the summary; stderr is not a
# terminal here, so the log gets the summary lines and no progress bars.
"${HANTUN:-hantun}" loops "$mesh" -o "$out/$name.json" --stats "$@" >"$out/logs/$name.log" 2>&1
code=$?
# Written last and whole: a summary made while the batch runs sees finished meshes only.
printf '%s\t%s\n' "$code" "$mesh" >"$out/$name.exit.tmp" && mv "$out/$name.exit.tmp" "$out/$name.exit"
exit "$code"
