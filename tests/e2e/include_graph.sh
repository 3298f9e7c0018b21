#!/bin/sh
# The areas' dependency rule: an area includes only headers of its own area and of areas below
# it, in the order base < sim < analysis, io < render < scene < study < cli, where analysis and
# io stand on one level and include neither the other. Every public header
# include/granseg/NAME.h has its area in the table below (a header without an entry, or an
# entry without its header, fails); src/AREA/*.c and src/AREA/*.h are AREA's, and a private
# header "AREA/NAME.h" is AREA's. Each #include "..." in a public header or a source file of
# src/AREA/ is checked; a break fails with one line per include,
#   FILE: includes HEADER (area X above area Y)
# and on success the script prints the include graph: each area with the areas it includes and
# how many #include lines do so. Before the repository, the check runs on a clean sample tree
# (which must pass) and on one defective copy per rule (each must fail with its line), so that
# it is known to catch what it looks for. INCLUDE_ROOT=DIR checks the tree under DIR instead.
# GRANSEG (the binary) is not needed.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Area levels; analysis and io share level 2 and are kept apart by a rule of their own.
cat > "$tmp/levels" <<'LEVELS'
base 0
sim 1
analysis 2
io 2
render 3
scene 4
study 5
cli 6
LEVELS

# The area of every public header of include/granseg/.
cat > "$tmp/headers" <<'HEADERS'
aggregate study
array base
claims study
atomic_file io
available_area analysis
calibration scene
build_info scene
caption io
checkpoint io
clock base
csv io
domains analysis
end_walls analysis
execute study
fields analysis
figure io
fits analysis
fs_util io
histogram analysis
html io
image base
image_scale io
manifest io
measures analysis
msw analysis
output io
params base
path base
plan scene
plot io
png_writer io
pool study
preset scene
render render
report study
scene scene
sim sim
slurm study
snapshot base
status base
store study
study study
sweep study
temperature analysis
tradeoff study
trajectory io
video io
video_reader io
voronoi analysis
walls analysis
HEADERS

