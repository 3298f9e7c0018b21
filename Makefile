# granseg build. `make demo` and `make test` are the two commands a new user needs; both
# check the Debian packages first (installing the missing ones when run as root), once: the
# check leaves the stamp build/.deps-ok, and `make deps` checks again.

CC      ?= cc
BUILD   ?= build
PREFIX  ?= /usr/local
OPT     ?= -O2
SAN     ?=
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)

# What the build needs, as KIND:NAME:PACKAGE (tools/check_deps.sh): pkg-config modules (pc),
# an installed Debian package (deb) and commands (cmd), each with the Debian 12 package that
# provides it.
DEPS := pc:gsl:libgsl-dev pc:inih:libinih-dev pc:qhull_r:libqhull-dev pc:libpng:libpng-dev \
        pc:libavcodec:libavcodec-dev pc:libavformat:libavformat-dev pc:libavutil:libavutil-dev \
        pc:libswscale:libswscale-dev pc:osmesa:libosmesa6-dev pc:cairo:libcairo2-dev \
        pc:plplot:libplplot-dev pc:cmocka:libcmocka-dev pc:nettle:nettle-dev pc:zlib:zlib1g-dev \
        deb:plplot-driver-cairo:plplot-driver-cairo cmd:pkg-config:pkg-config cmd:clang:clang
# What the tests need beyond the build: the browser that opens the HTML reports
# (tests/e2e/report_browser.sh) and the Python that drives it.
TEST_DEPS := cmd:chromium:chromium cmd:python3:python3
TEST_DEPS_STAMP := build/.test-deps-ok
PKG_MODULES := $(foreach d,$(filter pc:%,$(DEPS)),$(word 2,$(subst :, ,$(d))))
# One stamp for every BUILD directory: the nested makes of test, sanitize and fuzz-build do
# not check again.
DEPS_STAMP := build/.deps-ok

PKG_CFLAGS = $(shell pkg-config --cflags $(PKG_MODULES) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs $(PKG_MODULES) 2>/dev/null)

# -ffp-contract=off: no fused multiply-adds, so results do not depend on the compiler's choice.
CFLAGS_ALL = -std=c17 $(OPT) -g -Wall -Wextra -Werror -ffp-contract=off -D_GNU_SOURCE \
             -Iinclude -Isrc -I$(BUILD)/gen -MMD -MP -pthread $(SAN) $(PKG_CFLAGS) $(CFLAGS)
LDFLAGS_ALL = -pthread $(SAN) $(LDFLAGS)
LDLIBS_ALL  = $(PKG_LIBS) -lm $(LDLIBS)

.DEFAULT_GOAL := all

