/* The line search of S9 (opt-in): a Newton step that raises the residual is halved.
   Measured here at mesh 2: exact stick on the square R = 0 array (the
   simplest fibre cell), xy to 1e-3 in 4 points, line search on and off.
   When Step C took as many increments as Newton's failures made it (one to
   eight), the run without the search cut its increments back 362 times near
   the yield and the search was what made it converge. Since Step C runs in
   equal increments (docs/theory.md 7.2) it converges without the search as
   well, in 4 increments or, with another compiler's rounding, 638 (exact
   stick is still that sensitive here; with the search: 11 and 4). Both must
   reach the Coulomb limit and agree there. */
#include <string.h>
#include "harness.h"

static int run_xy(int line_search, int *increments, int *iterations, int *halvings, double *sxy)
{
    jamfe_solver_opts so = {0};
    jamfe_solver_stats st = {0};
    jamfe_model m;
    int anchor;
    jamfe_result r;
    double ds[9];
    so.line_search = line_search;
    if (th_paper_rve(&m, JAMFE_RVE_SQUARE, 0, 2, JAMFE_FRICTION_EXACT, 0, NULL, &anchor) != JAMFE_OK) return -1;
    r = th_stepc_mode(&m, anchor, &so, 1, 1e-3, NULL, &st, NULL, ds);
    *increments = st.increments + st.cutbacks;
    *iterations = st.iterations;
    *halvings = st.n_backtrack;
    if (r == JAMFE_OK) *sxy = ds[1];
    jamfe_model_free(&m);
    return r;
}

void test_linesearch(void)
{
    int inc_on = 0, it_on = 0, hv_on = 0, inc_off = 0, it_off = 0, hv_off = 0, r_on, r_off;
    double s_on = 0, s_off = 0, mup = 0.6 * 101e3;
    r_on = run_xy(JAMFE_LINE_SEARCH_ON, &inc_on, &it_on, &hv_on, &s_on);
    th_check(r_on == JAMFE_OK && fabs(s_on / mup - 1) < 0.05,
             "line search: exact stick on the square R = 0 array reaches 1e-3 at the Coulomb limit",
             "%s, ds_xy = %.4f mu p", jamfe_result_string(r_on), s_on / mup);
    th_check(hv_on > 0, "line search: it halves Newton steps on this run", "%d halvings", hv_on);
    if (th_quick) return; /* (valgrind: one run is enough) */
    r_off = run_xy(JAMFE_LINE_SEARCH_OFF, &inc_off, &it_off, &hv_off, &s_off);
    printf("  exact stick, square R = 0, xy to 1e-3: line search on: %s, %d increments, %d iterations, "
           "%d halvings, ds_xy %.6g mu p; off: %s, %d increments, %d iterations, ds_xy %.6g mu p\n",
           jamfe_result_string(r_on), inc_on, it_on, hv_on, s_on / mup, jamfe_result_string(r_off), inc_off, it_off,
           s_off / mup);
    th_check(r_off == JAMFE_OK && hv_off == 0 && fabs(s_off - s_on) < 1e-3 * mup,
             "line search: without it the run converges too (no halvings), to the same stress within 1e-3 mu p",
             "%s, %d halvings, |ds_xy(off) - ds_xy(on)| = %.3g mu p", jamfe_result_string(r_off), hv_off,
             fabs(s_off - s_on) / mup);
}
