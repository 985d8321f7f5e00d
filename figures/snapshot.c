/* snapshot - mesh pictures for the figures (Fig. 2d, the RVE sketches of
   Figs. 3c/4a and 5c/6a), drawn from the computed meshes.

   Builds the same RVE model as the CLI (cli/jamfe.c, build()), brings it
   to the end of Step C (computed, or read from a CLI restart file with
   --state), optionally runs modes from there, and writes the bodies'
   boundary faces as gnuplot polygon data: one quad per block of four lines
   "x y z body image" (blank line between quads). image is 0..26 with 13 the
   master cell; the images are the super-cell copies x + F L (paper Eq. 2).

     snapshot --geometry layers|square|staggered [--R r] [--mesh n]
              [--cell super|master] [--p v] [--mu v] [--state FILE]
              [--reference] [--section] [--images 1|9|27] [--cut sx sy sz]
              [--mode M ...] [--strain a] [--points k] [--scale k]
              --out PREFIX

   Without --mode it writes PREFIX.dat: the reference mesh (--reference) or
   the Step C state. With modes it writes PREFIX<mode>.dat for each, the
   displacement from the Step C state magnified by --scale (default 1):
   x = x_C + k (x_D - x_C). A mode that stops early is drawn where it
   stopped; its header says so and the exit status is 3.
   --section keeps only the faces on the plane z = 0 (the cross-section of
   a prismatic fibre array), as "x y body image"; --images 9 the in-plane
   images only (L_z = 0), 1 the master cell alone; --cut sx sy sz (signs)
   leaves out the 7 images of the octant on those sides of the master, so
   that the master shows. Faces on the cell boundary that the neighbouring
   image covers are left out. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#define JAMFE_IMPLEMENTATION
#include "../jamfe.h"

typedef struct opts {
    const char *geometry, *cell, *state, *out;
    double R, p, mu, strain, scale;
    int mesh, points, reference, section, images, n_modes, modes[9], cut[3];
} opts;

static int usage(const char *why, const char *arg)
{
    fprintf(stderr, "snapshot: %s%s%s\n", why, arg ? ": " : "", arg ? arg : "");
    fprintf(stderr, "usage: snapshot --geometry layers|square|staggered [--R r] [--mesh n] [--cell super|master]\n"
                    "                [--p v] [--mu v] [--state FILE] [--reference] [--section] [--images 1|9|27]\n"
                    "                [--cut sx sy sz]\n"
                    "                [--mode M ...] [--strain a] [--points k] [--scale k] --out PREFIX\n");
    return 2;
}

/* Faces of the C3D8 hexahedron, outward. */
static const int hexface[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

typedef struct face {
    int key[4]; /* sorted node numbers */
    int hex, f;
} face;

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int cmp_face(const void *a, const void *b)
{
    const face *p = (const face *)a, *q = (const face *)b;
    int i;
    for (i = 0; i < 4; i++)
        if (p->key[i] != q->key[i]) return p->key[i] < q->key[i] ? -1 : 1;
    return 0;
}

/* Boundary faces of the mesh (faces of one hexahedron only): each body's
   outer surface, the cell boundary included. Returns their count; *out is
   an array of (hex, face) pairs. */
static int boundary_faces(const jamfe_mesh *me, int **out)
{
    int n = 6 * me->n_hex, i, k, nb = 0;
    face *fa = (face *)malloc(sizeof(face) * (size_t)n);
    int *res = (int *)malloc(sizeof(int) * 2 * (size_t)n);
    if (!fa || !res) {
        free(fa);
        free(res);
        return -1;
    }
    for (i = 0; i < me->n_hex; i++)
        for (k = 0; k < 6; k++) {
            face *f = fa + 6 * i + k;
            int a;
            for (a = 0; a < 4; a++) f->key[a] = me->hex[8 * i + hexface[k][a]];
            qsort(f->key, 4, sizeof(int), cmp_int);
            f->hex = i;
            f->f = k;
        }
    qsort(fa, (size_t)n, sizeof(face), cmp_face);
    for (i = 0; i < n; i = k) {
        for (k = i + 1; k < n && cmp_face(fa + i, fa + k) == 0; k++) {
        }
        if (k == i + 1) {
            res[2 * nb] = fa[i].hex;
            res[2 * nb + 1] = fa[i].f;
            nb++;
        }
    }
    free(fa);
    *out = res;
    return nb;
}

/* Current position of every node of the master cell: X + u (s = NULL: X). */
static void positions(const jamfe_model *m, const jamfe_state *s, double *x)
{
    int n, i;
    for (n = 0; n < m->mesh.n_nodes; n++) {
        double u[3] = {0, 0, 0};
        if (s) jamfe_node_u(m, s, n, u);
        for (i = 0; i < 3; i++) x[3 * n + i] = m->mesh.X[3 * n + i] + u[i];
    }
}

/* Inverse of a 3x3 matrix (row-major); 0 if singular. */
static int inverse3(const double a[9], double b[9])
{
    double d = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) + a[2] * (a[3] * a[7] - a[4] * a[6]);
    if (d == 0) return 0;
    b[0] = (a[4] * a[8] - a[5] * a[7]) / d;
    b[1] = (a[2] * a[7] - a[1] * a[8]) / d;
    b[2] = (a[1] * a[5] - a[2] * a[4]) / d;
    b[3] = (a[5] * a[6] - a[3] * a[8]) / d;
    b[4] = (a[0] * a[8] - a[2] * a[6]) / d;
    b[5] = (a[2] * a[3] - a[0] * a[5]) / d;
    b[6] = (a[3] * a[7] - a[4] * a[6]) / d;
    b[7] = (a[1] * a[6] - a[0] * a[7]) / d;
    b[8] = (a[0] * a[4] - a[1] * a[3]) / d;
    return 1;
}

