#!/bin/sh
# Writes a C file holding each shader as a string constant plus a name table:
#   gs_shader_sources[] = {{"disk.vert", "..."}, ...}, gs_shader_source_count.
set -eu
out=$1; shift
tmp=$out.tmp
{
  echo '#include <stddef.h>'
  echo 'typedef struct gs_shader_source { const char *name; const char *text; } gs_shader_source;'
  echo 'const gs_shader_source gs_shader_sources[] = {'
  for f in "$@"; do
    printf '  {"%s",\n' "$(basename "$f")"
    sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/^/   "/' -e 's/$/\\n"/' "$f"
    echo '  },'
  done
  echo '  {NULL, NULL}};'
  echo "const size_t gs_shader_source_count = $#;"
} > "$tmp"
mv "$tmp" "$out"
