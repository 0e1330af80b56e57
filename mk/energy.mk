# mk/energy.mk -- binary energies (libgc/src/energy.c): tests.
#   make test-energy           brute-force property tests, reuse, hard constraints, OOM, bad input
#   TEST_ENERGY_N=100000 make test-energy   more random energies

TEST_ENERGY_N ?= 12000
ENERGY_TEST_BIN := $(BUILD)/tests/test_energy

$(ENERGY_TEST_BIN): tests/energy/test_energy.c $(LIB_A) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -Wall -Wextra $(OPTFLAGS) $(DEFS) -Ilibgc/include -o $@ $< $(LIB_A) $(OPT_LIBS) -lm

.PHONY: test-energy test-energy-sanitize
test-energy: $(ENERGY_TEST_BIN)
	$(ENERGY_TEST_BIN) $(TEST_ENERGY_N) 1

# ASan+UBSan build of the core + test, reduced size; and valgrind on the normal binary.
$(BUILD)/tests/test_energy_san: tests/energy/test_energy.c $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all $(DEFS) \
	    -Ilibgc/include -Ilibgc/src -o $@ tests/energy/test_energy.c $(CORE_SRC) -lm
test-energy-sanitize: $(BUILD)/tests/test_energy_san $(ENERGY_TEST_BIN)
	$(BUILD)/tests/test_energy_san 2000 7
	valgrind -q --error-exitcode=1 --leak-check=full $(ENERGY_TEST_BIN) 300 9

ALL_TARGETS += $(ENERGY_TEST_BIN)
TEST_TARGETS += test-energy
SANITIZE_TARGETS += test-energy-sanitize
