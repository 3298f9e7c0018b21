/// What the binary is built from, for the records that name it: the plan's calibration cache
/// and the reports' provenance. Defined in build/gen/build_commit.c, which tools/build_commit.sh
/// writes at every build.
#ifndef GRANSEG_BUILD_INFO_H
#define GRANSEG_BUILD_INFO_H

/// The commit the binary is built from (`git describe --always --dirty --abbrev=12`,
/// "unknown" outside a git checkout).
const char *gs_build_commit(void);

/// The optimisation and sanitizer flags the binary is built with ("-O2"; "none" without any).
const char *gs_build_flags(void);

#endif
