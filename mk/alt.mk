# mk/alt.mk -- the second max-flow algorithm (libgc/src/maxflow_eibfs.c, maxflow_alt.c): tests.
#   make test-alt            EIBFS vs the Edmonds-Karp oracle and BK (random, INF, grids, layered,
#                            mixed re-solves, AUTO rule, OOM loop, memory limit); built from the core
#                            sources with -DGCUT_ALT_STRICT (the solver checks its final state) and
#                            -DGCUT_ALT_MIN_ARCS=50000 (AUTO's size threshold, lowered), plus the
#                            64-bit-id and CSR-layout builds (reduced)
#   TEST_ALT_N=50000 make test-alt   more random graphs
#   make test-alt-sanitize   the same under ASan+UBSan and valgrind (reduced)
#   make build/tests/alt_bench       timing driver: build/tests/alt_bench FILE.max REPS bk eibfs auto

TEST_ALT_N ?= 6000
ALT_SRC := libgc/src/graph.c libgc/src/maxflow_bk.c libgc/src/dimacs.c libgc/src/status.c libgc/src/mem_hint.c libgc/src/maxflow_preflow.c \
           libgc/src/maxflow_alt.c libgc/src/maxflow_eibfs.c
ALT_HDR := $(CORE_HDR)
ALT_TEST_CFLAGS := -std=c99 -Wall -Wextra -O2 -g -DGCUT_ALT_STRICT -DGCUT_ALT_MIN_ARCS=50000 \
                   -Ilibgc/include -Ilibgc/src
ALT_TEST_SAN := -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all \
                -DGCUT_ALT_STRICT -DGCUT_ALT_MIN_ARCS=50000 -Ilibgc/include -Ilibgc/src

$(BUILD)/tests/test_alt: tests/core/test_alt.c tests/oracle/ek.c tests/core/testutil.h tests/core/testmodel.h $(ALT_SRC) $(ALT_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALT_TEST_CFLAGS) -o $@ tests/core/test_alt.c tests/oracle/ek.c $(ALT_SRC) -lm
$(BUILD)/tests/test_alt_idx64: tests/core/test_alt.c tests/oracle/ek.c tests/core/testutil.h tests/core/testmodel.h $(ALT_SRC) $(ALT_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALT_TEST_CFLAGS) -DGCUT_INDEX64 -o $@ tests/core/test_alt.c tests/oracle/ek.c $(ALT_SRC) -lm
$(BUILD)/tests/test_alt_csr: tests/core/test_alt.c tests/oracle/ek.c tests/core/testutil.h tests/core/testmodel.h $(ALT_SRC) $(ALT_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALT_TEST_CFLAGS) -DGCUT_ARCS_CSR -o $@ tests/core/test_alt.c tests/oracle/ek.c $(ALT_SRC) -lm
$(BUILD)/tests/test_alt_san: tests/core/test_alt.c tests/oracle/ek.c tests/core/testutil.h tests/core/testmodel.h $(ALT_SRC) $(ALT_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALT_TEST_SAN) -o $@ tests/core/test_alt.c tests/oracle/ek.c $(ALT_SRC) -lm
$(BUILD)/tests/alt_bench: tests/core/test_alt_bench.c $(ALT_SRC) $(ALT_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -O3 -DNDEBUG -Wall -Wextra -Ilibgc/include -Ilibgc/src -o $@ tests/core/test_alt_bench.c $(ALT_SRC) -lm

.PHONY: test-alt test-alt-sanitize
test-alt: $(BUILD)/tests/test_alt $(BUILD)/tests/test_alt_idx64 $(BUILD)/tests/test_alt_csr
	$(BUILD)/tests/test_alt $(TEST_ALT_N) 1
	$(BUILD)/tests/test_alt_idx64 1000 2
	$(BUILD)/tests/test_alt_csr 2000 3

test-alt-sanitize: $(BUILD)/tests/test_alt_san $(BUILD)/tests/test_alt
	$(BUILD)/tests/test_alt_san 1500 4
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_alt 200 5

ALL_TARGETS += $(BUILD)/tests/test_alt $(BUILD)/tests/alt_bench
TEST_TARGETS += test-alt
SANITIZE_TARGETS += test-alt-sanitize
