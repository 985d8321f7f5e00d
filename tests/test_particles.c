/* jamfe_find_particles: the free particles of a periodic cell, which the
   built-in arrays lock from jamfe_rve_info.centre and a user's deck locks
   with the CLI's --fibre. On the built-in cells the particles found must be
   the fibres the generators know. */
#include "harness.h"

static void check_cell(int geometry, int period2, const char *name)
{
    jamfe_model m;
    jamfe_rve_info info;
    double c[8][3], err = 0;
    int pr[8], anchor, n, i, k, want, all_prism = 1;
    char label[160];
    int ok = th_paper_rve(&m, geometry, 0.5, 2, JAMFE_FRICTION_PENALTY, period2, &info, &anchor) == JAMFE_OK;
    if (!th_check(ok, name, "model: %s", ok ? "built" : m.msg)) return;
    n = jamfe_find_particles(&m, 8, c, pr);
    /* the fibres of the generator, less those that are images of another
       (the paper's staggered cell: the middle fibre is the corner fibre's
       image by a2) */
    want = geometry == JAMFE_RVE_SQUARE ? 1 : geometry == JAMFE_RVE_STAGGERED ? (period2 ? 2 : 1) : 0;
    snprintf(label, sizeof label, "particles: %s: %d found", name, want);
    th_eq_int(label, n, want);
    for (i = 0; i < n && i < want; i++) {
        all_prism &= pr[i];
        for (k = 0; k < 3; k++) err += fabs(c[i][k] - info.centre[i][k]);
    }
    if (want > 0) {
        snprintf(label, sizeof label, "particles: %s: prisms along z on the generator's centre lines", name);
        th_check(all_prism && err <= 1e-12, label, "prismatic %d, |centre - info.centre| summed %.2e m", all_prism,
                 err);
    }
    jamfe_model_free(&m);
}

void test_particles(void)
{
    check_cell(JAMFE_RVE_BLOCK, 0, "block (tied to itself)");
    check_cell(JAMFE_RVE_LAYERS, 0, "layers (tied to themselves along x)");
    check_cell(JAMFE_RVE_SQUARE, 0, "square array (four quarters, one fibre)");
    check_cell(JAMFE_RVE_STAGGERED, 0, "staggered array, the paper's cell");
    check_cell(JAMFE_RVE_STAGGERED, 1, "staggered array, period 2");
}
