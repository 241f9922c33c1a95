#!/usr/bin/env bash
# Feeds OctoPrint's watched folder from tabby's output folder: every finished 3MF that
# `tabby watch` writes is sliced to G-code with PrusaSlicer, and the G-code is renamed into
# the watched folder whole, where OctoPrint picks it up.
#
# Usage: octoprint-feed.sh OUT WATCHED [--once] [--config PROFILE.ini]
#   OUT       tabby's output folder (tabby watch IN --out OUT)
#   WATCHED   OctoPrint's watched folder (Settings > Folders; default ~/.octoprint/watched)
#   --once    slice what is there and exit (for cron); default: look every
#             $TABBY_FEED_INTERVAL seconds (2)
#   --config  a PrusaSlicer config bundle or profile (.ini) for the printer, filament and
#             print settings; without it PrusaSlicer's defaults are used
# Environment: PRUSA_SLICER (default prusa-slicer), TABBY_FEED_INTERVAL.
#
# A 3MF in OUT is complete when it exists (tabby renames it into place last), so no settling
# is needed here. Each 3MF is sliced once; it is sliced again only when it is replaced by a
# newer one. Slicing writes to a hidden `.NAME.gcode.part` in WATCHED, which OctoPrint
# ignores, and renames it to NAME.gcode when done. Failures are logged in OUT/.octoprint-feed/.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  sed -n '6,13p' "$0" >&2
  exit 2
fi
out=$1
watched=$2
shift 2
once=0
config=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --once) once=1 ;;
    --config)
      [[ $# -ge 2 ]] || { echo "octoprint-feed: --config needs a file" >&2; exit 2; }
      config=(--load "$2")
      shift
      ;;
    *) echo "octoprint-feed: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
slicer=${PRUSA_SLICER:-prusa-slicer}
interval=${TABBY_FEED_INTERVAL:-2}
command -v "$slicer" >/dev/null || { echo "octoprint-feed: $slicer is not installed" >&2; exit 3; }
[[ -d $out ]] || { echo "octoprint-feed: $out is not a folder" >&2; exit 2; }
[[ -d $watched ]] || { echo "octoprint-feed: $watched is not a folder" >&2; exit 2; }
state="$out/.octoprint-feed"
mkdir -p "$state"

feed_one() {
  local model=$1 name mark part
  name=$(basename "$model" .3mf)
  mark="$state/$name.done"
  if [[ -e $mark && ! $model -nt $mark ]]; then
    return 0
  fi
  part="$watched/.$name.gcode.part"
  if "$slicer" --export-gcode "${config[@]}" --output "$part" "$model" >"$state/$name.log" 2>&1 \
    && [[ -s $part ]]; then
    mv -f "$part" "$watched/$name.gcode"
    echo "octoprint-feed: $name.gcode"
  else
    rm -f "$part"
    echo "octoprint-feed: slicing $name.3mf failed; see $state/$name.log" >&2
  fi
  # Not again until the 3MF is replaced.
  touch -r "$model" "$mark"
}

trap 'exit 0' INT TERM
while true; do
  for model in "$out"/*.3mf; do
    [[ -e $model ]] || continue
    feed_one "$model"
  done
  if [[ $once == 1 ]]; then
    break
  fi
  sleep "$interval"
done
