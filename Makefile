# pvolvis -- build, tests, reproduction, report.
#
#   make            build/pvolvis (and build/pvolvis-mpi)
#   make deps       install the Debian packages the project needs (idempotent)
#   make test       build and run every test
#   make reproduce  the paper's three processor sweeps into results/
#   make report     regenerate REPORT.md from results/
#   make bench      benchmarks (speed targets live here, never in tests)
#
# BUILD=dir puts every product in another folder (parallel work, sanitizers).

BUILD    ?= build
CC       ?= cc
MPICC    ?= mpicc
OPT      ?= -O2
CFLAGS   ?= $(OPT) -g -Wall -Wextra
SAN      ?=
ALLCFLAGS = $(CFLAGS) $(SAN) -std=gnu11 -pthread -Irenderer -Iharness -Ireference -MMD -MP
LDLIBS   = -lembree3 -lpng -linih -lm -pthread
TESTLIBS = -lcmocka

LIB_SRC  = $(wildcard renderer/*.c)
REF_SRC  = $(wildcard reference/*.c)
HAR_SRC  = $(filter-out harness/main.c,$(wildcard harness/*.c))
TEST_SRC = $(wildcard tests/test_*.c)
MPI_SRC  = $(wildcard mpi/*.c)

LIB_OBJ  = $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
REF_OBJ  = $(REF_SRC:%.c=$(BUILD)/obj/%.o)
HAR_OBJ  = $(HAR_SRC:%.c=$(BUILD)/obj/%.o)
TEST_BIN = $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

LIBS_A   = $(BUILD)/libpvharness.a $(BUILD)/libpvref.a $(BUILD)/libpvolvis.a

.PHONY: all deps depcheck test test-asan test-tsan reproduce report bench bench-peer fuzz clean
all: $(BUILD)/pvolvis $(if $(MPI_SRC),$(BUILD)/pvolvis-mpi)

deps:
	@sh harness/deps.sh install

depcheck:
	@sh harness/deps.sh check || sh harness/deps.sh install

$(BUILD)/obj/%.o: %.c | depcheck
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) -c $< -o $@

# env.json (harness/envinfo.c) records the compiler and flags of the build.
$(BUILD)/obj/harness/envinfo.o: ALLCFLAGS += -DPV_CC='"$(CC)"' -DPV_CFLAGS='"$(CFLAGS) $(SAN)"'

$(BUILD)/libpvolvis.a: $(LIB_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvref.a: $(REF_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^
$(BUILD)/libpvharness.a: $(HAR_OBJ)
	@mkdir -p $(dir $@); rm -f $@; ar rcs $@ $^

$(BUILD)/pvolvis: $(BUILD)/obj/harness/main.o $(LIBS_A)
	$(CC) $(ALLCFLAGS) -o $@ $< $(LIBS_A) $(LDLIBS)

$(BUILD)/pvolvis-mpi: $(MPI_SRC) $(LIBS_A) | depcheck
	$(MPICC) $(ALLCFLAGS) -o $@ $(MPI_SRC) $(LIBS_A) $(LDLIBS)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(LIBS_A)
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) -o $@ $< $(LIBS_A) $(LDLIBS) $(TESTLIBS)

test: all $(TEST_BIN)
	@sh tests/run.sh $(BUILD)

test-asan:
	$(MAKE) BUILD=build-asan OPT=-O1 SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" test

test-tsan:
	$(MAKE) BUILD=build-tsan OPT=-O1 SAN="-fsanitize=thread" test

reproduce: all
	sh harness/reproduce.sh $(BUILD)

report: all
	sh harness/report.sh $(BUILD)

bench: all
	sh harness/bench.sh $(BUILD)

bench-peer: all
	sh harness/bench-peer.sh $(BUILD)

fuzz:
	sh tests/fuzz/run.sh

clean:
	rm -rf build build-asan build-tsan build-*

-include $(wildcard $(BUILD)/obj/*/*.d)
