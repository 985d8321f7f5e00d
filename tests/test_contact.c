/* [S13] frictional contact on the layers RVE, and the Step C gap closure. */
#include <string.h>
#include "harness.h"

#define T 1e-3
#define P 101e3
#define MU 0.6

typedef struct lay {
    jamfe_mesh me;
    jamfe_model m;
    jamfe_state C;
    jamfe_rve_info info;
    jamfe_result r;
} lay;

/* The paper's layers (E = 2 GPa, nu = 0.42, delta = t/50), pressurised. */
static int g_friction = JAMFE_FRICTION_PENALTY, g_normal = JAMFE_NORMAL_PENALTY;

static void layers(lay *L, int mesh, double mu, int cell)
{
    jamfe_rve_opts o = {0};
    jamfe_material mat = {2e9, 0.42};
    jamfe_contact_opts co = {0};
    char msg[256];
    memset(L, 0, sizeof *L);
    o.geometry = JAMFE_RVE_LAYERS;
    o.t = T;
    o.mesh = mesh;
    jamfe_rve_mesh(&L->me, &o, &L->info, msg, sizeof msg);
    jamfe_model_init(&L->m, &L->me, &mat, JAMFE_ELEMENT_HYBRID);
    jamfe_periodic(&L->m, L->info.A, 0);
    co.mu = mu;
    co.cell = cell;
    co.friction = g_friction;
    co.normal = g_normal;
    jamfe_contact_setup(&L->m, &co);
    L->m.closure[1] = -(T / 50 + 0.5 * P / L->m.eps_n) / L->info.A[4];
    jamfe_state_init(&L->C, &L->m);
    L->r = jamfe_pressurise(&L->m, &L->C, P, L->m.rep[0], NULL, NULL);
}

static void drop(lay *L)
{
    jamfe_state_free(&L->C);
    jamfe_model_free(&L->m);
    jamfe_mesh_free(&L->me);
}

typedef struct rows {
    int n;
    double Fd[32], ds[32][9];
} rows;

static int keep(void *u, const jamfe_point *pt)
{
    rows *r = (rows *)u;
    if (r->n < 32) {
        r->Fd[r->n] = pt->Fd;
        memcpy(r->ds[r->n++], pt->ds, sizeof pt->ds);
    }
    return 0;
}

static jamfe_result run(lay *L, int mode, double a, int points, rows *out, jamfe_state *w)
{
    memset(out, 0, sizeof *out);
    return jamfe_run_mode(&L->m, &L->C, mode, a, points, NULL, keep, out, w);
}


/* Square fibre arrays: Step C with the fibre's rotation locked, then modes
   with the lock released to a tiny spring whose force must stay negligible. */
