# mk/python.mk -- Python binding (frontends/python, package `gcut`) and the Rust
# FFI example (frontends/rust).
#
#   make              also copies libgcut.so into frontends/python/gcut/_lib/ so
#                     `pip install ./frontends/python` ships it (no compiler needed)
#   make test-python  pytest on tests/python against build/lib
#   make test-rust    cargo test of frontends/rust against build/lib (skipped
#                     with a message when cargo is missing)

PY_PKG_DIR := frontends/python
PY_PKG_LIB := $(PY_PKG_DIR)/gcut/_lib/libgcut.so
RUST_DIR   := frontends/rust

$(PY_PKG_LIB): $(LIB_SO)
	@mkdir -p $(@D)
	cp -f $(LIB_SO) $@

ALL_TARGETS  += $(PY_PKG_LIB)

TEST_TARGETS += test-python test-rust

.PHONY: python-lib test-python test-rust
python-lib: $(PY_PKG_LIB)

# (a hung library call must not hang `make test`: 15 min cap, tracebacks after 5)
test-python: $(PY_PKG_LIB) $(LIB_SO)
	GCUT_LIBRARY=$(abspath $(LIB_LINK)) PYTHONPATH=$(abspath $(PY_PKG_DIR)) \
	    timeout 900 $(PYTHON) -m pytest -q -p no:cacheprovider -o faulthandler_timeout=300 \
	    tests/python

test-rust: $(LIB_SO)
	@if command -v cargo >/dev/null 2>&1; then \
	  echo "cargo test (frontends/rust, against $(BUILD)/lib)"; \
	  GCUT_LIB_DIR=$(abspath $(BUILD)/lib) GCUT_INDEX64=$(INDEX64) CARGO_TARGET_DIR=$(abspath $(BUILD)/rust) \
	    cargo test --offline --quiet --manifest-path $(RUST_DIR)/Cargo.toml; \
	else \
	  echo "test-rust: SKIPPED (cargo not installed; apt-get install cargo)"; \
	fi
