# pvolvis -- build, tests, reproduction, report.
#
#   make            build/pvolvis (and build/pvolvis-mpi)
#   make deps       install the Debian packages the project needs (idempotent)
#   make browser-deps  puppeteer-core from npm into tests/browser/node_modules
#                   (the browser test of pvolvis serve; skipped without it)
#   make test       build and run every test
#   make reproduce  the paper's three processor sweeps into results/
#   make report     regenerate REPORT.md (and results/*/README.md) from results/
#   make doc-paths  every path README.md, REPORT.md, docs/ and results/*/README.md name exists
#   make bench      benchmarks (speed targets live here, never in tests)
#   make bench-simd the SIMD walk engine against the scalar walk (results/bench/simd.csv; the default mode: results/simd/;
#                   the float engine in the default mode: results/fastwt/)
#   make growth     set-up, memory and cost per crossing against grid size
#   make growth-big the 200M-point grid rendered in the default mode
#   make roofline   one core's ceilings (likwid-bench) against the walk's work per intersection
#   make bench-serve  pvolvis serve's frame times (results/serve/)
#   make bench-multiblock  a multi-block scene against one block (results/multiblock/)
#   make accuracy-peer  VTK's renderers on the speed-against-error chart
#   make noise-check  two reproduce runs, one with added load: Tables 1-3 side by side
#
# BUILD=dir puts every product in another folder (parallel work, sanitizers).

BUILD    ?= build
# Parallel by default, one job per core (make -jN or -j1 still decides).
NPROC    := $(shell nproc 2>/dev/null || echo 2)
# (the top-level make only: a sub-make shares its parent's job server)
ifeq ($(MAKELEVEL),0)
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(NPROC)
endif
endif
CC       ?= cc
MPICC    ?= mpicc
OPT      ?= -O2
CFLAGS   ?= $(OPT) -g -Wall -Wextra -Wshadow
WERROR   ?=
SAN      ?=
# Per-layer include paths: each folder sees its own headers, the public
# headers in renderer/ (pvolvis.h, pvconf.h, mproc.h) and the private headers
# of the layers below it, never one above.  renderer's rooms, lowest first:
# base, data, geom, walk, scene; the harness's: reference, scene, experiments, cli
# (mpi beside cli).  Tests and fuzz targets test internals and see every room.
H        = harness
INC_base = -Irenderer -Irenderer/base
INC_data = $(INC_base) -Irenderer/data
INC_geom = $(INC_data) -Irenderer/geom
INC_walk = $(INC_geom) -Irenderer/walk
INC_renderer_scene = $(INC_walk) -Irenderer/scene
INC_reference = -Irenderer -I$(H)/reference
INC_scene = $(INC_reference) -I$(H)/scene
INC_experiments = $(INC_scene) -I$(H)/experiments
INC_cli  = $(INC_experiments) -I$(H)/cli
INC_mpi  = $(INC_scene) -I$(H)/mpi
INC_tests = $(INC_renderer_scene) $(INC_cli) $(INC_mpi)
INC_peer = $(INC_tests)
INC_fuzz = $(INC_tests) -Itests/fuzz
INCS     = $(INC_tests)
# the include path of a source file: that of its folder's layer (INC_ of
# the folder's path, renderer/scene's INC_renderer_scene, where one is set,
# else of its last name)
incof    = $(or $(INC_$(subst /,_,$(patsubst %/,%,$(dir $(1))))),$(INC_$(lastword $(subst /, ,$(patsubst %/,%,$(dir $(1)))))))
BASECFLAGS = $(CFLAGS) $(WERROR) $(SAN) -std=gnu11 -pthread -MMD -MP
ALLCFLAGS = $(BASECFLAGS) $(INCS)
LDLIBS   = -lembree3 -lcgns -ljson-c -lexpat -lz -lpng -linih -lmicrohttpd -lm -pthread
TESTLIBS = -lcmocka

