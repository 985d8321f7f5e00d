/* jamfe_inp_write.h - write a jamfe RVE model as an Abaqus/CalculiX input
   deck (issue 8, `jamfe --export-inp FILE`). crosscheck/README.md describes
   the deck and what CalculiX makes of it. Its companion cli/jamfe_inp_read.h
   reads a user's mesh from a deck (`jamfe --mesh-file`); the two headers
   are independent: include either, or both in any order.

   Use. Include jamfe.h first (its implementation, JAMFE_IMPLEMENTATION,
   compiled into one translation unit of the program), then this header:
       #include "jamfe.h"
       #include "jamfe_inp_write.h"
       jamfe_inp_opts o = {0};   p, mu, mode, strain, increments, Fh, anchor, ...
       if (jamfe_inp_write(&model, "cell.inp", &o, msg, sizeof msg) != 0) -> msg
   There is no implementation macro: every function is static (C99, no
   state of its own), so each translation unit that includes the header
   compiles its own copy. The functions: jamfe_inp_write (the deck, written
   to FILE.tmp and renamed), and the parts it is built from, for tests:
   jamfe_inp_reach, jamfe_inp_images_build and jamfe_inp_images_free (the
   image copies and contact pairs, below).

   The deck is the very same model as jamfe's: the same nodes and elements
   (compactly numbered 1..N: CalculiX is two orders of magnitude slower with
   sparse numbers), the same periodic pairing (rep[]), the same contact
   facets, the same fibre locks and springs, Step C (gap closure under
   displacement control, then the pressure) and one Step D mode.

   Periodicity. jamfe's node map  u_n = u_rep + H (X_n - X_rep),  H = F - I,
   becomes one *EQUATION per dependent node component i:
       u_n,i - u_rep,i - sum_k D_k H_ik = 0,   D = X_n - X_rep.
   H lives on three virtual nodes V1, V2, V3 (the last three nodes): virtual
   node k carries COLUMN k of H, i.e. DOF i of node Vk is H_ik. This is the
   pairing of jamfe_homogenised_stress ([S10]: virtual point j carries H e_j,
   its reaction component i is fH_ij = sum_n f_n,i D_n,j), so the reaction
   on DOF i of Vk would be V0 P_ik. CalculiX 2.20 reports zero reactions on
   such virtual nodes, so the deck also prints the summed reactions of the
   dependent nodes (master-cell and image nodes), one set DEPk per distinct
   offset D_k = X_n - X_rep (the '** dep DEPk D ...' comment lines), and
       V0 P = sum_k S_k (x) D_k,   S_k = summed RF of DEPk.
   (D need not be a lattice vector: the staggered cell's second row is tied
   to the first by half a cell.)

   Images (the paper's super-cell, Eq. (2)). jamfe's contact search sees the
   26 periodic images x + F L of the cell as copies without DOFs. CalculiX's
   search sees only the elements of the deck, so the deck carries explicit
   image copies of the elements that the master cell's contacts can reach
   across the cell boundary (jamfe_inp_images_build). A facet f of any body,
   in any of the 27 cells, is a master face of a slave group g when it faces
   g (outward normals more than 120 degrees apart), some node of f lies
   within the reach of a node of g and in front of it, f does not lie past
   a sharp edge of g (as a jamfe slave on a sharp edge takes only facets
   along its own face: at the junction of four square fibres the diagonal
   neighbour's face starts where g ends, and CalculiX's edge tolerance made
   the corner a contact that locked the shear modes), and f is on the
   master side of their interface (below). The reach (jamfe_inp_reach) is
   the gap closed in Step C, plus the largest relative slide the mode's
   strain gives over one cell, plus the largest facet diagonal (the facet
   that holds the projection point), plus jamfe's search radius (half a
   contact element). A master face outside the master cell is a face of an
   image element: the element copied by L = A s (s in {-1, 0, 1}^3), every
   node of which is tied to its original's independent node by
       u_img,i - u_rep,i - sum_k (X_img - X_rep)_k H_ik = 0,
   which is Eq. (2), u_img - u_orig = (F - I) L, composed with Eq. (1). An
   image node that falls on a master-cell node of the same independent node
   and offset (or on another image's node) is that node, so a periodic
   body's surface stays one connected patch across the cell boundary. The
   image elements have the solid's material scaled by image_scale (1e-6):
   all their nodes are dependent, so they add no unknowns; they deform
   exactly as their originals (a rigid translation F L apart), so they add
   image_scale times their originals' stiffness, and no mass (static steps).

   Contact. Slave groups: each body's contact facets, joined across edges
   where the outward normal keeps its dominant axis and sign (+x, -x, +y,
   ...): a node on a sharp edge is a slave of each face with that face's
   tributary area only (CalculiX sums a slave node's area over the slave
   faces of its pair), as jamfe's one slave per face there; and each group
   faces one way. One node-to-surface pair per group that has master faces,
   its master surface all of them: CalculiX's slave takes the face whose
   triangle is nearest and walks over its neighbours, one contact per pair,
   as jamfe's slave takes its closest facet (a slave in two pairs would be
   counted twice where the partner's and a diagonal neighbour's faces abut).
   One pass per physical interface (default): bodies glued by the periodic
   pairing are pieces of one periodic body (the four quarter fibres of the
   square cell are one fibre), each piece at a lattice offset of its body's
   instance (jamfe_inp__classes); between two periodic bodies the higher is
   the slave, within one the instance at the lower lattice offset, so the
   slave side does not change where the interface crosses the cell
   boundary. jamfe's contact is two-pass (every facet node is a slave, both
   sides of an interface): on a matching interface each pass carries about
   half the pressure, so its interface stiffness is 2 eps_n; the one-pass
   pairs have *SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR with slope
   2 eps_n (and tension p/1000 at large clearance), *FRICTION with mu and
   the stick slope mu p / s_slip (jamfe's elastic slip s_slip at the onset
   of sliding under the pressure p; jamfe's stick stiffness follows the
   current pressure, CalculiX's is constant). With two_pass both sides are
   slaves (jamfe's passes), slope eps_n and stick slope mu p / (2 s_slip).

   Locks and springs (jamfe_rve_constrain, [S13]). The springs of jamfe's
   model (m->spring_*) are *SPRING elements in every step: SPRING1 to the
   ground, SPRING2 between two nodes, and for an affine spring (a node
   springed to another node's affine image, u_a - u_b - H (X_a - X_b)) a
   SPRING2 to an extra node whose three components are tied by equations
   to u_b + H (X_a - X_b). The locks hold in Step 1 only (jamfe's Step C1):
   a lock without master (a fibre's rotation) as *BOUNDARY at 0; a lock tied
   to the anchor (the staggered cell's second fibre) as *BOUNDARY at the
   value its tie gives, H_1 (X_node - X_anchor), since in Step 1 all of H
   is prescribed and the anchor held. Steps 2 and 3 (OP=NEW) hold only the
   anchor.

   Elements: CalculiX has no hybrid hexahedron (C3D8H is rejected as an
   unknown element type), so the deck uses C3D8 (or C3D8I, or C3D8H for
   Abaqus) as chosen by the caller. Material: CalculiX's NEO HOOKE is the same
   decoupled law as jamfe's [S5]: C10 = mu/2, D1 = 2/kappa.

   Steps: 1 = jamfe's Step C1: all of H prescribed, H_ii = closure_i (gap
   plus half the penalty overclosure at p), anchor node and locks held
   (CalculiX has no contact stabilisation: the gap must be closed under
   displacement control). 2 = Step C2: by default all of H prescribed to
   jamfe's F^h - I (CalculiX 2.20 diverged under the dead loads: its Newton
   iteration sees no stiffness on DOFs of nodes that belong to no element
   and are only reached through equations, the same reason it reports zero
   reactions there), so the stress CalculiX reaches is compared with
   s^C = -p I; with force_control (JAMFE_INP_FORCE=1, for Abaqus) the lower
   triangle of H is held at 0 and the dead loads -p V0 act on DOF i of Vi,
   as in jamfe. 3 = Step D: all nine H_ij prescribed to F^d . F^h - I, with
   F^h the jamfe Step C result passed in (Fh: NULL -> estimated from the
   closure). Numbers are written with 13 significant digits: CalculiX
   rejects longer real fields ("*ERROR reading *BOUNDARY" for a
   23-character number). */
