#!/bin/sh
# granseg claims on a store of tiny runs (a sixteenth of the tray, 0.5 s, two seeds): it runs
# what is missing, writes claims.md and claims.csv with one row per record, a late value's row
# equals the mean of the members' late values that the aggregate writes, a difference's
# uncertainty is the seeds' standard errors combined, --collect gives the same bytes without
# running, a bad record stops it with the file, line and key, and a failed simulation leaves its
# record not evaluated in a table that is written, with exit 1.
set -eu
GRANSEG=${GRANSEG:-build/granseg}
ROOT=$(pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cat >"$T/tiny.ini" <<EOF2
base = $ROOT/presets/standard.ini
; the method the counts below were seen at, whatever the presets' default
[method]
integrator = exact
update_fraction = 0.01
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 0.5
sample_interval = 0.05
[sample]
measures = available_area
area_interval = 0.05
[output]
products = series
[sweep]
system.n_p = 250:450:100
scale.drive = 1, 0
runs = 2
aggregate = late
measure = available_area
EOF2
cat >"$T/one.ini" <<EOF2
base = $ROOT/presets/standard.ini
; the method the counts below were seen at, whatever the presets' default
[method]
integrator = exact
update_fraction = 0.01
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 400
[run]
duration = 0.5
sample_interval = 0.05
[sample]
measures = available_area
area_interval = 0.05
[output]
products = series
EOF2
cat >"$T/hist.ini" <<EOF2
base = $ROOT/presets/fig07_voronoi_hist.ini
; the method the counts below were seen at, whatever the presets' default
[method]
integrator = exact
update_fraction = 0.01
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 0.4
sample_interval = 0.05
measure_start = 0.2
[sample]
voronoi_interval = 0.05
[sweep]
system.n_p = 250, 450
runs = 2
EOF2
# a test binary as cmocka prints its cases
mkdir "$T/tests"
printf '#!/bin/sh\necho "[       OK ] passes"\necho "[  FAILED  ] fails"\n' >"$T/tests/test_fake"
chmod +x "$T/tests/test_fake"
cat >"$T/records.ini" <<'EOF2'
[T1]
quote = the late area at the densest point
place = fixture
a.preset = tiny.ini
a.select = system.n_p=450, scale.drive=1
a.kind = late
criterion = value > 0 and value < 1
size = sixteenth
duration = 0.5 s
seeds = 2
paper_tray = full

[T2]
quote = driven against undriven at the densest point
place = fixture
a.preset = tiny.ini
a.select = system.n_p=450, scale.drive=1
a.kind = late
b.preset = tiny.ini
b.select = system.n_p=450, scale.drive=0
b.kind = late
number = a - b
criterion = value >= 3 * se
partly = value > 0
paper_tray = quarter

[T3]
quote = a midpoint of three points
place = fixture
a.preset = tiny.ini
a.select = scale.drive=1
a.kind = midpoint
criterion = abs(value - 0.58) <= 2 * se
paper_tray = full

[T4]
quote = a statement no number decides
place = fixture
not_checked = the fixture says so

[T5]
quote = the right peak at the densest point
place = fixture
a.preset = hist.ini
a.select = system.n_p=450
a.kind = peak
a.peak = right
criterion = value > 0

[T6]
quote = the compacities with a right peak at or beside the left one
place = fixture
a.preset = hist.ini
a.kind = count
a.where = right_position - left_position >= 0 and not missing(right_width)
criterion = value == 2

[T7]
quote = a test that passes
place = fixture
a.kind = test
a.test = test_fake
a.case = passes
criterion = a == 1

[T8]
quote = a test that fails
place = fixture
a.kind = test
a.test = test_fake
a.case = fails
criterion = a == 1

[T9]
quote = the records combined
place = fixture
a.kind = verdicts
a.of = T1, T7, T8
criterion = value == 3
partly = value >= 2

[T10]
quote = every other number of a curve and a series
place = fixture
a.preset = tiny.ini
a.select = scale.drive=1
a.kind = min_step
b.preset = tiny.ini
b.select = scale.drive=1
b.kind = max_rel_se
c.preset = tiny.ini
c.select = scale.drive=1
c.kind = first_curve_max
d.preset = tiny.ini
d.select = scale.drive=1, system.n_p=250
d.kind = slope
number = a + b + c + d
criterion = value > -1000

[T11]
quote = one run of a preset without a sweep, from t = 0 to 0.25 s
place = fixture
a.preset = one.ini
a.measure = available_area
a.kind = rise_at
a.t = 0.25
criterion = value > -1
EOF2

"$GRANSEG" claims "$T/records.ini" --store "$T/store" --out "$T/out" --tests "$T/tests" -j 1 \
    --quiet || fail "claims exited $?"
[ -f "$T/out/claims.md" ] && [ -f "$T/out/claims.csv" ] || fail "no table"
[ "$(wc -l <"$T/out/claims.csv")" -eq 12 ] || fail "claims.csv has not 11 rows"
head -1 "$T/out/claims.csv" | grep -q '^id,quote,place,number,uncertainty,criterion,verdict,size,duration,seeds,note$' ||
    fail "claims.csv header"

# T1: the mean of the two seeds' late values of members.csv (n_p = 450 driven: members 8, 9)
want=$(awk -F, '$1 == 8 || $1 == 9 { s += $5; n++ } END { printf "%.4g", s / n }' \
    "$T/out/data/tiny/members.csv")
grep -q "^\"T1\",\"[^\"]*\",\"fixture\",$want," "$T/out/claims.csv" ||
    fail "T1 is not $want: $(sed -n 2p "$T/out/claims.csv")"
grep -q '^"T1",.*,"reproduced",.*a smaller system than the paper' "$T/out/claims.csv" ||
    fail "T1 verdict or size note: $(sed -n 2p "$T/out/claims.csv")"
# T2: a - b, its error sqrt(se_a^2 + se_b^2) with se = |y1 - y2| / 2 for two seeds
want=$(awk -F, '$1 == 8 || $1 == 9 { a += $5; ya[$1] = $5 } $1 == 10 || $1 == 11 { b += $5; yb[$1] = $5 }
    END { ea = (ya[8] - ya[9]) / 2; eb = (yb[10] - yb[11]) / 2;
          printf "%.4g,%.2g", (a - b) / 2, sqrt(ea * ea + eb * eb) }' "$T/out/data/tiny/members.csv")
grep -q "^\"T2\",\"[^\"]*\",\"fixture\",$want," "$T/out/claims.csv" ||
    fail "T2 is not $want: $(sed -n 3p "$T/out/claims.csv")"
# T2's verdict by its criterion (value >= 3 se) and partly (value > 0), from those numbers
t2=$(echo "$want" | awk -F, '{ if ($1 >= 3 * $2) print "reproduced"; else if ($1 > 0) print "partly";
    else print "differs" }')
grep -q "^\"T2\",.*,\"$t2\"," "$T/out/claims.csv" || fail "T2 is not $t2: $(sed -n 3p "$T/out/claims.csv")"
# T3: three points cannot carry a sigmoid
grep -q '^"T3",.*,"undecided",.*3 points: the fit needs 5' "$T/out/claims.csv" ||
    fail "T3: $(sed -n 4p "$T/out/claims.csv")"
grep -q '^"T4",.*,"not checked",.*the fixture says so' "$T/out/claims.csv" || fail "T4"
# T5: peaks.csv's right peak at n_p = 450 (its second row), with its error
want=$(awk -F, 'NR == 3 { printf "%.4g,%.2g", $11, $12 }' "$T/out/data/hist/peaks.csv")
grep -q "^\"T5\",\"[^\"]*\",\"fixture\",$want," "$T/out/claims.csv" ||
    fail "T5 is not $want: $(grep '^"T5"' "$T/out/claims.csv")"
want=$(awk -F, 'NR > 1 && $11 - $7 >= 0 && $13 != "nan" { n++ } END { print n + 0 }' \
    "$T/out/data/hist/peaks.csv")
grep -q "^\"T6\",\"[^\"]*\",\"fixture\",$want,0," "$T/out/claims.csv" || fail "T6 is not $want"
grep -q '^"T7",.*,1,0,"a == 1","reproduced"' "$T/out/claims.csv" || fail "T7"
grep -q '^"T8",.*,0,0,"a == 1","differs"' "$T/out/claims.csv" || fail "T8"
grep -q '^"T9",.*,2,0,"value == 3","partly"' "$T/out/claims.csv" || fail "T9"
grep -q '^"T10",.*"value > -1000","reproduced"' "$T/out/claims.csv" || fail "T10"
# T11: the sample at t = 0.25 s minus the first, of the one run (m000)
want=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "available_area") c = i }
    NR == 2 { first = $c } NR > 1 && $1 + 0 > 0.2499 && $1 + 0 < 0.2501 { printf "%.4g", $c - first }' \
    "$T/out/data/one/m000/series.csv")