AREAS := base sim analysis io render scene study
define area_rules
SRC_$(1) := $$(wildcard src/$(1)/*.c)
OBJ_$(1) := $$(SRC_$(1):src/%.c=$(BUILD)/obj/%.o)
$(BUILD)/lib/libgs_$(1).a: $$(OBJ_$(1))
	@mkdir -p $$(@D)
	rm -f $$@ && ar rcs $$@ $$^
endef
$(foreach a,$(AREAS),$(eval $(call area_rules,$(a))))

# Which libraries a test area links, most dependent first: a broken area does not stop the
# tests of the areas below it from building.
LIBS_base     := base
LIBS_sim      := sim base
LIBS_analysis := analysis sim base
LIBS_io       := io sim base
LIBS_render   := render analysis io sim base
LIBS_scene    := scene render analysis io sim base
LIBS_study    := study scene render analysis io sim base
LIBS_cli      := study scene render analysis io sim base
libs_of = $(foreach l,$(LIBS_$(1)),$(BUILD)/lib/libgs_$(l).a)
area_of = $(word 2,$(subst _, ,$(basename $(notdir $(1)))))

SRC_cli   := $(wildcard src/cli/*.c)
OBJ_cli   := $(SRC_cli:src/%.c=$(BUILD)/obj/%.o)
TEST_SRC  := $(wildcard tests/test_*.c)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_SRC := $(wildcard tests/bench/bench_*.c)
BENCH_BIN := $(BENCH_SRC:tests/bench/%.c=$(BUILD)/bench/%)
SHADERS   := $(wildcard shaders/*.vert shaders/*.frag)

.PHONY: FORCE all build deps demo test bench sanitize stress install clean format tests-build benches-build gallery gallery-full gallery-claims \
        keys paper paper-quick fuzz fuzz-build fuzz-regressions fuzz-targets

# The user-facing targets build in a nested make, which reads pkg-config's flags after the
# check has installed what was missing.
all: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) build

build: $(BUILD)/granseg

# `make deps` checks the build's packages and the tests'; `make` and `make demo` need only the
# build's, `make test` both.
deps:
	@sh tools/check_deps.sh $(DEPS) $(TEST_DEPS)
	@mkdir -p $(dir $(DEPS_STAMP)) && touch $(DEPS_STAMP) $(TEST_DEPS_STAMP)

$(DEPS_STAMP):
	@sh tools/check_deps.sh $(DEPS)
	@mkdir -p $(dir $(DEPS_STAMP)) && touch $(DEPS_STAMP)

$(TEST_DEPS_STAMP):
	@sh tools/check_deps.sh $(TEST_DEPS)
	@mkdir -p $(dir $(TEST_DEPS_STAMP)) && touch $(TEST_DEPS_STAMP)

# The flags the objects are compiled and linked with: the recipe runs every time and replaces
# the file only when they differ, so that a build with another OPT or SAN in the same BUILD
# compiles everything again and the binary is what its recorded flags say.
BUILD_FLAGS = $(subst ','\'',$(CC) $(CFLAGS_ALL) | $(LDFLAGS_ALL) $(LDLIBS_ALL))
$(BUILD)/gen/flags: FORCE
	@mkdir -p $(@D)
	@printf '%s\n' '$(BUILD_FLAGS)' | cmp -s - $@ || printf '%s\n' '$(BUILD_FLAGS)' > $@

$(BUILD)/obj/%.o: src/%.c $(BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

# Shaders become C string constants so that an installed binary needs no shader directory.
$(BUILD)/gen/shader_sources.c: $(SHADERS) tools/embed_shaders.sh
	@mkdir -p $(@D)
	sh tools/embed_shaders.sh $@ $(SHADERS)

$(BUILD)/obj/gen/shader_sources.o: $(BUILD)/gen/shader_sources.c $(BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/lib/libgs_render.a: $(BUILD)/obj/gen/shader_sources.o

# The commit and flags the binary is built from (the plan's calibration is kept per build, the
# reports' provenance names the commit): the recipe runs every time, and replaces the file only
# when either differs.
$(BUILD)/gen/build_commit.c: FORCE
	@mkdir -p $(@D)
	@sh tools/build_commit.sh $@ "$(OPT) $(SAN)"

$(BUILD)/obj/gen/build_commit.o: $(BUILD)/gen/build_commit.c $(BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/lib/libgs_scene.a: $(BUILD)/obj/gen/build_commit.o

.PHONY: FORCE
FORCE:

$(BUILD)/granseg: $(OBJ_cli) $(call libs_of,cli) $(BUILD)/gen/flags
	$(CC) $(LDFLAGS_ALL) -o $@ $(OBJ_cli) $(call libs_of,cli) $(LDLIBS_ALL)

.SECONDEXPANSION:
$(BUILD)/tests/%: tests/%.c $$(call libs_of,$$(call area_of,$$@)) $(BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(call libs_of,$(call area_of,$@)) $(LDFLAGS_ALL) $(LDLIBS_ALL)

$(BUILD)/bench/%: tests/bench/%.c $(call libs_of,cli) $(BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(call libs_of,cli) $(LDFLAGS_ALL) $(LDLIBS_ALL)

tests-build: $(BUILD)/granseg $(TEST_BIN)
benches-build: $(BUILD)/granseg $(BENCH_BIN)

# The plain suite also replays the fuzz targets' kept inputs and fuzzes each for FUZZ_CI_SECONDS
# (the sanitized suite leaves that to it: the targets carry ASan and UBSan already).
test: $(DEPS_STAMP) $(TEST_DEPS_STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) tests-build
	@if [ -z "$(SAN)" ]; then $(MAKE) --no-print-directory fuzz-build; fi
	@GRANSEG_FUZZ="$(if $(SAN),,$(FUZZ_BUILD) $(FUZZ_CI_SECONDS) $(FUZZ_TARGETS))" \
	  sh tests/run_tests.sh $(BUILD)

sanitize: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory test BUILD=build-san OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

bench: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) benches-build
	@for b in $(BENCH_BIN); do echo "== $$b"; $$b || exit 1; done

stress: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) tests-build
	@GRANSEG_STRESS=full sh tests/run_tests.sh $(BUILD)

demo: all
	$(BUILD)/granseg run presets/demo.ini --out output/demo
	@echo "The demo's page: $(CURDIR)/output/demo/index.html"

# The whole figure set (granseg paper): every distinct simulation once, in output/runs/, then
# the 15 figures in output/paper/figNN/. Full size: about 4e4 CPU seconds (`granseg plan
# presets/fig*.ini`); interrupted, the same command resumes.
paper: all
	$(BUILD)/granseg paper

# The same on the reduced presets of presets/quick/ (quarter tray or smaller, seconds of
# simulated time) into output/paper-quick/.
paper-quick: all
	$(BUILD)/granseg paper --presets presets/quick --out output/paper-quick

# Thumbnails of every figure preset from reduced runs (tools/gallery.sh), committed.
gallery: all
	sh tools/gallery.sh $(BUILD)/granseg

# The full-size runs' plots, where those runs exist under output/ (tools/gallery_full.sh).
gallery-full: all
	sh tools/gallery_full.sh $(BUILD)/granseg

# The claims runs' plots and snapshot panels (tools/gallery_claims.sh).
gallery-claims: all
	sh tools/gallery_claims.sh $(BUILD)/granseg

# The key reference, generated from the program's key tables (tests/e2e/keys_reference.sh
# checks that the committed file is this output).
keys: all
	$(BUILD)/granseg keys --markdown --out src/scene/KEYS.md

# The presets keep their folders (presets/quick/, presets/claims/, ...): their `base =` lines
# name each other by relative paths.
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/granseg/presets
	install -m 755 $(BUILD)/granseg $(DESTDIR)$(PREFIX)/bin/granseg
	find presets -name '*.ini' | sort | while read -r f; do \
	  install -D -m 644 "$$f" "$(DESTDIR)$(PREFIX)/share/granseg/$$f" || exit 1; \
	done

format:
	clang-format -i $$(find src include tests -name '*.[ch]')

# Fuzzing (tests/fuzz/): libFuzzer targets built by clang with ASan and UBSan, the libraries
# instrumented for coverage in a build of their own. `make fuzz` runs each target for
# FUZZ_SECONDS on one core; `make test` replays the kept crash inputs and seeds and then runs each
# target for FUZZ_CI_SECONDS.
FUZZ_SECONDS    ?= 60
FUZZ_CI_SECONDS ?= 10
FUZZ_BUILD      := build-fuzz
FUZZ_TARGETS    := preset xyz checkpoint
FUZZ_SAN        := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_BIN        := $(FUZZ_TARGETS:%=$(FUZZ_BUILD)/fuzz/fuzz_%)

fuzz-build:
	@$(MAKE) --no-print-directory -j$(JOBS) fuzz-targets CC=clang BUILD=$(FUZZ_BUILD) OPT=-O1 \
	  SAN="-fsanitize=fuzzer-no-link $(FUZZ_SAN)"

fuzz-targets: $(FUZZ_BIN)

$(FUZZ_BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h $(call libs_of,cli) \
                         $(FUZZ_BUILD)/gen/flags
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -fsanitize=fuzzer -o $@ $< $(call libs_of,cli) $(LDFLAGS_ALL) $(LDLIBS_ALL) -lz

fuzz: $(DEPS_STAMP) fuzz-build
	@sh tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-regressions: $(DEPS_STAMP) fuzz-build
	@sh tests/fuzz/run.sh $(FUZZ_BUILD) 0 $(FUZZ_TARGETS)

clean:
	rm -rf build build-san build-fuzz

-include $(shell find $(BUILD)/obj $(BUILD)/tests $(BUILD)/bench $(BUILD)/fuzz -name '*.d' 2>/dev/null)