#ifndef JAMFE_INP_WRITE_H
#define JAMFE_INP_WRITE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <errno.h>
#include <stdarg.h>

typedef struct jamfe_inp_opts {
    double p;          /* Step C pressure */
    double mu;         /* friction coefficient */
    int mode;          /* Step D mode 3 i + j (-1: no Step D) */
    double strain;     /* its final F^d_ij - delta_ij */
    int increments;    /* largest Step D increment = 1 / increments */
    const char *element; /* "C3D8" (default), "C3D8I", "C3D8H" (Abaqus only) */
    const double *Fh;  /* F^h of jamfe's Step C (row-major), or NULL */
    int anchor;        /* jamfe's anchor node (held in every step; the locks' master) */
    int no_images;     /* 1: no image copies (the master cell's contacts only) */
    double image_scale; /* material of the image elements = solid x image_scale (0: 1e-6) */
    double reach;      /* image facets copied within this distance (0: jamfe_inp_reach) */
    const char *title; /* comment line (the command), or NULL */
    int force_control; /* Step 2 as dead loads -p V0 (Abaqus; CalculiX 2.20 diverges) instead of
                          prescribing F^h (needs Fh) */
    int two_pass;      /* 1: both sides of every interface are slaves (jamfe's two passes), slope eps_n;
                          0 (default): one pass, slope 2 eps_n */
    double spring_scale; /* the springs' stiffness = jamfe's x spring_scale (0: 1) */
} jamfe_inp_opts;

/* The image copies and contact pairs of a deck (jamfe_inp_images_build).
   Image index img = (s0 + 1) + 3 (s1 + 1) + 9 (s2 + 1) for the shift
   L = A s, s in {-1, 0, 1}^3 (13: the master cell), as jamfe's search. */
typedef struct jamfe_inp_images {
    double reach;      /* the distance used (0: no images) */
    int n_nodes;       /* new image nodes (an image that falls on a master-cell node of the
                          same independent node and offset is that node) */
    int *node, *img;   /* [n_nodes] original jamfe node and image */
    double *X;         /* [3 n_nodes] reference positions X_node + L */
    int n_hex;         /* image elements */
    int *hex;          /* [8 n_hex] their nodes: < mesh.n_nodes a master-cell node, else
                          mesh.n_nodes + image node */
    int *hex_orig, *hex_img; /* [n_hex] original element and image */
    int n_groups;      /* slave surfaces: a body's facets, split at sharp edges */
    int *group_body;   /* [n_groups] */
    int *gstart, *gfacet; /* facets of group g: gfacet[gstart[g] .. gstart[g + 1] - 1] */
    int n_surf;        /* master surfaces: one connected patch each, one contact pair each */
    int *surf_group;   /* [n_surf] the slave group of its pair */
    int *sstart;       /* [n_surf + 1] faces of master surface s: sstart[s] .. sstart[s + 1] - 1 */
    int *sfacet, *simg; /* jamfe facet and image of each master face */
    int *selem;        /* its element in the deck, 0-based: < mesh.n_hex an original, else
                          mesh.n_hex + image element */
} jamfe_inp_images;

static void jamfe_inp_images_free(jamfe_inp_images *im)
{
    free(im->node);
    free(im->img);
    free(im->X);
    free(im->hex);
    free(im->hex_orig);
    free(im->hex_img);
    free(im->group_body);
    free(im->gstart);
    free(im->gfacet);
    free(im->surf_group);
    free(im->sstart);
    free(im->sfacet);
    free(im->simg);
    free(im->selem);
    memset(im, 0, sizeof *im);
}

/* The lattice shift L = A s of image img. */
static void jamfe_inp__shift(const jamfe_model *m, int img, double L[3])
{
    int s0 = img % 3 - 1, s1 = (img / 3) % 3 - 1, s2 = img / 9 - 1, i;
    for (i = 0; i < 3; i++) L[i] = s0 * m->A[3 * i] + s1 * m->A[3 * i + 1] + s2 * m->A[3 * i + 2];
}

/* Largest diagonal of a contact facet (reference). */
static double jamfe_inp__facet_diam(const jamfe_model *m)
{
    double h = 0;
    int f, a, k;
    for (f = 0; f < m->n_facets; f++)
        for (a = 0; a < 2; a++) {
            const double *x = m->mesh.X + 3 * (size_t)m->facet[4 * f + a], *y = m->mesh.X + 3 * (size_t)m->facet[4 * f + a + 2];
            double d = 0;
            for (k = 0; k < 3; k++) d += (x[k] - y[k]) * (x[k] - y[k]);
            if (sqrt(d) > h) h = sqrt(d);
        }
    return h;
}

/* The reach of the image copies for a mode of this strain: the gap closed
   in Step C (the closure along each lattice vector), the largest relative
   slide over one cell (|strain| (|a_1| + |a_2| + |a_3|)), the largest facet
   diagonal and jamfe's search radius (half a contact element). */
static double jamfe_inp_reach(const jamfe_model *m, double strain)
{
    double g = 0, a = 0;
    int k;
    for (k = 0; k < 3; k++) {
        double l = sqrt(m->A[k] * m->A[k] + m->A[3 + k] * m->A[3 + k] + m->A[6 + k] * m->A[6 + k]);
        if (fabs(m->closure[k]) * l > g) g = fabs(m->closure[k]) * l;
        a += l;
    }
    return g + fabs(strain) * a + jamfe_inp__facet_diam(m) + 0.5 * m->h_contact;
}

/* ptr = realloc(ptr, count elements of type), or goto oom (ptr kept). */
#define JAMFE_INP__GROW(ptr, type, count)                                            \
    do {                                                                             \
        type *jamfe_inp__t = (type *)realloc((ptr), sizeof(type) * (size_t)(count)); \
        if (!jamfe_inp__t) goto oom;                                                 \
        (ptr) = jamfe_inp__t;                                                        \
    } while (0)

#ifndef JAMFE_INP_READ_H /* its reader companion has the same: the header included first defines it */
/* The root of a's set in the union-find forest u (paths halved). */
static int jamfe_inp__root(int *u, int a)
{
    while (u[a] != a) a = u[a] = u[u[a]];
    return a;
}
#endif

/* Union of the sets of a and b (smaller root kept). */
static void jamfe_inp__union(int *uf, int a, int b)
{
    a = jamfe_inp__root(uf, a);
    b = jamfe_inp__root(uf, b);
    if (a != b) uf[a < b ? b : a] = a < b ? a : b;
}

/* Edges (node pair, item) sorted by nodes, for joining items that share an edge. */
typedef struct jamfe_inp__edge {
    int a, b, item;
} jamfe_inp__edge;

static int jamfe_inp__edge_cmp(const void *p, const void *q)
{
    const jamfe_inp__edge *x = (const jamfe_inp__edge *)p, *y = (const jamfe_inp__edge *)q;
    if (x->a != y->a) return x->a < y->a ? -1 : 1;
    if (x->b != y->b) return x->b < y->b ? -1 : 1;
    return x->item < y->item ? -1 : x->item > y->item;
}

/* Join the quadrilaterals quad[4 i] (n of them) of the same class cls[i]
   that share an edge into the sets of the union-find uf[n]. */
static int jamfe_inp__join(const int *quad, int n, const int *cls, int *uf)
{
    jamfe_inp__edge *e = (jamfe_inp__edge *)malloc(sizeof *e * 4 * ((size_t)n + 1));
    int i, a;
    if (!e) return -1;
    for (i = 0; i < n; i++) {
        uf[i] = i;
        for (a = 0; a < 4; a++) {
            int p = quad[4 * i + a], q = quad[4 * i + (a + 1) % 4];
            e[4 * i + a].a = p < q ? p : q;
            e[4 * i + a].b = p < q ? q : p;
            e[4 * i + a].item = i;
        }
    }
    qsort(e, 4 * (size_t)n, sizeof *e, jamfe_inp__edge_cmp);
    for (i = 1; i < 4 * n; i++) {
        int x = e[i - 1].item, y = e[i].item;
        if (e[i].a != e[i - 1].a || e[i].b != e[i - 1].b) continue;
        if (cls[x] != cls[y]) continue;
        jamfe_inp__union(uf, x, y);
    }
    free(e);
    return 0;
}