static void fibres(void)
{
    static const double Rs[3] = {0, 0.5, 1};
    int k;
    char name[160];
    for (k = 0; k < 3; k++) {
        jamfe_mesh me = {0};
        jamfe_model m;
        jamfe_state C, w;
        jamfe_rve_opts o = {0};
        jamfe_rve_info info;
        jamfe_contact_opts co = {0};
        jamfe_material mat = {2e9, 0.42};
        char msg[256];
        int anchor = -1;
        rows r;
        o.geometry = JAMFE_RVE_SQUARE;
        o.t = T;
        o.R = Rs[k] * T;
        o.mesh = 2;
        jamfe_rve_mesh(&me, &o, &info, msg, sizeof msg);
        jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
        jamfe_periodic(&m, info.A, 0);
        co.mu = MU;
        jamfe_contact_setup(&m, &co);
        jamfe_rve_constrain(&m, &info, P, &anchor);
        jamfe_state_init(&C, &m);
        jamfe_state_init(&w, &m);
        snprintf(name, sizeof name, "square R = %g t: Step C converges", Rs[k]);
        th_eq_int(name, jamfe_pressurise(&m, &C, P, anchor, NULL, NULL), JAMFE_OK);
        snprintf(name, sizeof name, "square R = %g t: F^h_xx closes the gap (1 - F^h_xx) c / delta", Rs[k]);
        th_rel(name, (1 - C.Fh[0]) * info.A[0] / (T / 50), 1.0, 0.05);
        snprintf(name, sizeof name, "square R = %g t: xz to 1e-3 converges", Rs[k]);
        memset(&r, 0, sizeof r);
        th_eq_int(name, jamfe_run_mode(&m, &C, 2, 1e-3, 4, NULL, keep, &r, &w), JAMFE_OK);
        snprintf(name, sizeof name, "square R = %g t: rotation spring force / (p t depth)", Rs[k]);
        th_le(name, fabs(jamfe_spring_force(&m, &w, 0)) / (P * T * info.A[8]), 1e-6);
        printf("  square R = %g t: F^h = %.7f %.7f %.7f; xz at 1e-3: ds_xz / (mu p) = %.4f\n", Rs[k], C.Fh[0], C.Fh[4],
               C.Fh[8], r.ds[3][2] / (MU * P));
        if (k == 0) {
            memset(&r, 0, sizeof r);
            jamfe_run_mode(&m, &C, 6, 1e-3, 4, NULL, keep, &r, &w);
            th_rel("square R = 0: zx plateau = mu p", r.ds[3][6] / (MU * P), 1.0, 1e-3);
        }
        {   /* the staggered cell: two fibres, the second one locked affinely in Step C */
            jamfe_mesh me2 = {0};
            jamfe_model m2;
            jamfe_state C2;
            jamfe_rve_info info2;
            int anchor2 = -1, res;
            o.geometry = JAMFE_RVE_STAGGERED;
            jamfe_rve_mesh(&me2, &o, &info2, msg, sizeof msg);
            jamfe_model_init(&m2, &me2, &mat, JAMFE_ELEMENT_HYBRID);
            jamfe_periodic(&m2, info2.A, 0);
            jamfe_contact_setup(&m2, &co);
            jamfe_rve_constrain(&m2, &info2, P, &anchor2);
            jamfe_state_init(&C2, &m2);
            res = jamfe_pressurise(&m2, &C2, P, anchor2, NULL, NULL);
            snprintf(name, sizeof name, "staggered R = %g t: Step C converges", Rs[k]);
            th_eq_int(name, res, JAMFE_OK);
            printf("  staggered R = %g t: F^h = %.7f %.7f %.7f (rows: hexagonal packing of circles would give "
                   "F^h_yy = %.4f)\n", Rs[k], C2.Fh[0], C2.Fh[4], C2.Fh[8], sqrt(3.0) * T / info2.A[0]);
            /* flat faces close the same gap in both packings; what differs is
               the elastic compliance of half-overlapping contacts, so the two
               F^h_yy agree to within the elastic strain p / E */
            if (k == 0)
                th_check(fabs(C2.Fh[4] - C.Fh[4]) <= P / 2e9,
                         "staggered R = 0: F^h_yy = the square array's to within p / E",
                         "%.9f vs %.9f, difference %.2e (p / E = %.2e)", C2.Fh[4], C.Fh[4], C2.Fh[4] - C.Fh[4], P / 2e9);
            jamfe_state_free(&C2);
            jamfe_model_free(&m2);
            jamfe_mesh_free(&me2);
            o.geometry = JAMFE_RVE_SQUARE;
        }
        jamfe_state_free(&C);
        jamfe_state_free(&w);
        jamfe_model_free(&m);
        jamfe_mesh_free(&me);
    }
}


/* Contact patch test across non-matching interfaces: three layers in a
   periodic stack, the middle one meshed 3 x 3 against 4 x 4 above and below
   (the outer two are one layer through the periodic boundary), pressed by p.
   Equilibrium fixes the total contact force; the two-pass node-to-surface
   pressure is not uniform on a non-matching interface, and the test reports
   by how much. */
