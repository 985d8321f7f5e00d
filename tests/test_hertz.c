/* [S13] Hertz line contact (plane strain): a cylinder of radius Rc pressed on
   a flat of the same material by a line load P per unit length has a contact
   half-width and peak pressure
       a = sqrt(4 P Rc / (pi E_star)),   p0 = 2 P / (pi a),
       1/E_star = (1 - nu^2)/E + (1 - nu^2)/E  (identical bodies),
   and the pressure p(x) = p0 sqrt(1 - (x/a)^2) for |x| < a.

   Construction, fitted to jamfe's periodic machinery: a cell of width W
   (periodic in x), height Ly = t0 + t1 (periodic in y) and one element of
   depth d (periodic in z: the fields do not vary along z, plane strain up
   to a uniform F_zz, which does not change the contact pressure).
     body 0: a flat slab 0 < y < t0;
     body 1: its lower face is the cylinder y = t0 + Rc - sqrt(Rc^2 - x^2),
             touching the slab along the line x = 0, its top face y = Ly.
   The y-periodicity joins the top of body 1 to the bottom of body 0, so the
   cell is an infinite stack of bump-on-slab contacts, spaced W apart in x.
   jamfe_pressurise(p) applies the nominal stress -p I to the cell, so every
   contact carries P = p W per unit depth; -p along x and z only adds
   stresses of order p = p0 / 10.6 away from the contact. Each mesh is
   refined towards the contact: h = a / n_a up to |x| = 1.25 a and to a
   depth a / 2, then growing by 1.3 per element along x and 1.5 along y.
   W = 16.7 a and t0 = t1 = 8.3 a keep the finite-body and neighbour
   corrections to a few tenths of a percent (doubling W and t moves a by
   0.13 % and p0 by 0.3 % at h = a/8); a / Rc = 0.012 keeps the strains
   (p0 / E = 0.36 %) in the linear range Hertz assumes.

   Measured: the pressure at each x column is the normal force of the slaves
   there (both bodies and both z planes: two-pass contact shares the load
   between the passes) over the flat's tributary area. a and p0 come from a
   least-squares fit of p0 sqrt(1 - (x/a)^2) to those nodal pressures; the
   nodal pressure at x = 0 is reported as well.

   Why the nodes are renumbered: the solver orders its unknowns by RCM of
   the element graph, which does not see contact. Here the two contact
   surfaces are joined by elements only through the periodic boundary, the
   far end of the element graph, so RCM puts them at opposite ends of the
   band and the first contact coupling widens the band to the whole system
   (30x slower already at h = a/4). The solver keeps the natural node
   order when its band is narrower than RCM's, so the nodes are numbered by
   columns (x), each column through both bodies (y), both rings folded
   (0, n-1, 1, n-2, ...) so that the periodic wrap-around and the contact
   stay within a few columns. */
#include <string.h>
#include <time.h>
#include "harness.h"

static const jamfe_material HZ_MAT = {2e9, 0.42};
#define HZ_RC 1e-3              /* cylinder radius Rc */
#define HZ_A (0.012 * HZ_RC)    /* the Hertz half-width the load is chosen for */
#define HZ_W (0.2 * HZ_RC)      /* cell width: contact spacing */
#define HZ_T (0.1 * HZ_RC)      /* thickness t0 = t1 of each body at x = 0 */
#define HZ_PENALTY 30.0         /* eps_N = 30 E / h (default 10): see test_hertz */

/* Node positions 0 = pos[0] < ... < pos[n] = L (returns n): spacing h up to
   u, then growing by the factor `grow`, scaled to end exactly at L. */
static int hz_grade(double h, double u, double L, double grow, double *pos, int cap)
{
    int nu = (int)ceil(u / h - 1e-9), n = 0, ng = 0, k;
    double s = 0, dx = h;
    while (s < L - nu * h) {
        dx *= grow;
        s += dx;
        ng++;
    }
    if (nu + ng + 1 > cap) return -1;
    for (k = 0; k <= nu; k++) pos[n++] = k * h;
    for (k = 0, dx = h; k < ng; k++) {
        dx *= grow;
        pos[n] = pos[n - 1] + dx * (L - nu * h) / s;
        n++;
    }
    pos[n - 1] = L;
    return n - 1;
}

