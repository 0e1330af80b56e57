# mk/core.mk -- the libgc max-flow core (graph.c, maxflow_bk.c, dimacs.c): tests.
#   make test-core             oracle tests (Edmonds-Karp), re-solves, bad input, OOM loop,
#                              DIMACS files, fuzz corpus replay, exported symbols, and
#                              test_unchanged (failed calls leave graph / energy / MRF as they were)
#   TEST_CORE_N=100000 make test-core   more random graphs
#   make test-core-sanitize    the same under ASan+UBSan (reduced) and valgrind (reduced)
#   make test-core-index64     the core tests with 64-bit ids (GCUT_INDEX64), reduced counts
#   make test-core-csr         the core tests with the CSR arc layout (GCUT_ARCS_CSR), reduced

TEST_CORE_N ?= 12000
CORE_TEST_CFLAGS := -std=c99 -Wall -Wextra $(OPTFLAGS) $(DEFS) -Ilibgc/include -Ilibgc/src
CORE_TEST_SAN := -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all $(DEFS) \
                 -Ilibgc/include -Ilibgc/src

$(BUILD)/tests/test_maxflow: tests/core/test_maxflow.c tests/oracle/ek.c tests/oracle/ek.h \
                             tests/core/testutil.h tests/core/testmodel.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_maxflow.c tests/oracle/ek.c $(LIB_A) $(OPT_LIBS) -lm

# The chain pre-flow before BK (maxflow_preflow.c) against the oracle and BK without it.
$(BUILD)/tests/test_preflow: tests/core/test_preflow.c tests/oracle/ek.c tests/oracle/ek.h \
                             tests/core/testutil.h tests/core/testmodel.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_preflow.c tests/oracle/ek.c $(LIB_A) $(OPT_LIBS) -lm
$(BUILD)/tests/test_preflow_san: tests/core/test_preflow.c tests/oracle/ek.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_preflow.c tests/oracle/ek.c $(CORE_SRC) -lm

$(BUILD)/tests/test_maxflow_san: tests/core/test_maxflow.c tests/oracle/ek.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_maxflow.c tests/oracle/ek.c $(CORE_SRC) -lm

$(BUILD)/tests/test_dimacs: tests/core/test_dimacs.c tests/core/testutil.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_dimacs.c $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_dimacs_san: tests/core/test_dimacs.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_dimacs.c $(CORE_SRC) -lm

$(BUILD)/tests/test_graph_api: tests/core/test_graph_api.c tests/core/testutil.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_graph_api.c $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_graph_api_san: tests/core/test_graph_api.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_graph_api.c $(CORE_SRC) -lm

# The failure contract (gcut.h): failing calls on a graph / energy / MRF and its twin,
# allocation failures at every k; status, message, state unchanged and usable.
$(BUILD)/tests/test_unchanged: tests/core/test_unchanged.c tests/core/testutil.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_unchanged.c $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_unchanged_san: tests/core/test_unchanged.c tests/core/testutil.h $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_unchanged.c $(CORE_SRC) -lm

# DIMACS fuzz target: corpus replay without libFuzzer (scripts/ci-fuzz.sh fuzzes it).
$(BUILD)/tests/fuzz_dimacs_replay: tests/fuzz/fuzz_dimacs.c tests/fuzz/regression_driver.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/fuzz/fuzz_dimacs.c tests/fuzz/regression_driver.c $(LIB_A) $(OPT_LIBS) -lm
$(BUILD)/tests/fuzz_dimacs_replay_san: tests/fuzz/fuzz_dimacs.c tests/fuzz/regression_driver.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/fuzz/fuzz_dimacs.c tests/fuzz/regression_driver.c $(CORE_SRC) -lm