/* The offset of a point from its independent node in lattice coordinates,
   t = A^-1 (X - X_r + L) (L may be NULL). With jamfe's own cells t is an
   integer vector; a cell whose rows are tied to each other through the
   node map (a primitive lattice inside the rectangular cell) has fractions. */
static void jamfe_inp__offset(const double Ai[9], const double X[3], const double Xr[3], const double L[3], double t[3])
{
    int k;
    double d[3];
    for (k = 0; k < 3; k++) d[k] = X[k] - Xr[k] + (L ? L[k] : 0);
    for (k = 0; k < 3; k++) t[k] = Ai[3 * k] * d[0] + Ai[3 * k + 1] * d[1] + Ai[3 * k + 2] * d[2];
}

static int jamfe_inp__same3(const double a[3], const double b[3])
{
    return fabs(a[0] - b[0]) < 1e-6 && fabs(a[1] - b[1]) < 1e-6 && fabs(a[2] - b[2]) < 1e-6;
}

/* Periodic classes of the bodies. Bodies glued by the periodic pairing are
   pieces of one periodic body (the four quarter fibres of the square cell
   are one fibre, cut by the cell boundary); piece b lies in the instance of
   its class at lattice offset off[b] (lattice coordinates), and a class is
   its own continuation along the axes in mask (a layer along x and z, a
   prismatic fibre along z). Returns 0, or -1 (memory). */
typedef struct jamfe_inp__bclass {
    int cls, mask; /* class (its first body); bits 0..2: repeats itself along a_1, a_2, a_3 */
    double off[3];
} jamfe_inp__bclass;

static int jamfe_inp__classes(const jamfe_model *m, const double Ai[9], jamfe_inp__bclass *bc)
{
    const jamfe_mesh *me = &m->mesh;
    int nb = me->n_bodies, nn = me->n_nodes, *nbody, b, n, k, changed;
    nbody = (int *)malloc(sizeof(int) * ((size_t)nn + 1));
    if (!nbody) return -1;
    for (n = 0; n < nn; n++) nbody[n] = -1;
    for (n = 0; n < me->n_hex; n++)
        for (k = 0; k < 8; k++) nbody[me->hex[8 * n + k]] = me->body[n];
    for (b = 0; b < nb; b++) bc[b].cls = -1, bc[b].mask = 0;
    for (b = 0; b < nb; b++) {
        if (bc[b].cls >= 0) continue;
        bc[b].cls = b;
        bc[b].off[0] = bc[b].off[1] = bc[b].off[2] = 0;
        do { /* spread the offsets over the ties (a few passes: few bodies) */
            changed = 0;
            for (n = 0; n < nn; n++) {
                int r = m->rep[n], bn = nbody[n], br = nbody[r];
                double t[3];
                if (r == n || bn < 0 || br < 0) continue;
                jamfe_inp__offset(Ai, me->X + 3 * (size_t)n, me->X + 3 * (size_t)r, NULL, t);
                if (bc[br].cls == b && bc[bn].cls < 0) {
                    bc[bn].cls = b;
                    for (k = 0; k < 3; k++) bc[bn].off[k] = bc[br].off[k] + t[k];
                    changed = 1;
                } else if (bc[bn].cls == b && bc[br].cls < 0) {
                    bc[br].cls = b;
                    for (k = 0; k < 3; k++) bc[br].off[k] = bc[bn].off[k] - t[k];
                    changed = 1;
                } else if (bc[bn].cls == b && bc[br].cls == b) {
                    for (k = 0; k < 3; k++) /* a tie that closes on the class: it repeats itself along k */
                        if (fabs(bc[br].off[k] + t[k] - bc[bn].off[k]) > 1e-6) bc[b].mask |= 1 << k;
                }
            }
        } while (changed);
    }
    for (b = 0; b < nb; b++) bc[b].mask = bc[bc[b].cls].mask;
    free(nbody);
    return 0;
}

/* Is the facet of body j in image img on the master side of its interface
   with the slave body b? One pass per physical interface, the same side all
   along it: between two classes the higher class is the slave; within a
   class the instance at the lower lattice offset (the offsets compared
   after the axes along which the class repeats itself, in the image order:
   z first, then y, then x); the same instance is the body's own surface.
   two_pass: every other instance. */
static int jamfe_inp__master_side(const jamfe_inp__bclass *bc, int b, int j, int img, int two_pass)
{
    double d[3];
    int k;
    if (bc[b].cls != bc[j].cls) return two_pass || bc[b].cls > bc[j].cls;
    d[0] = img % 3 - 1, d[1] = (img / 3) % 3 - 1, d[2] = img / 9 - 1;
    for (k = 0; k < 3; k++) {
        d[k] += bc[j].off[k] - bc[b].off[k];
        if ((bc[b].mask & (1 << k)) || fabs(d[k]) < 1e-6) d[k] = 0;
    }
    if (two_pass) return d[0] != 0 || d[1] != 0 || d[2] != 0;
    if (d[2] != 0) return d[2] > 0;
    if (d[1] != 0) return d[1] > 0;
    return d[0] > 0;
}

/* Slave groups, master faces within reach, image elements and master
   surfaces of the deck (see the header comment). reach <= 0: no images
   (the master cell's faces of the lower bodies only). Returns 0, or -1
   with msg (memory). */
