#!/bin/sh
# The HTML reports in a real browser: a short demo run (an MP4 movie), a run with a WebM movie,
# `paper` over figures 1, 2 and 5 of presets/quick/ (a run with a movie, a batch of snapshot
# members with movies, a batch with an aggregate and its members), a batch of figure 5 drawn
# from the same store and a small trade-off, each opened in headless Chromium by tests/support/report_check.py, which fails a
# page unless every image and video loaded and decoded, no console error or failed request
# occurred, every link resolves to a file inside the directory and its screenshot is not
# blank. The figure set is checked from a copy in another directory (relative links only).
# `granseg report DIR` writes every page again byte for byte. Defective copies of the demo's
# directory must fail, each with its reason: a missing image, a broken link, a console error,
# a remote image, a movie that does not decode.
# The screenshots are kept in $(dirname $GRANSEG)/report-browser/ (REPORT_SHOTS overrides).
set -u
G=${GRANSEG:-build/granseg}
CHROMIUM=${CHROMIUM:-chromium}
shots=${REPORT_SHOTS:-$(dirname "$G")/report-browser}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
command -v "$CHROMIUM" >/dev/null 2>&1 ||
  fail "no $CHROMIUM: the browser test needs the Debian package chromium (make deps installs it)"
command -v python3 >/dev/null 2>&1 || fail "no python3 (make deps installs it)"
check=tests/support/report_check.py
rm -rf "$shots" && mkdir -p "$shots" || fail "cannot create $shots"

# The demo, two simulated seconds.
"$G" run presets/demo.ini --set run.duration=2 --set output.figure_times=0.04,1,2 --quiet \
  --out "$tmp/demo" || fail "demo run"
for key in kind command commit date cpu cpu_s wall_s estimate_s; do
  grep -q "^$key = ." "$tmp/demo/provenance.ini" || fail "provenance.ini has no $key"
done
grep -q '^command = granseg run presets/demo.ini ' "$tmp/demo/provenance.ini" ||
  fail "provenance.ini does not hold the command line: $(grep command "$tmp/demo/provenance.ini")"
grep -q '<video controls' "$tmp/demo/index.html" || fail "the demo's page has no <video>"
grep -q 'src="figure.png" alt="[^"]' "$tmp/demo/index.html" || fail "the figure has no alt text"
grep -q 'http' "$tmp/demo/index.html" && fail "the demo's page names a remote address"

# A WebM movie (VP9) plays as the MP4 does.
"$G" run tests/data/small.ini --set output.products=movie,figure --set output.figure_times=0.5 \
  --set video.codec=vp9 --set run.duration=0.5 --set render.width=200 \
  --set render.frame_interval=0.05 --set run.checkpoint_interval=0 --quiet --out "$tmp/webm" ||
  fail "the VP9 run"
grep -q '<source src="movie.webm" type="video/webm">' "$tmp/webm/index.html" ||
  fail "the WebM run's page has no WebM <video>"

# The figure set: figures 1, 2 and 5 of presets/quick/, then a batch of figure 5 from its store.
"$G" paper --presets presets/quick --figures 1,2,5 --store "$tmp/runs" --out "$tmp/paper" \
  --quiet || fail "paper --figures 1,2,5"
"$G" batch presets/quick/fig05_msw_vs_c.ini --store "$tmp/runs" --out "$tmp/batch" --quiet ||
  fail "batch fig05"
for f in "$tmp/paper/index.html" "$tmp/paper/fig01/index.html" "$tmp/paper/fig02/index.html" \
  "$tmp/paper/fig05/index.html" "$tmp/paper/fig05/m000/index.html" "$tmp/batch/index.html"; do
  [ -s "$f" ] || fail "no $f"
done
grep -q '^kind = paper' "$tmp/paper/provenance.ini" || fail "the paper's provenance"
# figure 2's three members' figures as one image at the top: three times a member's height
size() { python3 -c 'import sys; d = open(sys.argv[1], "rb").read(24); print(int.from_bytes(d[16:20], "big"), int.from_bytes(d[20:24], "big"))' "$1"; }
set -- $(size "$tmp/paper/fig02/m000/figure.png") $(size "$tmp/paper/fig02/figure.png")
[ "$#" -eq 4 ] && [ "$3" -eq "$1" ] && [ "$4" -eq $((3 * $2)) ] ||
  fail "fig02/figure.png is not the three members' figures stacked: $*"