/* Is image sh (shifts -1..1) drawn? --images selects the master alone, the
   in-plane ring or all 27; --cut removes the octant of 7 images on the
   sides (sx, sy, sz) of the master, so that the master shows. */
static int drawn(const opts *o, const int sh[3])
{
    int k, in_cut = o->cut[0] != 0;
    for (k = 0; k < 3; k++)
        if (sh[k] < -1 || sh[k] > 1) return 0;
    if (o->images == 1 && (sh[0] || sh[1] || sh[2])) return 0;
    if (o->images == 9 && sh[2]) return 0;
    for (k = 0; k < 3 && in_cut; k++)
        if (sh[k] != 0 && sh[k] != o->cut[k]) in_cut = 0;
    return !(in_cut && (sh[0] || sh[1] || sh[2]));
}

/* Write the faces of the selected images. xC, FC: the base configuration;
   xD, FD (may be NULL): the deformed one, magnified by k from the base. */
static int write_faces(const char *path, const char *header, const jamfe_model *m, const int *bf, int nbf,
                       const double *xC, const double FC[9], const double *xD, const double FD[9], double k,
                       const opts *o)
{
    FILE *f = fopen(path, "w");
    int im, q, a, i, *side;
    double zmin = 1e300, Ai[9], lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, *xi;
    if (!f) {
        fprintf(stderr, "snapshot: cannot write %s\n", path);
        return 1;
    }
    for (i = 0; i < m->mesh.n_nodes; i++)
        if (m->mesh.X[3 * i + 2] < zmin) zmin = m->mesh.X[3 * i + 2];
    /* side[q] = 1 + 2k + (s > 0) (s = -1, +1) when boundary face q lies on the
       cell boundary plane k, s (fractional coordinate xi_k at its minimum
       or maximum), else 0: such a face is hidden by the neighbouring image
       across it whenever that image is drawn */
    side = (int *)calloc((size_t)nbf + 1, sizeof(int));
    xi = (double *)malloc(sizeof(double) * 3 * (size_t)m->mesh.n_nodes + 1);
    if (!side || !xi || !inverse3(m->A, Ai)) {
        free(side);
        free(xi);
        fclose(f);
        fprintf(stderr, "snapshot: out of memory or singular lattice\n");
        return 1;
    }
    for (i = 0; i < m->mesh.n_nodes; i++)
        for (a = 0; a < 3; a++) {
            const double *X = m->mesh.X + 3 * i;
            double v = Ai[3 * a] * X[0] + Ai[3 * a + 1] * X[1] + Ai[3 * a + 2] * X[2];
            xi[3 * i + a] = v;
            if (v < lo[a]) lo[a] = v;
            if (v > hi[a]) hi[a] = v;
        }
    for (q = 0; q < nbf; q++) {
        int k, s2;
        for (k = 0; k < 3; k++)
            for (s2 = -1; s2 <= 1; s2 += 2) {
                double plane = s2 < 0 ? lo[k] : hi[k];
                for (a = 0; a < 4; a++)
                    if (fabs(xi[3 * m->mesh.hex[8 * bf[2 * q] + hexface[bf[2 * q + 1]][a]] + k] - plane) > 1e-9) break;
                if (a == 4) side[q] = 1 + 2 * k + (s2 > 0);
            }
    }
    free(xi);
    fputs(header, f);
    for (im = 0; im < 27; im++) {
        int sh[3] = {im % 3 - 1, (im / 3) % 3 - 1, im / 9 - 1};
        double L[3], LC[3], LD[3];
        if (!drawn(o, sh)) continue;
        for (i = 0; i < 3; i++) L[i] = sh[0] * m->A[3 * i] + sh[1] * m->A[3 * i + 1] + sh[2] * m->A[3 * i + 2];
        for (i = 0; i < 3; i++) {
            LC[i] = FC[3 * i] * L[0] + FC[3 * i + 1] * L[1] + FC[3 * i + 2] * L[2];
            LD[i] = FD ? FD[3 * i] * L[0] + FD[3 * i + 1] * L[1] + FD[3 * i + 2] * L[2] : LC[i];
        }
        for (q = 0; q < nbf; q++) {
            int e = bf[2 * q], fc = bf[2 * q + 1];
            if (!o->section && side[q]) { /* hidden behind the neighbour across the cell boundary? */
                int nb[3] = {sh[0], sh[1], sh[2]}, k = (side[q] - 1) / 2;
                nb[k] += (side[q] - 1) % 2 ? 1 : -1;
                if (drawn(o, nb)) continue;
            }
            if (o->section) { /* only the faces lying on z = zmin */
                for (a = 0; a < 4; a++)
                    if (fabs(m->mesh.X[3 * m->mesh.hex[8 * e + hexface[fc][a]] + 2] - zmin) > 1e-12) break;
                if (a < 4) continue;
            }
            for (a = 0; a < 4; a++) {
                int n = m->mesh.hex[8 * e + hexface[fc][a]];
                double p[3];
                for (i = 0; i < 3; i++) {
                    double c = xC[3 * n + i] + LC[i];
                    p[i] = xD ? c + k * (xD[3 * n + i] + LD[i] - c) : c;
                }
                if (o->section)
                    fprintf(f, "%.9g %.9g %d %d\n", p[0], p[1], m->mesh.body[e], im);
                else
                    fprintf(f, "%.9g %.9g %.9g %d %d\n", p[0], p[1], p[2], m->mesh.body[e], im);
            }
            fputc('\n', f);
        }
    }
    free(side);
    if (fclose(f) != 0) {
        fprintf(stderr, "snapshot: error writing %s\n", path);
        return 1;
    }
    return 0;
}

