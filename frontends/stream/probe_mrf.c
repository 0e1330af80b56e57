/* Link probe (mk/stream.mk): links only when libgcut has the multi-label
 * optimizer calls gcut-stream uses.  Never run. */
#include "gcut.h"
int main(void)
{
    gcut_mrf *m = 0;
    int off[39];
    gcut_index dims[3] = {1, 1, 1};
    double e;
    gcut_mrf_create(&m, 1, 2, 0);
    gcut_mrf_set_data_costs_f(m, 0, 0);
    gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1, 0);
    gcut_mrf_set_grid(m, dims, 4, 0, 0);
    gcut_mrf_set_option(m, GCUT_MRF_MAX_CYCLES, 0);
    gcut_mrf_set_labels(m, 0, 0);
    gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    gcut_mrf_get_labels(m, 0, 0);
    gcut_mrf_errmsg(m);
    gcut_grid_offsets(4, off);
    gcut_mrf_free(m);
    return 0;
}
