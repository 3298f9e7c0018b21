#!/bin/sh
# Writes the verdicts of the figure rows of README.md and presets/README.md from the generated
# claims table (presets/claims/README.md, `granseg claims`' output). In each row of a figure
# table (a line beginning `| N |`), a cell that holds only verdict groups,
# `**VERDICT** (claims ID, ...), **VERDICT** (claims ID, ...)`, is written anew from the cell's
# own claim IDs, in their order: each ID with the table's verdict, neighbours of one verdict in
# one group. Other cells are left as they are (docs_check.sh holds every verdict of a document
# to the table). A document that names an ID the table lacks is left unchanged, with the file,
# line and ID on stderr, and the exit status is 1; the other document is still written.
#
# usage: tools/figure_verdicts.sh [ROOT]   (default: the repository this script is in)
set -eu
root=${1:-$(dirname "$0")/..}
table="$root/presets/claims/README.md"
[ -f "$table" ] || { echo "figure_verdicts: $table: no such file" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk -f "$(dirname "$0")/claims_table_verdicts.awk" "$table" > "$tmp/verdicts"
[ -s "$tmp/verdicts" ] || { echo "figure_verdicts: $table holds no generated table" >&2; exit 2; }
status=0
for doc in "$root/README.md" "$root/presets/README.md"; do
  [ -f "$doc" ] || continue
  new="$doc.figure_verdicts.$$"
  if awk -v vf="$tmp/verdicts" -v doc="$doc" '
    BEGIN {
      FS = "\t"; while ((getline l < vf) > 0) { split(l, c, "\t"); verdict[c[1]] = c[2] }; FS = " "
      group = "\\*\\*(reproduced|partly|differs|undecided|not evaluated|not checked)\\*\\* \\(claims? [A-Z][A-Z0-9]*(, [A-Z][A-Z0-9]*)*\\)"
      only_groups = "^ " group "(, " group ")* $"
    }
    # the cell written anew from its ids, or "" when one is not in the table
    function rebuilt(cell,    rest, ids, part, k, i, n, id, out, last, v) {
      n = 0; rest = cell
      while (match(rest, /\(claims? [^)]*\)/)) {
        ids = substr(rest, RSTART, RLENGTH); rest = substr(rest, RSTART + RLENGTH)
        sub(/^\(claims? /, "", ids); sub(/\)$/, "", ids)
        k = split(ids, part, ", ")
        for (i = 1; i <= k; i++) id[++n] = part[i]
      }
      out = ""; last = ""
      for (i = 1; i <= n; i++) {
        if (!(id[i] in verdict)) {
          printf "figure_verdicts: %s:%d: claim %s is not in the generated table\n", doc, NR, id[i] > "/dev/stderr"
          return ""
        }
        v = verdict[id[i]]
        if (v == last) out = out ", " id[i]
        else out = out (out == "" ? "" : "), ") "**" v "** (claims " id[i]
        last = v
      }
      return " " out ") "
    }
    !/^\| [0-9]+ \|/ { print; next }
    {
      # cells between the bars; a figure row has no bar inside a cell
      n = split($0, cell, "|"); line = cell[1]
      for (col = 2; col <= n; col++) {
        if (col < n && cell[col] ~ only_groups) {
          r = rebuilt(cell[col])
          if (r == "") bad = 1
          else {
            if (r != cell[col]) printf "figure_verdicts: %s:%d:%s\n", doc, NR, r > "/dev/stderr"
            cell[col] = r
          }
        }
        line = line "|" cell[col]
      }
      print line
    }
    END { exit bad }' "$doc" > "$new"; then
    if cmp -s "$new" "$doc"; then rm -f "$new"; else mv "$new" "$doc"; fi
  else
    rm -f "$new"
    status=1
  fi
done
exit "$status"