static int jamfe_inp_images_build(const jamfe_model *m, double reach, int two_pass, jamfe_inp_images *im, char *msg,
                                  size_t len)
{
    const jamfe_mesh *me = &m->mesh;
    int nf = m->n_facets, nn = me->n_nodes, ne = me->n_hex, f, g, G, img, k, a, i, rc = -1;
    int nhit = 0, caph = 0, capn = 0, capx = 0, *hit = NULL; /* hits: (group, facet, image) */
    int nch = 0, capc = 0; /* chain entries (next, offset code, deck node) in rlist */
    int *uf = NULL, *emap = NULL, *nmap = NULL, *rstart = NULL, *rlist = NULL;
    jamfe_inp__bclass *bcls = NULL;
    int *fgrp = NULL, nsharp = 0, capsh = 0; /* group of each facet; sharp edges */
    double *sharp = NULL;                     /* [7 nsharp] mid-point, outward direction, group */
    double *rD = NULL; /* [3 nch] the offset of each chain entry */
    double *cen = NULL, *nor = NULL, *gbox = NULL, AL[27][3], Ai[9];
    memset(im, 0, sizeof *im);
    im->reach = reach;
    cen = (double *)malloc(sizeof(double) * 3 * ((size_t)nf + 1));
    nor = (double *)malloc(sizeof(double) * 3 * ((size_t)nf + 1));
    uf = (int *)malloc(sizeof(int) * ((size_t)nf + 1));
    im->gstart = (int *)malloc(sizeof(int) * ((size_t)nf + 2));
    im->gfacet = (int *)malloc(sizeof(int) * ((size_t)nf + 1));
    im->group_body = (int *)malloc(sizeof(int) * ((size_t)nf + 1));
    emap = (int *)malloc(sizeof(int) * 27 * ((size_t)ne + 1));
    nmap = (int *)malloc(sizeof(int) * 27 * ((size_t)nn + 1));
    rstart = (int *)malloc(sizeof(int) * ((size_t)nn + 1));
    if (!cen || !nor || !uf || !im->gstart || !im->gfacet || !im->group_body || !emap || !nmap || !rstart)
        goto oom;
    for (img = 0; img < 27; img++) jamfe_inp__shift(m, img, AL[img]);
    jamfe_inv3(m->A, Ai);
    bcls = (jamfe_inp__bclass *)malloc(sizeof *bcls * ((size_t)me->n_bodies + 1));
    if (!bcls || jamfe_inp__classes(m, Ai, bcls)) goto oom;
    /* facet centroids and outward unit normals (reference) */
    for (f = 0; f < nf; f++) {
        const int *v = m->facet + 4 * f;
        double d1[3], d2[3], l;
        for (k = 0; k < 3; k++) {
            cen[3 * f + k] = 0;
            for (a = 0; a < 4; a++) cen[3 * f + k] += 0.25 * me->X[3 * (size_t)v[a] + k];
            d1[k] = me->X[3 * (size_t)v[2] + k] - me->X[3 * (size_t)v[0] + k];
            d2[k] = me->X[3 * (size_t)v[3] + k] - me->X[3 * (size_t)v[1] + k];
        }
        nor[3 * f] = d1[1] * d2[2] - d1[2] * d2[1];
        nor[3 * f + 1] = d1[2] * d2[0] - d1[0] * d2[2];
        nor[3 * f + 2] = d1[0] * d2[1] - d1[1] * d2[0];
        l = sqrt(nor[3 * f] * nor[3 * f] + nor[3 * f + 1] * nor[3 * f + 1] + nor[3 * f + 2] * nor[3 * f + 2]);
        for (k = 0; k < 3; k++) nor[3 * f + k] /= l > 0 ? l : 1;
    }
    /* slave groups: a body's facets joined across edges when their outward
       normals have the same dominant axis and sign (+x, -x, +y, ...). A node
       on a sharp edge is then a slave of each face with that face's area
       only, as jamfe's slaves; and each group faces one way, so that its
       master surface (below) has no piece across the way (CalculiX's search
       starts at the nearest master triangle and walks over its neighbours) */
    {
        int *cls = (int *)malloc(sizeof(int) * ((size_t)nf + 1)), r2;
        if (!cls) goto oom;
        for (f = 0; f < nf; f++) {
            int kk = 0;
            for (k = 1; k < 3; k++)
                if (fabs(nor[3 * f + k]) > fabs(nor[3 * f + kk])) kk = k;
            cls[f] = 2 * kk + (nor[3 * f + kk] < 0);
        }
        r2 = jamfe_inp__join(m->facet, nf, cls, uf);
        free(cls);
        if (r2) goto oom;
    }
    /* (facets of two bodies share no node: a group is one body's) */
    {
        int *gid = fgrp = (int *)malloc(sizeof(int) * ((size_t)nf + 1)), *fill;
        if (!gid) goto oom;
        for (f = 0; f < nf; f++) gid[f] = -1;
        for (f = 0; f < nf; f++) {
            int r = jamfe_inp__root(uf, f);
            if (gid[r] < 0) {
                gid[r] = im->n_groups;
                im->group_body[im->n_groups++] = m->facet_body[f];
            }
            gid[f] = gid[r];
        }
        memset(im->gstart, 0, sizeof(int) * ((size_t)im->n_groups + 1));
        for (f = 0; f < nf; f++) im->gstart[gid[f] + 1]++;
        for (G = 0; G < im->n_groups; G++) im->gstart[G + 1] += im->gstart[G];
        fill = (int *)calloc((size_t)im->n_groups + 1, sizeof(int));
        if (!fill) goto oom;
        for (f = 0; f < nf; f++) im->gfacet[im->gstart[gid[f]] + fill[gid[f]]++] = f;
        free(fill);
    }
    /* the sharp edges of each group: where it meets a facet of its body of
       another group with a normal more than 60 degrees apart (the corner of a
       square fibre), as mid-point, outward in-plane direction (off the
       group across the edge) and group */
    {
        jamfe_inp__edge *e = (jamfe_inp__edge *)malloc(sizeof *e * 4 * ((size_t)nf + 1));
        if (!e) goto oom;
        for (f = 0; f < nf; f++)
            for (a = 0; a < 4; a++) {
                int p = m->facet[4 * f + a], q = m->facet[4 * f + (a + 1) % 4];
                e[4 * f + a].a = p < q ? p : q;
                e[4 * f + a].b = p < q ? q : p;
                e[4 * f + a].item = f;
            }
        qsort(e, 4 * (size_t)nf, sizeof *e, jamfe_inp__edge_cmp);
        for (i = 1; i < 4 * nf; i++) {
            int f1 = e[i - 1].item, f2 = e[i].item, w;
            if (e[i].a != e[i - 1].a || e[i].b != e[i - 1].b || fgrp[f1] == fgrp[f2]) continue;
            if (nor[3 * f1] * nor[3 * f2] + nor[3 * f1 + 1] * nor[3 * f2 + 1] + nor[3 * f1 + 2] * nor[3 * f2 + 2] > 0.5) continue;
            for (w = 0; w < 2; w++) {
                int ff = w ? f2 : f1;
                const double *A = me->X + 3 * (size_t)e[i].a, *B = me->X + 3 * (size_t)e[i].b, *n0 = nor + 3 * ff;
                double ed[3], v[3], l = 0, dv = 0, nv = 0, *sh;
                if (nsharp == capsh) {
                    capsh = capsh ? 2 * capsh : 32;
                    if (!(sh = (double *)realloc(sharp, sizeof(double) * 7 * (size_t)capsh))) {
                        free(e);
                        goto oom;
                    }
                    sharp = sh;
                }
                sh = sharp + 7 * nsharp;
                for (k = 0; k < 3; k++) {
                    ed[k] = B[k] - A[k];
                    l += ed[k] * ed[k];
                    sh[k] = 0.5 * (A[k] + B[k]);
                    v[k] = sh[k] - cen[3 * ff + k];
                }
                l = sqrt(l);
                for (k = 0; k < 3; k++) ed[k] /= l > 0 ? l : 1;
                for (k = 0; k < 3; k++) dv += v[k] * ed[k], nv += v[k] * n0[k];
                for (k = 0; k < 3; k++) sh[3 + k] = v[k] - dv * ed[k] - nv * n0[k];
                l = sqrt(sh[3] * sh[3] + sh[4] * sh[4] + sh[5] * sh[5]);
                for (k = 0; k < 3; k++) sh[3 + k] /= l > 0 ? l : 1;
                sh[6] = fgrp[ff];
                nsharp++;
            }
        }
        free(e);
    }
    gbox = (double *)malloc(sizeof(double) * 6 * ((size_t)im->n_groups + 1));
    if (!gbox) goto oom;
    for (G = 0; G < im->n_groups; G++) {
        for (k = 0; k < 3; k++) gbox[6 * G + k] = 1e300, gbox[6 * G + 3 + k] = -1e300;
        for (i = im->gstart[G]; i < im->gstart[G + 1]; i++)
            for (a = 0; a < 4; a++)
                for (k = 0; k < 3; k++) {
                    double x = me->X[3 * (size_t)m->facet[4 * im->gfacet[i] + a] + k];
                    if (x < gbox[6 * G + k]) gbox[6 * G + k] = x;
                    if (x > gbox[6 * G + 3 + k]) gbox[6 * G + 3 + k] = x;
                }
    }
    /* master faces of each group: a facet of another fibre instance that
       faces one of the group's facets (normals more than 120 degrees apart)
       with a node within the reach of one of its nodes, in front of it, on
       the master side of their interface (jamfe_inp__classes);
       reach < 0: no images, the master cell's faces within -reach */
    for (G = 0; G < im->n_groups; G++) {
        int b = im->group_body[G];
        double rr = fabs(reach);
        for (f = 0; f < nf; f++) {
            int j = m->facet_body[f];
            for (img = 0; img < 27; img++) {
                const double *L = AL[img];
                int ok = 0;
                if (!jamfe_inp__master_side(bcls, b, j, img, two_pass)) continue;
                if (reach <= 0 && img != 13) continue;
                { /* not past a sharp edge of the group: jamfe's slave on a sharp edge
                     takes a master face only if it extends along the slave's own face
                     (at the junction of four square fibres the diagonal neighbour's
                     face starts where the slave's face ends) */
                    const double *xa = me->X + 3 * (size_t)m->facet[4 * f], *xc = me->X + 3 * (size_t)m->facet[4 * f + 2];
                    double diag = sqrt((xc[0] - xa[0]) * (xc[0] - xa[0]) + (xc[1] - xa[1]) * (xc[1] - xa[1]) +
                                       (xc[2] - xa[2]) * (xc[2] - xa[2]));
                    int q, past = 0;
                    for (q = 0; q < nsharp && !past; q++) {
                        const double *sh = sharp + 7 * q;
                        if ((int)sh[6] != G) continue;
                        past = (cen[3 * f] + L[0] - sh[0]) * sh[3] + (cen[3 * f + 1] + L[1] - sh[1]) * sh[4] +
                                   (cen[3 * f + 2] + L[2] - sh[2]) * sh[5] >
                               0.1 * diag;
                    }
                    if (past) continue;
                }
                {
                    for (a = 0; a < 4 && !ok; a++) { /* a node in the group's box grown by the reach */
                        int in = 1;
                        for (k = 0; k < 3; k++) {
                            double x = me->X[3 * (size_t)m->facet[4 * f + a] + k] + L[k];
                            if (x < gbox[6 * G + k] - rr || x > gbox[6 * G + 3 + k] + rr) in = 0;
                        }
                        ok = in;
                    }
                    if (!ok) continue;
                    ok = 0;
                    for (i = im->gstart[G]; i < im->gstart[G + 1] && !ok; i++) {
                        int s, t;
                        const double *ng;
                        g = im->gfacet[i];
                        ng = nor + 3 * g;
                        if (nor[3 * f] * ng[0] + nor[3 * f + 1] * ng[1] + nor[3 * f + 2] * ng[2] > -0.5) continue;
                        for (t = 0; t < 4 && !ok; t++) {
                            const double *xs = me->X + 3 * (size_t)m->facet[4 * g + t];
                            for (s = 0; s < 4 && !ok; s++) {
                                const double *xm = me->X + 3 * (size_t)m->facet[4 * f + s];
                                double d[3], dd = 0;
                                for (k = 0; k < 3; k++) {
                                    d[k] = xm[k] + L[k] - xs[k];
                                    dd += d[k] * d[k];
                                }
                                if (dd < rr * rr && d[0] * ng[0] + d[1] * ng[1] + d[2] * ng[2] > -0.25 * rr) ok = 1;
                            }
                        }
                    }
                }
                if (!ok) continue;
                if (nhit == capx) {
                    capx = capx ? 2 * capx : 64;
                    JAMFE_INP__GROW(hit, int, 3 * capx);
                }
                hit[3 * nhit] = G;
                hit[3 * nhit + 1] = f;
                hit[3 * nhit + 2] = img;
                nhit++;
            }
        }
    }
    /* image elements and nodes. A point of the super-cell is its independent
       node r and its lattice offset t (X - X_r = A t): the chain of r lists
       the deck nodes known for each t, the master-cell nodes first, so that
       an image node that is a master-cell node, or another image's node, is
       that node (the patches of a surface then join across the cell boundary) */
    for (i = 0; i < nn; i++) rstart[i] = -1; /* chain heads */
    for (i = 0; i < nn; i++) {
        int r = m->rep[i];
        if (nch == capc) {
            capc = capc ? 2 * capc : 64;
            JAMFE_INP__GROW(rlist, int, 2 * capc);
            JAMFE_INP__GROW(rD, double, 3 * capc);
        }
        rlist[2 * nch] = rstart[r];
        rlist[2 * nch + 1] = i;
        jamfe_inp__offset(Ai, me->X + 3 * (size_t)i, me->X + 3 * (size_t)r, NULL, rD + 3 * nch);
        rstart[r] = nch++;
    }
    for (k = 0; k < 27 * ne; k++) emap[k] = -1;
    for (k = 0; k < 27 * nn; k++) nmap[k] = -1;
    for (k = 0; k < nhit; k++) {
        int e = m->facet_hex[2 * hit[3 * k + 1]], node8[8], orig = 1;
        img = hit[3 * k + 2];
        if (img == 13 || emap[27 * e + img] != -1) continue;
        for (a = 0; a < 8; a++) {
            int n = me->hex[8 * e + a], r = m->rep[n], q;
            if (nmap[27 * n + img] < 0) {
                double t[3];
                jamfe_inp__offset(Ai, me->X + 3 * (size_t)n, me->X + 3 * (size_t)r, AL[img], t);
                for (q = rstart[r]; q >= 0; q = rlist[2 * q])
                    if (jamfe_inp__same3(rD + 3 * q, t)) break;
                if (q >= 0) {
                    nmap[27 * n + img] = rlist[2 * q + 1];
                } else {
                    if (im->n_nodes == capn) {
                        capn = capn ? 2 * capn : 64;
                        JAMFE_INP__GROW(im->node, int, capn);
                        JAMFE_INP__GROW(im->img, int, capn);
                        JAMFE_INP__GROW(im->X, double, 3 * capn);
                    }
                    im->node[im->n_nodes] = n;
                    im->img[im->n_nodes] = img;
                    for (q = 0; q < 3; q++) im->X[3 * im->n_nodes + q] = me->X[3 * (size_t)n + q] + AL[img][q];
                    nmap[27 * n + img] = nn + im->n_nodes++;
                    if (nch == capc) {
                        capc = capc ? 2 * capc : 64;
                        JAMFE_INP__GROW(rlist, int, 2 * capc);
                        JAMFE_INP__GROW(rD, double, 3 * capc);
                    }
                    rlist[2 * nch] = rstart[r];
                    rlist[2 * nch + 1] = nmap[27 * n + img];
                    memcpy(rD + 3 * nch, t, sizeof t);
                    rstart[r] = nch++;
                }
            }
            node8[a] = nmap[27 * n + img];
            orig &= node8[a] < nn;
        }
        if (orig) { /* the image is an element of the master cell (a cell that repeats a body) */
            int e2;
            for (e2 = 0; e2 < ne; e2++) {
                int same = 1;
                for (a = 0; a < 8 && same; a++) same = me->hex[8 * e2 + a] == node8[a];
                if (same) break;
            }
            if (e2 < ne) {
                emap[27 * e + img] = -2 - e2; /* <= -2: that original element */
                continue;
            }
        }
        if (im->n_hex == caph) {
            caph = caph ? 2 * caph : 64;
            JAMFE_INP__GROW(im->hex_orig, int, caph);
            JAMFE_INP__GROW(im->hex_img, int, caph);
            JAMFE_INP__GROW(im->hex, int, 8 * caph);
        }
        memcpy(im->hex + 8 * im->n_hex, node8, sizeof node8);
        im->hex_orig[im->n_hex] = e;
        im->hex_img[im->n_hex] = img;
        emap[27 * e + img] = im->n_hex++;
    }
    /* master surfaces: one per slave group, all its master faces (the hits
       are in group order). Not one per connected patch: a slave node in two
       pairs is in contact in both, and where two patches abut (the faces of
       the partner fibre and of the diagonal one, in one plane, at the
       junction of four square fibres) it would be counted twice; jamfe's
       slave takes the one closest facet, as CalculiX's slave does within
       one surface. The image nodes shared with the master cell make each
       periodic body's part of the surface one connected patch, so the walk
       from the nearest triangle stays on it across the cell boundary. */
    im->sstart = (int *)malloc(sizeof(int) * ((size_t)nhit + 2));
    im->surf_group = (int *)malloc(sizeof(int) * ((size_t)nhit + 1));
    im->sfacet = (int *)malloc(sizeof(int) * ((size_t)nhit + 1));
    im->simg = (int *)malloc(sizeof(int) * ((size_t)nhit + 1));
    im->selem = (int *)malloc(sizeof(int) * ((size_t)nhit + 1));
    if (!im->sstart || !im->surf_group || !im->sfacet || !im->simg || !im->selem) goto oom;
    for (k = 0; k < nhit; k++) {
        int e;
        if (k == 0 || hit[3 * k] != hit[3 * (k - 1)]) {
            im->sstart[im->n_surf] = k;
            im->surf_group[im->n_surf++] = hit[3 * k];
        }
        f = hit[3 * k + 1];
        img = hit[3 * k + 2];
        e = m->facet_hex[2 * f];
        im->sfacet[k] = f;
        im->simg[k] = img;
        im->selem[k] = img == 13 ? e : emap[27 * e + img] <= -2 ? -2 - emap[27 * e + img] : ne + emap[27 * e + img];
    }
    im->sstart[im->n_surf] = nhit;
    rc = 0;
    goto done;
oom:
    snprintf(msg, len, "export-inp: out of memory");
    jamfe_inp_images_free(im);
done:
    free(hit);
    free(uf);
    free(emap);
    free(nmap);
    free(rstart);
    free(rlist);
    free(cen);
    free(nor);
    free(gbox);
    free(bcls);
    free(rD);
    free(fgrp);
    free(sharp);
    return rc;
}

