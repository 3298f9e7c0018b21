#!/bin/sh
# The documents stay true to the program and free of development history. Fails when README.md
# or any committed *.md
#   - contains a development-history marker (the list below, case-insensitive), outside the
#     provenance header lines of measured tables: a line whose text starts with "Provenance:"
#     (after an optional "> ", "- " or "* "), which alone may carry a date, a machine and a
#     commit;
#   - documents a key that the program does not accept: a `section.key` (or `[section] key`,
#     or `sweep.section.key`) in a code span or code block, whose section is one of the
#     program's (`granseg keys`);
#   - documents a command that does not exist: `granseg WORD` in a code span or code block,
#     WORD not among the commands `granseg --help` lists;
#   - or when README.md is longer than 200 lines.
# Before the repository's documents, the check runs on a clean sample (which must pass) and on
# one defective copy per rule (each must fail), so that it is known to catch what it looks for.
# DOCS_ROOT=DIR checks the *.md files under DIR instead of the repository's.
set -u
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# history markers, as extended regular expressions matched case-insensitively
markers='stop [0-9]
(^|[^a-z])utc([^a-z]|$)
tried at
not kept
the lead([^a-z]|$)
this vm([^a-z]|$)
this machine
session [0-9]
model\.md
\.\./shared'
printf '%s\n' "$markers" > "$tmp/markers"

"$G" keys > "$tmp/keys" || { echo "FAIL: granseg keys"; exit 1; }
"$G" --help | sed -n '/^commands:/,/^$/p' | awk 'NF > 1 && $1 != "commands:" { print $1 }' \
  > "$tmp/commands"
[ -s "$tmp/commands" ] || { echo "FAIL: no command list from granseg --help"; exit 1; }
cut -d. -f1 "$tmp/keys" | sort -u > "$tmp/sections"

