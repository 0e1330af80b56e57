# gcut -- top-level Makefile (plain GNU make).
#
#   make                 build everything into build/ (library, CLIs, bindings' .so)
#   make test            bring in missing packages, then run every test
#   make demo            bring in missing packages, then run the main job on bundled data
#   make check-c89       build the ANSI C core with -std=c89 -pedantic -Werror
#   make check-sanitize  run the C tests under ASan+UBSan and valgrind
#   make install PREFIX=/usr/local
#
# Each part of the project adds its own rules in mk/*.mk; they append to
#   ALL_TARGETS   (built by `make`)
#   TEST_TARGETS  (phony targets run by `make test`)
#   SANITIZE_TARGETS, INSTALL_TARGETS
# and use the variables defined here.

.DEFAULT_GOAL := all
SHELL := /bin/bash

BUILD   ?= build
PREFIX  ?= /usr/local
CC      ?= cc
CXX     ?= c++
PYTHON  ?= python3
OPTFLAGS ?= -O3 -g
WARN    := -Wall -Wextra
CSTD    ?= -std=c89 -pedantic
INDEX64 ?= 0

VERSION       := 0.1.0
SOVERSION     := 0

ifeq ($(INDEX64),1)
  DEFS += -DGCUT_INDEX64
endif

CORE_CFLAGS := $(CSTD) $(WARN) $(OPTFLAGS) -fPIC -fvisibility=hidden \
               -DGCUT_BUILDING_LIBRARY -Ilibgc/include -Ilibgc/src $(DEFS) $(EXTRA_CFLAGS)

# The flags the library objects depend on, in a file rewritten only when they
# change: `make INDEX64=1` after `make` rebuilds the library instead of linking
# the 32-bit objects (the Rust and Python bindings then saw the wrong id width).
FLAGS_STAMP := $(BUILD)/obj/build.flags
BUILD_FLAGS := $(CC) $(CSTD) $(OPTFLAGS) $(DEFS) $(EXTRA_CFLAGS)
$(shell mkdir -p $(BUILD)/obj && { [ "$$(cat $(FLAGS_STAMP) 2>/dev/null)" = '$(BUILD_FLAGS)' ] || \
    printf '%s\n' '$(BUILD_FLAGS)' > $(FLAGS_STAMP); })

