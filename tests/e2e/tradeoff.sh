#!/bin/sh
# granseg tradeoff end to end: a small scene, a compound knob and an analysis knob, two seeds;
# the table, tradeoff.csv and tradeoff.png come out, --tol is read as a percentage, and bad
# knobs stop with exit code 2 and a message; a video knob reports PSNR and bytes per frame.
set -u
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/small.ini" <<INI
base = $(pwd)/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 44
n_p = 244
INI
fail=0
"$G" tradeoff "$tmp/small.ini" --seeds 2 --duration 0.2 --tol 50% --quiet --out "$tmp/out" \
  --measures temp_c,temp_p,msw_late,area_late,amplitude_c,amplitude_p \
  --knob "method.integrator+method.update_fraction=exact+0.01*,paper+0.01,exact+0.05" \
  --knob msw.blur=0,7.5e-4* > "$tmp/table.txt" 2> "$tmp/err.txt"
rc=$?
cat "$tmp/table.txt" "$tmp/err.txt"
[ "$rc" -eq 0 ] || { echo "FAIL: exit $rc"; fail=1; }
grep -q "cheapest settings within tol 50%" "$tmp/table.txt" || { echo "FAIL: no tol line"; fail=1; }
grep -q "^exact+0.05 " "$tmp/table.txt" || { echo "FAIL: no row exact+0.05"; fail=1; }
[ "$(wc -l < "$tmp/out/tradeoff.csv")" -eq 6 ] || { echo "FAIL: tradeoff.csv rows"; fail=1; }
grep -q "^method.integrator+method.update_fraction,paper+0.01,0,0,2," "$tmp/out/tradeoff.csv" ||
  { echo "FAIL: csv row paper+0.01"; fail=1; }
head -c 4 "$tmp/out/tradeoff.png" | grep -q PNG || { echo "FAIL: no PNG"; fail=1; }
for bad in "method.tc" "method.tc=1e-5" "nosection=1,2"; do
  "$G" tradeoff "$tmp/small.ini" --knob "$bad" > /dev/null 2> "$tmp/bad.txt"
  rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q -- "--knob" "$tmp/bad.txt"; then
    echo "FAIL: --knob $bad: exit $rc, $(cat "$tmp/bad.txt")"; fail=1
  fi
done
# a value the scene refuses (the Euler step beyond update_fraction 1) fails its own row, with
# the scene's reason, and the other settings still run
"$G" tradeoff "$tmp/small.ini" --seeds 1 --duration 0.1 --quiet --out "$tmp/refused" \
  --knob "method.integrator+method.update_fraction=exact+0.01*,paper+10,sweep+0.05" \
  > "$tmp/refused.txt" 2>&1
rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: a refused setting stopped the study: exit $rc"; fail=1; }
grep -q "^paper+10 .*FAILED: .*update_fraction 10 > 1" "$tmp/refused.txt" ||
  { echo "FAIL: no FAILED row with the reason for paper+10"; fail=1; }
grep -q "^sweep+0.05 .* [0-9.]*e+0[0-9] " "$tmp/refused.txt" ||
  { echo "FAIL: sweep+0.05 did not run beside the refused setting"; fail=1; }
"$G" tradeoff "$tmp/small.ini" --seeds 1 --duration 0.1 --quiet --out "$tmp/refused2" \
  --knob "method.integrator+method.update_fraction=paper+10*,paper+20" > /dev/null 2> "$tmp/bad.txt"
rc=$?
[ "$rc" -ne 0 ] && grep -q "every value is refused" "$tmp/bad.txt" ||
  { echo "FAIL: all values refused: exit $rc, $(cat "$tmp/bad.txt")"; fail=1; }
"$G" tradeoff "$tmp/small.ini" --measures temp_c,bogus --quiet > /dev/null 2> "$tmp/bad.txt"
rc=$?
[ "$rc" -eq 2 ] && grep -q "bogus" "$tmp/bad.txt" || { echo "FAIL: --measures bogus: exit $rc"; fail=1; }
"$G" tradeoff "$tmp/small.ini" --knob "method.nonsense=1,2" --quiet > /dev/null 2> "$tmp/bad.txt"
rc=$?
[ "$rc" -eq 2 ] && grep -q "nonsense" "$tmp/bad.txt" || { echo "FAIL: unknown key: exit $rc"; fail=1; }
# video knobs: the table says the PSNR and the bytes per frame, the CSV has their columns
"$G" tradeoff "$tmp/small.ini" --seeds 1 --duration 0.1 --quiet --out "$tmp/video" \
  --set output.products=movie --set render.width=160 --knob video.crf=0,30 \
  > "$tmp/video.txt" 2> "$tmp/err.txt"
rc=$?
[ "$rc" -eq 0 ] || { cat "$tmp/err.txt"; echo "FAIL: video knob: exit $rc"; fail=1; }
grep -q "video: PSNR [0-9.]* dB against the reference" "$tmp/video.txt" ||
  { cat "$tmp/video.txt"; echo "FAIL: no PSNR line"; fail=1; }
head -n 1 "$tmp/video/tradeoff.csv" | grep -q ",bytes_per_frame,psnr_db,psnr_drawn_db$" ||
  { echo "FAIL: csv video columns"; fail=1; }
grep -q "^video.crf,0,1,0,1,.*,inf,[0-9.]*$" "$tmp/video/tradeoff.csv" ||
  { cat "$tmp/video/tradeoff.csv"; echo "FAIL: csv reference row"; fail=1; }
exit $fail
