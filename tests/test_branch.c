/* [S11] Mirror-image branches (docs/theory.md 7.6). The square R = t cell
   in xx compression buckles sideways near F^d - 1 = -0.0035: s_xy leaves
   round-off and takes the sign rounding gives it, and builds used to
   report opposite branches (1.2e-3 mu p apart). The rule reports the
   branch whose first significant odd component is positive. Checked:
   the cell's symmetries are found (and lost when a node moves), the rule
   decides, kept factors and full Newton report the same rows, the rows
   of a run whose computed state took the other branch are that state
   reflected, and xx and yy then agree with x and y swapped (issue 17);
   and the Step C state reflected (stepc_mirror below). */
#include <string.h>
#include "harness.h"

#define MUP (0.6 * 101e3)
#define NPT 8

typedef struct run {
    double ds[NPT][9];
    int mirror[NPT], branch_at, branch_comp, n;
} run;

static int on_point(void *user, const jamfe_point *pt)
{
    run *r = (run *)user;
    if (r->n >= NPT) return 1;
    memcpy(r->ds[r->n], pt->ds, sizeof pt->ds);
    r->mirror[r->n] = pt->mirror;
    if (pt->branch && r->branch_at < 0) {
        r->branch_at = r->n;
        r->branch_comp = pt->branch_comp;
    }
    r->n++;
    return 0;
}

/* square R = t, mesh 4, xx or yy to -0.004 in 8 points; *last: the
   computed (unreflected) stress of the state reached */
static jamfe_result square_comp(int mode, int newton, run *out, double last[9])
{
    jamfe_solver_opts so = {0};
    jamfe_model m;
    jamfe_state C, W;
    jamfe_result r;
    int anchor, k;
    memset(out, 0, sizeof *out);
    out->branch_at = -1;
    so.newton = newton;
    r = th_paper_rve(&m, JAMFE_RVE_SQUARE, 1.0, 4, JAMFE_FRICTION_PENALTY, 0, NULL, &anchor);
    if (r != JAMFE_OK) return r;
    jamfe_state_init(&C, &m);
    jamfe_state_init(&W, &m);
    r = jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL);
    if (r == JAMFE_OK) r = jamfe_run_mode(&m, &C, mode, -0.004, NPT, &so, on_point, out, &W);
    if (r == JAMFE_OK) r = jamfe_homogenised_stress(&m, &W, last);
    for (k = 0; k < 9; k++) last[k] -= C.sC[k];
    jamfe_state_free(&W);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
    return r;
}

static double row_diff(const double a[9], const double b[9], int swap);
static run ra, rb;
static int on_point_raw(void *user, const jamfe_point *pt) /* the computed state's rows */
{
    run *r = (run *)user;
    int c, a;
    if (r->n >= NPT) return 1;
    for (c = 0; c < 9; c++) {
        int sg = 1;
        for (a = 0; a < 3; a++)
            if ((pt->mirror >> a & 1) && ((c / 3 == a) != (c % 3 == a))) sg = -sg;
        r->ds[r->n][c] = sg * pt->ds[c];
    }
    r->n++;
    return 0;
}

/* The Step C state of staggered R = t breaks y -> -y (F^h_xy = +-3.9e-7,
   the sign from rounding): jamfe_pressurise reports the branch with
   F^h_xy > 0, and jamfe_state_mirror gives the other. Checked: the mirror
   of a state twice is the state; the other branch's Step D rows in xz
   (even under y) are the mirror image of this branch's, to the
   Newton tolerance, so the reflected state is an equilibrium of the cell. */