/* The model of the CLI's build() (cli/jamfe.c), same defaults. */
static jamfe_result build(const opts *o, jamfe_model *m, jamfe_rve_info *info, int *anchor)
{
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts ro = {0};
    jamfe_contact_opts co = {0};
    ro.geometry = !strcmp(o->geometry, "layers") ? JAMFE_RVE_LAYERS
                  : !strcmp(o->geometry, "square") ? JAMFE_RVE_SQUARE
                                                   : JAMFE_RVE_STAGGERED;
    ro.t = 1e-3;
    ro.R = o->R * ro.t;
    ro.delta = 0.02 * ro.t;
    ro.mesh = o->mesh;
    co.mu = o->mu;
    co.slip_tol = 5e-4;
    co.cell = strcmp(o->cell, "master") ? JAMFE_CELL_SUPER : JAMFE_CELL_MASTER;
    co.friction = JAMFE_FRICTION_PENALTY;
    return jamfe_rve_model(m, &ro, &mat, &co, o->p, info, anchor);
}

static int parse(int argc, char **argv, opts *o)
{
    int i;
    memset(o, 0, sizeof *o);
    o->cell = "super";
    o->p = 101e3;
    o->mu = 0.6;
    o->strain = 0.01;
    o->scale = 1;
    o->mesh = 4;
    o->points = 4;
    o->images = 27;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--reference")) o->reference = 1;
        else if (!strcmp(a, "--section")) o->section = 1;
        else if (!strcmp(a, "--cut")) {
            int k;
            for (k = 0; k < 3; k++) {
                if (i + 1 >= argc) return usage("--cut needs three signs", NULL);
                o->cut[k] = atoi(argv[++i]);
                if (o->cut[k] != 1 && o->cut[k] != -1) return usage("--cut takes three of +1 or -1", argv[i]);
            }
        } else if (!strcmp(a, "--mode")) {
            while (i + 1 < argc && strncmp(argv[i + 1], "--", 2)) {
                int md = jamfe_mode_parse(argv[++i]);
                if (md < 0 || o->n_modes == 9) return usage("bad mode", argv[i]);
                o->modes[o->n_modes++] = md;
            }
        } else if (!v) return usage("missing value or unknown option", a);
        else if (!strcmp(a, "--geometry")) o->geometry = argv[++i];
        else if (!strcmp(a, "--cell")) o->cell = argv[++i];
        else if (!strcmp(a, "--state")) o->state = argv[++i];
        else if (!strcmp(a, "--out")) o->out = argv[++i];
        else if (!strcmp(a, "--R")) o->R = atof(argv[++i]);
        else if (!strcmp(a, "--p")) o->p = atof(argv[++i]);
        else if (!strcmp(a, "--mu")) o->mu = atof(argv[++i]);
        else if (!strcmp(a, "--strain")) o->strain = atof(argv[++i]);
        else if (!strcmp(a, "--scale")) o->scale = atof(argv[++i]);
        else if (!strcmp(a, "--mesh")) o->mesh = atoi(argv[++i]);
        else if (!strcmp(a, "--points")) o->points = atoi(argv[++i]);
        else if (!strcmp(a, "--images")) o->images = atoi(argv[++i]);
        else return usage("unknown option", a);
    }
    if (!o->geometry || (strcmp(o->geometry, "layers") && strcmp(o->geometry, "square") && strcmp(o->geometry, "staggered")))
        return usage("--geometry must be layers, square or staggered", o->geometry);
    if (!o->out) return usage("--out PREFIX is required", NULL);
    if (o->images != 1 && o->images != 9 && o->images != 27) return usage("--images must be 1, 9 or 27", NULL);
    if (o->mesh < 1 || o->points < 1 || o->strain == 0) return usage("bad --mesh, --points or --strain", NULL);
    return 0;
}

