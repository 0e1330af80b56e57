# mk/mrf.mk -- multi-label optimizers (libgc/src/mrf*.c) and Roy-Cox stereo
# (libgc/src/roy.c): tests and the GCO benchmark driver.
#   make test-mrf            brute-force property tests of expansion / swap / exact
#   make test-roy            Roy-Cox: brute force of eq. 5, one cut per pixel, random-dot stereogram
#   make test-mrf-sanitize   both under ASan+UBSan (reduced) and valgrind
#   make bench-stereo-mrf    gcut vs GCO (gco-wrapper) on Tsukuba/Venus/Teddy (slow: ~1-2 min)

MRF_TEST_BIN := $(BUILD)/tests/test_mrf
ROY_TEST_BIN := $(BUILD)/tests/test_roy

$(MRF_TEST_BIN): tests/mrf/test_mrf.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -Wall -Wextra $(OPTFLAGS) $(DEFS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

$(ROY_TEST_BIN): tests/roy/test_roy.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -Wall -Wextra $(OPTFLAGS) $(DEFS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

.PHONY: test-mrf test-roy test-mrf-sanitize bench-stereo-mrf
test-mrf: $(MRF_TEST_BIN)
	$(MRF_TEST_BIN)

test-roy: $(ROY_TEST_BIN)
	$(ROY_TEST_BIN)

$(BUILD)/tests/test_mrf_san: tests/mrf/test_mrf.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all $(DEFS) \
	    -Ilibgc/include -Ilibgc/src -o $@ tests/mrf/test_mrf.c $(CORE_SRC) -lm
$(BUILD)/tests/test_roy_san: tests/roy/test_roy.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all $(DEFS) \
	    -Ilibgc/include -Ilibgc/src -o $@ tests/roy/test_roy.c $(CORE_SRC) -lm
test-mrf-sanitize: $(BUILD)/tests/test_mrf_san $(BUILD)/tests/test_roy_san $(MRF_TEST_BIN)
	$(BUILD)/tests/test_mrf_san
	GCUT_ROY_SMALL=1 $(BUILD)/tests/test_roy_san
	valgrind -q --error-exitcode=1 --leak-check=full $(MRF_TEST_BIN)

bench-stereo-mrf: lib
	$(PYTHON) tests/mrf/bench_stereo.py --lib $(LIB_LINK)

# Registered once the max-flow core (libgc/src/graph.c) is in the tree.
ifneq ($(wildcard libgc/src/graph.c),)
ALL_TARGETS += $(MRF_TEST_BIN) $(ROY_TEST_BIN)
TEST_TARGETS += test-mrf test-roy
SANITIZE_TARGETS += test-mrf-sanitize
endif