/* Position of item i of a ring of n items in the order 0, n-1, 1, n-2, ...:
   neighbours on the ring (n-1 and 0 included) end up at most 2 apart. */
static int hz_fold(int i, int n) { return i < (n + 1) / 2 ? 2 * i : 2 * (n - 1 - i) + 1; }

typedef struct hz_key {
    long key;
    int node;
} hz_key;

static int hz_keycmp(const void *pa, const void *pb)
{
    const hz_key *a = (const hz_key *)pa, *b = (const hz_key *)pb;
    return (a->key > b->key) - (a->key < b->key);
}

static double hz_cylinder(double x) { return HZ_T + HZ_RC - sqrt(HZ_RC * HZ_RC - x * x); }

typedef struct hz_result {
    int ok, n_a, n_hex, iterations;
    double h, P, a, p0, a_fit, p0_fit, p_peak, force_ratio, seconds;
} hz_result;

/* p0 that best fits p0 sqrt(1 - (x/a)^2) to the nodal pressures p[] for a
   given a, and the squared residual it leaves. */
static double hz_residual(const double *x, const double *p, int n, double a, double *p0)
{
    double pf = 0, ff = 0, S = 0;
    int i;
    for (i = 0; i < n; i++) {
        double f = fabs(x[i]) < a ? sqrt(1 - x[i] * x[i] / (a * a)) : 0;
        pf += p[i] * f;
        ff += f * f;
    }
    *p0 = ff > 0 ? pf / ff : 0;
    for (i = 0; i < n; i++) {
        double f = fabs(x[i]) < a ? sqrt(1 - x[i] * x[i] / (a * a)) : 0, e = p[i] - *p0 * f;
        S += e * e;
    }
    return S;
}

