#!/bin/sh
# Runs the libFuzzer targets: first every kept crash input (tests/fuzz/regressions/TARGET/) and
# every seed, then, when SECONDS > 0, each target for SECONDS on one core.
#   sh tests/fuzz/run.sh BUILD SECONDS TARGET...
# The working corpus grows in BUILD/fuzz/corpus/TARGET; a crash is written to
# BUILD/fuzz/artifacts/TARGET/ and fails the run.
set -eu
build=$1
seconds=$2
shift 2
here=tests/fuzz
seeds() { # the seed directory of target $1, made from presets/ and tests/data/ where needed
  d="$build/fuzz/seeds/$1"
  rm -rf "$d"
  mkdir -p "$d"
  [ -d "$here/seeds/$1" ] && cp "$here/seeds/$1"/* "$d"/
  if [ "$1" = preset ]; then
    # preset, NUL, its base, NUL, overrides: the presets with their base given alongside
    for p in presets/*.ini tests/data/*.ini tests/data/presets/*.ini; do
      n=$(basename "$p" .ini)
      { sed 's/^base *=.*/base = base.ini/' "$p"; printf '\0'; cat presets/standard.ini
        printf '\0run.duration=3\nsystem.n_c=120\n'; } >"$d/$n-$(echo "$p" | cksum | cut -c1-6)"
    done
  fi
  echo "$d"
}
failed=0
for t in "$@"; do
  bin="$build/fuzz/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz: $bin is not built (make fuzz-build)"; exit 1; }
  s=$(seeds "$t")
  art="$build/fuzz/artifacts/$t"
  corpus="$build/fuzz/corpus/$t"
  mkdir -p "$art" "$corpus"
  regress=""
  [ -d "$here/regressions/$t" ] && regress=$(find "$here/regressions/$t" -type f | sort)
  # shellcheck disable=SC2086
  if ! "$bin" -rss_limit_mb=2048 $regress "$s"/* >"$build/fuzz/replay_$t.log" 2>&1; then
    tail -n 40 "$build/fuzz/replay_$t.log"
    echo "fuzz $t: a kept input or seed fails"
    failed=$((failed + 1))
    continue
  fi
  echo "fuzz $t: $(echo $regress | wc -w) kept inputs and $(ls "$s" | wc -l) seeds replay cleanly"
  [ "$seconds" -gt 0 ] || continue
  dict=""
  [ -f "$here/$t.dict" ] && dict="-dict=$here/$t.dict"
  # shellcheck disable=SC2086
  if "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
    $dict -artifact_prefix="$art/" "$corpus" "$s" >"$build/fuzz/fuzz_$t.log" 2>&1; then
    echo "fuzz $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/fuzz/fuzz_$t.log" |
      grep -o '[0-9]*$') runs in ${seconds} s, $(grep -o 'cov: [0-9]* ft: [0-9]*' \
      "$build/fuzz/fuzz_$t.log" | tail -n 1), nothing found"
  else
    tail -n 60 "$build/fuzz/fuzz_$t.log"
    echo "fuzz $t: found a failure, kept in $art/ (add it to $here/regressions/$t/)"
    failed=$((failed + 1))
  fi
done
[ "$failed" -eq 0 ]
