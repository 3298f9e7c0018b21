#!/bin/sh
# The run store verifies what it serves. A small batch (one observer with series.csv, plots,
# figure.png, voronoi_hist.csv, params.ini and final.bin) is stored; then each kind of stored
# file is damaged in each way (cut at a row boundary, or for a binary file at its middle; cut
# inside a row; one value edited, or for a binary file one byte; removed; emptied), and the
# same batch into a new directory either gives the bytes of the clean batch, with the store's
# file repaired, or fails naming the store's file: never exit 0 with other bytes. The same for
# the observer's own `.done` (its manifest). A damaged observer drawn by --collect (which runs
# nothing) is refused naming the file, and the next batch repairs it. A `.done` of an older
# granseg (no manifest) is trusted and its manifest recorded, after which damage is caught.
# A stored observer served to a request of another duration is checked too: an edited longer
# series.csv is not cut into a shorter request's rows, an edited final.bin is not continued
# into a longer request; each gives the bytes of an empty store's batch.
set -eu
. tests/support/e2e_setup.sh
cd "$tmp"
cat > s.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 40
n_p = 150
[run]
duration = 0.5
sample_interval = 0.1
[sample]
measures = msw, voronoi
msw_interval = 0.1
voronoi_interval = 0.1
[output]
products = series, plot, figure
figure_times = 0.2, 0.5
[sweep]
system.n_p = 150
aggregate = series
INI
"$G" batch s.ini --store S --out clean -j 1 --quiet
obs=$(ls -d S/*/o-*)
[ "$(echo "$obs" | wc -l)" -eq 1 ] || fail "not one observer"
for f in series.csv params.ini figure.png voronoi_hist.csv final.bin .done; do
  [ -f "$obs/$f" ] || fail "the stored observer has no $f"
done
grep -q '^granseg manifest 1$' "$obs/.done" || fail ".done holds no manifest"
cp -a S pristine

# every file of two directories but the PDFs (their creation date), the provenance and the
# pages that show it (each command's own date, command line and CPU time), byte for byte
same() { # a b
  (cd "$1" && find . -type f ! -name '*.pdf' ! -name '.granseg.lock' ! -name provenance.ini \
    ! -name index.html | sort) > list.a
  (cd "$2" && find . -type f ! -name '*.pdf' ! -name '.granseg.lock' ! -name provenance.ini \
    ! -name index.html | sort) > list.b
  cmp -s list.a list.b || { diff list.a list.b; return 1; }
  while read -r g; do cmp -s "$1/$g" "$2/$g" || { echo "$2/$g differs from $1/$g"; return 1; }; done < list.a
}

size() { wc -c < "$1" | tr -d ' '; }
text() { case $1 in *.csv | *.ini | .done) return 0 ;; esac; return 1; }
# cut at a row boundary: the first half of the lines (a binary file: its first half)
cut_row() {
  if text "$1"; then n=$(($(wc -l < "$1") / 2)); head -n "$n" "$1" > cut.tmp
  else head -c "$(($(size "$1") / 2))" "$1" > cut.tmp; fi
  cat cut.tmp > "$1"
}
# cut inside the last row
cut_mid() { head -c "$(($(size "$1") - 5))" "$1" > cut.tmp; cat cut.tmp > "$1"; }
# one value edited: the last digit of the last line that ends in one (a binary file: one byte
# in its middle)
edit() {
  if text "$1"; then
    n=$(awk '/[0-9]$/ { n = NR } END { print n + 0 }' "$1")
    [ "$n" -gt 0 ] || fail "$1: no line ends in a digit"
    awk -v n="$n" 'NR == n { c = substr($0, length($0)); $0 = substr($0, 1, length($0) - 1) (c == "9" ? "8" : c + 1) } { print }' "$1" > cut.tmp
    cat cut.tmp > "$1"
  else
    at=$(($(size "$1") / 2))
    b=$(od -An -tu1 -j "$at" -N 1 "$1" | tr -d ' ')
    printf "\\$(printf '%03o' $(((b + 1) % 256)))" | dd of="$1" bs=1 seek="$at" conv=notrunc 2> /dev/null
  fi
}
removed() { rm "$1"; }
emptied() { : > "$1"; }

repaired=0 refused=0 k=0
for f in series.csv params.ini figure.png voronoi_hist.csv final.bin .done; do
  for how in cut_row cut_mid edit removed emptied; do
    k=$((k + 1))
    rm -rf S && cp -a pristine S
    "$how" "$obs/$f"
    cmp -s "$obs/$f" "pristine/${obs#S/}/$f" 2> /dev/null && fail "$f $how: the file is unchanged"
    rc=0
    "$G" batch s.ini --store S --out "r$k" -j 1 --quiet 2> "r$k.err" || rc=$?
    if [ "$rc" -eq 0 ]; then
      same clean "r$k" || fail "$f $how: exit 0 with other bytes than the clean batch"
      if [ "$f" != .done ]; then
        cmp -s "$obs/$f" "pristine/${obs#S/}/$f" || fail "$f $how: exit 0, but the store's file is not repaired"
      fi
      grep -q '^granseg manifest 1$' "$obs/.done" || fail "$f $how: the repaired observer has no manifest"
      repaired=$((repaired + 1))
    else
      grep -qF "$tmp/$obs" "r$k.err" || { cat "r$k.err"; fail "$f $how: exit $rc without naming the store's file"; }
      refused=$((refused + 1))
    fi
  done
done

# --collect runs nothing: a damaged stored file is refused, named, and the next batch repairs it
rm -rf S && cp -a pristine S
edit "$obs/series.csv"
rc=0
"$G" batch s.ini --collect --store S --out collected --quiet 2> collect.err || rc=$?
[ "$rc" -ne 0 ] || fail "--collect: exit 0 from an edited series.csv"
grep -qF "$tmp/$obs/series.csv: its SHA-256 digest is not the one $tmp/$obs/.done records" collect.err ||
  { cat collect.err; fail "--collect: the message does not name the stored file"; }
[ ! -e collected/m000/.done ] || fail "--collect drew the damaged member"
"$G" batch s.ini --store S --out collected --quiet
same clean collected || fail "the batch after --collect did not repair the observer"

# an older granseg's marker: trusted, its manifest recorded, then damage is caught
rm -rf S && cp -a pristine S
printf 'finished\n' > "$obs/.done"
"$G" batch s.ini --store S --out legacy --quiet
same clean legacy || fail "an older marker's observer is not served as it is"
grep -q '^granseg manifest 1$' "$obs/.done" || fail "no manifest recorded for an older marker"
cmp -s "$obs/.done" "pristine/${obs#S/}/.done" || fail "the recorded manifest is not the run's"
edit "$obs/voronoi_hist.csv"
"$G" batch s.ini --store S --out legacy2 --quiet
same clean legacy2 || fail "damage after the recorded manifest is not repaired"

# served from another duration: rows cut from a longer observer, a shorter one continued
cat > r.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 40
n_p = 150
[run]
duration = 0.55
sample_interval = 0.1
[sample]
measures = msw
msw_interval = 0.1
[output]
products = series, plot
[sweep]
system.n_p = 150
aggregate = series
INI
"$G" batch r.ini --store T --out t55 --quiet
for d in 0.45 0.65; do
  "$G" batch r.ini --set run.duration=$d --store "E$d" --out "e$d" --quiet
done
cp -a T T.pristine
long=$(dirname "$(grep -l '^duration = 0.55' T/*/o-*/params.ini)")
edit "$long/series.csv"
"$G" batch r.ini --set run.duration=0.45 --store T --out t45 --quiet
same e0.45 t45 || fail "rows were served from an edited longer series.csv"
[ ! -e "$long/.done" ] || fail "the edited longer observer is still marked done"
"$G" batch r.ini --store T --out t55b --quiet
same t55 t55b || fail "the edited longer observer was not run again"
rm -rf T && cp -a T.pristine T
edit "$long/final.bin"
"$G" batch r.ini --set run.duration=0.65 --store T --out t65 --quiet
same e0.65 t65 || fail "a longer request was continued from an edited final.bin"
echo "ok ($k damaged stores: $repaired repaired, $refused refused naming the file)"