static void stepc_mirror(void)
{
    jamfe_solver_opts so = {0};
    jamfe_model m;
    jamfe_state C, D, W;
    int anchor, k, c, i;
    double d2 = 0, un = 0, worst = 0;
    if (th_paper_rve(&m, JAMFE_RVE_STAGGERED, 1.0, 4, JAMFE_FRICTION_PENALTY, 0, NULL, &anchor) != JAMFE_OK) return;
    jamfe_state_init(&C, &m);
    jamfe_state_init(&D, &m);
    jamfe_state_init(&W, &m);
    if (jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL) == JAMFE_OK) {
        th_check(C.Fh[1] > 1e-7 && (C.mirror == 0 || C.mirror == 2),
                 "branch: staggered R = t: Step C reports the branch with F^h_xy > 0",
                 "F^h_xy = %.4g (%s)", C.Fh[1], C.mirror ? "the computed state reflected by y -> -y" : "as computed");
        jamfe_state_copy(&D, &C);
        k = jamfe_state_mirror(&m, &D, 1);
        th_check(k == JAMFE_OK && D.Fh[1] < -1e-7, "branch: ... jamfe_state_mirror gives the other", "F^h_xy = %.4g",
                 D.Fh[1]);
        jamfe_state_copy(&W, &D);
        jamfe_state_mirror(&m, &W, 1);
        for (i = 0; i < C.n_nodes; i++) {
            double a[3], b[3];
            jamfe_node_u(&m, &W, i, a);
            jamfe_node_u(&m, &C, i, b);
            for (k = 0; k < 3; k++) {
                d2 = fmax(d2, fabs(a[k] - b[k]));
                un = fmax(un, fabs(b[k]));
            }
        }
        th_le("branch: ... and mirrored twice, the state itself (max |u'' - u| / max |u|)", d2 / un, 1e-14);
        ra.n = rb.n = 0;
        jamfe_run_mode(&m, &C, 2, 0.002, 4, &so, on_point_raw, &ra, &W);
        jamfe_run_mode(&m, &D, 2, 0.002, 4, &so, on_point_raw, &rb, &W);
        for (k = 0; k < 4 && k < ra.n && k < rb.n; k++)
            for (c = 0; c < 9; c++) {
                double mir[9];
                int j;
                for (j = 0; j < 9; j++) mir[j] = ((j / 3 == 1) != (j % 3 == 1) ? -1 : 1) * rb.ds[k][j];
                worst = fmax(worst, row_diff(ra.ds[k], mir, 0));
            }
        th_check(ra.n == 4 && rb.n == 4 && worst <= 1e-8,
                 "branch: ... xz from either branch: rows mirror images of each other (|ds - R ds'| / max(|ds|, mu p))",
                 "%.3g (%d and %d rows; tolerance 1e-8)", worst, ra.n, rb.n);
    }
    jamfe_state_free(&W);
    jamfe_state_free(&D);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
}

/* max |a - b| / max(|a|, mu p) over a row, b with x and y swapped if swap */
static double row_diff(const double a[9], const double b[9], int swap)
{
    static const int sw[9] = {4, 3, 5, 1, 0, 2, 7, 6, 8}; /* xx <-> yy, xy <-> yx, xz <-> yz, zx <-> zy */
    double sc = MUP, d = 0;
    int c;
    for (c = 0; c < 9; c++) sc = fmax(sc, fabs(a[c]));
    for (c = 0; c < 9; c++) d = fmax(d, fabs(a[c] - b[swap ? sw[c] : c]) / sc);
    return d;
}