# 64-bit ids (-DGCUT_INDEX64): the core's own sources only, so this does not depend
# on the rest of the library building with INDEX64.
# (graph.c dispatches to the second algorithm: its sources are compiled in too)
CORE_OWN_SRC := libgc/src/graph.c libgc/src/maxflow_bk.c libgc/src/dimacs.c libgc/src/status.c libgc/src/mem_hint.c libgc/src/maxflow_preflow.c \
                $(wildcard libgc/src/maxflow_alt.c libgc/src/maxflow_eibfs.c)
$(BUILD)/tests/idx64/%: tests/core/%.c tests/oracle/ek.c $(CORE_OWN_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -DGCUT_INDEX64 -o $@ $< tests/oracle/ek.c $(CORE_OWN_SRC) -lm

# The alternative CSR arc layout (-DGCUT_ARCS_CSR, see graph_internal.h), reduced.
$(BUILD)/tests/csr/%: tests/core/%.c tests/oracle/ek.c $(CORE_OWN_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -DGCUT_ARCS_CSR -o $@ $< tests/oracle/ek.c $(CORE_OWN_SRC) -lm

# Huge-page hint of the default allocator (libgc/src/mem_hint.c); skips where THP is off.
$(BUILD)/tests/test_mem_hint: tests/core/test_mem_hint.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_mem_hint.c $(LIB_A) $(OPT_LIBS) -lm

.PHONY: test-core test-core-sanitize test-core-index64 test-core-csr
test-core-index64: $(BUILD)/tests/idx64/test_maxflow $(BUILD)/tests/idx64/test_graph_api $(BUILD)/tests/idx64/test_dimacs \
                   $(BUILD)/tests/idx64/test_preflow
	$(BUILD)/tests/idx64/test_maxflow 2000 5
	$(BUILD)/tests/idx64/test_preflow 500 5
	$(BUILD)/tests/idx64/test_graph_api
	$(BUILD)/tests/idx64/test_dimacs tests/core/dimacs $(BUILD)/tests/idx64/test_dimacs.cut

test-core-csr: $(BUILD)/tests/csr/test_maxflow $(BUILD)/tests/csr/test_graph_api $(BUILD)/tests/csr/test_preflow
	$(BUILD)/tests/csr/test_maxflow 3000 6
	$(BUILD)/tests/csr/test_preflow 600 6
	$(BUILD)/tests/csr/test_graph_api

# Numbers under a decimal-comma LC_NUMERIC (de_DE made with localedef from Debian's
# locales package into build/locale; skipped with a message when it cannot be made).
$(BUILD)/tests/test_locale: tests/core/test_locale.c tests/core/testutil.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_locale.c $(LIB_A) $(OPT_LIBS) -lm
test-locale: $(BUILD)/tests/test_locale
	@if [ -d $(BUILD)/locale/de_DE.UTF-8 ] || { mkdir -p $(BUILD)/locale && \
	     localedef -i de_DE -f UTF-8 $(BUILD)/locale/de_DE.UTF-8 >/dev/null 2>&1; }; then \
	  LOCPATH=$(BUILD)/locale $(BUILD)/tests/test_locale de_DE.UTF-8; \
	else echo "test-locale: SKIPPED (localedef cannot make de_DE.UTF-8: apt-get install locales)"; fi

test-core: $(BUILD)/tests/test_maxflow $(BUILD)/tests/test_dimacs $(BUILD)/tests/fuzz_dimacs_replay \
           $(BUILD)/tests/test_graph_api $(BUILD)/tests/test_unchanged $(BUILD)/tests/test_mem_hint \
           $(BUILD)/tests/test_preflow $(LIB_SO) test-locale
	$(BUILD)/tests/test_maxflow $(TEST_CORE_N) 1
	$(BUILD)/tests/test_preflow 3000 1
	$(BUILD)/tests/test_mem_hint
	$(BUILD)/tests/test_graph_api
	$(BUILD)/tests/test_unchanged 400 1
	$(BUILD)/tests/test_dimacs tests/core/dimacs $(BUILD)/tests/test_dimacs.cut
	$(BUILD)/tests/fuzz_dimacs_replay tests/fuzz/corpus/fuzz_dimacs
	scripts/check_symbols.sh $(LIB_LINK)

test-core-sanitize: $(BUILD)/tests/test_maxflow_san $(BUILD)/tests/test_maxflow \
                    $(BUILD)/tests/test_dimacs_san $(BUILD)/tests/test_dimacs \
                    $(BUILD)/tests/fuzz_dimacs_replay_san $(BUILD)/tests/test_graph_api_san \
                    $(BUILD)/tests/test_graph_api $(BUILD)/tests/test_unchanged_san \
                    $(BUILD)/tests/test_unchanged $(BUILD)/tests/test_preflow_san $(BUILD)/tests/test_preflow
	$(BUILD)/tests/test_preflow_san 600 3
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_preflow 100 4
	$(BUILD)/tests/test_graph_api_san
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_graph_api
	$(BUILD)/tests/test_unchanged_san 200 3
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_unchanged 40 5
	$(BUILD)/tests/fuzz_dimacs_replay_san tests/fuzz/corpus/fuzz_dimacs
	$(BUILD)/tests/test_maxflow_san 2000 3
	$(BUILD)/tests/test_dimacs_san tests/core/dimacs $(BUILD)/tests/test_dimacs_san.cut
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_maxflow 300 4
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_dimacs tests/core/dimacs $(BUILD)/tests/test_dimacs_vg.cut

ALL_TARGETS += $(BUILD)/tests/test_maxflow $(BUILD)/tests/test_dimacs $(BUILD)/tests/test_graph_api \
               $(BUILD)/tests/test_unchanged $(BUILD)/tests/fuzz_dimacs_replay $(BUILD)/tests/test_mem_hint \
               $(BUILD)/tests/test_preflow
TEST_TARGETS += test-core test-core-index64 test-core-csr
SANITIZE_TARGETS += test-core-sanitize

# Timing driver for tests/core/bench_vs_pymaxflow.py (not part of make test).
$(BUILD)/tests/bench_core: tests/core/bench_core.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

# gcut_graph_add_grid_edges / gcut_graph_reserve vs gcut_graph_add_edges (random
# 1-3-D grids and offsets, bad input, OOM), in the default, CSR and 64-bit-id builds.
$(BUILD)/tests/test_grid_edges: tests/core/test_grid_edges.c tests/core/testutil.h $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_CFLAGS) -o $@ tests/core/test_grid_edges.c $(LIB_A) $(OPT_LIBS) -lm

.PHONY: test-core-grid
test-core-grid: $(BUILD)/tests/test_grid_edges $(BUILD)/tests/csr/test_grid_edges \
                $(BUILD)/tests/idx64/test_grid_edges
	$(BUILD)/tests/test_grid_edges 3000 1
	$(BUILD)/tests/csr/test_grid_edges 1000 2
	$(BUILD)/tests/idx64/test_grid_edges 1000 3

ALL_TARGETS += $(BUILD)/tests/test_grid_edges
TEST_TARGETS += test-core-grid

$(BUILD)/tests/test_grid_edges_san: tests/core/test_grid_edges.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(CORE_TEST_SAN) -o $@ tests/core/test_grid_edges.c $(CORE_SRC) -lm
.PHONY: test-core-grid-sanitize
test-core-grid-sanitize: $(BUILD)/tests/test_grid_edges_san $(BUILD)/tests/test_grid_edges
	$(BUILD)/tests/test_grid_edges_san 500 5
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_grid_edges 200 6
SANITIZE_TARGETS += test-core-grid-sanitize

# The Python graph class's fast paths (scaled grid edges, range t-links, signed
# t-link shifting) against per-call building and a brute-force minimum cut.
.PHONY: test-core-python
test-core-python: $(LIB_SO)
	GCUT_LIBRARY=$(abspath $(LIB_LINK)) $(PYTHON) tests/core/test_py_graph.py 300
TEST_TARGETS += test-core-python