# each row named by its compacity at its lower right, where the member's own figure is white
python3 - "$tmp/paper/fig02/m000/figure.png" "$tmp/paper/fig02/figure.png" <<'PY' ||
import sys
sys.path.insert(0, "tests/support")
from report_check import png_pixels
def dark(path, row):
    w, h, ch, rows = png_pixels(open(path, "rb").read())
    hh = h // (3 if row is not None else 1)
    y0 = (row or 0) * hh
    return sum(1 for y in range(y0 + hh - hh // 8, y0 + hh) for x in range(w - w // 4, w)
               if sum(rows[y][x * ch:x * ch + 3]) < 200)
member = dark(sys.argv[1], None)
rows = [dark(sys.argv[2], r) for r in range(3)]
print("dark pixels at the lower right: member", member, "stacked rows", rows)
sys.exit(0 if member == 0 and all(n > 50 for n in rows) else 1)
PY
  fail "fig02/figure.png's rows are not labelled with their compacities"
grep -q 'Figure 5: late mean stripe width against compacity' "$tmp/paper/index.html" ||
  fail "the front page does not name figure 5 in words"

# A claims table beside the figures (claims.csv, quoted cells with commas and quotes): the front
# page shows each statement, granseg's number with its uncertainty and the verdict; without the
# file it shows no such table.
grep -q 'id="claims"' "$tmp/paper/index.html" && fail "a claims table without claims.csv"
cat > "$tmp/paper/claims.csv" <<'CSV'
id,quote,number,uncertainty,criterion,verdict,size
fig05_sigmoid,"MSW(C) is a sigmoid, with no kink ""at all""",0.621,0.004,"rms(sqrt) > 1.5 rms(sigmoid)",reproduced,8
CSV
"$G" report "$tmp/paper" --quiet || fail "granseg report with claims.csv"
grep -q '<td>MSW(C) is a sigmoid, with no kink &quot;at all&quot;</td>' "$tmp/paper/index.html" ||
  fail "the claim's statement is not on the front page"
grep -q '<td class="n">0.621 ± 0.004</td>' "$tmp/paper/index.html" ||
  grep -q '<td>0.621 ± 0.004</td>' "$tmp/paper/index.html" || fail "the claim's number"
grep -q '<td>reproduced</td>' "$tmp/paper/index.html" || fail "the claim's verdict"

# A trade-off: its plot and its table in four figures, the CSV keeping every digit.
cat > "$tmp/small.ini" <<INI
base = $(pwd)/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 44
n_p = 244
INI
"$G" tradeoff "$tmp/small.ini" --seeds 1 --duration 0.2 --quiet --out "$tmp/tradeoff" \
  --measures temp_c,temp_p --knob "method.update_fraction=0.01*,0.05" > /dev/null ||
  fail "tradeoff"
grep -q '<td>method.update_fraction</td><td class="n">0.05</td>' "$tmp/tradeoff/index.html" ||
  fail "the trade-off's page has no row of update_fraction 0.05"

# Every page written again from the files alone: the same bytes.
find "$tmp/demo" "$tmp/webm" "$tmp/paper" "$tmp/batch" "$tmp/tradeoff" -name index.html | sort > "$tmp/pages"
mkdir "$tmp/before"
while read -r p; do cp "$p" "$tmp/before/$(echo "$p" | tr / _)"; done < "$tmp/pages"
for d in demo webm paper batch tradeoff; do "$G" report "$tmp/$d" --quiet || fail "granseg report $d"; done
while read -r p; do
  cmp -s "$p" "$tmp/before/$(echo "$p" | tr / _)" || fail "granseg report changed $p"
done < "$tmp/pages"
echo "ok: granseg report writes $(wc -l < "$tmp/pages") pages again byte for byte"

# The browser, on the demo, the batch and a copy of the figure set elsewhere.
mkdir -p "$tmp/elsewhere" && cp -r "$tmp/paper" "$tmp/elsewhere/paper" ||
  fail "cannot copy the figure set"
for d in demo webm batch tradeoff elsewhere/paper; do
  name=$(basename "$d")
  python3 "$check" "$CHROMIUM" "$tmp/$d" "$shots/$name" > "$tmp/check.txt" 2>&1
  rc=$?
  cat "$tmp/check.txt"
  [ "$rc" -eq 0 ] || fail "the browser found faults in $d's pages"
done

# Defective copies of the demo's directory: each must fail, for its reason.
defect() {
  rm -rf "$tmp/bad" && cp -r "$tmp/demo" "$tmp/bad" || fail "cannot copy the demo"
}
expect() {
  python3 "$check" "$CHROMIUM" "$tmp/bad" "$tmp/bad-shots" > "$tmp/bad.txt" 2>&1
  rc=$?
  if [ "$rc" -eq 0 ] || ! grep -q "$1" "$tmp/bad.txt"; then
    cat "$tmp/bad.txt"
    fail "$2: exit $rc without '$1'"
  fi
  echo "ok: $2 fails: $(grep -m1 "$1" "$tmp/bad.txt")"
}
defect && rm "$tmp/bad/figure.png"
expect "image figure.png did not load" "a missing image"
defect && sed -i 's|<h1>|<p><a href="plot_missing.csv">data</a></p><h1>|' "$tmp/bad/index.html"
expect "link plot_missing.csv names no file" "a broken link"
defect && sed -i 's|</body>|<script>console.error("granseg-defect")</script></body>|' \
  "$tmp/bad/index.html"
expect "console error: granseg-defect" "a console error"
defect && sed -i 's|<h1>|<img src="http://127.0.0.1:9/x.png" alt="remote"><h1>|' \
  "$tmp/bad/index.html"
expect "image http://127.0.0.1:9/x.png is not a relative link" "a remote image"
defect && cp "$tmp/demo/params.ini" "$tmp/bad/movie.mp4"
expect "video movie.mp4 has no decoded first frame" "a movie that does not decode"
echo "screenshots: $shots"
echo "PASS"