/* Node list in rows of 16 (Abaqus allows at most 16 entries a line). */
static void jamfe_inp__list(FILE *f, const int *v, int n)
{
    int i;
    for (i = 0; i < n; i++) fprintf(f, "%d%s", v[i], (i % 16 == 15 || i == n - 1) ? "\n" : ", ");
}

/* A real number for a data line, always with a decimal point or an
   exponent (CalculiX took the line "10000" under *SPRING for no data). */
static const char *jamfe_inp__real_str(double v, char buf[32])
{
    snprintf(buf, 32, "%.13g", v);
    if (!strpbrk(buf, ".eEn")) strcat(buf, ".");
    return buf;
}

/* CalculiX's time incrementation in every step: 12 iterations before it
   judges the convergence rate (default 4), 20 before it cuts back on a slow
   one (8), at most 80 (16), 10 cutbacks (5). With the defaults CalculiX
   cut the two-pass staggered R = 0 zx deck in 100 increments below the
   minimum increment at F^d - 1 = 2.3e-4 (the contact status of a few slaves
   alternating between iterations); with these it runs to 0.01. (8/16/50/10
   stopped at 0.0033; 20/30/200/20 also ran, but took 45 s instead of 16 s
   on the square R = t/2 shear decks, 4 s with the defaults.) */