/* One mesh with n_a elements across the half-width a. */
static hz_result hz_run(int n_a)
{
    hz_result R;
    const double E_star = HZ_MAT.E / (2 * (1 - HZ_MAT.nu * HZ_MAT.nu)), Ly = 2 * HZ_T;
    const double P = TH_PI * HZ_A * HZ_A * E_star / (4 * HZ_RC), p = P / HZ_W;
    double h = HZ_A / n_a, d = h, xh[256], yh[256], *xs, *bot, *top, *lef, *rig, *Fcol, *Acol;
    double A[9] = {0}, F_contact = 0;
    int nxh, ny, nx, i, j, k, nn, n0, *col, *surf, apex0 = -1, apex1 = -1, anchor = -1, *newid;
    jamfe_mesh me = {0};
    jamfe_model m;
    jamfe_state C;
    jamfe_contact_opts co = {0};
    jamfe_solver_opts so = {0};
    jamfe_solver_stats st;
    hz_key *keys;
    jamfe_result r;
    clock_t t0 = clock();
    memset(&R, 0, sizeof R);
    memset(&st, 0, sizeof st);
    memset(&C, 0, sizeof C); /* so that the frees below are safe on any failure */
    R.n_a = n_a;
    R.h = h;
    R.P = P;
    nxh = hz_grade(h, 1.25 * HZ_A, 0.5 * HZ_W, 1.3, xh, 256);
    ny = hz_grade(h, 0.5 * HZ_A, HZ_T, 1.5, yh, 256);
    if (nxh < 0 || ny < 0) return R;
    nx = 2 * nxh;
    xs = (double *)malloc(sizeof(double) * (nx + 1));
    bot = (double *)malloc(sizeof(double) * 2 * (nx + 1));
    top = (double *)malloc(sizeof(double) * 2 * (nx + 1));
    lef = (double *)malloc(sizeof(double) * 2 * (ny + 1));
    rig = (double *)malloc(sizeof(double) * 2 * (ny + 1));
    for (i = 0; i <= nxh; i++) {
        xs[nxh + i] = xh[i];
        xs[nxh - i] = -xh[i];
    }
    /* body 0: the slab, fine towards its top face y = t0 */
    for (i = 0; i <= nx; i++) {
        bot[2 * i] = top[2 * i] = xs[i];
        bot[2 * i + 1] = 0;
        top[2 * i + 1] = HZ_T;
    }
    for (j = 0; j <= ny; j++) {
        lef[2 * j] = -0.5 * HZ_W;
        rig[2 * j] = 0.5 * HZ_W;
        lef[2 * j + 1] = rig[2 * j + 1] = HZ_T - yh[ny - j];
    }
    jamfe_mesh_add_patch(&me, nx, ny, bot, top, lef, rig, 0, d, 1, 0);
    n0 = me.n_nodes;
    /* body 1: the cylinder face below, fine towards it */
    for (i = 0; i <= nx; i++) {
        bot[2 * i + 1] = hz_cylinder(xs[i]);
        top[2 * i + 1] = Ly;
    }
    for (j = 0; j <= ny; j++) {
        double y_edge = hz_cylinder(0.5 * HZ_W);
        lef[2 * j + 1] = rig[2 * j + 1] = y_edge + yh[j] / HZ_T * (Ly - y_edge);
    }
    jamfe_mesh_add_patch(&me, nx, ny, bot, top, lef, rig, 0, d, 1, 1);
    R.n_hex = me.n_hex;

    /* renumber (see the top of the file): key = (z plane, x column folded,
       y position on the ring body 0 bottom..top, body 1 bottom..top folded);
       the periodic copies (x = W/2 column, body 1 top row) go last */
    nn = me.n_nodes;
    keys = (hz_key *)malloc(sizeof(hz_key) * nn);
    col = (int *)malloc(sizeof(int) * nn);
    surf = (int *)malloc(sizeof(int) * nn);
    newid = (int *)malloc(sizeof(int) * nn);
    for (k = 0; k < nn; k++) {
        int b = k >= n0, l = b ? k - n0 : k, ii = l % (nx + 1), jj = (l / (nx + 1)) % (ny + 1);
        int kk = l / ((nx + 1) * (ny + 1)), L = 2 * ny + 1, s = b ? ny + 1 + jj : jj;
        int xslot = ii == nx ? nx : hz_fold(ii, nx), yslot = s >= L ? L : hz_fold(s, L);
        keys[k].key = ((long)kk * (nx + 1) + xslot) * (L + 1) + yslot;
        keys[k].node = k;
    }
    qsort(keys, (size_t)nn, sizeof *keys, hz_keycmp);
    {
        double *X = (double *)malloc(sizeof(double) * 3 * nn);
        for (k = 0; k < nn; k++) {
            int o = keys[k].node, b = o >= n0, l = b ? o - n0 : o, ii = l % (nx + 1), jj = (l / (nx + 1)) % (ny + 1);
            int kk = l / ((nx + 1) * (ny + 1));
            newid[o] = k;
            memcpy(X + 3 * k, me.X + 3 * o, 3 * sizeof(double));
            col[k] = ii;
            surf[k] = (!b && jj == ny) ? 1 : (b && jj == 0) ? 2 : 0; /* contact face of body 0 / 1 */
            if (kk == 0 && ii == nxh && !b && jj == ny) apex0 = k;
            if (kk == 0 && ii == nxh && b && jj == 0) apex1 = k;
            if (kk == 0 && ii == nxh && !b && jj == 0) anchor = k; /* bottom centre of the slab */
        }
        memcpy(me.X, X, sizeof(double) * 3 * nn);
        for (k = 0; k < 8 * me.n_hex; k++) me.hex[k] = newid[me.hex[k]];
        free(X);
    }

    A[0] = HZ_W;
    A[4] = Ly;
    A[8] = d;
    co.penalty = HZ_PENALTY;
    r = jamfe_model_init(&m, &me, &HZ_MAT, JAMFE_ELEMENT_HYBRID);
    if (r == JAMFE_OK) r = jamfe_periodic(&m, A, 0);
    if (r == JAMFE_OK) r = jamfe_contact_setup(&m, &co);
    /* Frictionless, body 1 could slide along x on the slab (F_xy is free in
       Step C), and with the nodes of both faces aligned the symmetric
       position is even unstable on the discretised surfaces (held by a tiny
       spring, body 1 slid half an element, to where the nodes nest). Tie
       the apex of the cylinder to the apex of the slab along x: by symmetry
       they move together, so the tie carries no force. */
    if (r == JAMFE_OK) r = jamfe_tie(&m, apex1, 0, apex0);
    /* close under displacement control first (the line contact has no
       stiffness at zero load): about 70 % of the Hertz approach */
    m.closure[1] = -(HZ_A * HZ_A / HZ_RC) / Ly;
    if (r == JAMFE_OK) r = jamfe_state_init(&C, &m);
    /* The matching meshes put every slave on a master node, a facet edge,
       where the closest facet can flip between iterations: the residual
       stalls near 1e-7 f_ref (the solver's documented contact floor, [S9]),
       so accept 1e-6 rather than spend 8 iterations per increment proving
       the floor. Four increments per step: the first contact, from zero
       load, otherwise cuts back. */
    so.rtol = 1e-6;
    so.n_inc = 4;
    if (r == JAMFE_OK) r = jamfe_pressurise(&m, &C, p, anchor, &so, &st);
    R.ok = r == JAMFE_OK;
    R.iterations = st.iterations;
    if (!R.ok) printf("  Hertz n_a = %d: %s\n", n_a, m.msg);

    Fcol = (double *)calloc((size_t)nx + 1, sizeof(double));
    Acol = (double *)calloc((size_t)nx + 1, sizeof(double));
    for (k = 0; k < m.n_slaves && R.ok; k++) {
        int n = m.slave[k];
        double f = m.slave_area[k] * C.c_tN[k];
        F_contact += f;
        if (!surf[n]) continue;
        Fcol[col[n]] += f;
        if (surf[n] == 1) Acol[col[n]] += m.slave_area[k];
    }
    if (R.ok) {
        double lo, hi, x_c = 0, g = 0.5 * (sqrt(5.0) - 1);
        int it;
        for (i = 0; i <= nx; i++) {
            Fcol[i] = Acol[i] > 0 ? Fcol[i] / Acol[i] : 0; /* now the pressure p(x_i) */
            if (Fcol[i] > 0 && fabs(xs[i]) > x_c) x_c = fabs(xs[i]);
        }
        /* golden-section search for the a of the best fit */
        lo = 0.5 * x_c;
        hi = 2 * x_c;
        for (it = 0; it < 80; it++) {
            double a1 = hi - g * (hi - lo), a2 = lo + g * (hi - lo), q;
            if (hz_residual(xs, Fcol, nx + 1, a1, &q) < hz_residual(xs, Fcol, nx + 1, a2, &q)) hi = a2;
            else lo = a1;
        }
        R.a_fit = 0.5 * (lo + hi);
        hz_residual(xs, Fcol, nx + 1, R.a_fit, &R.p0_fit);
        R.p_peak = Fcol[nxh];
        R.force_ratio = F_contact / (p * HZ_W * d);
        R.a = sqrt(4 * P * HZ_RC / (TH_PI * E_star));
        R.p0 = 2 * P / (TH_PI * R.a);
    }
    R.seconds = (double)(clock() - t0) / CLOCKS_PER_SEC;
    free(Fcol);
    free(Acol);
    free(keys);
    free(col);
    free(surf);
    free(newid);
    free(xs);
    free(bot);
    free(top);
    free(lef);
    free(rig);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
    jamfe_mesh_free(&me);
    return R;
}