[ -n "$want" ] || fail "T11: no row at t = 0.25 in one's series.csv"
grep -q "^\"T11\",\"[^\"]*\",\"fixture\",$want,-," "$T/out/claims.csv" ||
    fail "T11 is not $want: $(grep '^"T11"' "$T/out/claims.csv")"
grep -q '^| T2 | driven against undriven' "$T/out/claims.md" || fail "claims.md row T2"
# the others: T1, T5, T6, T7, T10, T11 reproduced, T9 partly, T8 differs, T3 undecided, T4
case $t2 in
reproduced) counts='7 reproduced, 1 partly, 1 differs' ;;
partly) counts='6 reproduced, 2 partly, 1 differs' ;;
*) counts='6 reproduced, 1 partly, 2 differs' ;;
esac
grep -q "^11 records: $counts, 1 undecided, 0 not evaluated, 1 not checked" \
    "$T/out/claims.md" || fail "claims.md counts: $(tail -1 "$T/out/claims.md")"

# from the store alone: the same bytes, nothing run
cp "$T/out/claims.csv" "$T/first.csv"
cp "$T/out/claims.md" "$T/first.md"
rm -rf "$T/out"
"$GRANSEG" claims "$T/records.ini" --store "$T/store" --out "$T/out" --tests "$T/tests" \
    --collect --quiet || fail "--collect exited $?"