int main(int argc, char **argv)
{
    opts o;
    jamfe_model m;
    jamfe_rve_info info;
    jamfe_state C, w;
    jamfe_result r;
    int anchor = 0, rc, nbf, *bf = NULL, i, k, status = 0;
    double *xC = NULL, *xD = NULL, I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    char path[4096], head[1024];
    if ((rc = parse(argc, argv, &o))) return rc;
    r = build(&o, &m, &info, &anchor);
    if (r != JAMFE_OK) {
        fprintf(stderr, "snapshot: building the model: %s\n", m.msg);
        jamfe_model_free(&m);
        return 1;
    }
    nbf = boundary_faces(&m.mesh, &bf);
    xC = (double *)malloc(sizeof(double) * 3 * (size_t)m.mesh.n_nodes);
    xD = (double *)malloc(sizeof(double) * 3 * (size_t)m.mesh.n_nodes);
    jamfe_state_init(&C, &m);
    jamfe_state_init(&w, &m);
    if (nbf < 0 || !xC || !xD) {
        fprintf(stderr, "snapshot: out of memory\n");
        status = 1;
        goto done;
    }
    snprintf(head, sizeof head,
             "# jamfe %s snapshot: geometry %s R %g mesh %d cell %s p %g mu %g; %d elements, %d boundary faces\n",
             JAMFE_VERSION_STRING, o.geometry, o.R, o.mesh, o.cell, o.p, o.mu, m.mesh.n_hex, nbf);
    if (o.reference) {
        char h2[1280];
        positions(&m, NULL, xC);
        snprintf(h2, sizeof h2, "%s# reference configuration (no load)\n", head);
        snprintf(path, sizeof path, "%s.dat", o.out);
        status = write_faces(path, h2, &m, bf, nbf, xC, I3, NULL, NULL, 1, &o);
        goto done;
    }
    if (o.state) {
        r = jamfe_state_read(&m, &C, o.state);
        if (r != JAMFE_OK) {
            fprintf(stderr, "snapshot: %s\n", m.msg);
            status = 1;
            goto done;
        }
    } else {
        r = jamfe_pressurise(&m, &C, o.p, anchor, NULL, NULL);
        if (r != JAMFE_OK) {
            fprintf(stderr, "snapshot: Step C: %s\n", m.msg);
            status = 3;
            goto done;
        }
    }
    positions(&m, &C, xC);
    if (o.n_modes == 0) {
        char h2[1280];
        snprintf(h2, sizeof h2, "%s# end of Step C: Fh %.9g %.9g %.9g\n", head, C.Fh[0], C.Fh[4], C.Fh[8]);
        snprintf(path, sizeof path, "%s.dat", o.out);
        status = write_faces(path, h2, &m, bf, nbf, xC, C.Fh, NULL, NULL, 1, &o);
        goto done;
    }
    for (k = 0; k < o.n_modes; k++) {
        char h2[2048];
        double F[9];
        r = jamfe_run_mode(&m, &C, o.modes[k], o.strain, o.points, NULL, NULL, NULL, &w);
        if (r != JAMFE_OK) {
            fprintf(stderr, "snapshot: %s\n", m.msg);
            status = 3;
        }
        for (i = 0; i < 9; i++) F[i] = w.H[i] + (i % 4 == 0 ? 1.0 : 0.0);
        positions(&m, &w, xD);
        snprintf(h2, sizeof h2,
                 "%s# mode %s F^d - 1 = %.6g of %.6g%s; displacement from Step C magnified %g times\n"
                 "# F %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
                 head, jamfe_mode_name(o.modes[k]), w.lambda * o.strain, o.strain,
                 r == JAMFE_OK ? "" : " (STOPPED: no convergence beyond)", o.scale, F[0], F[1], F[2], F[3], F[4], F[5],
                 F[6], F[7], F[8]);
        snprintf(path, sizeof path, "%s%s.dat", o.out, jamfe_mode_name(o.modes[k]));
        if (write_faces(path, h2, &m, bf, nbf, xC, C.Fh, xD, F, o.scale, &o)) status = 1;
    }
done:
    free(bf);
    free(xC);
    free(xD);
    jamfe_state_free(&C);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
    return status;
}
