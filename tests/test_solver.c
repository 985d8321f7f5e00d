/* [S9] Newton solver on boundary-value problems with known answers. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"

static int on(const jamfe_mesh *me, int n, int c, double v)
{
    return fabs(me->X[3 * n + c] - v) < 1e-9;
}

/* Block [0,L]^3-ish with rollers on x=0, y=0, z=0 and u_x prescribed on x=L. */
static void uniaxial(void)
{
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state s;
    jamfe_material mat = {2e9, 0.42};
    double L = 2.0, eps = 1e-6, fint[3 * 125], force = 0, uy = 0;
    int n, cnt = 0;
    jamfe_mesh_box(&me, 4, 4, 4, L, 1.0, 1.0);
    jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
    jamfe_state_init(&s, &m);
    for (n = 0; n < me.n_nodes; n++) {
        if (on(&me, n, 0, 0)) jamfe_fix(&m, n, 0, 0);
        if (on(&me, n, 1, 0)) jamfe_fix(&m, n, 1, 0);
        if (on(&me, n, 2, 0)) jamfe_fix(&m, n, 2, 0);
        if (on(&me, n, 0, L)) jamfe_fix(&m, n, 0, eps * L);
    }
    jamfe_step_begin(&m, &s);
    th_eq_int("uniaxial tension: solve", jamfe_solve(&m, &s, NULL, NULL), JAMFE_OK);
    jamfe_internal_force(&m, &s, fint, NULL, NULL);
    for (n = 0; n < me.n_nodes; n++) {
        if (on(&me, n, 0, L)) force += fint[3 * n];
        if (on(&me, n, 1, 1.0)) {
            uy += s.u[3 * n + 1];
            cnt++;
        }
    }
    /* nominal stress / strain; the neo-Hookean law departs from Hooke at O(eps) */
    th_rel("uniaxial tension with rollers recovers E", force / 1.0 / eps, mat.E, 1e-5);
    th_rel("uniaxial tension with rollers recovers nu", -(uy / cnt) / eps, mat.nu, 1e-5);
    jamfe_state_free(&s);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
}

/* Plane-strain cantilever L x h, clamped at x = 0, end shear P on x = L.
   Returns the mean tip deflection. */
static double cantilever(int nx, int ny, double nu, int form, jamfe_solver_stats *st)
{
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state s;
    jamfe_material mat = {1000.0, nu};
    double L = 10.0, h = 1.0, P = 1e-4, tip = 0;
    int n, cnt = 0;
    jamfe_mesh_box(&me, nx, ny, 1, L, h, 1.0);
    jamfe_model_init(&m, &me, &mat, form);
    jamfe_state_init(&s, &m);
    for (n = 0; n < me.n_nodes; n++) {
        jamfe_fix(&m, n, 2, 0.0); /* plane strain */
        if (on(&me, n, 0, 0)) {
            jamfe_fix(&m, n, 0, 0.0);
            jamfe_fix(&m, n, 1, 0.0);
        }
        if (on(&me, n, 0, L)) { /* consistent nodal forces of a uniform shear */
            double wy = (on(&me, n, 1, 0) || on(&me, n, 1, h)) ? 0.5 : 1.0;
            jamfe_load(&m, n, 1, P * wy / ny / 2.0);
        }
    }
    jamfe_step_begin(&m, &s);
    memset(st, 0, sizeof *st);
    if (jamfe_solve(&m, &s, NULL, st) != JAMFE_OK) tip = NAN;
    for (n = 0; n < me.n_nodes; n++)
        if (on(&me, n, 0, L)) {
            tip += s.u[3 * n + 1];
            cnt++;
        }
    jamfe_state_free(&s);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
    return tip / cnt;
}