# ---- the ANSI C core: every libgc/src/*.c ------------------------------------
CORE_SRC := $(sort $(wildcard libgc/src/*.c))
CORE_OBJ := $(CORE_SRC:libgc/src/%.c=$(BUILD)/obj/core/%.o)
CORE_HDR := $(wildcard libgc/include/*.h libgc/src/*.h)

# Optional modules (libgc/opt/, need a package or threads) append objects and
# link flags to these from their mk/ fragment.
OPT_OBJ  :=
OPT_LIBS :=

LIB_A     := $(BUILD)/lib/libgcut.a
LIB_SO    := $(BUILD)/lib/libgcut.so.$(VERSION)
LIB_SONAME := libgcut.so.$(SOVERSION)
LIB_LINK  := $(BUILD)/lib/libgcut.so

ALL_TARGETS      :=
TEST_TARGETS     :=
SANITIZE_TARGETS :=
INSTALL_TARGETS  :=

-include $(sort $(wildcard mk/*.mk))

$(BUILD)/obj/core/%.o: libgc/src/%.c $(CORE_HDR) $(FLAGS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) -c $< -o $@

$(LIB_A): $(CORE_OBJ) $(OPT_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(LIB_SO): $(CORE_OBJ) $(OPT_OBJ) libgc/gcut.map
	@mkdir -p $(@D)
	$(CC) -shared -Wl,-soname,$(LIB_SONAME) -Wl,--version-script=libgc/gcut.map \
	    -o $@ $(CORE_OBJ) $(OPT_OBJ) $(OPT_LIBS) -lm
	ln -sf libgcut.so.$(VERSION) $(BUILD)/lib/$(LIB_SONAME)
	ln -sf libgcut.so.$(VERSION) $(LIB_LINK)

# the pkg-config file names PREFIX, so it is written by each install (a file
# in build/ would keep the prefix of the first one)
GCUT_PC_SED = sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' \
	    -e 's|@LIBS_PRIVATE@|$(OPT_LIBS)|g' libgc/gcut.pc.in

.PHONY: all lib test demo deps check-c89 check-sanitize install clean
lib: $(LIB_A) $(LIB_SO)
all: lib $(ALL_TARGETS)

deps:
	@scripts/install-deps.sh

demo: deps
	@$(MAKE) --no-print-directory all
	@$(MAKE) --no-print-directory demo-run

test: deps
	@$(MAKE) --no-print-directory all
	@$(MAKE) --no-print-directory -k $(TEST_TARGETS) && echo "make test: all passed"

# The core alone, strictly, as C89, C99 and C11, and the header from C++.
check-c89:
	@mkdir -p $(BUILD)/c89 $(BUILD)/c99 $(BUILD)/c11
	@for f in $(CORE_SRC); do \
	  $(CC) -std=c89 -pedantic -Wall -Wextra -Werror -Wdeclaration-after-statement \
	      -Ilibgc/include -Ilibgc/src -c $$f -o $(BUILD)/c89/$$(basename $$f .c).o || exit 1; \
	  $(CC) -std=c99 -pedantic -Wall -Wextra -Werror -Ilibgc/include -Ilibgc/src \
	      -c $$f -o $(BUILD)/c99/$$(basename $$f .c).o || exit 1; \
	  $(CC) -std=c11 -pedantic -Wall -Wextra -Werror -Ilibgc/include -Ilibgc/src \
	      -c $$f -o $(BUILD)/c11/$$(basename $$f .c).o || exit 1; \
	done
	@printf '#include "gcut.h"\nint main(){return gcut_version_number()==0;}\n' > $(BUILD)/c89/hdr.cpp
	$(CXX) -std=c++11 -pedantic -Wall -Wextra -Werror -Ilibgc/include -c $(BUILD)/c89/hdr.cpp -o $(BUILD)/c89/hdr.o
	@rm -f $(BUILD)/c89/core_all.o && ld -r -o $(BUILD)/c89-core_all.o $(BUILD)/c89/[!h]*.o && mv $(BUILD)/c89-core_all.o $(BUILD)/c89/core_all.o
	@# libc beyond C89: madvise (POSIX, Linux only: libgc/src/mem_hint.c)
	@nm -u $(BUILD)/c89/core_all.o | awk '{print $$2}' | grep -vxE '(mem(cpy|move|set|cmp|chr)|str[a-z]*|malloc|calloc|realloc|free|f?printf|v?s?printf|sscanf|f(open|close|read|write|seek|tell|error|gets|puts|putc|getc|flush|eof)|clock|time|sqrt|log|exp|pow|floor|ceil|fabs|fmod|sin|cos|atan2?|qsort|strto[a-z]*|ato[fil]|is(space|digit|alpha|alnum|upper|lower|print|xdigit)|to(lower|upper)|abs|labs|getenv|remove|rename|localeconv|madvise|__[A-Za-z0-9_]+)' > $(BUILD)/c89/nonlibc.txt || true
	@if [ -s $(BUILD)/c89/nonlibc.txt ]; then cat $(BUILD)/c89/nonlibc.txt; \
	  echo "check-c89: core references symbols beyond libc (above)"; exit 1; fi
	@echo "check-c89: core OK as C89/C99/C11, header OK from C++11"

check-sanitize: deps
	@$(MAKE) --no-print-directory -k $(SANITIZE_TARGETS) && echo "check-sanitize: all passed"

install: all $(INSTALL_TARGETS)
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 $(LIB_A) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(LIB_SO) $(DESTDIR)$(PREFIX)/lib/
	ln -sf libgcut.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/$(LIB_SONAME)
	ln -sf libgcut.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libgcut.so
	install -m 644 libgc/include/gcut*.h $(DESTDIR)$(PREFIX)/include/
	$(GCUT_PC_SED) > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gcut.pc
	for b in $(wildcard $(BUILD)/bin/gcut $(BUILD)/bin/gcut-stream); do install -m 755 $$b $(DESTDIR)$(PREFIX)/bin/; done

clean:
	rm -rf $(BUILD)