cmp -s "$T/first.csv" "$T/out/claims.csv" && cmp -s "$T/first.md" "$T/out/claims.md" ||
    fail "--collect changed the table"
# --collect on an empty store: every data record is not evaluated
"$GRANSEG" claims "$T/records.ini" --store "$T/empty" --out "$T/none" --collect --quiet ||
    fail "--collect on an empty store exited $?"
[ "$(grep -c '"not evaluated"' "$T/none/claims.csv")" -eq 7 ] || fail "empty store"
# without --tests the test records are undecided, and so is what combines them
grep -q '^"T7",.*"undecided",.*not run: --tests DIR not given' "$T/none/claims.csv" ||
    fail "T7 without --tests"

# --only: the named records and those a verdicts record among them counts, in the file's
# order, each row the same bytes as in the whole table; nothing else is read
"$GRANSEG" claims "$T/records.ini" --only T9,T2 --store "$T/store" --out "$T/only" \
    --tests "$T/tests" --collect --quiet || fail "--only exited $?"
[ "$(cut -d, -f1 "$T/only/claims.csv" | tr '\n' ' ')" = 'id "T1" "T2" "T7" "T8" "T9" ' ] ||
    fail "--only T9,T2 rows: $(cut -d, -f1 "$T/only/claims.csv" | tr '\n' ' ')"
grep -E '^"T(1|2|7|8|9)",' "$T/first.csv" >"$T/only.want"
tail -n +2 "$T/only/claims.csv" | cmp -s - "$T/only.want" || fail "--only rows differ from the whole table's"
[ ! -d "$T/only/data/hist" ] && [ ! -d "$T/only/data/one" ] || fail "--only drew presets no kept record reads"
"$GRANSEG" claims "$T/records.ini" --only T4 --plan | grep -qx 'the records read no stored runs' ||
    fail "--only T4 --plan"