ROOMS    = base data geom walk scene
LIB_SRC  = $(foreach r,$(ROOMS),$(wildcard renderer/$(r)/*.c))
REF_SRC  = $(wildcard $(H)/reference/*.c)
SCN_SRC  = $(wildcard $(H)/scene/*.c)
EXP_SRC  = $(wildcard $(H)/experiments/*.c)
CLI_SRC  = $(filter-out $(H)/cli/main.c,$(wildcard $(H)/cli/*.c))
TEST_SRC = $(wildcard tests/test_*.c)
MPI_SRC  = $(wildcard $(H)/mpi/*.c)
MPI_OBJ  = $(MPI_SRC:%.c=$(BUILD)/obj/%.o)

LIB_OBJ  = $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
REF_OBJ  = $(REF_SRC:%.c=$(BUILD)/obj/%.o)
SCN_OBJ  = $(SCN_SRC:%.c=$(BUILD)/obj/%.o)
EXP_OBJ  = $(EXP_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ  = $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
TEST_BIN = $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

# link order: each library uses only those after it
LIBS_A   = $(BUILD)/libpvcli.a $(BUILD)/libpvexperiments.a $(BUILD)/libpvscene.a $(BUILD)/libpvref.a $(BUILD)/libpvolvis.a
MPI_LIBS = $(BUILD)/libpvscene.a $(BUILD)/libpvref.a $(BUILD)/libpvolvis.a

.PHONY: format format-check all deps browser-deps depcheck test test-run compile_commands.json FORCE test-asan test-tsan reproduce report doc-paths bench bench-simd bench-peer bench-serve bench-segments accuracy-peer noise-check fuzz fuzz-build clean bench-multiblock growth growth-big roofline
all: $(BUILD)/pvolvis $(if $(MPI_SRC),$(BUILD)/pvolvis-mpi) $(BUILD)/peer/embree_count

deps:
	@sh $(H)/scripts/deps.sh install

browser-deps:
	cd tests/browser && PUPPETEER_SKIP_DOWNLOAD=1 npm install --no-audit --no-fund

# A plain make only checks (and names what is missing); make deps installs.
depcheck:
	@sh $(H)/scripts/deps.sh check

# Test objects and other intermediates stay, so make test does not rebuild them.
.SECONDARY:

$(BUILD)/obj/%.o: %.c | depcheck
	@mkdir -p $(dir $@)
	$(CC) $(BASECFLAGS) $(XCFLAGS) $(call incof,$<) -c $< -o $@

# The build's commit and flags (renderer/base/version.c): rewritten only when they change.
PV_COMMIT = $(shell git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(shell git diff --quiet HEAD -- 2>/dev/null || echo -dirty)
$(BUILD)/gen/pvbuild.h: FORCE
	@mkdir -p $(dir $@)
	@printf '#define PV_BUILD_COMMIT "%s"\n#define PV_BUILD_CFLAGS "%s"\n' '$(PV_COMMIT)' '$(strip $(CFLAGS) $(WERROR) $(SAN))' > $@.tmp
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi
$(BUILD)/obj/renderer/base/version.o: $(BUILD)/gen/pvbuild.h
$(BUILD)/obj/renderer/base/version.o: XCFLAGS += -I$(BUILD)/gen

# the SIMD walk engine: its instruction sets give the same bits only with
# no contraction into fused multiply-adds (and sqrt inline)
$(BUILD)/obj/renderer/walk/simdwalk.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(BUILD)/obj/renderer/walk/simdwtslab.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
# the float engine: its fused multiply-adds written out (SF_MADD), none added
$(BUILD)/obj/renderer/walk/simdfloat.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
# the recorded segments' compositing lanes: the scalar walk's bits, no
# contraction in either of its targets (AVX2, default)
$(BUILD)/obj/renderer/walk/segments.o: XCFLAGS += -ffp-contract=off -Wno-psabi
# the recorded segments' tabulated preview: float lanes, the same bits on
# both targets (no contraction)
$(BUILD)/obj/renderer/walk/segpreview.o: XCFLAGS += -ffp-contract=off -Wno-psabi
# the float default-mode engine: the same bits on AVX2 and AVX-512 (no
# contraction; its operations plain IEEE ones)
$(BUILD)/obj/renderer/walk/simdfwt.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(BUILD)/obj/renderer/walk/simdfwtmb.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(BUILD)/obj/renderer/walk/simdfwtslab.o: XCFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
# the 8-bit pixels of a PNG (image.c): rounded by adding and taking away
# 2^23, lrintf's bytes only with no contraction into a fused multiply-add
$(BUILD)/obj/renderer/base/image.o: XCFLAGS += -ffp-contract=off
# the grid check: four cells in lanes give each cell's numbers bit for bit
# only with no contraction into fused multiply-adds
$(BUILD)/obj/renderer/geom/cellquality.o: XCFLAGS += -ffp-contract=off -Wno-psabi

# pvolvis-mpi's objects, built by mpicc, their header dependencies tracked.
$(BUILD)/obj/$(H)/mpi/%.o: $(H)/mpi/%.c | depcheck
	@mkdir -p $(dir $@)
	$(MPICC) $(BASECFLAGS) $(INC_mpi) -c $< -o $@

# env.json ($(H)/experiments/envinfo.c) records the compiler and flags of the build.
$(BUILD)/obj/$(H)/experiments/envinfo.o: XCFLAGS += -DPV_CC='"$(CC)"' -DPV_CFLAGS='"$(CFLAGS) $(SAN)"'

# the page, built into the program (harness/cli/web.c's .incbin)
$(BUILD)/obj/$(H)/cli/web.o: $(wildcard $(H)/web/*.html $(H)/web/*.js $(H)/web/*.css)

$(BUILD)/libpvolvis.a: $(LIB_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvref.a: $(REF_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvscene.a: $(SCN_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvexperiments.a: $(EXP_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvcli.a: $(CLI_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^

$(BUILD)/pvolvis: $(BUILD)/obj/$(H)/cli/main.o $(LIBS_A)
	$(CC) $(ALLCFLAGS) -o $@ $< $(LIBS_A) $(LDLIBS)

# the plain Embree all-hits count of make bench-peer (tests/peer/embree_count.c)
$(BUILD)/peer/embree_count: $(BUILD)/obj/tests/peer/embree_count.o $(MPI_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) -o $@ $< $(MPI_LIBS) $(LDLIBS)

$(BUILD)/pvolvis-mpi: $(MPI_OBJ) $(MPI_LIBS)
	$(MPICC) $(ALLCFLAGS) -o $@ $(MPI_OBJ) $(MPI_LIBS) $(LDLIBS)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(LIBS_A)
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) -o $@ $< $(LIBS_A) $(LDLIBS) $(TESTLIBS)

# make test installs what is missing first (make deps, the peers' packages
# and puppeteer-core), so a fresh clone runs every test; then builds and runs.
test:
	@$(MAKE) --no-print-directory deps
	@sh $(H)/scripts/deps.sh peer-install
	@[ -d tests/browser/node_modules/puppeteer-core ] || $(MAKE) --no-print-directory browser-deps
	@$(MAKE) --no-print-directory test-run
test-run: all $(TEST_BIN)
	@sh tests/run.sh $(BUILD)

# compile_commands.json for clangd and clang-tidy: one entry per C file.
compile_commands.json:
	@CC_FILES="$(LIB_SRC) $(REF_SRC) $(SCN_SRC) $(EXP_SRC) $(CLI_SRC) $(H)/cli/main.c $(TEST_SRC)" MPI_FILES="$(MPI_SRC)" \
	  CC_CMD="$(CC) $(ALLCFLAGS)" MPI_CMD="$(MPICC) $(ALLCFLAGS)" python3 -c 'import json, os; \
	  e = lambda c, fs: [{"directory": os.getcwd(), "file": f, "command": c + " -c " + f} for f in fs.split()]; \
	  json.dump(e(os.environ["CC_CMD"], os.environ["CC_FILES"]) + e(os.environ["MPI_CMD"], os.environ["MPI_FILES"]), \
	  open("$@.tmp", "w"), indent=1)' && mv $@.tmp $@ && echo "wrote $@"

# Sanitizers: the whole suite (cmocka tests and tests/cli/*.sh) on a build
# with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan), and on
# one with ThreadSanitizer (build-tsan).  Any report fails the test that
# made it.  PV_SANITIZER tells heavy tests to shrink their sizes (README,
# "Sanitizers").
ASAN_ENV = PV_SANITIZER=asan \
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp
TSAN_ENV = PV_SANITIZER=tsan \
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$(CURDIR)/tests/tsan.supp

test-asan:
	$(ASAN_ENV) $(MAKE) BUILD=build-asan OPT=-O1 SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" test

test-tsan:
	$(TSAN_ENV) $(MAKE) BUILD=build-tsan OPT=-O1 SAN="-fsanitize=thread" test

reproduce:
	@$(MAKE) --no-print-directory deps
	@$(MAKE) --no-print-directory all
	sh $(H)/scripts/reproduce.sh $(BUILD)

report: all
	sh $(H)/scripts/report.sh $(BUILD)

doc-paths:
	python3 $(H)/scripts/docpaths.py

bench: all
	sh $(H)/scripts/bench.sh $(BUILD)
	sh $(H)/scripts/bench-simd.sh $(BUILD)
	sh $(H)/scripts/bench-simdfwt.sh $(BUILD)

# the SIMD walk engine against the scalar walk (results/bench/simd.csv)
bench-simd: all
	sh $(H)/scripts/bench-simd.sh $(BUILD)
	sh $(H)/scripts/bench-simdwt.sh $(BUILD)
	sh $(H)/scripts/bench-simdfwt.sh $(BUILD)

bench-peer: all
	sh $(H)/scripts/bench-peer.sh $(BUILD)

# a multi-block scene's speed per intersection against one block's
# (results/multiblock/; CALLGRIND=1 adds instruction counts)
bench-multiblock: all
	sh $(H)/scripts/bench-multiblock.sh $(BUILD)
# set-up, memory and cost per crossing against grid size, to 21M points
# (results/growth/; minutes, 1 GB of grids in /tmp: not part of make test)
growth: all
	sh $(H)/scripts/growth.sh $(BUILD)
# the 200M-point grid (6.4 GB written to /tmp and deleted; minutes, heavy)
growth-big: all
	sh $(H)/scripts/growth-big.sh $(BUILD)

# one core's peak flops and bandwidths (likwid-bench, installed if missing)
# against the walk's instructions, cache misses and flops per intersection
# (results/roofline/; results/roofline/README.md)
roofline: all
	sh $(H)/scripts/roofline.sh $(BUILD)

# pvolvis serve's frame times (results/serve/frames.md)
bench-serve: all
	sh $(H)/scripts/serve-bench.sh $(BUILD)
	sh $(H)/scripts/serve-slider.sh $(BUILD)

# the recorded segments' compositing alone, single thread (segbench.c)
$(BUILD)/segbench: $(H)/scripts/segbench.c $(LIBS_A)
	$(CC) $(ALLCFLAGS) -o $@ $< $(LIBS_A) $(LDLIBS)
bench-segments: $(BUILD)/segbench
	$(BUILD)/segbench 7 1

# VTK's renderers on the accuracy chart (after make reproduce)
accuracy-peer: all
	sh $(H)/scripts/accuracy-peer.sh $(BUILD)

# two reproduce runs, one with a CPU-bound process started halfway through
# the sweeps: Tables 1-3's efficiencies at 2 processors side by side
noise-check: all
	sh $(H)/scripts/noisecheck.sh $(BUILD)

# ---- fuzzing: libFuzzer targets (clang) for the PLOT3D, VTK XML, CGNS and
# config readers and the traversal (fuzz_walk: perturbed grids, cameras,
# modes; harness/experiments/fuzzcase.c), tests/fuzz/; `make fuzz` runs them at once for
# FUZZ_SECONDS each (nice 10; FUZZ_TARGETS picks, tests/fuzz/run.sh) and
# writes results/fuzz/README.md's numbers to build-fuzz/.
FUZZ_CC      ?= clang
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= plot3d config walk-default walk-paper
FUZZ_SAN      = -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# the library's objects instrumented for the fuzzer, compiled once (make -j)
# and linked into every target
FUZZ_CFLAGS   = -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined \
                -fno-omit-frame-pointer -std=gnu11 -pthread $(INCS) -Itests/fuzz -MMD -MP
FUZZ_SRC      = $(LIB_SRC) $(H)/scene/config.c
FUZZ_WALK_SRC = $(LIB_SRC) $(REF_SRC) $(SCN_SRC) $(H)/experiments/fuzzcase.c
FUZZ_OBJ      = $(FUZZ_SRC:%.c=$(FUZZ_BUILD)/obj/%.o)
FUZZ_WALK_OBJ = $(FUZZ_WALK_SRC:%.c=$(FUZZ_BUILD)/obj/%.o)

$(FUZZ_BUILD)/obj/%.o: %.c | depcheck
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@
$(FUZZ_BUILD)/obj/renderer/walk/simdwalk.o: FUZZ_CFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(FUZZ_BUILD)/obj/renderer/walk/simdwtslab.o: FUZZ_CFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(FUZZ_BUILD)/obj/renderer/walk/simdfloat.o: FUZZ_CFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(FUZZ_BUILD)/obj/renderer/walk/simdfwt.o: FUZZ_CFLAGS += -ffp-contract=off -fno-math-errno -Wno-psabi
$(FUZZ_BUILD)/obj/renderer/base/image.o: FUZZ_CFLAGS += -ffp-contract=off
# (clang refuses the AVX2 clones' vector helpers without -mavx: the fuzz
# build, made for this machine only, compiles those files for AVX2 throughout)
$(FUZZ_BUILD)/obj/renderer/geom/cellquality.o: FUZZ_CFLAGS += -ffp-contract=off -Wno-psabi -mavx2
$(FUZZ_BUILD)/obj/renderer/walk/segments.o: FUZZ_CFLAGS += -ffp-contract=off -Wno-psabi -mavx2
$(FUZZ_BUILD)/obj/renderer/walk/segpreview.o: FUZZ_CFLAGS += -ffp-contract=off -Wno-psabi -mavx2

$(FUZZ_BUILD)/fuzz_walk: $(FUZZ_BUILD)/obj/tests/fuzz/fuzz_walk.o $(FUZZ_WALK_OBJ)
	$(FUZZ_CC) $(FUZZ_SAN) -pthread -o $@ $^ -lembree3 -lcgns -ljson-c -lexpat -lz -lpng -linih -lm

$(FUZZ_BUILD)/fuzz_%: $(FUZZ_BUILD)/obj/tests/fuzz/fuzz_%.o $(FUZZ_OBJ)
	$(FUZZ_CC) $(FUZZ_SAN) -pthread -o $@ $^ -lcgns -ljson-c -lexpat -lz -lpng -linih -lm

-include $(wildcard $(FUZZ_BUILD)/obj/*/*.d $(FUZZ_BUILD)/obj/*/*/*.d $(FUZZ_BUILD)/obj/*/*/*/*.d)

fuzz-build: $(FUZZ_BUILD)/fuzz_plot3d $(FUZZ_BUILD)/fuzz_config $(FUZZ_BUILD)/fuzz_vts $(FUZZ_BUILD)/fuzz_cgns $(FUZZ_BUILD)/fuzz_walk

fuzz: fuzz-build
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_TARGETS="$(FUZZ_TARGETS)" sh tests/fuzz/run.sh $(FUZZ_BUILD)

# The tree's C style (.clang-format): format rewrites, format-check lists
# the files that differ and fails.
FMT_SRC = $(wildcard renderer/*.[ch] renderer/*/*.[ch] $(H)/*/*.[ch] tests/*.[ch] tests/fuzz/*.[ch])
format:
	clang-format -i $(FMT_SRC)
format-check:
	@bad=0; for f in $(FMT_SRC); do clang-format $$f | cmp -s - $$f || { echo "format-check: $$f differs from .clang-format (make format)"; bad=1; }; done; exit $$bad

clean:
	rm -rf build build-asan build-tsan build-*

-include $(wildcard $(BUILD)/obj/*/*.d $(BUILD)/obj/*/*/*.d)

# tests/extwrite: data files as other tools write them (stdio and libcgns
# only, none of libpvolvis), for tests/cli/extformats.sh
$(BUILD)/tests/extwrite: tests/extwrite.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WERROR) -std=gnu11 -o $@ $< -lcgns -lpng -lm
test-run: $(BUILD)/tests/extwrite
