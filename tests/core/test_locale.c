/*
 * test_locale.c -- numbers in spec text, parameters and DIMACS files read with '.'
 * whatever the host's LC_NUMERIC (a GUI's setlocale(LC_ALL, ""), Python's
 * locale.setlocale): under a comma locale strtod read "0.5" as 0, silently.
 * Usage: test_locale LOCALE   (a locale whose decimal point is ',', e.g. de_DE.UTF-8;
 * mk/core.mk makes one with localedef under build/ and points LOCPATH at it).
 */
#include <locale.h>
#include "testutil.h"

int main(int argc, char **argv)
{
    const char *name = argc > 1 ? argv[1] : "de_DE.UTF-8";
    const char *spec = "input im : gray\nparam lam : real = 0.5 in [0, 2.5]\n"
                       "labels 0 .. 1\ndata = abs(im - label * 1.5) * lam\nsmooth = a != b\n"
                       "output o = label\n";
    const char *dimacs = "p max 3 2\nn 1 s\nn 3 t\na 1 2 2.5\na 2 3 1.25e1\n";
    gcut_spec *s = NULL;
    gcut_graph *g = NULL;
    gcut_diag dg;
    char err[256], *end;
    double v = -1, flow = -1;
    if (setlocale(LC_NUMERIC, name) == NULL) {
        fprintf(stderr, "test_locale: locale %s not available\n", name);
        return 1;
    }
    /* the locale is really a comma one: what made the bug */
    CHECK(strtod("0.5", &end) == 0 && *end == '.', "locale %s does not use a decimal comma", name);
    CHECK(gcut_spec_parse(&s, spec, strlen(spec), "loc.gce", NULL, &dg) == GCUT_OK, "parse: %s", dg.msg);
    if (s != NULL) {
        CHECK(gcut_spec_get_param(s, "lam", &v) == GCUT_OK && v == 0.5, "default 0.5 read as %g", v);
        CHECK(gcut_spec_set_param_str(s, "lam", "0.25") == GCUT_OK && gcut_spec_get_param(s, "lam", &v) == GCUT_OK &&
                  v == 0.25, "set_param_str 0.25: %g (%s)", v, gcut_spec_errmsg(s));
        CHECK(gcut_spec_set_param_str(s, "lam", "0,25") == GCUT_ERANGE, "0,25 is not a spec number");
        /* messages write '.' too */
        CHECK(gcut_spec_set_param(s, "lam", 3.5) == GCUT_ERANGE && strstr(gcut_spec_errmsg(s), "3.5") != NULL &&
                  strstr(gcut_spec_errmsg(s), "2.5") != NULL, "message: %s", gcut_spec_errmsg(s));
        gcut_spec_free(s);
    }
    CHECK(gcut_dimacs_parse(&g, dimacs, strlen(dimacs), "loc.max", NULL, err, sizeof err) == GCUT_OK,
          "dimacs: %s", err);
    if (g != NULL) {
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 2.5, "dimacs flow %g, expected 2.5", flow);
        gcut_graph_free(g);
    }
    return t_report("test_locale");
}
