# mk/dsl.mk -- the .gce energy language (libgc/src/spec_*.c): tests and benchmarks.
#   make test-dsl            unit tests with oracles, golden good/bad specs, fuzz corpus replay,
#                            multi-view models vs their C APIs (test_multiview)
#   make test-dsl-cli        gcut run with the multi-view specs (tests/dsl/cli_multiview.sh)
#   make test-dsl-sanitize   the same under ASan+UBSan, and valgrind on the unit tests
#   make bench-dsl           DSL cost evaluation vs the hand-written C reference (not in make test)
#   GOLDEN_UPDATE=1 tests/dsl/run_golden.sh build/tests/dsl_tool   rewrite the golden files

DSL_TEST_CFLAGS := -std=c99 -Wall -Wextra $(OPTFLAGS) $(DEFS) -Ilibgc/include
DSL_TEST_SAN := -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all $(DEFS) \
                -Ilibgc/include -Ilibgc/src

$(BUILD)/tests/test_dsl: tests/dsl/test_dsl.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_CFLAGS) -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_multiview: tests/dsl/test_multiview.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_CFLAGS) -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_multiview_san: tests/dsl/test_multiview.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_SAN) -o $@ tests/dsl/test_multiview.c $(CORE_SRC) -lm

$(BUILD)/tests/dsl_tool: tests/dsl/dsl_tool.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_CFLAGS) -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/fuzz_spec_replay: tests/fuzz/fuzz_spec.c tests/fuzz/regression_driver.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_CFLAGS) -o $@ tests/fuzz/fuzz_spec.c tests/fuzz/regression_driver.c $(LIB_A) $(OPT_LIBS) -lm

$(BUILD)/tests/test_dsl_san: tests/dsl/test_dsl.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_SAN) -o $@ tests/dsl/test_dsl.c $(CORE_SRC) -lm

$(BUILD)/tests/dsl_tool_san: tests/dsl/dsl_tool.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_SAN) -o $@ tests/dsl/dsl_tool.c $(CORE_SRC) -lm

$(BUILD)/tests/fuzz_spec_replay_san: tests/fuzz/fuzz_spec.c tests/fuzz/regression_driver.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(DSL_TEST_SAN) -o $@ tests/fuzz/fuzz_spec.c tests/fuzz/regression_driver.c $(CORE_SRC) -lm

.PHONY: test-dsl test-dsl-sanitize bench-dsl
test-dsl: $(BUILD)/tests/test_dsl $(BUILD)/tests/dsl_tool $(BUILD)/tests/fuzz_spec_replay \
          $(BUILD)/tests/test_multiview
	$(BUILD)/tests/test_dsl
	$(BUILD)/tests/test_multiview
	tests/dsl/run_golden.sh $(BUILD)/tests/dsl_tool
	$(BUILD)/tests/fuzz_spec_replay tests/fuzz/corpus/fuzz_spec

# gcut run with energies/stereo-kz.gce, multicam.gce, roy.gce on a generated scene
.PHONY: test-dsl-cli
test-dsl-cli: $(BUILD)/bin/gcut
	tests/dsl/cli_multiview.sh $(BUILD)/bin/gcut

test-dsl-sanitize: $(BUILD)/tests/test_dsl_san $(BUILD)/tests/dsl_tool_san \
                   $(BUILD)/tests/fuzz_spec_replay_san $(BUILD)/tests/test_dsl \
                   $(BUILD)/tests/test_multiview_san $(BUILD)/tests/test_multiview
	$(BUILD)/tests/test_dsl_san
	$(BUILD)/tests/test_multiview_san
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_multiview
	tests/dsl/run_golden.sh $(BUILD)/tests/dsl_tool_san
	$(BUILD)/tests/fuzz_spec_replay_san tests/fuzz/corpus/fuzz_spec
	valgrind -q --error-exitcode=1 --leak-check=full $(BUILD)/tests/test_dsl

# The speed target of issue 4 (item 3): needs ../shared/data (or DATA=...).
$(BUILD)/bin/dsl_speed_ref: scripts/dsl_speed_ref.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=gnu99 -Wall -Wextra $(OPTFLAGS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

bench-dsl: $(BUILD)/bin/dsl_speed_ref
	scripts/bench_dsl.sh

ALL_TARGETS += $(BUILD)/tests/test_dsl $(BUILD)/tests/dsl_tool $(BUILD)/tests/fuzz_spec_replay \
               $(BUILD)/tests/test_multiview
TEST_TARGETS += test-dsl test-dsl-cli
SANITIZE_TARGETS += test-dsl-sanitize