static void patch_nonmatching(void)
{
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state C;
    jamfe_material mat = {2e9, 0.42};
    jamfe_contact_opts co = {0};
    double d = T / 50, h = T / 3, A[9] = {0}, c[8][3], sum = 0, lo = 1e300, hi = 0;
    int b, q, k, nx[3] = {4, 3, 4};
    for (b = 0; b < 3; b++) {
        for (q = 0; q < 8; q++) {
            c[q][0] = q == 1 || q == 2 || q == 5 || q == 6 ? 2 * T : 0;
            c[q][1] = b * (h + d) + (q == 2 || q == 3 || q == 6 || q == 7 ? h : 0);
            c[q][2] = q >= 4 ? 2 * T : 0;
        }
        jamfe_mesh_add_block(&me, nx[b], 1, nx[b], (const double(*)[3])c, b, NULL);
    }
    A[0] = A[8] = 2 * T;
    A[4] = 3 * h + 2 * d;
    jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID);
    th_eq_int("non-matching patch: periodic stack pairs", jamfe_periodic(&m, A, 0), JAMFE_OK);
    co.mu = MU;
    jamfe_contact_setup(&m, &co);
    m.closure[1] = -(2 * d + P / m.eps_n) / A[4];
    /* the middle layer floats until its gaps close: lock its translations
       to the anchor through the map (the second fibre's treatment) */
    for (k = 0; k < m.mesh.n_nodes; k++)
        if (m.rep[k] == k && m.mesh.X[3 * k + 1] > h + 0.5 * d && m.mesh.X[3 * k + 1] < 2 * h + 1.5 * d) break;
    for (q = 0; q < 3; q++) jamfe_lock(&m, k, q, m.rep[0], 1e-8 * 2e9 * T);
    jamfe_state_init(&C, &m);
    th_eq_int("non-matching patch: Step C converges", jamfe_pressurise(&m, &C, P, m.rep[0], NULL, NULL), JAMFE_OK);
    for (k = 0; k < m.n_slaves; k++) {
        sum += m.slave_area[k] * C.c_tN[k];
        if (C.c_stat[k]) {
            lo = fmin(lo, C.c_tN[k]);
            hi = fmax(hi, C.c_tN[k]);
        }
    }
    /* two interfaces, each seen from both sides */
    th_rel("non-matching patch: total contact force = p x 2 interfaces", sum, P * 2 * (2 * T) * (2 * T), 1e-6);
    printf("  non-matching patch: nodal contact pressure (both passes) from %.5g to %.5g Pa, non-uniformity "
           "(max - min) / mean = %.3f\n", lo, hi, (hi - lo) / (0.5 * (hi + lo)));
    jamfe_state_free(&C);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
}

