# The verdicts of the generated claims table in presets/claims/README.md (the lines between
# its claims.md markers), one "ID<TAB>VERDICT" line per record. Shared by
# tools/figure_verdicts.sh and tests/e2e/docs_check.sh, so both read the table alike.
/^<!-- claims.md begins -->/ { on = 1; next }
/^<!-- claims.md ends -->/ { on = 0; next }
on && /^\| [A-Z][A-Z0-9]* \|/ && match($0, /\| \*\*[a-z ]+\*\* \|/) {
  printf "%s\t%s\n", $2, substr($0, RSTART + 4, RLENGTH - 8)
}