static void locking(void)
{
    /* Timoshenko beam, plane strain: E' = E/(1-nu^2), shear factor 5/6 */
    double E = 1000, nu = 0.4999, L = 10, h = 1, P = 1e-4, I = h * h * h / 12;
    double Ep = E / (1 - nu * nu), G = E / (2 * (1 + nu));
    double beam = P * L * L * L / (3 * Ep * I) + P * L / (5.0 / 6.0 * G * h);
    double hyb[4], q1;
    int k, nk = th_quick ? 2 : 4;
    jamfe_solver_stats st;
    char name[128];
    for (k = 0; k < nk; k++) {
        int f = 1 << k;
        hyb[k] = cantilever(20 * f, 2 * f, nu, JAMFE_ELEMENT_HYBRID, &st);
        printf("  cantilever nu = 0.4999, %d x %d hybrid: tip / beam = %.6f (%d eq, band %d)\n", 20 * f, 2 * f,
               hyb[k] / beam, st.n_eq, st.kl);
    }
    q1 = cantilever(80, 8, nu, JAMFE_ELEMENT_DISPLACEMENT, &st);
    printf("  cantilever nu = 0.4999, 80 x 8 plain Q1: tip / beam = %.6f\n", q1 / beam);
    /* The 2D solution with a rigid clamp differs from Timoshenko theory by
       O(h/L) end effects (about 1.6 % here), so the check is: the hybrid
       element converges (successive changes shrink) to within 2 % of it. */
    for (k = 2; k < nk; k++) {
        snprintf(name, sizeof name, "hybrid cantilever converges: change %d < change %d", k, k - 1);
        th_check(fabs(hyb[k] - hyb[k - 1]) < 0.5 * fabs(hyb[k - 1] - hyb[k - 2]), name, "%.3g < 0.5 x %.3g",
                 fabs(hyb[k] - hyb[k - 1]) / beam, fabs(hyb[k - 1] - hyb[k - 2]) / beam);
    }
    snprintf(name, sizeof name, "hybrid cantilever within 2%% of the beam solution (%d x %d)", 20 << (nk - 1),
             2 << (nk - 1));
    th_rel(name, hyb[nk - 1], beam, 0.02);
    th_le("plain Q1 locks at nu = 0.4999 (80 x 8: tip / beam)", q1 / beam, 0.2);
}

/* A 3x3x3 block stretched by 30 % in one increment: the log must show
   quadratic convergence. Returns the residual history. */
static void quadratic(void)
{
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state s;
    jamfe_material mat = {1.0, 0.3};
    jamfe_solver_opts o = {0};
    jamfe_solver_stats st = {0};
    FILE *log = tmpfile();
    char line[256];
    double res[40];
    int n, nr = 0, quad = 0, k;
    jamfe_mesh_box(&me, 3, 3, 3, 1.0, 1.0, 1.0);
    for (n = 0; n < me.n_nodes; n++) me.X[3 * n + 1] += 0.1 * me.X[3 * n] * me.X[3 * n + 2]; /* distort */
    jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
    jamfe_state_init(&s, &m);
    for (n = 0; n < me.n_nodes; n++) {
        if (on(&me, n, 0, 0)) {
            jamfe_fix(&m, n, 0, 0);
            jamfe_fix(&m, n, 1, 0);
            jamfe_fix(&m, n, 2, 0);
        }
        if (on(&me, n, 0, 1)) jamfe_fix(&m, n, 0, 0.3);
    }
    o.log = log;
    o.newton = JAMFE_NEWTON_FULL; /* a tangent at every iteration: the test of its consistency */
    jamfe_step_begin(&m, &s);
    th_eq_int("30% stretch in one increment: solve", jamfe_solve(&m, &s, &o, &st), JAMFE_OK);
    rewind(log);
    while (log && fgets(line, sizeof line, log) && nr < 40) {
        char *p = strstr(line, "|R|/f_ref");
        if (p) res[nr++] = atof(p + 9);
    }
    if (log) fclose(log);
    for (k = 1; k < nr; k++)
        if (res[k - 1] < 1e-2 && res[k - 1] > 1e-13 && res[k] <= 10 * res[k - 1] * res[k - 1]) quad++;
    th_eq_int("30% stretch: one increment, no cutback", st.increments + st.cutbacks, 1);
    th_le("30% stretch: Newton iterations", st.iterations, 8);
    th_check(quad >= 1, "log shows quadratic convergence (r_k+1 <= 10 r_k^2)", "%d quadratic steps of %d, last %.2e",
             quad, nr, nr ? res[nr - 1] : -1.0);
    th_le("final relative residual", nr ? res[nr - 1] : 1.0, 1e-10);
    jamfe_state_free(&s);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
}

