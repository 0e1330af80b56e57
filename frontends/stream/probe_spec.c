/* Link probe (mk/stream.mk): links only when libgcut has the spec API calls
 * gcut-stream uses.  Never run. */
#include "gcut.h"
int main(void)
{
    gcut_spec *s = 0;
    gcut_array a;
    const char *n;
    const double *v;
    int k;
    double d;
    gcut_spec_parse_file(&s, "x", 0, 0);
    gcut_spec_input_count(s);
    gcut_spec_input_info(s, 0, &n, &k, &k, &n);
    gcut_spec_get_param(s, "x", &d);
    gcut_spec_set_param(s, "x", 1);
    gcut_spec_check(s);
    gcut_spec_bind(s, "x", &a);
    gcut_spec_run(s, &d);
    gcut_spec_build(s);
    gcut_spec_label_values(s, &v, &k);
    gcut_spec_output(s, 0, 0, &a);
    gcut_spec_param_count(s);
    gcut_spec_param_info(s, 0, &n, &k, &d, &d, &d, &n, &n, &n);
    gcut_spec_stat(s, 0, &d);
    gcut_spec_data_costs(s, 0, 0, &k);
    gcut_spec_weights(s, 0, 0, &k);
    gcut_spec_errmsg(s);
    gcut_spec_free(s);
    return 0;
}
