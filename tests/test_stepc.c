/* [S11] Step C in equal increments (docs/theory.md 7.2): the friction
   springs record the pressurisation's path, so two solvers must take the
   same path to give the same Step C state. Measured on the staggered R = 0
   cell at mesh 4, where kept factorisations used to take 8 increments and
   full Newton 2, and the xy stress from the two Step C states differed by
   0.6 % of mu p: now both take 10 + 10 increments and agree. */
#include "harness.h"

#define MUP (0.6 * 101e3)

static int stepc_xy(int newton, int linsolver, double Fh[9], int *increments, double *sxy)
{
    jamfe_solver_opts so = {0};
    jamfe_solver_stats st = {0};
    jamfe_model m;
    int anchor;
    jamfe_result r;
    double ds[9];
    so.newton = newton;
    so.linsolver = linsolver;
    if (th_paper_rve(&m, JAMFE_RVE_STAGGERED, 0, 4, JAMFE_FRICTION_PENALTY, 0, NULL, &anchor) != JAMFE_OK) return -1;
    r = th_stepc_mode(&m, anchor, &so, 1, 2e-3, &st, NULL, Fh, ds);
    *increments = st.increments;
    if (r == JAMFE_OK) *sxy = ds[1];
    jamfe_model_free(&m);
    return r;
}

void test_stepc(void)
{
    double Fk[9], Ff[9], sk = 0, sf = 0, dF = 0;
    int nk = 0, nf = 0, rk, rf, k;
    if (th_quick) return; /* (valgrind: two Step C of the staggered cell at mesh 4 take minutes there) */
    rk = stepc_xy(JAMFE_NEWTON_KEEP, JAMFE_LINSOLVE_AUTO, Fk, &nk, &sk);
    rf = stepc_xy(JAMFE_NEWTON_FULL, JAMFE_LINSOLVE_AUTO, Ff, &nf, &sf);
    for (k = 0; k < 9; k++) dF = fmax(dF, fabs(Fk[k] - Ff[k]));
    th_check(rk == JAMFE_OK && rf == JAMFE_OK && nk == 20 && nf == nk,
             "Step C: kept factors and full Newton take the same equal increments (staggered R = 0, mesh 4)",
             "%d and %d increments (10 + 10 expected: JAMFE__STEPC_INC, no cutback)", nk, nf);
    th_check(dF < 1e-11, "Step C: ... and end at the same F^h", "max |F^h(keep) - F^h(full)| = %.3g", dF);
    th_check(rk == JAMFE_OK && rf == JAMFE_OK && fabs(sk - sf) < 1e-6 * MUP,
             "Step C: ... and the xy stress that follows (2e-3, 4 increments) agrees to 1e-6 mu p",
             "ds_xy %.9g and %.9g mu p", sk / MUP, sf / MUP);
    {   /* other linear solvers, other rounding: this Step C breaks the x -> -x
           symmetry (F^h_xy = +-1.25e-5) where the slaves above the junctions
           of two lower fibres choose between them, a tie that rounding
           decided until jamfe__closest broke it by index (the UMFPACK and
           LAPACK builds ended at F^h_xy = -8.5e-6 and +8.7e-6) */
        static const int ls[2] = {JAMFE_LINSOLVE_BANDED, JAMFE_LINSOLVE_DENSE};
        for (k = 0; k < 2; k++) {
            double Fs[9], ss = 0, d = 0;
            int ns = 0, q, rs = stepc_xy(JAMFE_NEWTON_KEEP, ls[k], Fs, &ns, &ss);
            for (q = 0; q < 9; q++) d = fmax(d, fabs(Fs[q] - Fk[q]));
            th_check(rs == JAMFE_OK && rk == JAMFE_OK && d < 1e-11 && fabs(ss - sk) < 1e-6 * MUP,
                     k == 0 ? "Step C: ... and the banded LU gives the same F^h and xy stress"
                            : "Step C: ... and so does the dense LU",
                     "max |F^h - F^h(auto)| = %.3g (F^h_xy %.6g and %.6g), ds_xy %.9g and %.9g mu p", d, Fs[1], Fk[1],
                     ss / MUP, sk / MUP);
        }
    }
}
