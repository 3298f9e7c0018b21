# Sourced by the end-to-end tests that run granseg under valgrind.
# valgrind_skip_reason BINARY: prints why valgrind cannot check BINARY on this host, or nothing
# when it can: valgrind is not installed; BINARY is a sanitized build (which checks its memory
# itself, and which valgrind cannot run); or valgrind stops at an instruction it does not model
# in a shared library that runs before granseg's own code (valgrind 3.19 does not know rdtscp,
# which libhwy, loaded with the video libraries, executes as it loads on some CPUs). A command
# that only prints its help tells that apart from a fault of granseg's; any other failure there
# prints nothing, so that the caller's own check runs and reports it.
valgrind_skip_reason() {
  if grep -q __asan_init "$1" 2> /dev/null; then
    echo "a sanitized build: the valgrind check is the plain build's"
    return
  fi
  if ! command -v valgrind > /dev/null 2>&1; then
    echo "valgrind is not installed"
    return
  fi
  vg_log=$(mktemp)
  # in a shell of its own, whose report of the signal goes to /dev/null with its stderr
  if ! sh -c 'valgrind -q --error-exitcode=9 "$0" info --help > /dev/null 2> "$1"' "$1" "$vg_log" \
    2> /dev/null; then
    # the faulting frame, "FUNCTION (in LIBRARY)", when it lies in a shared library
    where=$(sed -n '/Illegal opcode/{n;s/^==[0-9]*== *at 0x[0-9A-Fa-f]*: //p;q;}' "$vg_log")
    if echo "$where" | grep -q '(in /.*\.so[.0-9]*)$'; then
      echo "valgrind does not know an instruction a library runs as it loads: $where"
    fi
  fi
  rm -f "$vg_log"
}