#define JAMFE_INP__CONTROLS "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n12, 20, 9, 80, 10, 4, , 10\n"

/* Summed reactions of the dependent-node sets DEP1 .. DEPn (one total line per set). */
static void jamfe_inp__rfsets(FILE *f, int nsets)
{
    int k;
    for (k = 0; k < nsets; k++) fprintf(f, "*NODE PRINT, NSET=DEP%d, TOTALS=ONLY\nRF\n", k + 1);
}

/* One *EQUATION per component c: u_node,c - u_rep,c - sum_k D_k H_ck = 0
   (deck numbers; virtual node k + 1 = v1 + k carries column k of H). */
static void jamfe_inp__tie(FILE *f, int node, int rep, const double D[3], int v1)
{
    int c, k, nt = 2;
    for (k = 0; k < 3; k++) nt += D[k] != 0;
    for (c = 0; c < 3; c++) {
        int t = 2;
        fprintf(f, "*EQUATION\n%d\n%d, %d, 1., %d, %d, -1.", nt, node, c + 1, rep, c + 1);
        for (k = 0; k < 3; k++) {
            if (D[k] == 0) continue;
            fprintf(f, "%s%d, %d, %.13g", t % 4 == 0 ? "\n" : ", ", v1 + k, c + 1, -D[k]);
            t++;
        }
        fprintf(f, "\n");
    }
}

/* Writes the deck; returns 0, or -1 with msg (I/O, memory, a model the
   deck cannot express). */