void test_hertz(void)
{
    /* 4, 8, 16 elements across the half-width a (h halves each time, and the
       contact edge x = a stays on a node, so the errors are comparable) */
    static const int n_a[3] = {4, 8, 16};
    hz_result R[3];
    /* --quick (the valgrind subset): a/h = 4 only, which passes the finest
       mesh's tolerances too (a 1.7 %, p0 1.5 %); a/h = 8 takes 20 min under
       valgrind since Step C runs in full Newton */
    int n = th_quick ? 1 : 3, k;
    char name[160];
    /* Tolerance on the finest mesh, 2 % for a and for p0, from the error
       budget: discretisation (the fit's error falls roughly as 0.1 h / a:
       <= 0.6 % at h = a/16), the finite cell and its neighbours (a few
       tenths of a percent, see the top), the strains (p0 / E = 0.36 %) and
       the penalty (penalty 10 -> 30 -> 100 moves a by 0.09 % then 0.03 %,
       p0 by 0.16 % then 0.06 % at h = a/8: at 30 its effect is < 0.1 %). */
    const double tol = 0.02;
    printf("  Hertz line contact (plane strain), Rc = %g, E = %g, nu = %g, a/Rc = %.3f, W/a = %.1f, t/a = %.1f, "
           "penalty %g E/h\n", HZ_RC, HZ_MAT.E, HZ_MAT.nu, HZ_A / HZ_RC, HZ_W / HZ_A, HZ_T / HZ_A, HZ_PENALTY);
    printf("  %4s %6s %6s %12s %12s %8s %12s %8s %12s %8s %10s %5s %7s\n", "a/h", "hex", "h/a", "a Hertz", "a fit", "err",
           "p0 Hertz", "p0 fit", "p(0) node", "p(0)", "F/(pWd)-1", "iter", "cpu s");
    for (k = 0; k < n; k++) {
        hz_result *r = &R[k];
        R[k] = hz_run(n_a[k]);
        snprintf(name, sizeof name, "Hertz a/h = %d: pressurise converges", n_a[k]);
        th_check(r->ok, name, "%d Newton iterations, %.2f s", r->iterations, r->seconds);
        if (!r->ok) return;
        printf("  %4d %6d %6.4f %12.6g %12.6g %+7.3f%% %12.6g %+7.3f%% %12.6g %+7.3f%% %+10.2e %5d %7.2f\n", n_a[k], r->n_hex,
               r->h / r->a, r->a, r->a_fit, 100 * (r->a_fit / r->a - 1), r->p0, 100 * (r->p0_fit / r->p0 - 1), r->p_peak,
               100 * (r->p_peak / r->p0 - 1), r->force_ratio - 1, r->iterations, r->seconds);
        /* the contact forces of both passes carry the whole line load; their
           sum of magnitudes exceeds its y part by at most (a/Rc)^2/2 = 7e-5 */
        snprintf(name, sizeof name, "Hertz a/h = %d: contact force (both passes) = P x depth", n_a[k]);
        th_rel(name, R[k].force_ratio, 1.0, 1e-4);
    }
    for (k = 1; k < n; k++) {
        snprintf(name, sizeof name, "Hertz: |a error| decreases from a/h = %d to %d", n_a[k - 1], n_a[k]);
        th_check(fabs(R[k].a_fit / R[k].a - 1) < fabs(R[k - 1].a_fit / R[k - 1].a - 1), name, "%.3f%% -> %.3f%%",
                 100 * (R[k - 1].a_fit / R[k - 1].a - 1), 100 * (R[k].a_fit / R[k].a - 1));
        snprintf(name, sizeof name, "Hertz: |p0 error| decreases from a/h = %d to %d", n_a[k - 1], n_a[k]);
        th_check(fabs(R[k].p0_fit / R[k].p0 - 1) < fabs(R[k - 1].p0_fit / R[k - 1].p0 - 1), name, "%.3f%% -> %.3f%%",
                 100 * (R[k - 1].p0_fit / R[k - 1].p0 - 1), 100 * (R[k].p0_fit / R[k].p0 - 1));
    }
    k = n - 1;
    snprintf(name, sizeof name, "Hertz a/h = %d: half-width a (fit) = sqrt(4 P Rc / (pi E*))", n_a[k]);
    th_rel(name, R[k].a_fit, R[k].a, tol);
    snprintf(name, sizeof name, "Hertz a/h = %d: peak pressure p0 (fit) = 2 P / (pi a)", n_a[k]);
    th_rel(name, R[k].p0_fit, R[k].p0, tol);
    snprintf(name, sizeof name, "Hertz a/h = %d: nodal pressure at x = 0 = p0", n_a[k]);
    th_rel(name, R[k].p_peak, R[k].p0, tol);
}
