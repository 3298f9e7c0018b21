#!/bin/sh
# tools/figure_verdicts.sh rebuilds the figure rows' verdicts from the generated claims table:
# rows whose verdicts were changed by hand come back as the committed documents have them
# (which docs_check.sh holds to the table), groups split and merged by verdict, and a row that
# names a claim the table lacks is refused with the file and line, the document left as it was.
set -eu
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "figure_verdicts: $*"; exit 1; }
mkdir -p "$tmp/root/presets/claims"
cp README.md "$tmp/root/README.md"
cp presets/README.md "$tmp/root/presets/README.md"
cp presets/claims/README.md "$tmp/root/presets/claims/README.md"
sh tools/figure_verdicts.sh "$tmp/root" 2>"$tmp/log" || fail "on the committed documents: $(cat "$tmp/log")"
[ ! -s "$tmp/log" ] || fail "the committed documents changed: $(cat "$tmp/log")"
# a whole group with a wrong verdict, and one group split in two with a wrong half
sed -i 's/\*\*reproduced\*\* (claims S4)/**differs** (claims S4)/' "$tmp/root/README.md"
grep -q '^| 9 |.*\*\*reproduced\*\* (claims S1), ' "$tmp/root/presets/README.md" ||
  fail "presets/README.md's figure 9 row is not as this test expects"
sed -i '/^| 9 |/s/\*\*reproduced\*\* (claims S1), \*\*[a-z ]*\*\* (claims S1B)/**partly** (claims S1, S1B)/' \
  "$tmp/root/presets/README.md"
cmp -s "$tmp/root/presets/README.md" presets/README.md && fail "the test's edit of figure 9 did not apply"
sh tools/figure_verdicts.sh "$tmp/root" 2>"$tmp/log" || fail "$(cat "$tmp/log")"
cmp "$tmp/root/README.md" README.md || fail "README.md's rows are not the table's"
cmp "$tmp/root/presets/README.md" presets/README.md || fail "presets/README.md's rows are not the table's"
grep -q 'README.md:[0-9]*: \*\*reproduced\*\* (claims S4)' "$tmp/log" || fail "no line for the change: $(cat "$tmp/log")"
# an id the table lacks: exit 1, the file and line named, the document unchanged
sed -i 's/(claims S4)/(claims S4, Z9)/' "$tmp/root/README.md"
cp "$tmp/root/README.md" "$tmp/before"
rc=0
sh tools/figure_verdicts.sh "$tmp/root" 2>"$tmp/log" || rc=$?
[ "$rc" -eq 1 ] || fail "an unknown claim: exit $rc"
grep -q 'README.md:[0-9]*: claim Z9 is not in the generated table' "$tmp/log" || fail "$(cat "$tmp/log")"
cmp -s "$tmp/before" "$tmp/root/README.md" || fail "the refused document was rewritten"
echo "ok: the figure rows follow the generated table"
