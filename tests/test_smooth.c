/* [S13] smooth master surfaces (Nagata patches) on the fibre arrays: which
   facets get a patch, how close the patches are to the exact section, the
   continuity of the surface and its normal across facet edges (periodic
   boundary included), the residual as the gradient of the energy and the
   consistent tangent. */
#include <string.h>
#include "harness.h"

#define T 1e-3
#define P 101e3
#define MU 0.6

typedef struct fib {
    jamfe_model m;
    jamfe_state C;
    jamfe_rve_info info;
    int anchor, r;
} fib;

static int build(fib *F, int geometry, double R, int mesh, int surface)
{
    jamfe_rve_opts o = {0};
    jamfe_contact_opts co = {0};
    jamfe_material mat = {2e9, 0.42};
    memset(F, 0, sizeof *F);
    o.geometry = geometry;
    o.t = T;
    o.R = R * T;
    o.mesh = mesh;
    co.mu = MU;
    co.surface = surface;
    F->r = jamfe_rve_model(&F->m, &o, &mat, &co, P, &F->info, &F->anchor);
    if (F->r == JAMFE_OK) F->r = jamfe_state_init(&F->C, &F->m);
    return F->r;
}

static void drop(fib *F)
{
    jamfe_state_free(&F->C);
    jamfe_model_free(&F->m);
}

/* Distance from X to the exact rounded-square section around the nearest
   fibre centre of the lattice (signed: > 0 outside). */
static double off_section(const fib *F, const double X[3])
{
    double t = F->info.t, R = F->info.R, best = 1e300;
    int f, i, j, k;
    for (f = 0; f < F->info.n_fibres; f++) /* the nearest of the sections around every centre */
        for (i = -1; i <= 1; i++)
            for (j = -1; j <= 1; j++) {
                double e[2], a0, a1, off;
                for (k = 0; k < 2; k++)
                    e[k] = X[k] - F->info.centre[f][k] - i * F->info.A[3 * k] - j * F->info.A[3 * k + 1];
                a0 = fabs(e[0]) - (t - R);
                a1 = fabs(e[1]) - (t - R);
                off = a0 > 0 && a1 > 0 ? sqrt(a0 * a0 + a1 * a1) - R : (fabs(e[0]) > fabs(e[1]) ? fabs(e[0]) : fabs(e[1])) - t;
                if (fabs(off) < fabs(best)) best = off;
            }
    return best;
}

/* Largest distance of the master surface from the exact section, sampled on
   a 5 x 5 grid of every facet, in the reference configuration. */
static double surface_error(fib *F)
{
    double worst = 0;
    int f, i, j;
    for (f = 0; f < F->m.n_facets; f++)
        for (i = 0; i <= 4; i++)
            for (j = 0; j <= 4; j++) {
                double xi[2] = {-1 + 0.5 * i, -1 + 0.5 * j}, x[3], n[3], e;
                jamfe_contact_surface(&F->m, &F->C, f, xi, x, n);
                e = fabs(off_section(F, x));
                if (e > worst) worst = e;
            }
    return worst;
}

/* Across every edge shared by two facets (directly or through the periodic
   ties), the largest jump of position and of the unit normal at the edge's
   midpoint. */