set +e
msg=$("$GRANSEG" claims "$T/records.ini" --only T2,T99 --store "$T/store" --out "$T/only99" \
    --collect --quiet 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || fail "--only T99 exited $code: $msg"
echo "$msg" | grep -q "records.ini: --only: no record 'T99'" || fail "--only T99 message: $msg"
[ ! -e "$T/only99/claims.csv" ] || fail "a refused --only left a table"

# a bad record: exit 2, the file, line and key
sed 's/^b.select = system.n_p=450, scale.drive=0$/b.select = system.n_q=450/' "$T/records.ini" \
    >"$T/bad.ini"
set +e
msg=$("$GRANSEG" claims "$T/bad.ini" --store "$T/store" --out "$T/bad" --collect --quiet 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || fail "a bad record exited $code: $msg"
echo "$msg" | grep -q "bad.ini:.*\[T2\] b.select: 'system.n_q' is not a swept key" ||
    fail "bad record message: $msg"
[ ! -f "$T/bad/claims.csv" ] || fail "a bad record left a table"
# a measure the preset's runs do not write, refused before anything is read
grep -v '^a.measure = available_area$' "$T/records.ini" >"$T/bad2.ini"
set +e
msg=$("$GRANSEG" claims "$T/bad2.ini" --store "$T/empty2" --out "$T/bad2" --collect --quiet 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || fail "a missing column exited $code: $msg"
echo "$msg" | grep -q "bad2.ini:.*\[T11\] a.measure: 'msw' is not a series.csv column" ||
    fail "missing column message: $msg"
# the numerical method may change for every record (the integrators' figure-level trade), and
# the table says so above its rows; a key of the physics may not
set +e
msg=$("$GRANSEG" claims "$T/records.ini" --store "$T/empty3" --out "$T/bad3" --collect \
    --set restitution.cc=1 --quiet 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || fail "--set restitution.cc exited $code: $msg"
echo "$msg" | grep -q "only method.integrator, method.update_fraction and method.noise_reading may change" ||
    fail "--set refusal message: $msg"
[ ! -e "$T/bad3/claims.csv" ] || fail "a refused --set left a table"
"$GRANSEG" claims "$T/records.ini" --store "$T/store" --out "$T/sweep" --collect \
    --set method.integrator=sweep --set method.update_fraction=0.05 --quiet
head -1 "$T/sweep/claims.md" | grep -qx 'Every preset evaluated with `method.integrator=sweep`, `method.update_fraction=0.05`.' ||
    fail "the method line: $(head -1 "$T/sweep/claims.md")"
# the reading of the noise may change too, named above the rows as the method is
"$GRANSEG" claims "$T/records.ini" --store "$T/store" --out "$T/vector" --collect \
    --set method.noise_reading=vector --quiet
head -1 "$T/vector/claims.md" | grep -qx 'Every preset evaluated with `method.noise_reading=vector`.' ||
    fail "the noise-reading line: $(head -1 "$T/vector/claims.md")"
grep '^"T2",' "$T/vector/claims.csv" | grep -q '"not evaluated"' ||
    fail "T2 in the other noise reading read the stored runs: $(grep '^"T2",' "$T/vector/claims.csv")"
# the store's runs are at the presets' method: at another, a record that reads runs is not
# evaluated
grep '^"T2",' "$T/sweep/claims.csv" | grep -q '"not evaluated"' ||
    fail "T2 at another method read the stored runs: $(grep '^"T2",' "$T/sweep/claims.csv")"
# an evaluation into a directory an earlier one drew from stored runs reads only what it draws
# itself: at another method the earlier method's members do not stand in for runs not stored
"$GRANSEG" claims "$T/records.ini" --store "$T/store" --out "$T/out" --collect \
    --set method.integrator=sweep --set method.update_fraction=0.05 --quiet
grep '^"T2",' "$T/out/claims.csv" | grep -q '"not evaluated"' ||
    fail "T2 read an earlier evaluation's members: $(grep '^"T2",' "$T/out/claims.csv")"

# a simulation that fails (a random placement far above its jamming): the table is written with
# its record not evaluated and the others evaluated, and the command exits 1 saying so
sed "s/^n_p = 400$/n_p = 600/" "$T/one.ini" >"$T/jam.ini"
printf '[init]\nmethod = random\n' >>"$T/jam.ini"
# J2 is T11 again: a record of the stored run beside the one that cannot start
{ cat <<EOF2
[J1]
quote = the run that cannot start
place = fixture
a.preset = jam.ini
a.measure = available_area
a.kind = late
criterion = value > 0

EOF2
  awk '/^\[T11\]$/ { keep = 1; print "[J2]"; next } keep' "$T/records.ini"; } >"$T/jam_records.ini"
set +e
msg=$("$GRANSEG" claims "$T/jam_records.ini" --store "$T/store" --out "$T/jam" -j 1 2>&1)
code=$?
set -e
[ "$code" -eq 1 ] || fail "a failed simulation exited $code: $msg"
echo "$msg" | grep -q "granseg claims: 1 of 2 simulations failed (their logs are above): their records are not evaluated in $T/jam/claims.md" ||
    fail "failed simulation message: $msg"
grep -q '^"J1",.*"not evaluated"' "$T/jam/claims.csv" || fail "J1: $(grep '^"J1",' "$T/jam/claims.csv")"
grep -q '^"J2",.*"reproduced"' "$T/jam/claims.csv" || fail "J2: $(grep '^"J2",' "$T/jam/claims.csv")"
echo "claims_table: ok"
