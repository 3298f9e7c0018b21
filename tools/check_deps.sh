#!/bin/sh
# The build's Debian 12 dependencies (make deps): each argument is KIND:NAME:PACKAGE, where KIND
# says how NAME is found (pc: a pkg-config module, deb: an installed Debian package, cmd: a
# command on PATH) and PACKAGE is the Debian package that provides it. Prints nothing and exits
# 0 when everything is there. Otherwise it names what is missing and, run as root, installs the
# packages with apt-get and checks again; run as another user, it prints the apt-get command
# and exits 1.
set -u

# Sets missing_pc, missing_deb, missing_cmd and the packages that provide them; true when
# nothing is missing.
check() {
  missing_pc="" missing_deb="" missing_cmd="" packages="" have_pkg_config=0
  command -v pkg-config >/dev/null 2>&1 && have_pkg_config=1
  for entry in "$@"; do
    kind=${entry%%:*}
    rest=${entry#*:}
    name=${rest%%:*}
    package=${rest#*:}
    case $kind in
      pc) [ "$have_pkg_config" = 1 ] && pkg-config --exists "$name" 2>/dev/null && continue
          missing_pc="$missing_pc $name" ;;
      deb) dpkg -s "$name" >/dev/null 2>&1 && continue
           missing_deb="$missing_deb $name" ;;
      cmd) command -v "$name" >/dev/null 2>&1 && continue
           missing_cmd="$missing_cmd $name" ;;
      *) echo "granseg: check_deps.sh: '$entry' is not KIND:NAME:PACKAGE (pc, deb or cmd)" >&2
         exit 2 ;;
    esac
    case " $packages " in *" $package "*) ;; *) packages="$packages $package" ;; esac
  done
  [ -z "$packages" ]
}

report() {
  [ -n "$missing_pc" ] && echo "granseg: missing pkg-config modules:$missing_pc" >&2
  [ -n "$missing_deb" ] && echo "granseg: missing Debian packages:$missing_deb" >&2
  [ -n "$missing_cmd" ] && echo "granseg: missing commands:$missing_cmd" >&2
  return 0
}

check "$@" && exit 0
report
if [ "$(id -u)" != 0 ]; then
  echo "granseg: install them as root: sudo apt-get install -y$packages" >&2
  exit 1
fi
echo "granseg: installing:$packages" >&2
# shellcheck disable=SC2086
apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $packages || {
  echo "granseg: apt-get install -y$packages failed" >&2
  exit 1
}
check "$@" && exit 0
report
echo "granseg: still missing after apt-get install -y$packages" >&2
exit 1
