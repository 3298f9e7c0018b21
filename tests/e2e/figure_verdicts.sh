#!/bin/sh
# tools/figure_verdicts.sh writes the figure rows' verdicts from the generated claims table: on
# a small root, a cell of verdict groups is rebuilt from its ids (a wrong verdict corrected,
# neighbours of one verdict merged, a group split where its ids' verdicts differ), other cells
# and other lines are left alone, and a document that names a claim the table lacks is left
# unchanged with its file and line named while the other is written. On the committed
# documents, which docs_check.sh holds to the table, it changes nothing.
set -eu
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "figure_verdicts: $*"; exit 1; }
r="$tmp/small"
mkdir -p "$r/presets/claims"
cat > "$r/presets/claims/README.md" <<'T'
<!-- claims.md begins -->
| id | the paper | where | number | criterion | verdict | size | note |
|---|---|---|---|---|---|---|---|
| A1 | q | p | 1 | `a` | **reproduced** | s |  |
| A2 | q | p | 1 | `a` | **reproduced** | s |  |
| B1 | q | p | 1 | `a` | **partly** | s |  |
| C1 | q | p | - | `a` | **not evaluated** | s |  |
<!-- claims.md ends -->
T
cat > "$r/README.md" <<'T'
Prose keeps its words: **differs** (claims A1).
| figure | shows | verdict |
|---|---|---|
| 1 | a cell with **partly** (claims A1) in prose | **differs** (claims A1), **partly** (claims A2) |
| 2 | two verdicts in one group | **partly** (claims A1, B1, C1) |
| 3 | already right | **reproduced** (claims A1, A2), **partly** (claims B1) |
T
cat > "$r/presets/README.md" <<'T'
| 1 | `cmd` | 10 | **reproduced** (claim B1) | <img src="x.png"> |
| 2 | `cmd` | 10 | **partly** (claims Z9) | <img src="x.png"> |
T
cp "$r/presets/README.md" "$tmp/presets_before"
rc=0
sh tools/figure_verdicts.sh "$r" 2>"$tmp/log" || rc=$?
[ "$rc" -eq 1 ] || fail "a claim the table lacks: exit $rc ($(cat "$tmp/log"))"
grep -q "presets/README.md:2: claim Z9 is not in the generated table" "$tmp/log" || fail "$(cat "$tmp/log")"
cmp -s "$tmp/presets_before" "$r/presets/README.md" || fail "the refused document was rewritten"
cat > "$tmp/want" <<'T'
Prose keeps its words: **differs** (claims A1).
| figure | shows | verdict |
|---|---|---|
| 1 | a cell with **partly** (claims A1) in prose | **reproduced** (claims A1, A2) |
| 2 | two verdicts in one group | **reproduced** (claims A1), **partly** (claims B1), **not evaluated** (claims C1) |
| 3 | already right | **reproduced** (claims A1, A2), **partly** (claims B1) |
T
cmp "$tmp/want" "$r/README.md" || fail "README.md: $(diff "$tmp/want" "$r/README.md")"
grep -q 'README.md:4: \*\*reproduced\*\* (claims A1, A2)' "$tmp/log" || fail "no line for a change: $(cat "$tmp/log")"
! grep -q 'README.md:6:' "$tmp/log" || fail "a row that did not change is reported: $(cat "$tmp/log")"
for f in "$r"/*figure_verdicts* "$r"/presets/*figure_verdicts*; do
  [ ! -e "$f" ] || fail "a temporary file is left: $f"
done
# the other document, once its unknown id is gone, is written too
sed -i '/Z9/d' "$r/presets/README.md"
sh tools/figure_verdicts.sh "$r" 2>"$tmp/log" || fail "$(cat "$tmp/log")"
# shellcheck disable=SC2016
grep -q '^| 1 | `cmd` | 10 | \*\*partly\*\* (claims B1) | <img src="x.png"> |$' "$r/presets/README.md" ||
  fail "presets/README.md: $(cat "$r/presets/README.md")"
# the committed documents
c="$tmp/committed"
mkdir -p "$c/presets/claims"
cp README.md "$c/README.md"
cp presets/README.md "$c/presets/README.md"
cp presets/claims/README.md "$c/presets/claims/README.md"
sh tools/figure_verdicts.sh "$c" 2>"$tmp/log" || fail "on the committed documents: $(cat "$tmp/log")"
[ ! -s "$tmp/log" ] || fail "the committed documents changed: $(cat "$tmp/log")"
cmp -s "$c/README.md" README.md || fail "README.md was rewritten"
cmp -s "$c/presets/README.md" presets/README.md || fail "presets/README.md was rewritten"
echo "ok: the figure rows follow the generated table"