static void edge_jumps(fib *F, const jamfe_state *s, double *dx, double *dn)
{
    static const double cxi[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    const jamfe_model *m = &F->m;
    int f, g, a, b, p, q;
    *dx = *dn = 0;
    for (f = 0; f < m->n_facets; f++)
        for (g = f + 1; g < m->n_facets; g++)
            for (a = 0; a < 4; a++) {
                int fa = m->rep[m->facet[4 * f + a]], fb = m->rep[m->facet[4 * f + (a + 1) % 4]];
                for (b = 0; b < 4; b++) {
                    int ga = m->rep[m->facet[4 * g + b]], gb = m->rep[m->facet[4 * g + (b + 1) % 4]];
                    double xf[3], nf[3], xg[3], ng[3], xi1[2], xi2[2], Lx[3], e = 0, en = 0;
                    int k;
                    if (!(fa == gb && fb == ga)) continue; /* the same edge, run the other way round */
                    p = a, q = (a + 1) % 4;
                    xi1[0] = 0.5 * (cxi[p][0] + cxi[q][0]);
                    xi1[1] = 0.5 * (cxi[p][1] + cxi[q][1]);
                    p = b, q = (b + 1) % 4;
                    xi2[0] = 0.5 * (cxi[p][0] + cxi[q][0]);
                    xi2[1] = 0.5 * (cxi[p][1] + cxi[q][1]);
                    jamfe_contact_surface(&F->m, s, f, xi1, xf, nf);
                    jamfe_contact_surface(&F->m, s, g, xi2, xg, ng);
                    /* through a periodic tie the two facets are one lattice
                       vector apart: compare up to that shift (F L) */
                    for (k = 0; k < 3; k++)
                        Lx[k] = (m->mesh.X[3 * m->facet[4 * f + a] + k] - m->mesh.X[3 * fa + k]) -
                                (m->mesh.X[3 * m->facet[4 * g + (b + 1) % 4] + k] - m->mesh.X[3 * gb + k]);
                    for (k = 0; k < 3; k++) {
                        double FL = Lx[k] + s->H[3 * k] * Lx[0] + s->H[3 * k + 1] * Lx[1] + s->H[3 * k + 2] * Lx[2];
                        e += (xf[k] - xg[k] - FL) * (xf[k] - xg[k] - FL);
                        en += (nf[k] - ng[k]) * (nf[k] - ng[k]);
                    }
                    if (sqrt(e) > *dx) *dx = sqrt(e);
                    if (sqrt(en) > *dn) *dn = sqrt(en);
                }
            }
}

void test_smooth(void)
{
    fib F;
    char name[200];
    int k;
    /* which facets get a patch */
    {
        static const struct { int geometry; double R; int surface, want; const char *what; } cases[] = {
            {JAMFE_RVE_LAYERS, 0, JAMFE_SURFACE_SMOOTH, 0, "layers: every facet flat"},
            {JAMFE_RVE_SQUARE, 0, JAMFE_SURFACE_SMOOTH, 0, "square R = 0: every face flat (sharp edges: one normal per face)"},
            {JAMFE_RVE_SQUARE, 1, JAMFE_SURFACE_SMOOTH, -1, "square R = t: every facet smooth"},
            {JAMFE_RVE_SQUARE, 1, JAMFE_SURFACE_FACETED, 0, "square R = t, --surface faceted: none smooth"},
            {JAMFE_RVE_STAGGERED, 0.5, JAMFE_SURFACE_SMOOTH, -2, "staggered R = t/2: the arcs' facets smooth, the flats' not"},
        };
        for (k = 0; k < 5; k++) {
            int want, got;
            build(&F, cases[k].geometry, cases[k].R, 4, cases[k].surface);
            want = cases[k].want == -1 ? F.m.n_facets : cases[k].want == -2 ? F.m.n_facets / 2 : cases[k].want;
            got = jamfe_contact_smooth_facets(&F.m);
            snprintf(name, sizeof name, "smooth surface: %s", cases[k].what);
            th_check(F.r == JAMFE_OK && got == want, name, "%d of %d facets smooth (want %d)", got, F.m.n_facets, want);
            drop(&F);
        }
    }
    /* how close to the exact section: circles, meshes 2 and 4 */
    {
        double es[2], ef[2];
        int i;
        for (i = 0; i < 2; i++) {
            build(&F, JAMFE_RVE_SQUARE, 1, 2 << i, JAMFE_SURFACE_SMOOTH);
            es[i] = surface_error(&F);
            drop(&F);
            build(&F, JAMFE_RVE_SQUARE, 1, 2 << i, JAMFE_SURFACE_FACETED);
            ef[i] = surface_error(&F);
            drop(&F);
            printf("  circle, mesh %d: largest distance from the circle %.3e t (smooth), %.3e t (faceted)\n", 2 << i,
                   es[i] / T, ef[i] / T);
        }
        /* chords: O(h^2); the quadratic edge curves tangent to the exact
           normals: O(h^4) (one more order where the mesh is graded) */
        th_le("smooth surface: circle, mesh 4: 30x closer to the circle than the chords", 30 * es[1], ef[1]);
        th_check(es[0] / es[1] > 8, "smooth surface: circle: error falls at order >= 3 (meshes 2, 4)",
                 "%.3e -> %.3e (ratio %.1f)", es[0], es[1], es[0] / es[1]);
        build(&F, JAMFE_RVE_STAGGERED, 0.5, 4, JAMFE_SURFACE_SMOOTH);
        es[0] = surface_error(&F);
        drop(&F);
        build(&F, JAMFE_RVE_STAGGERED, 0.5, 4, JAMFE_SURFACE_FACETED);
        ef[0] = surface_error(&F);
        drop(&F);
        printf("  staggered R = t/2, mesh 4: %.3e t (smooth), %.3e t (faceted)\n", es[0] / T, ef[0] / T);
        th_le("smooth surface: R = t/2: 10x closer to the section than the chords", 10 * es[0], ef[0]);
    }
    /* continuity across edges, in the reference state and after Step C */
    {
        double dx, dn;
        build(&F, JAMFE_RVE_SQUARE, 1, 4, JAMFE_SURFACE_SMOOTH);
        edge_jumps(&F, &F.C, &dx, &dn);
        th_check(dx < 1e-15 && dn < 1e-12, "smooth surface: circle: continuous position and normal across every edge",
                 "position jump %.2e m, normal jump %.2e", dx, dn);
        if (th_quick) { /* Step C and the runs below take most of the time under valgrind */
            drop(&F);
            return;
        }
        th_eq_int("smooth surface: circle: Step C converges", jamfe_pressurise(&F.m, &F.C, P, F.anchor, NULL, NULL),
                  JAMFE_OK);
        edge_jumps(&F, &F.C, &dx, &dn);
        th_check(dx < 1e-15 && dn < 1e-12, "smooth surface: circle after Step C: continuous position and normal",
                 "position jump %.2e m, normal jump %.2e", dx, dn);
        {
            /* the tangent, with the contacts closed and sticking */
            double err;
            jamfe_check_tangent(&F.m, &F.C, 1e-8, &err);
            th_le("smooth surface: circle after Step C: tangent = FD of the residual", err, 1e-6);
        }
        {
            /* frictionless: the residual is the gradient of the stored energy
               (elastic + penalty); moved off equilibrium by a random field */
            jamfe_state s;
            unsigned long long seed = 12345;
            int nn = F.m.mesh.n_nodes, n;
            double *f = (double *)calloc(3 * (size_t)nn, sizeof(double)), *d = (double *)calloc(3 * (size_t)nn, sizeof(double));
            double W0, Wp, Wm, h = 1e-11, fd = 0;
            jamfe_state_init(&s, &F.m);
            jamfe_state_copy(&s, &F.C);
            F.m.copt.mu = 0;
            for (n = 0; n < 3 * nn; n++) s.u[n] += 2e-5 * T * th_rand(&seed);
            jamfe_internal_force(&F.m, &s, f, NULL, &W0);
            for (n = 0; n < nn; n++)
                if (F.m.rep[n] == n)
                    for (k = 0; k < 3; k++) {
                        d[3 * n + k] = th_rand(&seed);
                        fd += f[3 * n + k] * d[3 * n + k];
                    }
            for (n = 0; n < 3 * nn; n++) s.u[n] += h * d[n];
            jamfe_internal_force(&F.m, &s, NULL, NULL, &Wp);
            for (n = 0; n < 3 * nn; n++) s.u[n] -= 2 * h * d[n];
            jamfe_internal_force(&F.m, &s, NULL, NULL, &Wm);
            th_rel("smooth surface: frictionless residual = gradient of the energy (directional, FD)",
                   (Wp - Wm) / (2 * h), fd, 1e-6);
            F.m.copt.mu = MU;
            jamfe_state_free(&s);
            free(f);
            free(d);
        }
        drop(&F);
    }
    /* the staggered rows with rounded corners no longer nest on the chords:
       F^h_yy as the square array's (the flats meet level) */
    {
        double yy_sq, yy_st;
        build(&F, JAMFE_RVE_SQUARE, 0.5, 4, JAMFE_SURFACE_SMOOTH);
        jamfe_pressurise(&F.m, &F.C, P, F.anchor, NULL, NULL);
        yy_sq = F.C.Fh[4];
        drop(&F);
        build(&F, JAMFE_RVE_STAGGERED, 0.5, 4, JAMFE_SURFACE_SMOOTH);
        th_eq_int("smooth surface: staggered R = t/2: Step C converges",
                  jamfe_pressurise(&F.m, &F.C, P, F.anchor, NULL, NULL), JAMFE_OK);
        yy_st = F.C.Fh[4];
        drop(&F);
        /* rigid shoulders rest delta^2 / (16 R) lower than level flats: 5e-5 t
           per row, 2.5e-5 in F^h_yy; the rest is the contacts' compliance */
        th_check(fabs(yy_st - yy_sq) < 1e-4, "smooth surface: staggered R = t/2: F^h_yy = the square array's to 1e-4",
                 "%.7f vs %.7f (the chords nested the rows to 0.9832)", yy_st, yy_sq);
    }
}
