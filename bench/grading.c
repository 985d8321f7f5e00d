/* The circles' in-plane shear against the element size at the contact axes
   (docs/theory.md 12.5): square R = t, xy to 0.01 in 20 points, paper
   parameters, on a mesh of n elements per t graded toward the contact zones
   by b (jamfe_rve_opts.bias: largest over smallest element, default 3).

       build/gcc/bench_grading              the quick rows: (4, 3), (4, 6), (8, 3), about 30 s
       build/gcc/bench_grading n b [...]    any rows, e.g. 16 10 (about 25 min here)

   One line per row: h_contact / t and ds_xy / (mu p) at 0.001, 0.005, 0.01. */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

#define MUP (0.6 * 101e3)

static int keep(void *user, const jamfe_point *pt)
{
    double *at = (double *)user; /* ds_xy at 0.001, 0.005, 0.01 */
    if (fabs(pt->Fd - 0.001) < 1e-9) at[0] = pt->ds[1];
    if (fabs(pt->Fd - 0.005) < 1e-9) at[1] = pt->ds[1];
    if (fabs(pt->Fd - 0.01) < 1e-9) at[2] = pt->ds[1];
    return 0;
}

static int row(int n, double bias)
{
    jamfe_rve_opts o = {0};
    jamfe_contact_opts co = {0};
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_info info = {0};
    jamfe_model m;
    jamfe_state C, W;
    int anchor = -1;
    double at[3] = {NAN, NAN, NAN};
    jamfe_result r;
    o.geometry = JAMFE_RVE_SQUARE;
    o.t = 1e-3;
    o.R = 1e-3;
    o.mesh = n;
    o.bias = bias;
    co.mu = 0.6;
    r = jamfe_rve_model(&m, &o, &mat, &co, 101e3, &info, &anchor);
    if (r == JAMFE_OK) {
        jamfe_state_init(&C, &m);
        jamfe_state_init(&W, &m);
        r = jamfe_pressurise(&m, &C, 101e3, anchor, NULL, NULL);
        if (r == JAMFE_OK) r = jamfe_run_mode(&m, &C, jamfe_mode_parse("xy"), 0.01, 20, NULL, keep, at, &W);
        jamfe_state_free(&W);
        jamfe_state_free(&C);
    }
    printf("mesh %2d bias %4.1f  h_contact/t %.4f  ds_xy/(mu p) at 0.001 %.3f  0.005 %.3f  0.01 %.3f%s%s\n", n, bias,
           info.h_contact / o.t, at[0] / MUP, at[1] / MUP, at[2] / MUP, r ? "  stopped: " : "", r ? m.msg : "");
    fflush(stdout);
    jamfe_model_free(&m);
    return r != JAMFE_OK;
}

int main(int argc, char **argv)
{
    int i, bad = 0;
    printf("square R = t, xy, 20 points to 0.01: the softening against the element size at the contact axes\n");
    if (argc < 3) return row(4, 3) | row(4, 6) | row(8, 3);
    for (i = 1; i + 1 < argc; i += 2) bad |= row(atoi(argv[i]), atof(argv[i + 1]));
    return bad;
}
