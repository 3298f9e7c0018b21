# Sourced first by the end-to-end tests that work in a temporary directory (from the
# repository root): G, the granseg binary ($GRANSEG, default build/granseg) as an absolute
# path, so that it still runs after a `cd`; root, the repository; tmp, a directory that is
# removed at exit; fail, which prints its arguments after "FAIL:" and exits 1.
G=${GRANSEG:-build/granseg}
G=$(cd "$(dirname "$G")" && pwd)/$(basename "$G")
root=$(pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# tiny_tray_preset BASE N_P: the start of a preset on BASE for a sixteenth of the paper's tray
# with 100 c's and N_P p's; the caller appends the rest.
tiny_tray_preset() {
  printf 'base = %s\n[system]\nlx = 0.045\nly = 0.0225\nn_c = 100\nn_p = %s\n' "$1" "$2"
}
