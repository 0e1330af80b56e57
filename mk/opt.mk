# mk/opt.mk -- optional modules (libgc/opt/): node ordering (BFS always; AMD and METIS
# when SuiteSparse is installed) and the two-thread max-flow (POSIX threads).  They are
# compiled into libgcut through OPT_OBJ / OPT_LIBS; the ANSI C core does not use them.
#   make test-opt                 exactness tests (ordered / parallel == serial), planning
#   TEST_OPT_N=2000 make test-opt more random graphs

OPT_SRC := $(sort $(wildcard libgc/opt/*.c))
# The library's core objects call into libgc/opt from gcut_graph_maxflow (GCUT_OPT_ORDER,
# GCUT_OPT_THREADS; see gcut__opt_wants in graph_internal.h).  `make check-c89` and the
# tests that compile libgc/src/*.c alone do not use CORE_CFLAGS: they build without it.
CORE_CFLAGS += -DGCUT_HAVE_OPT
$(BUILD)/obj/core/graph.o: mk/opt.mk
OPT_HASH := \#
OPT_HAVE_SUITESPARSE := $(shell printf '$(OPT_HASH)include <suitesparse/amd.h>\n$(OPT_HASH)include <suitesparse/cholmod.h>\nint main(void){return 0;}\n' | \
    $(CC) -x c - -o /dev/null -lamd -lcholmod -lsuitesparseconfig >/dev/null 2>&1 && echo 1)
OPT_CFLAGS := -std=c99 $(WARN) $(OPTFLAGS) -fPIC -fvisibility=hidden -pthread \
              -DGCUT_BUILDING_LIBRARY -DGCUT_HAVE_OPT -Ilibgc/include -Ilibgc/src -Ilibgc/opt $(DEFS) \
              $(EXTRA_CFLAGS)
ifeq ($(OPT_HAVE_SUITESPARSE),1)
  OPT_CFLAGS += -DGCUT_HAVE_SUITESPARSE
  OPT_LIBS += -lcholmod -lamd -lsuitesparseconfig
endif
OPT_LIBS += -pthread
OPT_OBJ += $(OPT_SRC:libgc/opt/%.c=$(BUILD)/obj/opt/%.o)

$(BUILD)/obj/opt/%.o: libgc/opt/%.c libgc/opt/opt_internal.h $(CORE_HDR) $(FLAGS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(OPT_CFLAGS) -c $< -o $@

OPT_TEST_BIN := $(BUILD)/tests/test_opt
TEST_OPT_N ?= 400

$(OPT_TEST_BIN): tests/opt/test_opt.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 $(WARN) $(OPTFLAGS) $(DEFS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

.PHONY: test-opt test-opt-sanitize
test-opt: $(OPT_TEST_BIN)
	$(OPT_TEST_BIN) $(TEST_OPT_N) 1

$(BUILD)/tests/test_opt_san: tests/opt/test_opt.c $(CORE_SRC) $(OPT_SRC) $(CORE_HDR) libgc/opt/opt_internal.h
	@mkdir -p $(@D)
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -pthread \
	    $(filter -DGCUT_HAVE_SUITESPARSE,$(OPT_CFLAGS)) -DGCUT_HAVE_OPT -DGCUT_OPT_DEBUG $(DEFS) -Ilibgc/include -Ilibgc/src -Ilibgc/opt \
	    -o $@ tests/opt/test_opt.c $(CORE_SRC) $(OPT_SRC) $(OPT_LIBS) -lm
test-opt-sanitize: $(BUILD)/tests/test_opt_san $(OPT_TEST_BIN)
	$(BUILD)/tests/test_opt_san 60 3
	valgrind -q --error-exitcode=1 --leak-check=full $(OPT_TEST_BIN) 20 5

ALL_TARGETS += $(OPT_TEST_BIN)
TEST_TARGETS += test-opt
SANITIZE_TARGETS += test-opt-sanitize

# timing driver for scripts/bench_maxflow.py (not a test)
OPT_BENCH_BIN := $(BUILD)/tests/bench_opt
$(OPT_BENCH_BIN): tests/opt/bench_opt.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 $(WARN) $(OPTFLAGS) $(DEFS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm
ALL_TARGETS += $(OPT_BENCH_BIN)