/* Compression of a clamped block: with a tight iteration limit the solver
   must cut back and still finish; past inversion it must stop cleanly. */
static void cutbacks(void)
{
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state s, sd;
    jamfe_material mat = {1.0, 0.3};
    jamfe_solver_opts o = {0};
    jamfe_solver_stats st = {0};
    double diff = 0;
    int n, r, c;
    jamfe_mesh_box(&me, 2, 2, 2, 1.0, 1.0, 1.0);
    jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
    jamfe_state_init(&s, &m);
    for (n = 0; n < me.n_nodes; n++) {
        if (on(&me, n, 2, 0)) {
            jamfe_fix(&m, n, 0, 0);
            jamfe_fix(&m, n, 1, 0);
            jamfe_fix(&m, n, 2, 0);
        }
        if (on(&me, n, 2, 1)) {
            jamfe_fix(&m, n, 0, 0.6);
            jamfe_fix(&m, n, 1, 0);
            jamfe_fix(&m, n, 2, -0.5);
        }
    }
    o.max_iter = 3;
    jamfe_step_begin(&m, &s);
    r = jamfe_solve(&m, &s, &o, &st);
    th_eq_int("large shear + compression with max_iter 3: completes", r, JAMFE_OK);
    th_check(st.cutbacks >= 1, "... after cutting back", "%d cutbacks, %d increments", st.cutbacks, st.increments);
    /* same problem, dense solver: same answer */
    jamfe_state_init(&sd, &m);
    o.linsolver = JAMFE_LINSOLVE_DENSE;
    o.max_iter = 0;
    jamfe_step_begin(&m, &sd);
    jamfe_solve(&m, &sd, &o, NULL);
    o.linsolver = JAMFE_LINSOLVE_BANDED;
    jamfe_step_begin(&m, &s);
    memset(s.u, 0, sizeof(double) * 3 * me.n_nodes);
    jamfe_step_begin(&m, &s);
    jamfe_solve(&m, &s, &o, NULL);
    for (c = 0; c < 3 * me.n_nodes; c++) diff = fmax(diff, fabs(s.u[c] - sd.u[c]));
    th_le("Newton with banded LU = with dense LU (max |du| / size)", diff, 1e-10);
    jamfe_state_free(&sd);

    /* beyond inversion: u_z = -1.2 on a unit block cannot be reached */
    for (n = 0; n < me.n_nodes; n++)
        if (on(&me, n, 2, 1)) {
            jamfe_fix(&m, n, 0, 0.0);
            jamfe_fix(&m, n, 2, -1.2);
        }
    memset(s.u, 0, sizeof(double) * 3 * me.n_nodes);
    o.dlam_min = 1e-4;
    memset(&st, 0, sizeof st);
    jamfe_step_begin(&m, &s);
    r = jamfe_solve(&m, &s, &o, &st);
    th_eq_int("unreachable compression: JAMFE_ERR_CONVERGENCE", r, JAMFE_ERR_CONVERGENCE);
    th_check(s.lambda > 0.3 && s.lambda < 1.0 / 1.2, "... state kept at the last converged point",
             "lambda = %.6f, message: %s", s.lambda, m.msg);
    {
        int finite = 1;
        for (c = 0; c < 3 * me.n_nodes; c++) finite &= isfinite(s.u[c]);
        th_check(finite, "... with a finite state", "%d cutbacks", st.cutbacks);
    }
    jamfe_state_free(&s);
    jamfe_model_free(&m);

    /* a floating block under load: singular, reported */
    jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
    jamfe_state_init(&s, &m);
    jamfe_load(&m, 0, 0, 1.0);
    jamfe_step_begin(&m, &s);
    r = jamfe_solve(&m, &s, NULL, NULL);
    th_eq_int("unconstrained block: JAMFE_ERR_SINGULAR", r, JAMFE_ERR_SINGULAR);
    th_check(strstr(m.msg, "rigid") != NULL, "... message explains", "%s", m.msg);
    jamfe_state_free(&s);
    jamfe_model_free(&m);

    /* an inverted reference mesh is refused by jamfe_model_init */
    {
        int t[4], a;
        memcpy(t, me.hex, sizeof t);
        for (a = 0; a < 4; a++) {
            me.hex[a] = me.hex[a + 4];
            me.hex[a + 4] = t[a];
        }
        r = jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
        th_eq_int("inverted reference element refused", r, JAMFE_ERR_MESH);
        th_check(strstr(m.msg, "element 0") != NULL, "... naming the element", "%s", m.msg);
    }
    jamfe_mesh_free(&me);
}

