#!/bin/sh
# Writes the verdicts of the figure rows of README.md and presets/README.md from the generated
# claims table (presets/claims/README.md, `granseg claims`' output): in each row of a figure
# table (a line beginning `| N |`), the verdicts column's `**VERDICT** (claims ID, ...)` groups
# are rebuilt from the row's own claim IDs, in their order, each with the table's verdict and
# neighbours of one verdict in one group. The IDs a row names are kept; a row naming an ID the
# table lacks is an error. docs_check.sh holds the documents to the same table.
#
# usage: tools/figure_verdicts.sh [ROOT]   (default: the repository this script is in)
set -eu
root=${1:-$(dirname "$0")/..}
table="$root/presets/claims/README.md"
[ -f "$table" ] || { echo "figure_verdicts: $table: no such file" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk '
  /^<!-- claims.md begins -->/ { on = 1; next }
  /^<!-- claims.md ends -->/ { on = 0; next }
  on && /^\| [A-Z][A-Z0-9]* \|/ && match($0, /\| \*\*[a-z ]+\*\* \|/) {
    printf "%s\t%s\n", $2, substr($0, RSTART + 4, RLENGTH - 8)
  }' "$table" > "$tmp/verdicts"
[ -s "$tmp/verdicts" ] || { echo "figure_verdicts: $table holds no generated table" >&2; exit 2; }
status=0
for doc in "$root/README.md" "$root/presets/README.md"; do
  [ -f "$doc" ] || continue
  awk -v vf="$tmp/verdicts" -v doc="$doc" '
    BEGIN {
      FS = "\t"; while ((getline l < vf) > 0) { split(l, c, "\t"); verdict[c[1]] = c[2] }; FS = " "
      group = "\\*\\*(reproduced|partly|differs|undecided|not evaluated|not checked)\\*\\* \\(claims? [A-Z][A-Z0-9]*(, [A-Z][A-Z0-9]*)*\\)"
      span = group "(, " group ")*"
    }
    !/^\| [0-9]+ \|/ || !match($0, span) { print; next }
    {
      head = substr($0, 1, RSTART - 1); m = substr($0, RSTART, RLENGTH)
      tail = substr($0, RSTART + RLENGTH)
      n = 0; rest = m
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
          bad = 1; v = "?"
        } else v = verdict[id[i]]
        if (v == last) out = out ", " id[i]
        else out = out (out == "" ? "" : "), ") "**" v "** (claims " id[i]
        last = v
      }
      line = head out ")" tail
      if (line != $0) printf "figure_verdicts: %s:%d: %s\n", doc, NR, out ")" > "/dev/stderr"
      print line
    }
    END { exit bad }' "$doc" > "$tmp/doc" || status=1
  [ "$status" -ne 0 ] || cmp -s "$tmp/doc" "$doc" || cat "$tmp/doc" > "$doc"
done
exit "$status"