void test_contact(void)
{
    lay L;
    jamfe_state w;
    rows r, r2;
    double G = 2e9 / (2 * 1.42);
    int stick, slip, k;
    layers(&L, 2, MU, JAMFE_CELL_SUPER);
    th_eq_int("layers Step C (gap closure, then -p I): converges", L.r, JAMFE_OK);
    {   /* the cell height after Step C: the layer thickness t, compressed by
           the hydrostatic strain p / (3 kappa), plus the penalty overclosure */
        double kappa = 2e9 / (3 * (1 - 2 * 0.42)), h = L.C.Fh[4] * L.info.A[4];
        double expect = T * (1 - P / (3 * kappa)) - P / (2 * L.m.eps_n);
        th_check(fabs(h - expect) / T < 5 * P / 2e9, "Step C: F^h_yy closes the gap delta to within the elastic strain",
                 "height %.12g m, t (1 - p/3kappa) - overclosure = %.12g m, difference %.2e t", h, expect, (h - expect) / T);
        th_rel("Step C: s^C = -p (dead nominal stress)", L.C.sC[4], -P, 1e-12);
    }
    {   /* uniform contact pressure across the matching interface */
        double sum = 0, lo = 1e300, hi = 0;
        for (k = 0; k < L.m.n_slaves; k++) {
            sum += L.m.slave_area[k] * L.C.c_tN[k];
            if (L.C.c_tN[k] < lo) lo = L.C.c_tN[k];
            if (L.C.c_tN[k] > hi) hi = L.C.c_tN[k];
        }
        th_rel("Step C: contact force of both passes = p x interface area", sum, P * 2 * T * 2 * T, 1e-9);
        th_le("Step C: contact pressure uniform (max - min) / mean", (hi - lo) / (0.5 * (hi + lo)), 1e-9);
    }
    jamfe_state_init(&w, &L.m);
    /* xy: elastic-slip stick, then sliding at mu times the contact pressure */
    th_eq_int("layers xy to 1e-3: converges", run(&L, 1, 1e-3, 10, &r, &w), JAMFE_OK);
    jamfe_contact_count(&L.m, &w, &stick, &slip);
    th_eq_int("layers xy at 1e-3: every slave slides", slip, L.m.n_slaves);
    th_rel("layers xy plateau: s_xy = mu x current contact pressure (p - ds_yy)", r.ds[9][1], MU * (P - r.ds[9][4]), 1e-9);
    th_rel("layers xy plateau / (mu p)", r.ds[9][1] / (MU * P), 1.0, 1e-4);
    {   /* springs in series: 1/G_app = 1/G + s / (mu p t) (docs/conventions.md 4.3) */
        double s = L.m.s_slip, Gapp = 1 / (1 / G + s / (MU * P * T));
        th_rel("layers xy stick slope = G_app of the elastic-slip law", r.ds[0][1] / r.Fd[0], Gapp, 1e-3);
        printf("  layers xy: initial slope %.6g Pa, G_app %.6g Pa, G %.6g Pa (elastic slip s = %.3g m)\n",
               r.ds[0][1] / r.Fd[0], Gapp, G, s);
    }
    {   /* consistent tangent with contact, away from kinks: the slaves have slid
           off the master nodes (matching meshes put them on facet corners,
           where a C0 surface has no derivative). Sliding state: the upper
           layer moved on by s/10 without a commit, so every slave is inside
           the slip branch; sticking state: unloaded from there by 1e-4. */
        double err;
        int n;
        jamfe_state sl;
        jamfe_state_init(&sl, &L.m);
        jamfe_state_copy(&sl, &w);
        for (n = 0; n < L.m.mesh.n_nodes; n++)
            if (L.m.rep[n] == n && L.m.mesh.X[3 * n + 1] > 0.5 * T + 0.01 * T) {
                sl.u[3 * n] += 0.1 * L.m.s_slip;
                sl.u[3 * n + 2] += 2e-9; /* off the facet edges along z too, beyond the search tolerance */
            }
        jamfe_check_tangent(&L.m, &sl, 1e-9, &err);
        th_le("contact tangent (slip, super-cell images) = FD of the residual", err, 1e-6);
        jamfe_mode_begin(&L.m, &w, 1, 0.9e-3);
        jamfe_solve(&L.m, &w, NULL, NULL);
        jamfe_contact_count(&L.m, &w, &stick, &slip);
        jamfe_state_copy(&sl, &w);
        for (n = 0; n < L.m.mesh.n_nodes; n++)
            if (L.m.rep[n] == n && L.m.mesh.X[3 * n + 1] > 0.5 * T + 0.01 * T) sl.u[3 * n + 2] += 2e-9;
        jamfe_check_tangent(&L.m, &sl, 1e-9, &err);
        th_check(stick == L.m.n_slaves && err < 1e-6, "contact tangent (stick, after unloading) = FD of the residual",
                 "%d sticking, error %.2e", stick, err);
        jamfe_state_free(&sl);
    }
    /* odd response (paper Eq. 9) */
    th_eq_int("layers xy to -1e-3: converges", run(&L, 1, -1e-3, 10, &r2, &w), JAMFE_OK);
    {
        double e = 0;
        for (k = 0; k < 10; k++) e = fmax(e, fabs(r2.ds[k][1] + r.ds[k][1]) / fabs(r.ds[k][1]));
        th_le("layers xy odd: s(-g) = -s(g) (max rel. difference over 10 points)", e, 1e-9);
    }
    /* yy > 1: the layers separate, stress bounded by +p */
    th_eq_int("layers yy to +1e-3: converges", run(&L, 4, 1e-3, 4, &r, &w), JAMFE_OK);
    jamfe_contact_count(&L.m, &w, &stick, &slip);
    th_check(stick + slip == 0, "layers yy > 1: contact opens", "%d in contact", stick + slip);
    th_rel("layers yy > 1: ds_yy = +p once open", r.ds[3][4], P, 1e-9);
    th_le("layers yy > 1: slope 0 once open (|ds_4 - ds_3| / p)", fabs(r.ds[3][4] - r.ds[2][4]) / P, 1e-12);
    {   /* branching with contact history: memory copy vs restart file */
        lay L2;
        rows a, b;
        jamfe_state w2;
        layers(&L2, 2, MU, JAMFE_CELL_SUPER);
        char pbuf[512];
        jamfe_state_write(&L.m, &L.C, th_path(pbuf, sizeof pbuf, "test_contact.state"));
        jamfe_state_read(&L2.m, &L2.C, pbuf);
        jamfe_state_init(&w2, &L2.m);
        run(&L, 1, 1e-3, 5, &a, &w);
        run(&L2, 1, 1e-3, 5, &b, &w2);
        th_check(memcmp(&a, &b, sizeof a) == 0, "layers xy from a restart file = from memory, bit for bit", "%.17g",
                 a.ds[4][1]);
        remove(pbuf);
        jamfe_state_free(&w2);
        drop(&L2);
    }
    jamfe_state_free(&w);
    drop(&L);
    {   /* super-cell vs master cell: the slaves on the cell boundary slide past
           it onto the neighbouring image's surface, which master mode cannot see */
        lay S, M;
        jamfe_state ws, wm;
        rows rs, rm;
        int ss, sl, ms, ml;
        layers(&S, 2, MU, JAMFE_CELL_SUPER);
        layers(&M, 2, MU, JAMFE_CELL_MASTER);
        jamfe_state_init(&ws, &S.m);
        jamfe_state_init(&wm, &M.m);
        run(&S, 1, 2e-3, 4, &rs, &ws);
        run(&M, 1, 2e-3, 4, &rm, &wm);
        jamfe_contact_count(&S.m, &ws, &ss, &sl);
        jamfe_contact_count(&M.m, &wm, &ms, &ml);
        th_check(ss + sl == S.m.n_slaves && ms + ml < M.m.n_slaves,
                 "xy 2e-3: super-cell keeps every contact, master cell loses the boundary ones",
                 "super %d of %d in contact, master %d of %d", ss + sl, S.m.n_slaves, ms + ml, M.m.n_slaves);
        printf("  layers xy at 2e-3: s_xy / (mu p) = %.6f (super), %.6f (master)\n", rs.ds[3][1] / (MU * P),
               rm.ds[3][1] / (MU * P));
        jamfe_state_free(&ws);
        jamfe_state_free(&wm);
        drop(&S);
        drop(&M);
    }
    {   /* frictionless layers carry no xy shear beyond the pre-stress effect */
        lay F;
        jamfe_state wf;
        layers(&F, 2, 0.0, JAMFE_CELL_SUPER);
        jamfe_state_init(&wf, &F.m);
        run(&F, 1, 1e-3, 2, &r, &wf);
        th_le("mu = 0: xy shear stress / (G Fd)", fabs(r.ds[1][1]) / (G * 1e-3), 1e-4);
        jamfe_state_free(&wf);
        drop(&F);
    }
    {   /* energy: on every increment the external work covers the change of
           stored energy (elastic + penalty + elastic slip); the rest is the
           frictional dissipation, which must not be negative */
        lay E;
        jamfe_state s;
        double Wp = 0, sp[9], Fp[9], dmin = 1e300, dsum = 0, wext = 0;
        int i, q;
        layers(&E, 2, MU, JAMFE_CELL_SUPER);
        jamfe_state_init(&s, &E.m);
        jamfe_state_copy(&s, &E.C);
        jamfe_mode_begin(&E.m, &s, 1, 1e-3);
        jamfe_internal_force(&E.m, &s, NULL, NULL, &Wp);
        jamfe_homogenised_stress(&E.m, &s, sp);
        for (q = 0; q < 9; q++) Fp[q] = s.H[q];
        for (i = 1; i <= 40; i++) {
            double W, sc[9], dW = 0;
            jamfe_solve_to(&E.m, &s, i / 40.0, NULL, NULL);
            jamfe_internal_force(&E.m, &s, NULL, NULL, &W);
            jamfe_homogenised_stress(&E.m, &s, sc);
            for (q = 0; q < 9; q++) dW += E.m.V0 * 0.5 * (sp[q] + sc[q]) * (s.H[q] - Fp[q]); /* trapezoid */
            wext += fabs(dW);
            dmin = fmin(dmin, (dW - (W - Wp)) / fabs(dW));
            dsum += dW - (W - Wp);
            Wp = W;
            memcpy(sp, sc, sizeof sp);
            memcpy(Fp, s.H, sizeof Fp);
        }
        {   /* the elastic-slip spring (mu t_N / s) |g_T|^2 / 2 is a potential only at
               fixed t_N: while sticking, the relative change of the contact
               pressure bounds what its "stored energy" can overstate */
            double dp = 0, sc[9];
            jamfe_homogenised_stress(&E.m, &s, sc);
            dp = 2 * fabs(sc[4] - E.C.sC[4]) / P;
            th_check(dmin > -dp && dsum > 0, "layers xy: frictional dissipation >= 0 on every increment (40 increments)",
                     "smallest D / |dW_ext| = %.2e (bound 2 |dt_N| / t_N = %.2e), dissipated %.3e J of %.3e J", dmin, dp,
                     dsum, wext);
        }
        jamfe_state_free(&s);
        drop(&E);
    }
    {   /* exact stick (augmented Lagrangian): the pre-yield slope is G itself
           for xy and rho G for yx (docs/conventions.md 4.3); the plateau is unchanged */
        lay X;
        jamfe_state wx;
        double rho = 1.0 / 1.02;
        g_friction = JAMFE_FRICTION_EXACT;
        layers(&X, 2, MU, JAMFE_CELL_SUPER);
        g_friction = JAMFE_FRICTION_PENALTY;
        jamfe_state_init(&wx, &X.m);
        th_eq_int("exact stick: layers Step C", X.r, JAMFE_OK);
        th_eq_int("exact stick: layers xy to 1e-4", run(&X, 1, 1e-4, 5, &r, &wx), JAMFE_OK);
        th_rel("exact stick: layers xy slope = G", r.ds[0][1] / r.Fd[0], G, 1e-4);
        th_rel("exact stick: layers xy plateau = mu x contact pressure", r.ds[4][1], MU * (P - r.ds[4][4]), 1e-9);
        th_eq_int("exact stick: layers yx to 2e-5", run(&X, 3, 2e-5, 1, &r, &wx), JAMFE_OK);
        th_rel("exact stick: layers yx slope = rho G", r.ds[0][3] / r.Fd[0], rho * G, 1e-4);
        jamfe_state_free(&wx);
        drop(&X);
    }
    {   /* exact normal contact: the compressive moduli without the contacts'
           compliance (the penalty gives M / (1 + M h / (20 E t)), 6 % low at
           mesh 2); tolerance 1e-3 = the Uzawa test's 1e-2 of that 6 % plus
           the secant's curvature over 2.5e-4 */
        lay X;
        jamfe_state wx;
        double Mo = 2e9 * (1 - 0.42) / ((1 + 0.42) * (1 - 2 * 0.42)), rho = 1.0 / 1.02;
        g_normal = JAMFE_NORMAL_EXACT;
        layers(&X, 2, MU, JAMFE_CELL_SUPER);
        g_normal = JAMFE_NORMAL_PENALTY;
        jamfe_state_init(&wx, &X.m);
        th_eq_int("exact normal: layers Step C", X.r, JAMFE_OK);
        th_rel("exact normal: Step C ends at s^C = -p", X.C.sC[4], -P, 1e-9);
        th_eq_int("exact normal: layers yy to -2.5e-4", run(&X, 4, -2.5e-4, 1, &r, &wx), JAMFE_OK);
        th_rel("exact normal: layers yy slope = M", r.ds[0][4] / r.Fd[0], Mo, 1e-3);
        th_eq_int("exact normal: layers xx to -2.5e-4", run(&X, 0, -2.5e-4, 1, &r, &wx), JAMFE_OK);
        th_rel("exact normal: layers xx slope = rho M", r.ds[0][0] / r.Fd[0], rho * Mo, 1e-3);
        th_eq_int("exact normal: layers xy to 1e-3", run(&X, 1, 1e-3, 4, &r, &wx), JAMFE_OK);
        th_rel("exact normal: layers xy plateau = mu x contact pressure", r.ds[3][1], MU * (P - r.ds[3][4]), 1e-9);
        jamfe_state_free(&wx);
        drop(&X);
    }
    patch_nonmatching();
    if (!th_quick) fibres(); /* the fibre arrays take most of the time under valgrind */
}
