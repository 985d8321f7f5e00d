/* [S13] contact where a flattened contact zone meets curved nodes: the
   limiter of Nagata's curvature vector (its chain rule in the contact force,
   the projection it makes possible), and the interpenetration measure that
   the solver uses to refuse interpenetrated states (docs/theory.md 6.7,
   6.8). This file needs the library's internal functions, so it compiles
   its own static copy of the implementation (JAMFE_STATIC): the rest of the
   suite links tests/impl.c. */
#define JAMFE_STATIC
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"
#include "harness.h"

#define T 1e-3
#define P0 101e3

static int nop(void *u, const jamfe_point *pt)
{
    (void)u;
    (void)pt;
    return 0;
}

void test_kinks(void)
{
    static const double origin[3] = {0, 0, 0}; /* absolute positions (jamfe__patch_x) */
    jamfe_rve_opts o = {0};
    jamfe_contact_opts co = {0};
    jamfe_material mat = {2e9, 0.42};
    jamfe_solver_opts so = {0};
    jamfe_rve_info info;
    jamfe_model m;
    jamfe_state C, W;
    jamfe__cwork *c;
    int anchor = -1, f, n_lim = 0, f_lim = -1, r, nd, bd;
    double d;
    o.geometry = JAMFE_RVE_SQUARE;
    o.t = T;
    o.R = T; /* circles */
    o.mesh = 4;
    co.mu = 0.6;
    if (!th_check(jamfe_rve_model(&m, &o, &mat, &co, P0, &info, &anchor) == JAMFE_OK, "kinks: square R = t model",
                  "%s", m.msg))
        return;
    jamfe_state_init(&C, &m);
    jamfe_state_init(&W, &m);
    th_eq_int("kinks: square R = t: Step C", jamfe_pressurise(&m, &C, P0, anchor, NULL, NULL), JAMFE_OK);
    /* Step C: every slave held by contact, so the overlap is the penalty's
       overclosure t_N / eps_N (at most, the largest pressure's) */
    {
        double tmax = 0;
        int k;
        for (k = 0; k < m.n_slaves; k++)
            if (C.c_tN[k] > tmax) tmax = C.c_tN[k];
        d = jamfe_overlap(&m, &C, &nd, &bd);
        th_check(d > 0 && d <= 2 * tmax / m.eps_n, "kinks: after Step C the largest overlap is the penalty overclosure",
                 "%.3g m at node %d in body %d; 2 max t_N / eps_N = %.3g m", d, nd, bd, 2 * tmax / m.eps_n);
    }
    /* xx compression to -0.006: the contact zones flatten between the
       circles' curved nodes and some curvature vectors are limited */
    r = jamfe_run_mode(&m, &C, jamfe_mode_parse("xx"), -0.006, 12, &so, nop, NULL, &W);
    th_eq_int("kinks: square R = t xx to -0.006 converges", r, JAMFE_OK);
    c = (jamfe__cwork *)((jamfe__work *)m.work)->contact;
    jamfe__contact_grid(&m, &W, c);
    for (f = 0; f < m.n_facets; f++) {
        jamfe__cx P[JAMFE__PMAX][3];
        jamfe__surf S;
        jamfe__patch_x(&m, c, c->F, f, 13, origin, P);
        jamfe__surf_make(c, f, (const jamfe__cx(*)[3])P, &S);
        if (S.limited) {
            n_lim++;
            if (f_lim < 0) f_lim = f;
        }
    }
    th_check(n_lim > 0, "kinks: xx -0.006: the limiter acts on patches of the flattened contact zones",
             "%d of %d facets limited", n_lim, m.n_facets);
    if (f_lim >= 0) {
        /* the contact force's chain rule through the limited curvature
           vectors: g = d(v . x(xi; P))/dP against the complex step of
           jamfe__surf_make + jamfe__surf_eval, at points all over the patch */
        const int np = jamfe__npatch(c, f_lim);
        jamfe__cx P[JAMFE__PMAX][3];
        double worst = 0, gmax = 0;
        int q, i, j;
        jamfe__patch_x(&m, c, c->F, f_lim, 13, origin, P);
        for (q = 0; q < 4; q++) {
            jamfe__cx xi[2] = {-0.9 + 0.6 * q, 0.7 - 0.45 * q}, v[3] = {0.3, -0.8, 0.52}, g[3 * JAMFE__PMAX];
            jamfe__surf S;
            memset(g, 0, sizeof g);
            jamfe__surf_make(c, f_lim, (const jamfe__cx(*)[3])P, &S);
            jamfe__surf_force(c, f_lim, &S, (const jamfe__cx(*)[3])P, xi, 1.0, v, g);
            for (i = 0; i < np; i++)
                for (j = 0; j < 3; j++) {
                    const double h = 1e-30;
                    jamfe__cx save = P[i][j], x[3], dv;
                    P[i][j] += I * h;
                    jamfe__surf_make(c, f_lim, (const jamfe__cx(*)[3])P, &S);
                    jamfe__surf_eval(&S, xi, x, NULL, NULL, NULL, NULL, NULL);
                    P[i][j] = save;
                    dv = (v[0] * x[0] + v[1] * x[1] + v[2] * x[2]);
                    if (fabs(creal(g[3 * i + j])) > gmax) gmax = fabs(creal(g[3 * i + j]));
                    if (fabs(cimag(dv) / h - creal(g[3 * i + j])) > worst) worst = fabs(cimag(dv) / h - creal(g[3 * i + j]));
                }
        }
        th_check(worst <= 1e-10 * gmax, "kinks: contact force through the limited curvature vectors = complex step",
                 "facet %d: largest difference %.3g of %.3g", f_lim, worst, gmax);
    }
    /* every slave is held (no slave falls behind a kink unsupported) */
    {
        double tmax = 0;
        int k;
        for (k = 0; k < m.n_slaves; k++)
            if (W.c_tN[k] > tmax) tmax = W.c_tN[k];
        d = jamfe_overlap(&m, &W, &nd, &bd);
        th_check(d <= 2 * tmax / m.eps_n, "kinks: xx -0.006: the largest overlap is the penalty overclosure (every slave held)",
                 "%.3g h at node %d in body %d; 2 max t_N / eps_N = %.3g h", d / m.h_contact, nd, bd,
                 2 * tmax / m.eps_n / m.h_contact);
    }
    {   /* the VTK file carries it per node ("overlap"): its largest value is
           jamfe_overlap's */
        char path[512];
        static char buf[1 << 22];
        FILE *f;
        size_t n;
        double vmax = -1;
        char *q, *end;
        th_path(path, sizeof path, "test_kinks.vtu");
        jamfe_write_vtu(&m, &W, path, 0);
        f = fopen(path, "r");
        n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
        if (f) fclose(f);
        buf[n] = 0;
        q = strstr(buf, "Name=\"overlap\"");
        end = q ? strstr(q, "</DataArray>") : NULL;
        if (q && end)
            for (q = strchr(q, '>') + 1; q < end;) {
                double v = strtod(q, &q);
                if (v > vmax) vmax = v;
                while (*q == ' ' || *q == '\n') q++;
            }
        th_check(q && fabs(vmax - d) <= 1e-9 * d, "kinks: VTK point data \"overlap\": its largest value is jamfe_overlap's",
                 "%.12g vs %.12g m", vmax, d);
        remove(path);
    }
    /* the measure sees a body pushed into its neighbour: every node of the
       body with the first slave moved by 0.2 h towards the neighbour that
       slave touches (the +x face: the circles' contact axis at x = t) */
    {
        jamfe_state Sh;
        int n, b0 = c->sbody[0];
        jamfe_state_init(&Sh, &m);
        jamfe_state_copy(&Sh, &W);
        for (n = 0; n < m.mesh.n_nodes; n++) {
            int e, in = 0;
            for (e = 0; e < m.mesh.n_hex && !in; e++) {
                int a;
                if (m.mesh.body[e] != b0) continue;
                for (a = 0; a < 8; a++) in |= m.mesh.hex[8 * e + a] == n;
            }
            if (in && m.rep[n] == n) Sh.u[3 * n] += 0.2 * m.h_contact;
        }
        d = jamfe_overlap(&m, &Sh, &nd, &bd);
        th_check(d > 0.1 * m.h_contact && d < 0.3 * m.h_contact && bd != b0,
                 "kinks: a body pushed 0.2 h into its neighbour: the overlap measure finds it",
                 "%.3g h at node %d in body %d (pushed: body %d)", d / m.h_contact, nd, bd, b0);
        jamfe_state_free(&Sh);
    }
    jamfe_state_free(&W);
    jamfe_state_free(&C);
    jamfe_model_free(&m);
}