# Code spans and code-block lines of one Markdown file, one per line as "LINE<TAB>TEXT".
code_of() {
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; next }
    fence { printf "%d\t%s\n", NR, $0; next }
    {
      line = $0
      while (match(line, /`[^`]+`/)) {
        printf "%d\t%s\n", NR, substr(line, RSTART + 1, RLENGTH - 2)
        line = substr(line, RSTART + RLENGTH)
      }
    }' "$1"
}

# Checks the *.md files listed in $1 (README.md among them is held to 200 lines); prints one
# line per problem and returns 1 when there is any.
check_files() {
  bad=0
  while IFS= read -r f; do
    [ -f "$f" ] || continue
    if [ "$f" = "$2/README.md" ]; then
      n=$(wc -l < "$f")
      [ "$n" -le 200 ] || { echo "$f: $n lines, more than 200"; bad=1; }
    fi
    # history markers, provenance lines exempt
    hits=$(grep -n -i -E -f "$tmp/markers" "$f" | grep -v -E '^[0-9]+:[[:space:]]*([>*-][[:space:]]*)?Provenance:')
    if [ -n "$hits" ]; then
      printf '%s\n' "$hits" | sed "s|^|$f:|; s|\$|   <- development history|" | head -n 50
      bad=1
    fi
    code_of "$f" > "$tmp/code"
    # keys: section.key, sweep.section.key, [section] key
    awk -F '\t' -v keysf="$tmp/keys" -v secf="$tmp/sections" -v file="$f" '
      BEGIN {
        while ((getline k < keysf) > 0) key[k] = 1
        while ((getline s < secf) > 0) sec[s] = 1
        split("h c md ini csv png pdf mp4 webm mkv sh xyz bin txt json so o a tmp part", e, " ")
        for (i in e) ext[e[i]] = 1
      }
      function check(tok, line) {
        n = split(tok, p, ".")
        if (!(p[1] in sec) || (n == 2 && p[2] in ext)) return
        if (p[1] == "sweep" && n == 3) {
          sub_key = p[2] "." p[3]
          if (sub_key in key || (p[2] == "scale" && (p[3] == "sigma" || p[3] == "gamma"))) return
        } else if (n == 2 && tok in key) return
        printf "%s:%d: `%s` is not a key of the program (granseg keys)\n", file, line, tok
        bad = 1
      }
      {
        text = $2
        while (match(text, /[A-Za-z0-9_\/]*[a-z_]+\.[a-z_][a-z_0-9]*(\.[a-z_][a-z_0-9]*)?/)) {
          tok = substr(text, RSTART, RLENGTH)
          before = RSTART > 1 ? substr(text, RSTART - 1, 1) : ""
          after = substr(text, RSTART + RLENGTH, 1)
          text = substr(text, RSTART + RLENGTH)
          # paths, options and longer dotted names (file.tar.gz, 1.5e-3) are not keys
          if (tok ~ /\// || before ~ /[.\/A-Za-z0-9-]/ || after ~ /[A-Za-z0-9\/]/) continue
          check(tok, $1)
        }
        text = $2
        while (match(text, /\[[a-z_]+\] [a-z_]+/)) {
          tok = substr(text, RSTART + 1, RLENGTH - 1)
          text = substr(text, RSTART + RLENGTH)
          split(tok, q, "] ")
          if ((q[1] in sec) && !((q[1] "." q[2]) in key) && q[1] != "sweep") {
            printf "%s:%d: `[%s] %s` is not a key of the program (granseg keys)\n", file, $1, q[1], q[2]
            bad = 1
          }
        }
      }
      END { exit bad }' "$tmp/code" || bad=1
    # commands: granseg WORD
    awk -F '\t' -v cmdf="$tmp/commands" -v file="$f" '
      BEGIN { while ((getline c < cmdf) > 0) cmd[c] = 1 }
      {
        text = $2
        while (match(text, /granseg [a-z][a-z_-]*/)) {
          w = substr(text, RSTART + 8, RLENGTH - 8)
          text = substr(text, RSTART + RLENGTH)
          if (!(w in cmd)) { printf "%s:%d: `granseg %s` is not a command (granseg --help)\n", file, $1, w; bad = 1 }
        }
      }
      END { exit bad }' "$tmp/code" || bad=1
  done < "$1"
  return $bad
}

# --- the check checks: a clean sample passes, each defect fails ---------------------------
mkdir -p "$tmp/clean/src"
cat > "$tmp/clean/README.md" <<'MD'
# sample

granseg runs a preset: `granseg run presets/demo.ini --set system.n_p=300` and
`granseg info presets/standard.ini`; `[sample] measures` names the measures and
`sweep.system.n_p = 4000:9600:800` sweeps; the header is in `include/granseg/render.h`,
the output in `output/demo/series.csv`, a figure is `fig05_msw_vs_c.ini`.

```
granseg batch presets/fig05_msw_vs_c.ini --set sweep.scale.sigma=0.1,1 -j 2
```

Provenance: commit 0123abc, 2026-01-01 10:00 UTC, Intel Xeon (2 cores), `make bench`.
MD
printf '# area\n\nThe key `c.radius` and `[render] width`.\n' > "$tmp/clean/src/README.md"
find "$tmp/clean" -name '*.md' > "$tmp/list"
if ! check_files "$tmp/list" "$tmp/clean" > "$tmp/out"; then
  cat "$tmp/out"; echo "FAIL: the clean sample is refused"; exit 1
fi
selftest() { # name, text appended to the sample README
  rm -rf "$tmp/bad"; cp -r "$tmp/clean" "$tmp/bad"
  printf '%s\n' "$2" >> "$tmp/bad/README.md"
  find "$tmp/bad" -name '*.md' > "$tmp/list"
  if check_files "$tmp/list" "$tmp/bad" > "$tmp/out"; then
    echo "FAIL: the check does not catch: $1"; exit 1
  fi
}
selftest "stop N" "Made faster at stop 4."
selftest "UTC" "Run at 10:00 utc."
selftest "tried at" "Tried at 8 threads."
selftest "not kept" "A heap was tried and not kept."
selftest "the lead" "As the lead asked."
selftest "this VM" "On this VM it is fast."
selftest "this machine" "On this machine it is fast."
selftest "session N" "Written in session 3."
selftest "MODEL.md" "See MODEL.md."
selftest "../shared" "See ../shared/DESIGN.md."
selftest "unknown key" 'Set `system.nonsense = 1`.'
selftest "unknown [section] key" 'Set `[render] nonsense`.'
selftest "unknown swept key" 'Sweep `sweep.system.nonsense=1,2`.'
selftest "unknown command" 'Run `granseg frobnicate x.ini`.'
selftest "unknown command in a code block" '```
granseg frobnicate x.ini
```'
selftest "README over 200 lines" "$(seq 1 200 | sed 's/^/line /')"

# --- the repository's documents ------------------------------------------------------------
if [ -n "${DOCS_ROOT:-}" ]; then
  root=$DOCS_ROOT
  find "$root" -name '*.md' -not -path '*/build*' -not -path '*/.git/*' > "$tmp/list"
else
  root=.
  if git ls-files --error-unmatch README.md > /dev/null 2>&1; then
    git ls-files '*.md' | sed 's|^|./|' > "$tmp/list"
  else
    find . -name '*.md' -not -path './build*' -not -path './.git/*' > "$tmp/list"
  fi
fi
if check_files "$tmp/list" "$root" > "$tmp/out"; then
  echo "ok: $(wc -l < "$tmp/list") documents"
  exit 0
fi
cat "$tmp/out"
echo "FAIL: $(grep -c . "$tmp/out") problems in the documents"
exit 1
