/* A run that cannot converge says where and why: the point, the last
   residual and the contacts that were switching, or that none was. Forced here by a Newton iteration limit too small for Step C of
   the square array, whose gaps close and contacts switch in its first
   increments. */
#include <string.h>
#include "harness.h"

void test_messages(void)
{
    jamfe_solver_opts so = {0};
    jamfe_model m;
    jamfe_state C;
    jamfe_rve_info info;
    int anchor, ok;
    jamfe_result r;
    ok = th_paper_rve(&m, JAMFE_RVE_SQUARE, 0, 2, JAMFE_FRICTION_PENALTY, 0, &info, &anchor) == JAMFE_OK;
    if (!th_check(ok, "failure message: square array model", "%s", ok ? "built" : m.msg)) return;
    jamfe_state_init(&C, &m);
    so.max_iter = 2;     /* Newton cannot finish an increment in 2 iterations here ... */
    so.dlam_min = 0.05;  /* ... and two cutbacks end the run */
    so.newton = JAMFE_NEWTON_FULL;
    r = jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL);
    th_check(r == JAMFE_ERR_CONVERGENCE && strstr(m.msg, "stopped at lambda = ") && strstr(m.msg, "|R|/f_ref = ") &&
                 (strstr(m.msg, "no contact changed status") || strstr(m.msg, "first at node ")),
             "failure message: names the point, the last residual and what the contacts did", "%s: %s",
             jamfe_result_string(r), m.msg);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
}