static int jamfe_inp_write(const jamfe_model *m, const char *path, const jamfe_inp_opts *o, char *msg, size_t len)
{
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, ne = me->n_hex, i, k, b, rc = -1, ni, nh, naux = 0, v1, anchor;
    double Fh[9], scale = o->image_scale > 0 ? o->image_scale : 1e-6, tiny;
    double G = m->mat.E / (2 * (1 + m->mat.nu)), K = m->mat.E / (3 * (1 - 2 * m->mat.nu));
    const char *el = o->element && o->element[0] ? o->element : "C3D8";
    int mi = o->mode >= 0 ? o->mode / 3 : -1, mj = o->mode >= 0 ? o->mode % 3 : -1;
    int *lists = NULL, *aux = NULL, nsets = 0, capset = 0;
    double *setD = NULL;
    jamfe_inp_images im;
    const int *fh = m->facet_hex;
    FILE *f = NULL;
    char tmp[4096];

    memset(&im, 0, sizeof im);
    if (!m->periodic) {
        snprintf(msg, len, "export-inp: the model is not a periodic cell");
        return -1;
    }
    anchor = o->anchor;
    if (anchor < 0 || anchor >= nn || m->rep[anchor] != anchor) {
        snprintf(msg, len, "export-inp: anchor node %d is not an independent node", anchor);
        return -1;
    }
    for (k = 0; k < m->n_locks; k++)
        if (m->lock_master[k] >= 0 && m->lock_master[k] != anchor) {
            snprintf(msg, len, "export-inp: lock %d follows node %d, not the anchor %d (not expressible as a Step 1 *BOUNDARY)",
                     k, m->lock_master[k], anchor);
            return -1;
        }
    tiny = 1e-12 * (fabs(m->A[0]) + fabs(m->A[4]) + fabs(m->A[8]));
    for (i = 0; i < 9; i++) Fh[i] = o->Fh ? o->Fh[i] : (i % 4 == 0 ? 1.0 + m->closure[i / 4] : 0.0);
    if (m->n_facets > 0 && me->n_bodies > 0 &&
        jamfe_inp_images_build(m, (o->no_images ? -1.0 : 1.0) * (o->reach > 0 ? o->reach : jamfe_inp_reach(m, o->strain)),
                               o->two_pass, &im, msg,
                               len) != 0)
        return -1;
    ni = im.n_nodes;
    nh = im.n_hex;
    aux = (int *)malloc(sizeof(int) * ((size_t)m->n_springs + 1)); /* deck node of each affine spring's far end */
    if (!aux) goto oom;
    for (i = 0; i < m->n_springs; i++) aux[i] = m->spring_node[i][1] >= 0 && m->spring_affine[i] ? nn + ni + 1 + naux++ : 0;
    v1 = nn + ni + naux + 1; /* virtual nodes v1, v1 + 1, v1 + 2 */

    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "w");
    if (!f) {
        snprintf(msg, len, "export-inp: cannot write %.200s", tmp);
        goto fail;
    }
    fprintf(f, "** jamfe %s RVE deck (cli/jamfe_inp_write.h; crosscheck/README.md)\n", JAMFE_VERSION_STRING);
    if (o->title) fprintf(f, "** %s\n", o->title);
    fprintf(f, "** nodes 1..%d = jamfe nodes 0..%d; image nodes %d..%d; spring nodes %d..%d; virtual nodes V1 V2 V3 = %d %d %d\n",
            nn, nn - 1, nn + 1, nn + ni, nn + ni + 1, nn + ni + naux, v1, v1 + 1, v1 + 2);
    fprintf(f, "** DOF i of virtual node Vk = H_ik = F_ik - delta_ik (column k of F - I, as jamfe's [S10])\n");
    fprintf(f, "** V0 %.13g  lattice A (columns) %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g\n", m->V0,
            m->A[0], m->A[1], m->A[2], m->A[3], m->A[4], m->A[5], m->A[6], m->A[7], m->A[8]);
    fprintf(f, "** p %.13g eps_n %.13g s_slip %.13g h_contact %.13g mu %.13g\n", o->p, m->eps_n, m->s_slip,
            m->h_contact, o->mu);
    fprintf(f, "** closure %.13g %.13g %.13g\n", m->closure[0], m->closure[1], m->closure[2]);
    fprintf(f, "** Fh %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g (%s)\n", Fh[0], Fh[1], Fh[2], Fh[3], Fh[4],
            Fh[5], Fh[6], Fh[7], Fh[8], o->Fh ? "jamfe Step C" : "estimated from the closure");
    fprintf(f, "** images %d elements %d nodes; %d slave groups, %d master surfaces (pairs), %d master faces;"
               " reach %.6g; material x %g\n",
            nh, ni, im.n_groups, im.n_surf, im.n_surf > 0 ? im.sstart[im.n_surf] : 0, im.reach, scale);
    fprintf(f, "** locks %d springs %d anchor %d\n", m->n_locks, m->n_springs, anchor + 1);
    if (o->mode >= 0) fprintf(f, "** mode %s strain %.13g\n", jamfe_mode_name(o->mode), o->strain);
    fprintf(f, "*HEADING\njamfe RVE: %d nodes, %d elements, %d bodies, %d contact facets, %d image elements\n", nn, ne,
            me->n_bodies, m->n_facets, nh);
    fprintf(f, "*NODE, NSET=NALL\n");
    for (i = 0; i < nn; i++)
        fprintf(f, "%d, %.13g, %.13g, %.13g\n", i + 1, me->X[3 * i], me->X[3 * i + 1], me->X[3 * i + 2]);
    if (ni > 0) {
        fprintf(f, "** image nodes: X = X_orig + L (the original node and image of each in the equations below)\n");
        fprintf(f, "*NODE, NSET=NIMAGE\n");
        for (i = 0; i < ni; i++) fprintf(f, "%d, %.13g, %.13g, %.13g\n", nn + 1 + i, im.X[3 * i], im.X[3 * i + 1], im.X[3 * i + 2]);
    }
    if (naux > 0) {
        fprintf(f, "** far ends of the affine springs: u = u_b + H (X_a - X_b)\n*NODE, NSET=NSPRING\n");
        for (i = 0; i < m->n_springs; i++)
            if (aux[i]) {
                const double *x = me->X + 3 * (size_t)m->spring_node[i][0];
                fprintf(f, "%d, %.13g, %.13g, %.13g\n", aux[i], x[0], x[1], x[2]);
            }
    }
    fprintf(f, "*NODE, NSET=VIRT\n%d, 0, 0, 0\n%d, 0, 0, 0\n%d, 0, 0, 0\n", v1, v1 + 1, v1 + 2);
    fprintf(f, "** jamfe's element is the hybrid C3D8H; CalculiX has none (\"unknown element type\"):\n"
               "** C3D8 or C3D8I there, C3D8H on Abaqus (jamfe --export-inp with JAMFE_INP_ELEMENT=C3D8H)\n");
    fprintf(f, "*ELEMENT, TYPE=%s, ELSET=EALL\n", el);
    for (i = 0; i < ne; i++) {
        fprintf(f, "%d", i + 1);
        for (k = 0; k < 8; k++) fprintf(f, ", %d", me->hex[8 * i + k] + 1);
        fprintf(f, "\n");
    }
    for (b = 0; b < me->n_bodies; b++) {
        int c = 0;
        fprintf(f, "*ELSET, ELSET=BODY%d\n", b);
        for (i = 0; i < ne; i++)
            if (me->body[i] == b) fprintf(f, "%d%s", i + 1, (++c % 16 == 0) ? "\n" : ", ");
        if (c % 16) fprintf(f, "\n");
    }
    if (nh > 0) {
        fprintf(f, "** image elements: element orig copied by L = A s (the paper's super-cell), all nodes tied\n");
        for (i = 0; i < nh; i++)
            fprintf(f, "** image element %d = element %d, s %d %d %d\n", ne + 1 + i, im.hex_orig[i] + 1, im.hex_img[i] % 3 - 1,
                    (im.hex_img[i] / 3) % 3 - 1, im.hex_img[i] / 9 - 1);
        fprintf(f, "*ELEMENT, TYPE=%s, ELSET=EIMAGE\n", el);
        for (i = 0; i < nh; i++) {
            fprintf(f, "%d", ne + 1 + i);
            for (k = 0; k < 8; k++) fprintf(f, ", %d", im.hex[8 * i + k] + 1);
            fprintf(f, "\n");
        }
    }
    fprintf(f, "*MATERIAL, NAME=SOLID\n*HYPERELASTIC, NEO HOOKE\n%.13g, %.13g\n", G / 2, 2 / K);
    fprintf(f, "*SOLID SECTION, ELSET=EALL, MATERIAL=SOLID\n");
    if (nh > 0) {
        fprintf(f, "** images: the solid x %g (their nodes are all dependent: no unknowns; they deform as\n"
                   "** their originals, so they add %g x the originals' stiffness)\n",
                scale, scale);
        fprintf(f, "*MATERIAL, NAME=IMAGE\n*HYPERELASTIC, NEO HOOKE\n%.13g, %.13g\n", scale * G / 2, 2 / (scale * K));
        fprintf(f, "*SOLID SECTION, ELSET=EIMAGE, MATERIAL=IMAGE\n");
    }
    /* springs: jamfe_spring / jamfe_lock, in every step */
    for (i = 0; i < m->n_springs; i++) {
        int a = m->spring_node[i][0], bb = m->spring_node[i][1], c = m->spring_comp[i] + 1, id = ne + nh + 1 + i;
        double ks = m->spring_k[i] * (o->spring_scale > 0 ? o->spring_scale : 1.0);
        char rb[32];
        if (i == 0)
            fprintf(f, "** jamfe's stabilising springs (fibre rotations, the second fibre's translations), k = %.6g"
                       " x %g\n", m->spring_k[0], o->spring_scale > 0 ? o->spring_scale : 1.0);
        if (bb < 0) {
            fprintf(f, "*ELEMENT, TYPE=SPRING1, ELSET=SPR%d\n%d, %d\n*SPRING, ELSET=SPR%d\n%d\n%s\n", i + 1, id, a + 1,
                    i + 1, c, jamfe_inp__real_str(ks, rb));
        } else {
            fprintf(f, "*ELEMENT, TYPE=SPRING2, ELSET=SPR%d\n%d, %d, %d\n*SPRING, ELSET=SPR%d\n%d, %d\n%s\n", i + 1, id,
                    a + 1, aux[i] ? aux[i] : bb + 1, i + 1, c, c, jamfe_inp__real_str(ks, rb));
        }
    }

    /* periodic equations (master-cell dependent nodes, image nodes, far
       ends of the affine springs) and the dependent-node sets: one per
       distinct offset D = X_n - X_rep, so that V0 P = sum_sets RF (x) D */
    lists = (int *)malloc(sizeof(int) * 2 * ((size_t)nn + (size_t)ni + 1)); /* set of each node, then members */
    if (!lists) goto oom;
    fprintf(f, "** periodicity: u_n,i - u_rep,i - sum_k (X_n - X_rep)_k H_ik = 0\n");
    for (i = 0; i < nn + ni; i++) {
        int n = i < nn ? i : im.node[i - nn], r = m->rep[n], q;
        double D[3], L[3] = {0, 0, 0};
        lists[i] = -1;
        if (i < nn && r == n) continue;
        if (i >= nn) jamfe_inp__shift(m, im.img[i - nn], L);
        for (k = 0; k < 3; k++) { /* as jamfe's image map: X_n - X_rep + L */
            D[k] = me->X[3 * (size_t)n + k] - me->X[3 * (size_t)r + k] + L[k];
            if (fabs(D[k]) < tiny) D[k] = 0;
        }
        for (q = 0; q < nsets; q++)
            if (fabs(D[0] - setD[3 * q]) < tiny && fabs(D[1] - setD[3 * q + 1]) < tiny && fabs(D[2] - setD[3 * q + 2]) < tiny) break;
        if (q == nsets) {
            if (nsets == capset) {
                capset = capset ? 2 * capset : 32;
                JAMFE_INP__GROW(setD, double, 3 * capset);
            }
            memcpy(setD + 3 * nsets++, D, sizeof D);
        }
        lists[i] = q;
        jamfe_inp__tie(f, i + 1, r + 1, D, v1);
    }
    for (i = 0; i < m->n_springs; i++)
        if (aux[i]) {
            int a = m->spring_node[i][0], r = m->rep[m->spring_node[i][1]];
            double D[3];
            for (k = 0; k < 3; k++) D[k] = me->X[3 * (size_t)a + k] - me->X[3 * (size_t)r + k];
            fprintf(f, "** far end of spring %d: the affine image of node %d at node %d\n", i + 1, r + 1, a + 1);
            jamfe_inp__tie(f, aux[i], r + 1, D, v1);
        }
    fprintf(f, "** dependent-node sets DEPk by offset D = X_n - X_rep; nominal stress V0 P = sum_k RF(DEPk) (x) D_k\n");
    for (k = 0; k < nsets; k++) {
        int c = 0;
        fprintf(f, "** dep DEP%d D %.13g %.13g %.13g\n*NSET, NSET=DEP%d\n", k + 1, setD[3 * k], setD[3 * k + 1],
                setD[3 * k + 2], k + 1);
        for (i = 0; i < nn + ni; i++)
            if (lists[i] == k) lists[nn + ni + c++] = i + 1;
        jamfe_inp__list(f, lists + nn + ni, c);
    }

    /* contact */
    if (m->n_facets > 0) {
        double slope_t = m->s_slip > 0 ? o->mu * o->p / m->s_slip : 0;
        int G, sf, *used = (int *)calloc((size_t)im.n_groups + 1, sizeof(int));
        if (!used) goto oom;
        for (sf = 0; sf < im.n_surf; sf++) used[im.surf_group[sf]] = 1;
        fprintf(f, "** the contact facets of each body (all of them; read by jamfe --mesh-file)\n");
        for (b = 0; b < me->n_bodies; b++) {
            int any = 0;
            for (i = 0; i < m->n_facets; i++) any |= m->facet_body[i] == b;
            if (!any) continue;
            fprintf(f, "*SURFACE, NAME=FACETS%d, TYPE=ELEMENT\n", b);
            for (i = 0; i < m->n_facets; i++)
                if (m->facet_body[i] == b) fprintf(f, "%d, S%d\n", fh[2 * i] + 1, fh[2 * i + 1] + 1);
        }
        fprintf(f, "** slave surfaces: each body's facets, split where the normal's dominant axis changes\n");
        for (G = 0; G < im.n_groups; G++) {
            if (!used[G]) continue;
            fprintf(f, "*SURFACE, NAME=SLAVE%d, TYPE=ELEMENT\n", G + 1);
            for (i = im.gstart[G]; i < im.gstart[G + 1]; i++)
                fprintf(f, "%d, S%d\n", fh[2 * im.gfacet[i]] + 1, fh[2 * im.gfacet[i] + 1] + 1);
        }
        free(used);
        fprintf(f, "** master surfaces: connected patches of the lower bodies' and the images' faces that face a\n"
                   "** slave surface within reach (CalculiX's search walks over one patch)\n");
        for (sf = 0; sf < im.n_surf; sf++) {
            fprintf(f, "*SURFACE, NAME=MASTER%d, TYPE=ELEMENT\n", sf + 1);
            for (i = im.sstart[sf]; i < im.sstart[sf + 1]; i++)
                fprintf(f, "%d, S%d\n", im.selem[i] + 1, fh[2 * im.sfacet[i] + 1] + 1);
        }
        fprintf(f, "*SURFACE INTERACTION, NAME=JAMFE\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n");
        if (o->two_pass)
            fprintf(f, "** two passes as jamfe (both sides of every interface are slaves, each carries about\n"
                       "** half the pressure): slope = jamfe's eps_n %.6g; tension at large clearance p/1000\n",
                    m->eps_n);
        else
            fprintf(f, "** slope = 2 x jamfe's eps_n %.6g: jamfe's contact is two-pass (every facet node is a\n"
                       "** slave, each side carries about half the pressure), these pairs are one-pass;\n"
                       "** tension at large clearance p/1000 (CalculiX node-to-surface)\n", m->eps_n);
        fprintf(f, "%.13g, %.13g\n", (o->two_pass ? 1 : 2) * m->eps_n, 1e-3 * o->p);
        fprintf(f, "** mu, stick slope = mu p / s_slip (jamfe's elastic slip %.6g at pressure p%s)\n", m->s_slip,
                o->two_pass ? ", halved: a pass carries p/2" : "");
        if (o->two_pass) slope_t *= 0.5;
        fprintf(f, "*FRICTION\n%.13g, %.13g\n", o->mu, slope_t > 0 ? slope_t : 1e-3 * m->eps_n);
        for (i = 0; i < im.n_surf; i++) {
            int G = im.surf_group[i], q, nimg = 0;
            for (q = im.sstart[i]; q < im.sstart[i + 1]; q++) nimg += im.simg[q] != 13;
            fprintf(f, "** body %d (slave group %d) against body %d: %d faces, %d of them of images\n", im.group_body[G],
                    G + 1, m->facet_body[im.sfacet[im.sstart[i]]], im.sstart[i + 1] - im.sstart[i], nimg);
            fprintf(f, "*CONTACT PAIR, INTERACTION=JAMFE, TYPE=NODE TO SURFACE\nSLAVE%d, MASTER%d\n", G + 1, i + 1);
        }
    }

    /* Step 1: gap closure (C1) with the locks */
    {
        double dl = 0.2;
        fprintf(f, "** Step 1 = jamfe Step C1: close the gaps under displacement control, locks held\n");
        fprintf(f, "*STEP, NLGEOM, INC=10000\n%s*STATIC\n%g, 1., 1e-6, %g\n", JAMFE_INP__CONTROLS, dl, dl);
        fprintf(f, "*BOUNDARY\n%d, 1, 3, 0.\n", anchor + 1);
        for (k = 0; k < 3; k++)
            for (i = 0; i < 3; i++)
                fprintf(f, "%d, %d, %d, %.13g\n", v1 + k, i + 1, i + 1, i == k ? m->closure[i] : 0.0);
        for (k = 0; k < m->n_locks; k++) {
            int n = m->lock_node[k], c = m->lock_comp[k], ms = m->lock_master[k];
            /* held at 0, or at its tie to the anchor: H_1 (X_n - X_anchor), H_1 = diag(closure) */
            double u = ms >= 0 ? m->closure[c] * (me->X[3 * (size_t)n + c] - me->X[3 * (size_t)ms + c]) : 0.0;
            fprintf(f, "** lock %d: node %d component %d %s\n%d, %d, %d, %.13g\n", k + 1, n + 1, c + 1,
                    ms >= 0 ? "follows the anchor through the map" : "held", n + 1, c + 1, c + 1, u);
        }
        fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
        jamfe_inp__rfsets(f, nsets);
        fprintf(f, "*END STEP\n");
        if (o->force_control) { /* Step 2: dead load -p I (C2), as jamfe (Abaqus) */
            fprintf(f, "** Step 2 = jamfe Step C2: dead nominal stress -p I on the virtual nodes\n"
                       "** (force -p V0 on DOF i of Vi), lower triangle of F - I held (no rotation), locks released\n");
            fprintf(f, "*STEP, NLGEOM, INC=10000\n%s*STATIC\n%g, 1., 1e-6, %g\n", JAMFE_INP__CONTROLS, dl, dl);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = k + 1; i < 3; i++) fprintf(f, "%d, %d, %d, 0.\n", v1 + k, i + 1, i + 1);
            fprintf(f, "*CLOAD\n");
            for (k = 0; k < 3; k++) fprintf(f, "%d, %d, %.13g\n", v1 + k, k + 1, -o->p * m->V0);
        } else { /* Step 2: F^h of jamfe's Step C prescribed (CalculiX: see the header) */
            fprintf(f, "** Step 2 = jamfe Step C2 under displacement control: F = F^h of jamfe's Step C\n"
                       "** prescribed (CalculiX 2.20 diverges under dead loads on the virtual nodes), locks\n"
                       "** released; the stress reached is compared with jamfe's s^C = -p I\n");
            fprintf(f, "*STEP, NLGEOM, INC=10000\n%s*STATIC\n%g, 1., 1e-6, %g\n", JAMFE_INP__CONTROLS, dl, dl);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = 0; i < 3; i++)
                    fprintf(f, "%d, %d, %d, %.13g\n", v1 + k, i + 1, i + 1, Fh[3 * i + k] - (i == k ? 1.0 : 0.0));
        }
        fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
        jamfe_inp__rfsets(f, nsets);
        fprintf(f, "*END STEP\n");
        if (o->mode >= 0) {
            double di = 1.0 / (o->increments > 0 ? o->increments : 10);
            fprintf(f, "** Step 3 = jamfe Step D, mode %s: F = F^d . F^h, F^d = 1 + %.9g e_%c (x) e_%c\n",
                    jamfe_mode_name(o->mode), o->strain, "xyz"[mi], "xyz"[mj]);
            fprintf(f, "*STEP, NLGEOM, INC=10000\n%s*STATIC\n%g, 1., 1e-6, %g\n", JAMFE_INP__CONTROLS, di, di);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = 0; i < 3; i++) {
                    double H = Fh[3 * i + k] - (i == k ? 1.0 : 0.0) + (i == mi ? o->strain * Fh[3 * mj + k] : 0.0);
                    fprintf(f, "%d, %d, %d, %.13g\n", v1 + k, i + 1, i + 1, H);
                }
            if (o->force_control) {
                fprintf(f, "*CLOAD, OP=NEW\n");
                for (k = 0; k < 3; k++) fprintf(f, "%d, %d, 0.\n", v1 + k, k + 1);
            }
            fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
            jamfe_inp__rfsets(f, nsets);
            fprintf(f, "*NODE FILE\nU, RF\n*END STEP\n");
        }
    }
    if (ferror(f) | fclose(f)) {
        f = NULL;
        snprintf(msg, len, "export-inp: error writing %.200s", tmp);
        goto fail;
    }
    f = NULL;
    if (rename(tmp, path) != 0) {
        snprintf(msg, len, "export-inp: cannot rename %.100s to %.100s", tmp, path);
        goto fail;
    }
    rc = 0;
    goto fail;
oom:
    snprintf(msg, len, "export-inp: out of memory");
fail:
    if (f) {
        fclose(f);
        remove(tmp);
    }
    jamfe_inp_images_free(&im);
    free(lists);
    free(setD);
    free(aux);
    return rc;
}

#endif /* JAMFE_INP_WRITE_H */
