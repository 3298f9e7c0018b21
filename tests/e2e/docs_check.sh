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
#   - shows program output that the program does not print. Shown output is a fenced code
#     block (``` or ~~~) whose lines starting with "$ " are commands, each "$ granseg ARGS",
#     followed by lines of what it prints. The check runs `granseg ARGS` through sh, from the
#     root of a copy of the repository's files (without output/), and requires every shown
#     line, with trailing blanks removed, to be a whole line of its stdout and stderr
#     together, in the order shown; a line "..." stands for lines left out. A "$ " command that
#     is not granseg, or a "$ granseg" line outside a fenced block, is refused. Commands shown
#     so are cheap (errors, `plan`, `info`): each has 30 s;
#   - names a file that does not exist: in a code span or code block, a repository path
#     (`include/granseg/x.h`, `granseg/x.h`, `src/...`, `tests/...`, `tools/...`,
#     `presets/...`, `shaders/...`; `{a,b}` is expanded, `*` must match at least one file;
#     paths with `<`, `NN` or `...` are templates and not checked), or a bare source name
#     `x.h` (in include/granseg/ or a folder of src/), `x.c` or `x.sh` (any folder of the
#     repository), all relative to the repository root; or, in a Markdown link `[text](to)`
#     that is not a URL, a target that does not exist beside the document, or an anchor `#a`
#     that is none of the target document's headings. Output names (`series.csv`, `movie.mp4`)
#     are not checked;
#   - is an area README (src/AREA/README.md) whose "Files" list is not exactly the files of
#     its folder. The list is the list items after a heading "## Files", up to the next
#     heading; each item starts with one file name in a code span (`- `name.c`: what it
#     holds`); the folder's files are every file in src/AREA/ but README.md. An area README
#     without a "## Files" heading fails as well;
#   - states a verdict of a claim, `**VERDICT** (claims ID, ID)` outside code, that is not the
#     verdict of each ID in the generated table of presets/claims/README.md (`granseg claims`'
#     claims.md between the lines `<!-- claims.md begins -->` and `<!-- claims.md ends -->`),
#     or that table's rows are not the records of presets/claims/claims.ini, in their order;
#   - or when README.md is longer than 200 lines.
# Before the repository's documents, the check runs on a clean sample (which must pass) and on
# one defective copy per rule (each must fail), so that it is known to catch what it looks for.
# DOCS_ROOT=DIR checks the *.md files under DIR instead of the repository's (the files they
# name, and the commands they show, are still the repository's).
set -u
G=${GRANSEG:-build/granseg}
case $G in */*) G=$(cd "$(dirname "$G")" && pwd)/$(basename "$G") ;; esac
[ -z "${DOCS_ROOT:-}" ] || DOCS_ROOT=$(cd "$DOCS_ROOT" && pwd)
cd "$(dirname "$0")/../.." || exit 1 # the repository's root
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# the documents show the reference host's estimates (the plan's calibration taken as 1.00)
GRANSEG_CALIBRATION=none
export GRANSEG_CALIBRATION

# history markers, as extended regular expressions matched case-insensitively
markers='stop [0-9]
(^|[^a-z])utc([^a-z]|$)
tried at
not kept
the lead([^a-z]|$)
this vm([^a-z]|$)
this machine
on the machine
shared with other work
a minute here
or an earlier one
changed[^.]* now
session [0-9]
model\.md
\.\./shared'
printf '%s\n' "$markers" > "$tmp/markers"

"$G" keys > "$tmp/keys" || { echo "FAIL: granseg keys"; exit 1; }
"$G" --help | sed -n '/^commands:/,/^$/p' | awk 'NF > 1 && $1 != "commands:" { print $1 }' \
  > "$tmp/commands"
[ -s "$tmp/commands" ] || { echo "FAIL: no command list from granseg --help"; exit 1; }
cut -d. -f1 "$tmp/keys" | sort -u > "$tmp/sections"

# The repository's files, for the names documents give and the commands they show: a list of
# every file (relative to the root), and a copy without output/ in which the commands run.
if git ls-files --error-unmatch README.md > /dev/null 2>&1; then
  git ls-files -co --exclude-standard
else
  find . -type f -not -path './build*' -not -path './.git/*' | sed 's|^\./||'
fi | while IFS= read -r p; do [ -f "$p" ] && printf '%s\n' "$p"; done > "$tmp/files"
mkdir "$tmp/run"
grep -v '^output/' "$tmp/files" | tar cf - -T - | tar xf - -C "$tmp/run" ||
  { echo "FAIL: cannot copy the repository"; exit 1; }

# Code spans and code-block lines of one Markdown file, one per line as "LINE<TAB>TEXT". A code
# block is fenced (``` or ~~~) or indented by four spaces (or a tab) after a blank line.
code_of() {
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; blank = 0; next }
    fence { printf "%d\t%s\n", NR, $0; next }
    /^[ \t]*$/ { blank = 1; next }
    /^(    |\t)/ && (blank || indented) { indented = 1; blank = 0; printf "%d\t%s\n", NR, $0; next }
    {
      indented = 0; blank = 0
      line = $0
      while (match(line, /`[^`]+`/)) {
        printf "%d\t%s\n", NR, substr(line, RSTART + 1, RLENGTH - 2)
        line = substr(line, RSTART + RLENGTH)
      }
    }' "$1"
}

# The commands a Markdown file shows and what they print: "C<TAB>LINE<TAB>ARGS" for a command,
# "O<TAB>LINE<TAB>TEXT" for each shown line after it, "E<TAB>LINE<TAB>WHY" for a misplaced one.
shown_of() {
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; cmd = 0; next }
    fence && /^\$ / {
      if ($0 ~ /^\$ granseg( |$)/) { cmd = 1; printf "C\t%d\t%s\n", NR, substr($0, 11) }
      else { cmd = 0; printf "E\t%d\tonly granseg commands are shown with \"$ \": %s\n", NR, $0 }
      next
    }
    fence && cmd { sub(/[ \t]+$/, ""); printf "O\t%d\t%s\n", NR, $0; next }
    !fence && /^[ \t]*\$ granseg/ { printf "E\t%d\t\"$ granseg\" outside a fenced code block\n", NR }
  ' "$1"
}

# Runs each command of a shown_of list (file $1) in the copy of the repository and compares.
check_shown() { # file, shown list
  rc=0
  : > "$tmp/expect"
  line=0
  while IFS="$(printf '\t')" read -r kind n text; do
    case $kind in
      E) echo "$1:$n: $text"; rc=1 ;;
      C)
        [ "$line" -gt 0 ] && { run_one "$1" "$line" "$args" || rc=1; }
        line=$n; args=$text; : > "$tmp/expect" ;;
      O) printf '%s\n' "$text" >> "$tmp/expect" ;;
    esac
  done < "$2"
  [ "$line" -gt 0 ] && { run_one "$1" "$line" "$args" || rc=1; }
  return $rc
}
run_one() { # file, line, args; the shown lines are in $tmp/expect
  (cd "$tmp/run" && eval "timeout 30 \"\$G\" $3") > "$tmp/got" 2>&1 < /dev/null
  sed 's/[ \t]*$//' "$tmp/got" > "$tmp/got.trim"
  awk -v file="$1" -v line="$2" -v args="$3" -v gotf="$tmp/got.trim" '
    BEGIN { while ((getline g < gotf) > 0) got[++ng] = g; at = 1 }
    $0 == "..." { next }
    {
      while (at <= ng && got[at] != $0) at++
      if (at > ng) {
        printf "%s:%d: `granseg %s` does not print the shown line: %s\n", file, line, args, $0
        bad = 1; exit
      }
      at++
    }
    END { exit bad }' "$tmp/expect"
}

# The names in one file's code that must exist (see the header); prints the problems.
check_names() { # file, code list
  ls -A "$(dirname "$1")" > "$tmp/here"
  awk -F '\t' -v file="$1" -v filesf="$tmp/files" -v heref="$tmp/here" '
    BEGIN {
      while ((getline p < heref) > 0) here[p] = 1
      while ((getline p < filesf) > 0) {
        have[p] = 1; all[++nf] = p
        n = split(p, c, "/"); base = c[n]
        dir = substr(p, 1, length(p) - length(base))
        if (base ~ /\.h$/ && (dir == "include/granseg/" || dir ~ /^src\/[^\/]+\/$/)) header[base] = 1
        if (base ~ /\.(c|sh)$/) source[base] = 1
        for (k = 1; k < n; k++) { d = d0(c, k); have[d] = 1; have[d "/"] = 1 }
      }
    }
    function d0(c, k,   s, i) { s = c[1]; for (i = 2; i <= k; i++) s = s "/" c[i]; return s }
    function glob_re(g,   r) {
      r = g; gsub(/[.+^$()|\\]/, "\\\\&", r); gsub(/\*/, "[^/]*", r); gsub(/\?/, "[^/]", r)
      return "^" r "$"
    }
    function exists(p, pool,   i, r, b) {   # pool: "" for a path, "h" or "c" for a bare name
      if (p ~ /[*?]/) {
        r = glob_re(p)
        for (i = 1; i <= nf; i++) {
          if (pool == "") { if (all[i] ~ r) return 1; continue }
          b = all[i]; sub(/.*\//, "", b)
          if (b ~ r && (pool == "c" || (b in header))) return 1
        }
        return 0
      }
      if (pool != "" && (p in here)) return 1
      if (pool == "h") return p in header
      if (pool == "c") return p in source
      return p in have
    }
    function expand(tok, out,   pre, mid, post, n, alt, i) {   # one {a,b} group
      if (!match(tok, /\{[^{}]*\}/)) { out[1] = tok; return 1 }
      pre = substr(tok, 1, RSTART - 1); mid = substr(tok, RSTART + 1, RLENGTH - 2)
      post = substr(tok, RSTART + RLENGTH)
      n = split(mid, alt, ",")
      for (i = 1; i <= n; i++) out[i] = pre alt[i] post
      return n
    }
    function check(tok, pool, line,   n, t, i) {
      if (tok ~ /<|>|NN|\.\.\./) return
      n = expand(tok, t)
      for (i = 1; i <= n; i++)
        if (!exists(t[i], pool)) {
          printf "%s:%d: `%s` names a file that does not exist\n", file, line, t[i]; bad = 1
        }
    }
    {
      text = $2
      while (match(text, /(include\/granseg|granseg|src|tests|tools|presets|shaders)\/[A-Za-z0-9_.*?{},\/<>-]*/)) {
        tok = substr(text, RSTART, RLENGTH)
        before = RSTART > 1 ? substr(text, RSTART - 1, 1) : ""
        text = substr(text, RSTART + RLENGTH)
        if (before ~ /[A-Za-z0-9_.\/~-]/) continue
        sub(/[.,]+$/, "", tok)
        if (tok ~ /^granseg\//) { if (tok !~ /\.h$/) continue; tok = "include/" tok }
        check(tok, "", $1)
      }
      text = $2
      while (match(text, /[A-Za-z0-9_*?{},-]+\.(h|c|sh)/)) {
        tok = substr(text, RSTART, RLENGTH)
        before = RSTART > 1 ? substr(text, RSTART - 1, 1) : ""
        after = substr(text, RSTART + RLENGTH, 1)
        text = substr(text, RSTART + RLENGTH)
        if (before ~ /[A-Za-z0-9_.\/~-]/ || after ~ /[A-Za-z0-9_\/-]/) continue
        check(tok, tok ~ /\.h$/ ? "h" : "c", $1)
      }
    }
    END { exit bad }' "$2"
}

# The Markdown links of one file: a relative target exists beside it, and an anchor is one
# of the target's headings (GitHub's anchors: lower case, punctuation dropped, "-" for " ").
anchors_of() {
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; next }
    !fence && /^#+ / {
      h = tolower($0); sub(/^#+ +/, "", h); sub(/[ \t#]+$/, "", h)
      gsub(/[^a-z0-9 _-]/, "", h); gsub(/ /, "-", h)
      if (h in seen) { seen[h]++; h = h "-" seen[h] - 1 } else seen[h] = 1
      print h
    }' "$1"
}
check_links() { # file
  rc=0
  dir=$(dirname "$1")
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; next }
    fence { next }
    {
      line = $0
      gsub(/`[^`]*`/, "", line)
      while (match(line, /\]\([^) ]+\)/)) {
        printf "%d\t%s\n", NR, substr(line, RSTART + 2, RLENGTH - 3)
        line = substr(line, RSTART + RLENGTH)
      }
    }' "$1" > "$tmp/links"
  while IFS="$(printf '\t')" read -r n to; do
    case $to in *://*|mailto:*) continue ;; esac
    path=${to%%#*}
    anchor=""
    case $to in *'#'*) anchor=${to#*#} ;; esac
    if [ -n "$path" ]; then target=$dir/$path; else target=$1; fi
    if [ ! -e "$target" ]; then
      echo "$1:$n: the link ($to) names a file that does not exist"; rc=1; continue
    fi
    if [ -n "$anchor" ]; then
      case $target in
        *.md) anchors_of "$target" | grep -qxF "$anchor" ||
          { echo "$1:$n: the link ($to) names a heading that $target lacks"; rc=1; } ;;
      esac
    fi
  done < "$tmp/links"
  return $rc
}

# An area README's "## Files" list against its folder.
check_area_files() { # README of src/AREA
  dir=$(dirname "$1")
  awk '
    /^## / { infiles = ($0 ~ /^## Files[ \t]*$/); if (infiles) found = 1; next }
    /^#/ { infiles = 0; next }
    infiles && /^[-*] / {
      if (match($0, /^[-*] +`[^`]+`/)) { s = substr($0, RSTART, RLENGTH); sub(/^[-*] +`/, "", s); sub(/`$/, "", s); print "F\t" NR "\t" s }
      else print "E\t" NR "\ta Files item must start with its file name in a code span"
    }
    END { if (!found) print "E\t1\tan area README needs a \"## Files\" list of its folder" }' "$1" > "$tmp/listed"
  rc=0
  while IFS="$(printf '\t')" read -r kind n name; do
    if [ "$kind" = E ]; then echo "$1:$n: $name"; rc=1
    elif [ ! -f "$dir/$name" ] || [ "$name" = README.md ]; then
      echo "$1:$n: the Files list names $name, which is not a file of $dir"; rc=1
    fi
  done < "$tmp/listed"
  for p in "$dir"/* "$dir"/.[!.]*; do
    [ -f "$p" ] || continue
    b=$(basename "$p")
    [ "$b" = README.md ] && continue
    awk -F '\t' -v b="$b" '$1 == "F" && $3 == b { found = 1 } END { exit !found }' "$tmp/listed" ||
      { echo "$1: the Files list lacks $b, a file of $dir"; rc=1; }
  done
  return $rc
}

# The verdicts of the generated claims table under root $2, as "ID<TAB>VERDICT" lines.
table_verdicts() { # root
  awk -f tools/claims_table_verdicts.awk "$1/presets/claims/README.md" 2> /dev/null
}
# A document's verdicts of claims against the table; prints the problems.
check_verdicts() { # file, root
  table_verdicts "$2" > "$tmp/verdicts"
  awk -v file="$1" -v vf="$tmp/verdicts" '
    BEGIN { FS = "\t"; while ((getline l < vf) > 0) { split(l, c, "\t"); verdict[c[1]] = c[2] }; FS = " " }
    /^[ \t]*(```|~~~)/ { fence = !fence; next }
    fence { next }
    {
      line = $0
      gsub(/`[^`]*`/, "", line)
      while (match(line, /\*\*(reproduced|partly|differs|undecided|not evaluated|not checked)\*\* \(claims? [A-Z][A-Z0-9]*(, [A-Z][A-Z0-9]*)*\)/)) {
        m = substr(line, RSTART, RLENGTH); line = substr(line, RSTART + RLENGTH)
        v = m; sub(/^\*\*/, "", v); sub(/\*\*.*/, "", v)
        ids = m; sub(/.*\(claims? /, "", ids); sub(/\)$/, "", ids)
        n = split(ids, id, ", ")
        for (i = 1; i <= n; i++) {
          if (!(id[i] in verdict)) {
            printf "%s:%d: claim %s is not in the generated table (presets/claims/README.md)\n", file, NR, id[i]; bad = 1
          } else if (verdict[id[i]] != v) {
            printf "%s:%d: **%s** for claim %s, where the generated table says %s\n", file, NR, v, id[i], verdict[id[i]]; bad = 1
          }
        }
      }
    }
    END { exit bad }' "$1"
}
# The generated table's rows against the records, in order.
check_claims_table() { # root
  [ -f "$1/presets/claims/claims.ini" ] && [ -f "$1/presets/claims/README.md" ] || return 0
  sed -n 's/^\[\([^]]*\)\][[:space:]]*$/\1/p' "$1/presets/claims/claims.ini" > "$tmp/ids.ini"
  table_verdicts "$1" | cut -f1 > "$tmp/ids.table"
  cmp -s "$tmp/ids.ini" "$tmp/ids.table" && return 0
  echo "$1/presets/claims/README.md: the generated table's rows are not the records of presets/claims/claims.ini (regenerate it with granseg claims)"
  return 1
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
    # code, less the shown output of commands (which the program, not the document, names)
    shown_of "$f" > "$tmp/shown"
    code_of "$f" | awk -F '\t' 'NR == FNR { if ($1 == "O") out[$2] = 1; next } !($1 in out)' \
      "$tmp/shown" - > "$tmp/code"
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
    # files: repository paths and source names in code, links
    check_names "$f" "$tmp/code" || bad=1
    check_links "$f" || bad=1
    # shown output: what the program prints
    check_shown "$f" "$tmp/shown" || bad=1
    # an area README's Files list
    case $f in "$2"/src/*/README.md) check_area_files "$f" || bad=1 ;; esac
    # the verdicts of claims it states
    check_verdicts "$f" "$2" || bad=1
  done < "$1"
  check_claims_table "$2" || bad=1
  return $bad
}

# --- the check checks: a clean sample passes, each defect fails ---------------------------
mkdir -p "$tmp/clean/src/demo"
cat > "$tmp/clean/README.md" <<'MD'
# sample

granseg runs a preset: `granseg run presets/demo.ini --set system.n_p=300` and
`granseg info presets/standard.ini`; `[sample] measures` names the measures and
`sweep.system.n_p = 4000:9600:800` sweeps; the header is in `include/granseg/render.h`
(`granseg/sim.h`, `include/granseg/{plan,scene}.h`, `sim.h`, `png_*.h`), the code in `runner.c`
and `src/scene/`, the check in `docs_check.sh` among `tests/e2e/*.sh`, the tests are
`tests/test_<area>_<topic>.c`, the figures `presets/figNN_*.ini`; the output in
`output/demo/series.csv`, a figure is `fig05_msw_vs_c.ini`. See [the area](src/demo/README.md),
its [files](src/demo/README.md#files) and [the top](#sample).

```
granseg batch presets/fig05_msw_vs_c.ini --set sweep.scale.sigma=0.1,1 -j 2
```

```
$ granseg info presets/demo.ini --set systemlx=0.2
granseg info: --set 'systemlx=0.2': expected section.key=value
...
$ granseg keys
...
run.duration
```

Provenance: commit 0123abc, 2026-01-01 10:00 UTC, Intel Xeon (2 cores), `make bench`.
MD
printf '# area\n\nThe key `c.radius` and `[render] width`.\n' > "$tmp/clean/src/README.md"
printf '# demo\n\n## Files\n\n- `one.c`: one\n- `two.h`: two,\n  on two lines\n\n## Next\n\n- `msw.c` is a file of another area\n' \
  > "$tmp/clean/src/demo/README.md"
: > "$tmp/clean/src/demo/one.c"
mkdir -p "$tmp/clean/presets/claims"
printf '[R1]\nquote = q\n\n[S2]\nquote = q\n' > "$tmp/clean/presets/claims/claims.ini"
printf '# claims\n\n<!-- claims.md begins -->\n| id | the paper |\n|---|---|\n| R1 | q | 0.6 | `a > 0` | **partly** | - |\n| S2 | q | - | `-` | **not checked** | - |\n<!-- claims.md ends -->\n\nR1 is **partly** (claims R1), S2 **not checked** (claim S2).\n' \
  > "$tmp/clean/presets/claims/README.md"
printf 'Claim R1: **partly** (claims R1, R1); an example, `**reproduced** (claims R1)`.\n' >> "$tmp/clean/README.md"
: > "$tmp/clean/src/demo/two.h"
find "$tmp/clean" -name '*.md' > "$tmp/list"
if ! check_files "$tmp/list" "$tmp/clean" > "$tmp/out"; then
  cat "$tmp/out"; echo "FAIL: the clean sample is refused"; exit 1
fi
selftest() { # name, text appended to the sample README[, command run in the copy]
  rm -rf "$tmp/bad"; cp -r "$tmp/clean" "$tmp/bad"
  printf '%s\n' "$2" >> "$tmp/bad/README.md"
  [ $# -lt 3 ] || (cd "$tmp/bad" && eval "$3")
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
selftest "on the machine" "With other builds on the machine."
selftest "shared with other work" "Measured on two cores shared with other work."
selftest "a minute here" "It takes about a minute here."
selftest "or an earlier one" "Made by this commit's binary (or an earlier one)."
selftest "changed ... now" "The verdict changed: it is now partly."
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
selftest "unknown key in an indented code block" '
    granseg run presets/demo.ini --set system.nonsense=1'
selftest "shown output the program does not print" '```
$ granseg info presets/demo.ini --set systemlx=0.2
granseg info: --set systemlx=0.2: expected key=value
```'
selftest "shown output in another order" '```
$ granseg keys
run.duration
system.lx
```'
selftest "a shown command outside a fenced block" '
    $ granseg info presets/demo.ini --set systemlx=0.2
    granseg info: --set '"'systemlx=0.2'"': expected section.key=value'
selftest "a shown command that is not granseg" '```
$ make demo
```'
selftest "a missing header" 'In `include/granseg/nonsense.h`.'
selftest "a missing granseg/ header" 'In `granseg/nonsense.h`.'
selftest "a missing header in a brace list" 'In `include/granseg/{sim,nonsense}.h`.'
selftest "a missing bare header" 'In `nonsense.h`.'
selftest "a bare header that is no granseg header" 'In `docs_check.h`.'
selftest "a missing source path" 'In `src/scene/nonsense.c`.'
selftest "a missing bare source" 'In `nonsense.c`.'
selftest "a missing script" 'Run `sh tools/nonsense.sh`.'
selftest "a missing bare script" 'Run `nonsense.sh`.'
selftest "a pattern that matches nothing" 'Every `tests/e2e/nonsense_*.sh`.'
selftest "a missing preset" '```
granseg run presets/nonsense.ini
```'
selftest "a link to a missing file" 'See [it](src/nonsense/README.md).'
selftest "a link to a missing heading" 'See [it](src/demo/README.md#nonsense).'
selftest "a link to a missing heading of its own" 'See [it](#nonsense).'
selftest "a file the Files list lacks" "" ': > src/demo/three.c'
selftest "a Files list naming a missing file" "" 'rm src/demo/two.h'
selftest "a Files item without its code span" "" \
  'sed "s/^- .two.h.: two,/- two.h: two,/" src/demo/README.md > x && mv x src/demo/README.md'
selftest "an area README without a Files list" "" \
  'sed "s/^## Files/## Parts/" src/demo/README.md > x && mv x src/demo/README.md'
selftest "a verdict of a claim that is not the table's" 'Figure 5: **reproduced** (claims R1).'
selftest "a verdict of one of several claims that is not the table's" '**partly** (claims R1, S2)'
selftest "a verdict of a claim the table lacks" '**partly** (claims R9)'
selftest "a generated table that lacks a record" "" 'printf "[R3]\nquote = q\n" >> presets/claims/claims.ini'
selftest "README over 200 lines" "$(seq 1 200 | sed 's/^/line /')"

# --- the repository's documents ------------------------------------------------------------
if [ -n "${DOCS_ROOT:-}" ]; then
  root=$DOCS_ROOT
  find "$root" -name '*.md' -not -path '*/build*' -not -path '*/.git/*' > "$tmp/list"
else
  root=.
  if git ls-files --error-unmatch README.md > /dev/null 2>&1; then
    git ls-files -co --exclude-standard '*.md' | sed 's|^|./|' > "$tmp/list"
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
