#!/usr/bin/env bash
# Runs every example of examples/ with two tabby binaries and compares what they write, byte for byte:
# the 3MF and the report (the report's timings left out). A refactoring that must not change
# behaviour passes this with the binary of the commit before it and the binary after it.
#
#   scripts/same-outputs.sh BEFORE_BINARY AFTER_BINARY
#
# Exit status: 0 when every output is identical, 1 when one differs, 2 on a usage error.
set -euo pipefail
if [ $# -ne 2 ] || [ ! -x "$1" ] || [ ! -x "$2" ]; then
    echo "usage: $0 BEFORE_BINARY AFTER_BINARY (both executable)" >&2
    exit 2
fi
before=$(realpath "$1")
after=$(realpath "$2")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The report without the fields that measure time.
strip_report() {
    python3 -c 'import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k != "timings" and not k.endswith("seconds")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))' "$1"
}

status=0
for model in "$root"/examples/*/*.stl; do
    name=$(basename "$model" .stl)
    for side in before after; do
        bin=$before
        [ "$side" = after ] && bin=$after
        mkdir -p "$work/$side"
        "$bin" apply --quiet "$model" -o "$work/$side/$name.3mf" || { echo "$name: $side failed"; status=1; }
    done
    for side in before after; do
        strip_report "$work/$side/$name.report.json" >"$work/$side/$name.report.stripped"
    done
    if cmp -s "$work/before/$name.3mf" "$work/after/$name.3mf" &&
        cmp -s "$work/before/$name.report.stripped" "$work/after/$name.report.stripped"; then
        echo "$name: identical"
    else
        echo "$name: DIFFERS"
        status=1
    fi
done
exit $status
