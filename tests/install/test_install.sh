#!/bin/sh
# test_install.sh -- `make install` as a user does it (README "A complete C
# example"): install into a temporary prefix, build the README's C example
# against it through pkg-config (shared, with an rpath, and static), run both,
# and check what was installed: library with its soname links, headers,
# pkg-config file naming the prefix of *this* install, the CLIs, and none of
# Boehm GC's names (DESIGN.md).  A second install to another prefix must name
# that prefix.
#   tests/install/test_install.sh [BUILD]      (run by make test-install)
set -eu
BUILD=${1:-build}
CC=${CC:-cc}
T=$(mktemp -d "${TMPDIR:-/tmp}/gcut-install.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail() { echo "test-install: FAIL: $*" >&2; exit 1; }

# the README's C example, exactly as printed there
awk '/^```c$/ {on = 1; next} on && /^```$/ {exit} on {print}' README.md > "$T/example.c"
[ -s "$T/example.c" ] || fail "no C example found in README.md"

for p in a b; do
    make --no-print-directory -s install BUILD="$BUILD" PREFIX="$T/$p" > "$T/install-$p.log" 2>&1 ||
        { cat "$T/install-$p.log" >&2; fail "make install PREFIX=$T/$p"; }
    P=$T/$p
    for f in lib/libgcut.a lib/libgcut.so lib/pkgconfig/gcut.pc include/gcut.h include/gcut_graph.h \
             include/gcut_energy.h include/gcut_mrf.h include/gcut_spec.h bin/gcut; do
        [ -e "$P/$f" ] || fail "$f not installed"
    done
    soname=$(ls "$P/lib" | grep -E '^libgcut\.so\.[0-9]+$' || true)
    [ -n "$soname" ] && [ -e "$P/lib/$soname" ] || fail "no soname link libgcut.so.N in lib/"
    for boehm in lib/libgc.so lib/libgc.a include/gc.h include/gc bin/gc; do
        [ ! -e "$P/$boehm" ] || fail "$boehm installed: clashes with Boehm GC / graphviz"
    done
    grep -qx "prefix=$P" "$P/lib/pkgconfig/gcut.pc" ||
        fail "gcut.pc names $(sed -n 's/^prefix=//p' "$P/lib/pkgconfig/gcut.pc"), not $P"
    "$P/bin/gcut" --version > /dev/null || fail "installed gcut --version"
done

export PKG_CONFIG_PATH="$T/b/lib/pkgconfig"
P=$T/b
# shared, as the README links it
$CC "$T/example.c" $(pkg-config --cflags --libs gcut) -Wl,-rpath,"$P/lib" -o "$T/ex_shared" ||
    fail "README example does not build against the installed shared library"
out=$("$T/ex_shared") || fail "shared example does not run"
case "$out" in "min E = "*) ;; *) fail "shared example printed '$out'" ;; esac
# it uses the installed library, not the build tree's
ldd "$T/ex_shared" | grep -q "$P/lib/libgcut.so" || fail "example is not linked to $P/lib/libgcut.so"
# static, as the pkg-config file says
$CC "$T/example.c" $(pkg-config --cflags gcut) "$(pkg-config --variable=libdir gcut)/libgcut.a" \
    $(pkg-config --variable=staticlibs gcut) -o "$T/ex_static" ||
    fail "README example does not link statically with pkg-config --variable=staticlibs"
if ldd "$T/ex_static" | grep -q libgcut; then fail "static example still needs libgcut.so"; fi
out2=$("$T/ex_static") || fail "static example does not run"
[ "$out2" = "$out" ] || fail "static example printed '$out2', shared '$out'"
echo "test-install: installed to two prefixes; README example built shared and static: $out"
