# mk/install.mk -- `make install` tested as a user runs it: two temporary
# prefixes, the README's C example built against each through pkg-config
# (shared with an rpath, and static), installed names checked.
.PHONY: test-install
test-install: all
	@tests/install/test_install.sh $(BUILD)
TEST_TARGETS += test-install