void test_branch(void)
{
    jamfe_model m;
    jamfe_mesh me = {0};
    double A[9] = {2e-3, 0, 0, 0, 2e-3, 0, 0, 0, 2e-3}, lastk[9], lastf[9], lasty[9], worst = 0, off = 0;
    jamfe_material mat = {2e9, 0.42};
    run rk, rf, ry;
    jamfe_result r1, r2, r3;
    int i, k, c, ok;
    char name[160];
    /* the symmetries of a periodic block, and of the same block with one
       interior node moved along x */
    jamfe_mesh_box(&me, 4, 4, 4, 2e-3, 2e-3, 2e-3);
    ok = jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID) == JAMFE_OK && jamfe_periodic(&m, A, 0) == JAMFE_OK;
    th_check(ok && jamfe_mirror_axes(&m) == 7, "branch: a periodic box maps onto itself under x, y, z -> -x, -y, -z",
             "mirror axes %d (7 expected)", ok ? jamfe_mirror_axes(&m) : -1);
    jamfe_model_free(&m);
    for (i = 0; i < me.n_nodes; i++)
        if (fabs(me.X[3 * i] - 0.5e-3) < 1e-9 && fabs(me.X[3 * i + 1] - 1e-3) < 1e-9 && fabs(me.X[3 * i + 2] - 1e-3) < 1e-9)
            me.X[3 * i] += 1e-5;
    ok = jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID) == JAMFE_OK && jamfe_periodic(&m, A, 0) == JAMFE_OK;
    th_check(ok && jamfe_mirror_axes(&m) == 6, "branch: ... one node moved along x leaves y and z only",
             "mirror axes %d (6 expected)", ok ? jamfe_mirror_axes(&m) : -1);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
    {   /* the discrete problem's symmetry at the Step C state: square R = t/2
           and R = 0 have all three (R = 0 failed all three while the state's
           reflection sent both slaves of a corner node to one: theory 7.7) */
        static const double Rs[2] = {0.5, 0.0};
        static const int want[2] = {7, 7};
        for (k = 0; k < 2; k++) {
            jamfe_solver_opts so = {0};
            jamfe_state C;
            int anchor, v = -1;
            if (th_paper_rve(&m, JAMFE_RVE_SQUARE, Rs[k], 2, JAMFE_FRICTION_PENALTY, 0, NULL, &anchor) != JAMFE_OK) continue;
            jamfe_state_init(&C, &m);
            if (jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL) == JAMFE_OK) v = jamfe_mirror_verified(&m, &C);
            snprintf(name, sizeof name, "branch: square R = %g t, mesh 2: the symmetries the contact has at Step C", Rs[k]);
            th_check(v == want[k] && jamfe_mirror_axes(&m) == 7, name, "%d of the geometry's %d (%d expected)", v,
                     jamfe_mirror_axes(&m), want[k]);
            jamfe_state_free(&C);
            jamfe_model_free(&m);
        }
    }
    if (th_quick) return; /* (valgrind: three runs of the square cell at mesh 4) */
    r1 = square_comp(0, JAMFE_NEWTON_KEEP, &rk, lastk);
    r2 = square_comp(0, JAMFE_NEWTON_FULL, &rf, lastf);
    r3 = square_comp(4, JAMFE_NEWTON_KEEP, &ry, lasty);
    th_check(r1 == JAMFE_OK && r2 == JAMFE_OK && rk.n == NPT && rf.n == NPT && rk.branch_at >= 0,
             "branch: square R = t, xx compression: the path breaks a mirror symmetry and the rule decides",
             "decided at point %d of %d (component %d)", rk.branch_at + 1, rk.n, rk.branch_comp);
    if (rk.branch_at < 0 || rf.n != NPT) return;
    c = rk.branch_comp;
    th_check(rk.ds[rk.branch_at][c] > 0, "branch: ... the decided component is positive where it was decided",
             "s_%d = %.4g Pa", c, rk.ds[rk.branch_at][c]);
    worst = 0;
    for (k = 0; k < NPT; k++) worst = fmax(worst, row_diff(rk.ds[k], rf.ds[k], 0));
    th_le("branch: ... kept factors and full Newton report the same rows (|ds - ds_ref| / max(|ds|, mu p))", worst, 1e-6);
    /* yy: here (both builds of make test) the computed state takes the
       other branch, and the rows are its mirror image: the reflection is
       checked on it, and the x <-> y symmetry of the cell, which holds
       with the rule whichever branch each run computed */
    th_check(r3 == JAMFE_OK && ry.n == NPT, "branch: square R = t, yy compression runs",
             "pt->mirror = %d at the last point (0: the computed state)", ry.n == NPT ? ry.mirror[NPT - 1] : -1);
    if (ry.n != NPT) return;
    for (c = 0; c < 9; c++) { /* the last row is the computed state reflected by pt->mirror */
        int sg = 1, a;
        for (a = 0; a < 3; a++)
            if ((ry.mirror[NPT - 1] >> a & 1) && ((c / 3 == a) != (c % 3 == a))) sg = -sg;
        off = fmax(off, fabs(ry.ds[NPT - 1][c] - sg * lasty[c]) / MUP);
    }
    snprintf(name, sizeof name, "branch: ... the rows are the computed state reflected as pt->mirror = %d says",
             ry.mirror[NPT - 1]);
    th_le(name, off, 1e-12);
    worst = 0;
    for (k = 0; k < NPT; k++) worst = fmax(worst, row_diff(rk.ds[k], ry.ds[k], 1));
    th_le("branch: ... and equal the xx rows with x and y swapped (the cell's x <-> y symmetry)", worst, 1e-6);
    stepc_mirror();
}
