/* [S3] linear algebra: RCM ordering, banded LU and the bordered solve
   against LAPACK's dense LU on the same matrices. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"

#define GX 15
#define GY 12
#define NV (GX * GY)
#define NB 9

/* A random non-symmetric matrix on the graph of a GX x GY grid (5-point
   stencil) whose vertex labels are shuffled, plus an NB-wide border. */
typedef struct {
    int label[NV];             /* shuffled label of grid vertex */
    double a[NV][5];           /* stencil values: self, -x, +x, -y, +y */
    double B[NV][NB], C[NB][NV], D[NB][NB];
} problem;

static int nbr(int v, int k)
{
    int x = v % GX, y = v / GX;
    switch (k) {
    case 0: return v;
    case 1: return x > 0 ? v - 1 : -1;
    case 2: return x < GX - 1 ? v + 1 : -1;
    case 3: return y > 0 ? v - GX : -1;
    default: return y < GY - 1 ? v + GX : -1;
    }
}

static void make_problem(problem *p, unsigned long long seed)
{
    int v, k, i, j;
    for (v = 0; v < NV; v++) p->label[v] = v;
    for (v = NV - 1; v > 0; v--) { /* Fisher-Yates shuffle */
        int w = (int)((th_rand(&seed) + 1.0) * 0.5 * (v + 1));
        int t;
        if (w > v) w = v;
        t = p->label[v];
        p->label[v] = p->label[w];
        p->label[w] = t;
    }
    for (v = 0; v < NV; v++)
        for (k = 0; k < 5; k++) p->a[v][k] = k == 0 ? 6.0 + th_rand(&seed) : th_rand(&seed);
    for (i = 0; i < NV; i++)
        for (j = 0; j < NB; j++) {
            p->B[i][j] = 0.1 * th_rand(&seed);
            p->C[j][i] = 0.1 * th_rand(&seed);
        }
    for (i = 0; i < NB; i++)
        for (j = 0; j < NB; j++) p->D[i][j] = (i == j ? 5.0 : 0.0) + 0.2 * th_rand(&seed);
}

static void fill(jamfe_linsys *ls, const problem *p, int nb)
{
    int v, k, i, j;
    jamfe_linsys_zero(ls);
    for (v = 0; v < NV; v++)
        for (k = 0; k < 5; k++) {
            int w = nbr(v, k);
            if (w >= 0) jamfe_linsys_add(ls, p->label[v], p->label[w], p->a[v][k]);
        }
    for (i = 0; i < NV; i++)
        for (j = 0; j < nb; j++) {
            jamfe_linsys_add(ls, p->label[i], NV + j, p->B[i][j]);
            jamfe_linsys_add(ls, NV + j, p->label[i], p->C[j][i]);
        }
    for (i = 0; i < nb; i++)
        for (j = 0; j < nb; j++) jamfe_linsys_add(ls, NV + i, NV + j, p->D[i][j]);
}

static double max_rel_diff(const double *a, const double *b, int n)
{
    double d = 0, s = 0;
    int i;
    for (i = 0; i < n; i++) {
        if (fabs(a[i] - b[i]) > d) d = fabs(a[i] - b[i]);
        if (fabs(b[i]) > s) s = fabs(b[i]);
    }
    return d / s;
}

