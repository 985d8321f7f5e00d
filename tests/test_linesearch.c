/* The line search of S9 (opt-in): a Newton step that raises the residual is halved.
   Without it, exact stick on the square R = 0 array (the simplest fibre
   cell) cut its increments back hundreds of times near the yield; with it
   every output point converges in one increment. Measured here at mesh 2:
   exact stick, xy to 1e-3 in 4 points, line search on and off. */
#include <string.h>
#include "harness.h"

static int run_xy(int line_search, int *increments, int *iterations, double *sxy)
{
    jamfe_solver_opts so = {0};
    jamfe_solver_stats st = {0};
    jamfe_model m;
    jamfe_state C, W;
    int anchor, k;
    jamfe_result r;
    so.line_search = line_search;
    if (th_paper_rve(&m, JAMFE_RVE_SQUARE, 0, 2, JAMFE_FRICTION_EXACT, 0, NULL, &anchor) != JAMFE_OK) return -1;
    jamfe_state_init(&C, &m);
    jamfe_state_init(&W, &m);
    r = jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL);
    if (r == JAMFE_OK) r = jamfe_state_copy(&W, &C);
    if (r == JAMFE_OK) r = jamfe_mode_begin(&m, &W, 1, 1e-3);
    so.dlam_max = 0.25;
    for (k = 1; k <= 4 && r == JAMFE_OK; k++) r = jamfe_solve_to(&m, &W, 0.25 * k, &so, &st);
    *increments = st.increments + st.cutbacks;
    *iterations = st.iterations;
    if (r == JAMFE_OK) {
        double P[9];
        jamfe_homogenised_stress(&m, &W, P);
        *sxy = P[1] - W.sC[1];
    }
    jamfe_state_free(&W);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
    return r;
}

void test_linesearch(void)
{
    int inc_on = 0, it_on = 0, inc_off = 0, it_off = 0, r_on, r_off;
    double s_on = 0, s_off = 0;
    r_on = run_xy(JAMFE_LINE_SEARCH_ON, &inc_on, &it_on, &s_on);
    if (th_quick) { /* the run without takes 362 increments: not under valgrind */
        th_check(r_on == JAMFE_OK && fabs(s_on / (0.6 * 101e3) - 1) < 0.05,
                 "line search: exact stick on the square R = 0 array reaches 1e-3 at the Coulomb limit",
                 "%s, ds_xy = %.4f mu p", jamfe_result_string(r_on), s_on / (0.6 * 101e3));
        return;
    }
    r_off = run_xy(JAMFE_LINE_SEARCH_OFF, &inc_off, &it_off, &s_off);
    printf("  exact stick, square R = 0, xy to 1e-3: line search on: %s, %d increments, %d iterations, "
           "ds_xy %.6g mu p; off: %s, %d increments, %d iterations\n",
           jamfe_result_string(r_on), inc_on, it_on, s_on / (0.6 * 101e3), jamfe_result_string(r_off), inc_off, it_off);
    th_check(r_on == JAMFE_OK && fabs(s_on / (0.6 * 101e3) - 1) < 0.05,
             "line search: exact stick on the square R = 0 array reaches 1e-3 at the Coulomb limit",
             "%s, ds_xy = %.4f mu p", jamfe_result_string(r_on), s_on / (0.6 * 101e3));
    th_check(r_on == JAMFE_OK && (r_off != JAMFE_OK || it_on < it_off),
             "line search: fewer Newton iterations than without it (or without it the run fails)",
             "%d against %d (%s without)", it_on, it_off, jamfe_result_string(r_off));
}