# check ROOT TABLE: the tree under ROOT against the header table TABLE. Prints one line per
# problem and returns 1 when there is any; otherwise writes the include graph to $tmp/graph.
check() {
  root=$1
  table=$2
  : > "$tmp/files"
  for h in "$root"/include/granseg/*.h; do
    [ -f "$h" ] && printf 'header\t%s\n' "${h#"$root"/}" >> "$tmp/files"
  done
  for d in "$root"/src/*/; do
    [ -d "$d" ] || continue
    area=$(basename "$d")
    for f in "$d"*.c "$d"*.h; do
      [ -f "$f" ] && printf '%s\t%s\n' "$area" "${f#"$root"/}" >> "$tmp/files"
    done
  done
  awk -F '\t' -v root="$root" -v levels="$tmp/levels" -v table="$table" \
      -v graph="$tmp/graph" '
    BEGIN {
      while ((getline line < levels) > 0) { split(line, p, " "); level[p[1]] = p[2]; order[++areas] = p[1] }
      while ((getline line < table) > 0) {
        split(line, p, " ")
        if (!(p[2] in level)) { printf "include/granseg/%s.h: area %s in the header table is none of the areas\n", p[1], p[2]; bad = 1 }
        area_of["granseg/" p[1] ".h"] = p[2]
        listed["include/granseg/" p[1] ".h"] = 1
      }
    }
    # the area of a quoted include, or "" when the header belongs to none
    function area_of_include(h,    d) {
      if (h in area_of) return area_of[h]
      d = h
      sub(/\/.*/, "", d)
      if (d != h && d in level) return d
      return ""
    }
    {
      file = $2
      if ($1 == "header") {
        if (!(file in listed)) { printf "%s: no area in the header table\n", file; bad = 1; next }
        seen[file] = 1
        from = area_of["granseg/" substr(file, length("include/granseg/") + 1)]
      } else {
        from = $1
        if (!(from in level)) { printf "%s: src/%s is none of the areas\n", file, from; bad = 1; next }
      }
      path = root "/" file
      while ((getline line < path) > 0) {
        if (line !~ /^[ \t]*#[ \t]*include[ \t]*"/) continue
        h = line
        sub(/^[ \t]*#[ \t]*include[ \t]*"/, "", h)
        sub(/".*/, "", h)
        to = area_of_include(h)
        if (to == "") { printf "%s: includes %s, a header of no area\n", file, h; bad = 1; continue }
        if (level[to] > level[from]) {
          printf "%s: includes %s (area %s above area %s)\n", file, h, to, from; bad = 1
        } else if (to != from && level[to] == level[from]) {
          printf "%s: includes %s (area %s beside area %s: the two include neither the other)\n", file, h, to, from
          bad = 1
        }
        count[from, to]++
      }
      close(path)
    }
    END {
      for (f in listed)
        if (!(f in seen)) { printf "%s: in the header table, but there is no such header\n", f; bad = 1 }
      if (bad) exit 1
      for (i = 1; i <= areas; i++) {
        a = order[i]
        text = ""
        for (j = 1; j <= areas; j++)
          if ((a, order[j]) in count)
            text = text (text == "" ? "" : ", ") order[j] " " count[a, order[j]]
        printf "  %-8s -> %s\n", a, (text == "" ? "(nothing)" : text) > graph
      }
    }' "$tmp/files"
}

# --- the check checks: a clean sample passes, each defect fails with its line -------------
sample="$tmp/clean"
mkdir -p "$sample/include/granseg" "$sample/src/base" "$sample/src/analysis" "$sample/src/io" \
  "$sample/src/render"
printf 'st base\nan analysis\nlo io\nhi render\n' > "$tmp/sample_headers"
printf '#include <stddef.h>\n' > "$sample/include/granseg/st.h"
printf '#include "granseg/st.h"\n' > "$sample/include/granseg/an.h"
printf '#include "granseg/st.h"\n' > "$sample/include/granseg/lo.h"
printf '#include "granseg/lo.h"\n#include "granseg/an.h"\n' > "$sample/include/granseg/hi.h"
printf '#include "granseg/st.h"\n' > "$sample/src/base/st.c"
printf '#include "granseg/an.h"\n#include "analysis/an_private.h"\n' > "$sample/src/analysis/an.c"
printf '#include "granseg/st.h"\n' > "$sample/src/analysis/an_private.h"
printf '#include <stdio.h>\n#include "granseg/lo.h"\n' > "$sample/src/io/lo.c"
printf '#include "granseg/hi.h"\n#include "render/hi_private.h"\n' > "$sample/src/render/hi.c"
printf '  #  include "granseg/lo.h"\n' > "$sample/src/render/hi_private.h"
if ! check "$sample" "$tmp/sample_headers" > "$tmp/out"; then
  cat "$tmp/out"; echo "FAIL: the clean sample is refused"; exit 1
fi
# selftest NAME EXPECTED_LINE FILE TEXT [TABLE_LINE]: TEXT appended to FILE of a copy of the
# sample (and TABLE_LINE to its table) must fail with EXPECTED_LINE among the problems.
selftest() {
  rm -rf "$tmp/bad"
  cp -r "$sample" "$tmp/bad"
  cp "$tmp/sample_headers" "$tmp/bad_headers"
  mkdir -p "$(dirname "$tmp/bad/$3")"
  printf '%s\n' "$4" >> "$tmp/bad/$3"
  [ $# -ge 5 ] && printf '%s\n' "$5" >> "$tmp/bad_headers"
  if check "$tmp/bad" "$tmp/bad_headers" > "$tmp/out"; then
    echo "FAIL: the check does not catch: $1"; exit 1
  fi
  if ! grep -qxF "$2" "$tmp/out"; then
    cat "$tmp/out"; echo "FAIL: the check does not say \"$2\" for: $1"; exit 1
  fi
}
selftest "a lower area including a higher public header" \
  "src/base/st.c: includes granseg/hi.h (area render above area base)" \
  src/base/st.c '#include "granseg/hi.h"'
selftest "a public header including a higher one" \
  "include/granseg/lo.h: includes granseg/hi.h (area render above area io)" \
  include/granseg/lo.h '#include "granseg/hi.h"'
selftest "a lower area including a higher private header" \
  "src/io/lo.c: includes render/hi_private.h (area render above area io)" \
  src/io/lo.c '#include "render/hi_private.h"'
selftest "a private header including a higher header" \
  "src/analysis/an_private.h: includes granseg/hi.h (area render above area analysis)" \
  src/analysis/an_private.h '# include "granseg/hi.h"'
selftest "io including analysis" \
  "src/io/lo.c: includes granseg/an.h (area analysis beside area io: the two include neither the other)" \
  src/io/lo.c '#include "granseg/an.h"'
selftest "analysis including io" \
  "src/analysis/an.c: includes granseg/lo.h (area io beside area analysis: the two include neither the other)" \
  src/analysis/an.c '#include "granseg/lo.h"'
selftest "a header without an entry" \
  "include/granseg/new.h: no area in the header table" \
  include/granseg/new.h '#include "granseg/st.h"'
selftest "an entry without its header" \
  "include/granseg/gone.h: in the header table, but there is no such header" \
  src/base/st.c '' 'gone io'
selftest "an include of no area" \
  "src/io/lo.c: includes local.h, a header of no area" \
  src/io/lo.c '#include "local.h"'
selftest "a header given an area that does not exist" \
  "include/granseg/st.h: area kernel in the header table is none of the areas" \
  src/base/st.c '' 'st kernel'
selftest "a source directory of no area" \
  "src/extra/x.c: src/extra is none of the areas" \
  src/extra/x.c '#include "granseg/st.h"'

# --- the repository -------------------------------------------------------------------------
root=${INCLUDE_ROOT:-.}
if check "$root" "$tmp/headers" > "$tmp/out"; then
  echo "ok: $(wc -l < "$tmp/files") files; include graph (area -> included area, #include lines):"
  cat "$tmp/graph"
  exit 0
fi
cat "$tmp/out"
echo "FAIL: $(grep -c . "$tmp/out") problems with the areas' includes"
exit 1