void test_linalg(void)
{
    static problem p;
    int xadj[NV + 1], adj[4 * NV], order[NV], pos[NV], v, k, cnt = 0, bw0 = 0, bw1 = 0, nb;
    unsigned long long seed = 12345;
    jamfe_linsys dense, band;
    make_problem(&p, 7);
    /* CSR graph in label numbering */
    {
        int inv[NV];
        for (v = 0; v < NV; v++) inv[p.label[v]] = v;
        for (v = 0; v < NV; v++) {
            int g = inv[v];
            xadj[v] = cnt;
            for (k = 1; k < 5; k++)
                if (nbr(g, k) >= 0) adj[cnt++] = p.label[nbr(g, k)];
        }
        xadj[NV] = cnt;
    }
    th_eq_int("rcm returns ok", jamfe_rcm(NV, xadj, adj, order), JAMFE_OK);
    for (v = 0; v < NV; v++) pos[v] = -1;
    for (k = 0; k < NV; k++) pos[order[k]] = k;
    {
        int ok = 1;
        for (v = 0; v < NV; v++) ok &= pos[v] >= 0;
        th_check(ok, "rcm order is a permutation", "%d vertices", NV);
    }
    for (v = 0; v < NV; v++)
        for (k = xadj[v]; k < xadj[v + 1]; k++) {
            int d0 = abs(v - adj[k]), d1 = abs(pos[v] - pos[adj[k]]);
            if (d0 > bw0) bw0 = d0;
            if (d1 > bw1) bw1 = d1;
        }
    /* a GX x GY grid has an optimal bandwidth of min(GX, GY) = 12 */
    th_check(bw1 <= 2 * GY && bw1 < bw0, "rcm narrows the band of a shuffled 15x12 grid",
             "bandwidth %d -> %d (optimum %d)", bw0, bw1, GY);

    for (nb = 0; nb <= NB; nb += NB) {
        double rhs[NV + NB], x1[NV + NB], x2[NV + NB];
        int i;
        char name[96];
        for (i = 0; i < NV + nb; i++) rhs[i] = th_rand(&seed);
        th_eq_int("dense init", jamfe_linsys_init(&dense, NV, nb, JAMFE_LINSOLVE_DENSE, 0, 0, NULL), JAMFE_OK);
        th_eq_int("banded init", jamfe_linsys_init(&band, NV, nb, JAMFE_LINSOLVE_BANDED, bw1, bw1, pos), JAMFE_OK);
        fill(&dense, &p, nb);
        fill(&band, &p, nb);
        memcpy(x1, rhs, sizeof rhs);
        memcpy(x2, rhs, sizeof rhs);
        th_eq_int("dense solve", jamfe_linsys_solve(&dense, x1), JAMFE_OK);
        th_eq_int("banded solve", jamfe_linsys_solve(&band, x2), JAMFE_OK);
        snprintf(name, sizeof name, "banded%s solution equals dense LU (max rel. diff)",
                 nb ? " + 9-wide bordered" : "");
        th_le(name, max_rel_diff(x2, x1, NV + nb), 1e-12);
        {   /* kept factors: a second right-hand side through _resolve equals a fresh _solve */
            double y1[NV + NB], y2[NV + NB];
            for (i = 0; i < NV + nb; i++) y1[i] = y2[i] = th_rand(&seed);
            th_eq_int("banded resolve with the kept factors", jamfe_linsys_resolve(&band, y1), JAMFE_OK);
            fill(&band, &p, nb);
            jamfe_linsys_solve(&band, y2);
            snprintf(name, sizeof name, "banded%s resolve = factor + solve (max rel. diff)", nb ? " + border" : "");
            th_le(name, max_rel_diff(y1, y2, NV + nb), 0.0);
            for (i = 0; i < NV + nb; i++) y1[i] = y2[i] = th_rand(&seed);
            jamfe_linsys_resolve(&dense, y1);
            fill(&dense, &p, nb);
            jamfe_linsys_solve(&dense, y2);
            th_le("dense resolve = factor + solve (max rel. diff)", max_rel_diff(y1, y2, NV + nb), 0.0);
            jamfe_linsys_zero(&dense);
            th_eq_int("resolve after zero (no factors): refused", jamfe_linsys_resolve(&dense, y1), JAMFE_ERR_ARG);
        }
        jamfe_linsys_free(&dense);
        jamfe_linsys_free(&band);
    }
    /* an entry outside the declared band is refused, not written elsewhere */
    jamfe_linsys_init(&band, 10, 0, JAMFE_LINSOLVE_BANDED, 1, 1, NULL);
    th_eq_int("entry outside the band is refused", jamfe_linsys_add(&band, 0, 5, 1.0), JAMFE_ERR_ARG);
    {   /* a singular matrix is reported */
        double x[10] = {0};
        int i;
        for (i = 0; i < 9; i++) jamfe_linsys_add(&band, i, i, 1.0);
        th_eq_int("singular banded matrix reported", jamfe_linsys_solve(&band, x), JAMFE_ERR_SINGULAR);
    }
    jamfe_linsys_free(&band);
#ifdef JAMFE_UMFPACK
    {   /* the sparse backend: the same bordered system as dense LU, twice (the
           second reuses the symbolic analysis), then a singular matrix */
        jamfe_linsys sp;
        double rhs[NV + NB], x1[NV + NB], x2[NV + NB];
        int i, rep;
        for (i = 0; i < NV + NB; i++) rhs[i] = th_rand(&seed);
        jamfe_linsys_init(&dense, NV, NB, JAMFE_LINSOLVE_DENSE, 0, 0, NULL);
        fill(&dense, &p, NB);
        memcpy(x1, rhs, sizeof rhs);
        jamfe_linsys_solve(&dense, x1);
        jamfe_linsys_free(&dense);
        th_eq_int("sparse init", jamfe_linsys_init(&sp, NV, NB, JAMFE_LINSOLVE_SPARSE, 0, 0, NULL), JAMFE_OK);
        for (rep = 0; rep < 2; rep++) {
            jamfe_linsys_zero(&sp);
            fill(&sp, &p, NB);
            memcpy(x2, rhs, sizeof rhs);
            th_eq_int(rep ? "sparse solve (symbolic analysis reused)" : "sparse solve", jamfe_linsys_solve(&sp, x2),
                      JAMFE_OK);
            th_le("sparse (UMFPACK) + 9-wide border equals dense LU (max rel. diff)", max_rel_diff(x2, x1, NV + NB),
                  1e-12);
        }
        th_check(sp.symbolic != NULL && sp.flops > 0, "sparse: UMFPACK's analysis kept, flops counted", "%g flops",
                 sp.flops);
        jamfe_linsys_free(&sp);
        jamfe_linsys_init(&sp, 10, 0, JAMFE_LINSOLVE_SPARSE, 0, 0, NULL);
        {
            double x[10] = {0};
            /* rows 8 and 9 equal to 1e-15: a rigid mode in floating point (UMFPACK scales
               rows, so a merely small row would not do) */
            for (i = 0; i < 8; i++) jamfe_linsys_add(&sp, i, i, 1.0);
            jamfe_linsys_add(&sp, 8, 8, 1.0);
            jamfe_linsys_add(&sp, 8, 9, 1.0);
            jamfe_linsys_add(&sp, 9, 8, 1.0);
            jamfe_linsys_add(&sp, 9, 9, 1.0 + 1e-15);
            th_eq_int("nearly singular sparse matrix reported (pivot ratio 1e-15)", jamfe_linsys_solve(&sp, x),
                      JAMFE_ERR_SINGULAR);
        }
        jamfe_linsys_free(&sp);
    }
#else
    th_eq_int("sparse solver refused when not compiled in (-DJAMFE_UMFPACK)",
              jamfe_linsys_init(&band, 10, 0, JAMFE_LINSOLVE_SPARSE, 0, 0, NULL), JAMFE_ERR_ARG);
#endif
}
