#!/bin/sh
# The loop of make gallery-full and make gallery-claims: a 640 px copy of each existing image,
# the names of those not made yet on the closing line.
# usage: gallery_thumbs.sh GRANSEG OUT_DIR LABEL NAME:PATH_UNDER_OUTPUT...
set -eu
G=$1
out=$2
label=$3
shift 3
mkdir -p "$out"
made=0
missing=""
for entry in "$@"; do
  name=${entry%%:*}
  src=output/${entry#*:}
  if [ -f "$src" ]; then
    "$G" thumbnail "$src" "$out/$name.png" --width 640
    made=$((made + 1))
  else
    missing="$missing $name"
  fi
done
echo "$label: $made images in $out${missing:+; not made yet:$missing}"