/* Kept factorisations against full Newton on the layered RVE (mesh 2),
   sheared in xy through the onset of sliding: the same points to the
   solver tolerance, with far fewer factorisations, and the log says which
   steps used kept factors. */
static void keep_vs_full(void)
{
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts ro = {0};
    jamfe_contact_opts co = {0};
    jamfe_model m;
    jamfe_state C, w;
    jamfe_solver_stats st[2];
    double P[2][10][9], diff = 0;
    int anchor, nw, k, i, kept_logged = 0;
    ro.geometry = JAMFE_RVE_LAYERS;
    ro.t = 1e-3;
    ro.mesh = 2;
    co.mu = 0.6;
    th_eq_int("layers mesh 2: model", jamfe_rve_model(&m, &ro, &mat, &co, 101e3, NULL, &anchor), JAMFE_OK);
    jamfe_state_init(&C, &m);
    jamfe_state_init(&w, &m);
    th_eq_int("layers mesh 2: Step C", jamfe_pressurise(&m, &C, 101e3, anchor, NULL, NULL), JAMFE_OK);
    for (nw = 0; nw < 2; nw++) {
        jamfe_solver_opts o = {0};
        FILE *log = nw == 0 ? tmpfile() : NULL;
        o.newton = nw == 0 ? JAMFE_NEWTON_KEEP : JAMFE_NEWTON_FULL;
        o.dlam_max = 0.1;
        o.log = log;
        memset(&st[nw], 0, sizeof st[nw]);
        jamfe_state_copy(&w, &C);
        jamfe_mode_begin(&m, &w, 1, 2e-3);
        for (k = 0, i = 0; k < 10; k++) {
            i += jamfe_solve_to(&m, &w, 0.1 * (k + 1), &o, &st[nw]) == JAMFE_OK;
            jamfe_homogenised_stress(&m, &w, P[nw][k]);
        }
        th_eq_int(nw ? "xy, full Newton: points converged" : "xy, kept factors: points converged", i, 10);
        if (log) {
            char line[256];
            rewind(log);
            while (fgets(line, sizeof line, log))
                if (strstr(line, "(kept LU)")) kept_logged++;
            fclose(log);
        }
    }
    for (k = 0; k < 10; k++)
        for (i = 0; i < 9; i++) diff = fmax(diff, fabs(P[0][k][i] - P[1][k][i]) / (0.6 * 101e3));
    th_le("kept factors = full Newton, every point and component (max |ds| / mu p)", diff, 1e-8);
    th_check(st[0].n_factor * 3 <= st[1].n_factor && st[0].n_resolve > 0,
             "kept factors: a third of full Newton's factorisations or fewer", "%d (and %d kept solves) against %d",
             st[0].n_factor, st[0].n_resolve, st[1].n_factor);
    th_check(kept_logged == st[0].n_resolve, "the log marks each step made with kept factors", "%d marked, %d made",
             kept_logged, st[0].n_resolve);
    th_eq_int("full Newton makes no kept solves", st[1].n_resolve, 0);
    th_check(st[1].nnz > 0 && st[1].nnz <= (long)(st[1].n_eq + st[1].n_border) * (st[1].n_eq + st[1].n_border),
             "stats: nonzeros of the tangent counted", "%ld of %d^2", st[1].nnz, st[1].n_eq + st[1].n_border);
    th_check(st[1].t_contact > 0 && st[1].t_contact <= st[1].t_assembly, "stats: contact time is part of assembly",
             "%.4f of %.4f s", st[1].t_contact, st[1].t_assembly);
    jamfe_state_free(&C);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
}

void test_solver(void)
{
    uniaxial();
    locking();
    quadratic();
    cutbacks();
    keep_vs_full();
}
