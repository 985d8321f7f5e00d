/* jamfe_inp.h - export a jamfe RVE model as an Abaqus/CalculiX input deck
   (issue 8, `jamfe --export-inp FILE`). Included by examples/jamfe.c after
   jamfe.h; C99, no state of its own.

   The deck is the very same model as jamfe's: the same nodes and elements
   (compactly numbered 1..N: CalculiX is two orders of magnitude slower with
   sparse numbers), the same periodic pairing (rep[]), the same contact
   facets, Step C (gap closure under displacement control, then the dead
   load -p I on the virtual nodes) and one Step D mode.

   Periodicity. jamfe's node map  u_n = u_rep + H (X_n - X_rep),  H = F - I,
   becomes one *EQUATION per dependent node component i:
       u_n,i - u_rep,i - sum_k D_k H_ik = 0,   D = X_n - X_rep.
   H lives on three virtual nodes V1, V2, V3 (numbers N+1..N+3): virtual
   node k carries COLUMN k of H, i.e. DOF i of node Vk is H_ik. This is the
   pairing of jamfe_homogenised_stress ([S10]: virtual point j carries H e_j,
   its reaction component i is fH_ij = sum_n f_n,i D_n,j), so the reaction
   on DOF i of Vk would be V0 P_ik. CalculiX 2.20 reports zero reactions on
   such virtual nodes, so the deck also prints the summed reactions of the
   dependent nodes, grouped by their lattice shift: with
   D_n = sum_k s_nk a_k (s_nk in {-1, 0, 1}), set DEP<k>P holds the nodes
   with s_nk = +1 and DEP<k>M those with s_nk = -1, and
       V0 P = sum_k (S_k^+ - S_k^-) (x) a_k,   S = summed RF of the set.
   For an axis-aligned cell this is V0 P_ik = L_k sum f_i.

   Elements: CalculiX has no hybrid hexahedron (C3D8H is rejected as an
   unknown element type), so the deck uses C3D8 (or C3D8I, or C3D8H for
   Abaqus) as chosen by the caller. Material: CalculiX's NEO HOOKE is the same
   decoupled law as jamfe's [S5]: C10 = mu/2, D1 = 2/kappa.

   Contact: one node-to-surface pair per pair of bodies (the higher body's
   facets are the slave surface), *SURFACE BEHAVIOR PRESSURE-OVERCLOSURE=LINEAR
   with slope 2 eps_n (jamfe's contact is two-pass: both sides are slaves
   and each carries about half the pressure, so its interface stiffness is
   2 eps_n; the exported pair is one-pass), *FRICTION with mu and the stick slope
   mu p / s_slip (jamfe's elastic slip s_slip at the onset of sliding under
   the contact pressure p). CalculiX's search sees no periodic images: a
   slave node that slides past the cell boundary loses its master. With
   ghost != 0, the master elements touching the cell boundary normal to the
   sliding direction of the mode (x for xy, z for zy, ...) are copied one
   period across it (ghost elements of negligible stiffness whose nodes are
   all tied by equations to the originals) so the master surface continues
   over one element beyond both cell faces along that direction.

   Steps: 1 = jamfe's Step C1: all of H prescribed, H_ii = closure_i (gap
   plus half the penalty overclosure at p), anchor node held (CalculiX has
   no contact stabilisation: the gap must be closed under displacement
   control). 2 = Step C2: by default all of H prescribed to jamfe's F^h - I
   (CalculiX 2.20 diverged under the dead loads: its Newton iteration sees
   no stiffness on DOFs of nodes that belong to no element and are only
   reached through equations, the same reason it reports zero reactions
   there), so the stress CalculiX reaches is compared with s^C = -p I; with
   force_control (JAMFE_INP_FORCE=1, for Abaqus) the lower triangle of H
   is held at 0 and the dead loads -p V0 act on DOF i of Vi, as in jamfe.
   3 = Step D: all nine H_ij prescribed to F^d . F^h - I, with F^h the
   jamfe Step C result passed in (Fh: NULL -> estimated from the closure).
   Numbers are written with 13 significant digits: CalculiX rejects longer
   real fields ("*ERROR reading *BOUNDARY" for a 23-character number). */
#ifndef JAMFE_INP_H
#define JAMFE_INP_H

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
    int ghost;         /* 1: ghost master column along the sliding direction */
    const char *title; /* comment line (the command), or NULL */
    int force_control; /* Step 2 as dead loads -p V0 (Abaqus; CalculiX 2.20 diverges) instead of
                          prescribing F^h (needs Fh) */
} jamfe_inp_opts;

/* Node list in rows of 16 (Abaqus allows at most 16 entries a line). */
static void jamfe_inp__list(FILE *f, const int *v, int n)
{
    int i;
    for (i = 0; i < n; i++) fprintf(f, "%d%s", v[i], (i % 16 == 15 || i == n - 1) ? "\n" : ", ");
}

/* Summed reactions of the dependent-node sets (one total line per set). */
static void jamfe_inp__rfsets(FILE *f, const int cnt[6])
{
    int k;
    for (k = 0; k < 6; k++)
        if (cnt[k] > 0) fprintf(f, "*NODE PRINT, NSET=DEP%c%c, TOTALS=ONLY\nRF\n", "XYZ"[k / 2], k % 2 ? 'M' : 'P');
}

/* Writes the deck; returns 0, or -1 with msg (errno-style failures: I/O,
   memory). */
static int jamfe_inp_write(const jamfe_model *m, const char *path, const jamfe_inp_opts *o, char *msg, size_t len)
{
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, ne = me->n_hex, i, j, k, b, rc = -1;
    int ng = 0, neg = 0, *gnode = NULL, *gorig = NULL, *ghex = NULL, *gmap = NULL, nvirt;
    double *gX = NULL, Ai[9], lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, Fh[9];
    double G = m->mat.E / (2 * (1 + m->mat.nu)), K = m->mat.E / (3 * (1 - 2 * m->mat.nu));
    const char *el = o->element && o->element[0] ? o->element : "C3D8";
    int mi = o->mode >= 0 ? o->mode / 3 : -1, mj = o->mode >= 0 ? o->mode % 3 : -1, gdir = -1;
    int *lists = NULL, nl, cnt[6] = {0, 0, 0, 0, 0, 0};
    /* the element and face (S1..S6) of every contact facet ([S10]) */
    const int *fh = m->facet_hex;
    FILE *f = NULL;
    char tmp[4096];

    if (!m->periodic) {
        snprintf(msg, len, "export-inp: the model is not a periodic cell");
        return -1;
    }
    jamfe_inv3(m->A, Ai);
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++) {
            double xi = Ai[3 * k] * me->X[3 * i] + Ai[3 * k + 1] * me->X[3 * i + 1] + Ai[3 * k + 2] * me->X[3 * i + 2];
            if (xi < lo[k]) lo[k] = xi;
            if (xi > hi[k]) hi[k] = xi;
        }
    for (i = 0; i < 9; i++) Fh[i] = o->Fh ? o->Fh[i] : (i % 4 == 0 ? 1.0 + m->closure[i / 4] : 0.0);

    /* ghost column: copies of the master-body elements that carry a contact
       facet and touch a cell face normal to the sliding direction */
    if (o->ghost && mi >= 0 && mi != mj && m->n_facets > 0 && me->n_bodies > 1) gdir = mi;
    if (gdir >= 0) {
        int *cand = (int *)calloc((size_t)ne, sizeof(int));
        gmap = (int *)malloc(sizeof(int) * 2 * (size_t)nn);
        ghex = (int *)malloc(sizeof(int) * 16 * (size_t)ne);
        gorig = (int *)malloc(sizeof(int) * 2 * (size_t)nn);
        gX = (double *)malloc(sizeof(double) * 6 * (size_t)nn);
        gnode = (int *)malloc(sizeof(int) * 2 * (size_t)nn);
        if (!cand || !gmap || !ghex || !gorig || !gX || !gnode) {
            free(cand);
            goto oom;
        }
        for (i = 0; i < m->n_facets; i++)
            if (m->facet_body[i] == 0) cand[fh[2 * i]] = 1; /* body 0 is the master of every pair */
        for (b = 0; b < 2; b++) { /* b = 0: touching lo, copied +a; b = 1: touching hi, copied -a */
            double sgn = b == 0 ? 1.0 : -1.0;
            for (i = 0; i < nn; i++) gmap[b * nn + i] = -1;
            for (i = 0; i < ne; i++) {
                int touch = 0, a;
                if (!cand[i]) continue;
                for (a = 0; a < 8; a++) {
                    const double *x = me->X + 3 * (size_t)me->hex[8 * i + a];
                    double xi = Ai[3 * gdir] * x[0] + Ai[3 * gdir + 1] * x[1] + Ai[3 * gdir + 2] * x[2];
                    if (fabs(xi - (b == 0 ? lo[gdir] : hi[gdir])) < 1e-9) touch = 1;
                }
                if (!touch) continue;
                for (a = 0; a < 8; a++) {
                    int n = me->hex[8 * i + a];
                    if (gmap[b * nn + n] < 0) {
                        gmap[b * nn + n] = ng;
                        gorig[ng] = n;
                        for (k = 0; k < 3; k++) gX[3 * ng + k] = me->X[3 * n + k] + sgn * m->A[3 * k + gdir];
                        ng++;
                    }
                    ghex[8 * neg + a] = gmap[b * nn + n];
                }
                neg++;
            }
        }
        free(cand);
    }
    nvirt = nn + ng; /* virtual nodes nvirt+1..nvirt+3 */

    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "w");
    if (!f) {
        snprintf(msg, len, "export-inp: cannot write %.200s", tmp);
        goto fail;
    }
    fprintf(f, "** jamfe %s RVE deck (examples/jamfe_inp.h; crosscheck/README.md)\n", JAMFE_VERSION_STRING);
    if (o->title) fprintf(f, "** %s\n", o->title);
    fprintf(f, "** nodes 1..%d = jamfe nodes 0..%d; ghost nodes %d..%d; virtual nodes V1 V2 V3 = %d %d %d\n", nn,
            nn - 1, nn + 1, nn + ng, nvirt + 1, nvirt + 2, nvirt + 3);
    fprintf(f, "** DOF i of virtual node Vk = H_ik = F_ik - delta_ik (column k of F - I, as jamfe's [S10])\n");
    fprintf(f, "** V0 %.13g  lattice A (columns) %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g\n", m->V0,
            m->A[0], m->A[1], m->A[2], m->A[3], m->A[4], m->A[5], m->A[6], m->A[7], m->A[8]);
    fprintf(f, "** p %.13g eps_n %.13g s_slip %.13g h_contact %.13g mu %.13g\n", o->p, m->eps_n, m->s_slip,
            m->h_contact, o->mu);
    fprintf(f, "** closure %.13g %.13g %.13g\n", m->closure[0], m->closure[1], m->closure[2]);
    fprintf(f, "** Fh %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g %.13g (%s)\n", Fh[0], Fh[1], Fh[2], Fh[3], Fh[4],
            Fh[5], Fh[6], Fh[7], Fh[8], o->Fh ? "jamfe Step C" : "estimated from the closure");
    if (o->mode >= 0) fprintf(f, "** mode %s strain %.13g\n", jamfe_mode_name(o->mode), o->strain);
    fprintf(f, "*HEADING\njamfe RVE: %d nodes, %d elements, %d bodies, %d contact facets\n", nn, ne, me->n_bodies,
            m->n_facets);
    fprintf(f, "*NODE, NSET=NALL\n");
    for (i = 0; i < nn; i++)
        fprintf(f, "%d, %.13g, %.13g, %.13g\n", i + 1, me->X[3 * i], me->X[3 * i + 1], me->X[3 * i + 2]);
    if (ng > 0) {
        fprintf(f, "*NODE, NSET=NGHOST\n");
        for (i = 0; i < ng; i++) fprintf(f, "%d, %.13g, %.13g, %.13g\n", nn + 1 + i, gX[3 * i], gX[3 * i + 1], gX[3 * i + 2]);
    }
    fprintf(f, "*NODE, NSET=VIRT\n%d, 0, 0, 0\n%d, 0, 0, 0\n%d, 0, 0, 0\n", nvirt + 1, nvirt + 2, nvirt + 3);
    fprintf(f, "** jamfe's element is the hybrid C3D8H; CalculiX has none (\"unknown element type\"):\n"
               "** C3D8 or C3D8I there, C3D8H on Abaqus (jamfe --export-inp with JAMFE_INP_ELEMENT=C3D8H)\n");
    fprintf(f, "*ELEMENT, TYPE=%s, ELSET=EALL\n", el);
    for (i = 0; i < ne; i++) {
        fprintf(f, "%d", i + 1);
        for (k = 0; k < 8; k++) fprintf(f, ", %d", me->hex[8 * i + k] + 1);
        fprintf(f, "\n");
    }
    for (b = 0; b < me->n_bodies; b++) {
        int cnt = 0;
        fprintf(f, "*ELSET, ELSET=BODY%d\n", b);
        for (i = 0; i < ne; i++)
            if (me->body[i] == b) fprintf(f, "%d%s", i + 1, (++cnt % 16 == 0) ? "\n" : ", ");
        if (cnt % 16) fprintf(f, "\n");
    }
    if (neg > 0) {
        fprintf(f, "** ghost master column (negligible stiffness, all nodes tied by equations)\n");
        fprintf(f, "*ELEMENT, TYPE=%s, ELSET=EGHOST\n", el);
        for (i = 0; i < neg; i++) {
            fprintf(f, "%d", ne + 1 + i);
            for (k = 0; k < 8; k++) fprintf(f, ", %d", nn + 1 + ghex[8 * i + k]);
            fprintf(f, "\n");
        }
    }
    fprintf(f, "*MATERIAL, NAME=SOLID\n*HYPERELASTIC, NEO HOOKE\n%.13g, %.13g\n", G / 2, 2 / K);
    fprintf(f, "*SOLID SECTION, ELSET=EALL, MATERIAL=SOLID\n");
    if (neg > 0) {
        fprintf(f, "*MATERIAL, NAME=GHOST\n*HYPERELASTIC, NEO HOOKE\n%.13g, %.13g\n", 1e-6 * G / 2, 2 / (1e-6 * K));
        fprintf(f, "*SOLID SECTION, ELSET=EGHOST, MATERIAL=GHOST\n");
    }

    /* periodic equations, and the dependent-node sets by lattice shift */
    lists = (int *)malloc(sizeof(int) * 6 * ((size_t)nn + (size_t)ng + 1));
    if (!lists) goto oom;
    {
        fprintf(f, "** periodicity: u_n,i - u_rep,i - sum_k (X_n - X_rep)_k H_ik = 0\n");
        for (i = 0; i < nn + ng; i++) {
            int n = i < nn ? i : gorig[i - nn], r = m->rep[n], nt, c;
            const double *Xn = i < nn ? me->X + 3 * (size_t)i : gX + 3 * (size_t)(i - nn);
            double D[3], s[3];
            if (i < nn && r == n) continue;
            for (k = 0; k < 3; k++) D[k] = Xn[k] - me->X[3 * r + k];
            for (k = 0; k < 3; k++) {
                s[k] = Ai[3 * k] * D[0] + Ai[3 * k + 1] * D[1] + Ai[3 * k + 2] * D[2];
                if (fabs(s[k] - 1) < 1e-6) lists[(2 * k) * (nn + ng + 1) + cnt[2 * k]++] = i + 1;
                else if (fabs(s[k] + 1) < 1e-6) lists[(2 * k + 1) * (nn + ng + 1) + cnt[2 * k + 1]++] = i + 1;
                else if (fabs(s[k]) > 1e-6) {
                    snprintf(msg, len, "export-inp: node %d is %g periods from its partner", i + 1, s[k]);
                    goto fail;
                }
            }
            nt = 2;
            for (k = 0; k < 3; k++) nt += D[k] != 0;
            for (c = 0; c < 3; c++) {
                int t = 2;
                fprintf(f, "*EQUATION\n%d\n%d, %d, 1., %d, %d, -1.", nt, i + 1, c + 1, r + 1, c + 1);
                for (k = 0; k < 3; k++) {
                    if (D[k] == 0) continue;
                    fprintf(f, "%s%d, %d, %.13g", t % 4 == 0 ? "\n" : ", ", nvirt + 1 + k, c + 1, -D[k]);
                    t++;
                }
                fprintf(f, "\n");
            }
        }
        for (k = 0; k < 6; k++) {
            if (cnt[k] == 0) continue;
            fprintf(f, "*NSET, NSET=DEP%c%c\n", "XYZ"[k / 2], k % 2 ? 'M' : 'P');
            jamfe_inp__list(f, lists + k * (nn + ng + 1), cnt[k]);
        }
        fprintf(f, "** nominal stress: V0 P = sum_k (RF(DEPkP) - RF(DEPkM)) (x) a_k\n");
    }

    /* contact */
    nl = 0;
    if (m->n_facets > 0) {
        double slope_t = m->s_slip > 0 ? o->mu * o->p / m->s_slip : 0;
        for (b = 0; b < me->n_bodies; b++) {
            int any = 0;
            for (i = 0; i < m->n_facets; i++) any |= m->facet_body[i] == b;
            if (!any) continue;
            fprintf(f, "*SURFACE, NAME=SURF%d, TYPE=ELEMENT\n", b);
            for (i = 0; i < m->n_facets; i++)
                if (m->facet_body[i] == b) fprintf(f, "%d, S%d\n", fh[2 * i] + 1, fh[2 * i + 1] + 1);
            if (b == 0 && neg > 0) { /* the ghost copies of body 0's facets */
                for (i = 0; i < m->n_facets; i++) {
                    int g;
                    if (m->facet_body[i] != 0) continue;
                    for (g = 0; g < neg; g++) { /* ghost element g copies element fh[2 * i]? */
                        int a, same = 1;
                        for (a = 0; a < 8 && same; a++) same = gorig[ghex[8 * g + a]] == me->hex[8 * fh[2 * i] + a];
                        if (same) fprintf(f, "%d, S%d\n", ne + 1 + g, fh[2 * i + 1] + 1);
                    }
                }
            }
        }
        fprintf(f, "*SURFACE INTERACTION, NAME=JAMFE\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n");
        fprintf(f, "** slope = 2 x jamfe's eps_n %.6g: jamfe's contact is two-pass (every facet node is a\n"
                   "** slave, each side carries about half the pressure), this pair is one-pass;\n"
                   "** tension at large clearance p/1000 (CalculiX node-to-surface)\n", m->eps_n);
        fprintf(f, "%.13g, %.13g\n", 2 * m->eps_n, 1e-3 * o->p);
        fprintf(f, "** mu, stick slope = mu p / s_slip (jamfe's elastic slip %.6g at pressure p)\n", m->s_slip);
        fprintf(f, "*FRICTION\n%.13g, %.13g\n", o->mu, slope_t > 0 ? slope_t : 1e-3 * m->eps_n);
        for (b = 1; b < me->n_bodies; b++)
            for (j = 0; j < b; j++) {
                fprintf(f, "*CONTACT PAIR, INTERACTION=JAMFE, TYPE=NODE TO SURFACE\nSURF%d, SURF%d\n", b, j);
                nl++;
            }
    }
    (void)nl;

    /* Step 1: gap closure (C1) */
    {
        int anchor = m->rep[0];
        double dl = 0.2;
        fprintf(f, "** Step 1 = jamfe Step C1: close the gaps under displacement control\n");
        fprintf(f, "*STEP, NLGEOM, INC=10000\n*STATIC\n%g, 1., 1e-6, %g\n", dl, dl);
        fprintf(f, "*BOUNDARY\n%d, 1, 3, 0.\n", anchor + 1);
        for (k = 0; k < 3; k++)
            for (i = 0; i < 3; i++)
                fprintf(f, "%d, %d, %d, %.13g\n", nvirt + 1 + k, i + 1, i + 1, i == k ? m->closure[i] : 0.0);
        fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
        jamfe_inp__rfsets(f, cnt);
        fprintf(f, "*END STEP\n");
        if (o->force_control) { /* Step 2: dead load -p I (C2), as jamfe (Abaqus) */
            fprintf(f, "** Step 2 = jamfe Step C2: dead nominal stress -p I on the virtual nodes\n"
                       "** (force -p V0 on DOF i of Vi), lower triangle of F - I held (no rotation)\n");
            fprintf(f, "*STEP, NLGEOM, INC=10000\n*STATIC\n%g, 1., 1e-6, %g\n", dl, dl);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = k + 1; i < 3; i++) fprintf(f, "%d, %d, %d, 0.\n", nvirt + 1 + k, i + 1, i + 1);
            fprintf(f, "*CLOAD\n");
            for (k = 0; k < 3; k++) fprintf(f, "%d, %d, %.13g\n", nvirt + 1 + k, k + 1, -o->p * m->V0);
        } else { /* Step 2: F^h of jamfe's Step C prescribed (CalculiX: see the header) */
            fprintf(f, "** Step 2 = jamfe Step C2 under displacement control: F = F^h of jamfe's Step C\n"
                       "** prescribed (CalculiX 2.20 diverges under dead loads on the virtual nodes);\n"
                       "** the stress reached is compared with jamfe's s^C = -p I\n");
            fprintf(f, "*STEP, NLGEOM, INC=10000\n*STATIC\n%g, 1., 1e-6, %g\n", dl, dl);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = 0; i < 3; i++)
                    fprintf(f, "%d, %d, %d, %.13g\n", nvirt + 1 + k, i + 1, i + 1, Fh[3 * i + k] - (i == k ? 1.0 : 0.0));
        }
        fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
        jamfe_inp__rfsets(f, cnt);
        fprintf(f, "*END STEP\n");
        if (o->mode >= 0) {
            double di = 1.0 / (o->increments > 0 ? o->increments : 10);
            fprintf(f, "** Step 3 = jamfe Step D, mode %s: F = F^d . F^h, F^d = 1 + %.9g e_%c (x) e_%c\n",
                    jamfe_mode_name(o->mode), o->strain, "xyz"[mi], "xyz"[mj]);
            fprintf(f, "*STEP, NLGEOM, INC=10000\n*STATIC\n%g, 1., 1e-6, %g\n", di, di);
            fprintf(f, "*BOUNDARY, OP=NEW\n%d, 1, 3, 0.\n", anchor + 1);
            for (k = 0; k < 3; k++)
                for (i = 0; i < 3; i++) {
                    double H = Fh[3 * i + k] - (i == k ? 1.0 : 0.0) + (i == mi ? o->strain * Fh[3 * mj + k] : 0.0);
                    fprintf(f, "%d, %d, %d, %.13g\n", nvirt + 1 + k, i + 1, i + 1, H);
                }
            if (o->force_control) {
                fprintf(f, "*CLOAD, OP=NEW\n");
                for (k = 0; k < 3; k++) fprintf(f, "%d, %d, 0.\n", nvirt + 1 + k, k + 1);
            }
            fprintf(f, "*NODE PRINT, NSET=VIRT\nU\n");
            jamfe_inp__rfsets(f, cnt);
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
    if (f) fclose(f);
    free(gnode);
    free(gorig);
    free(ghex);
    free(gmap);
    free(gX);
    free(lists);
    return rc;
}

/* ========================================================================
   Reading a user mesh from an Abaqus/CalculiX deck (`jamfe --mesh-file`)

   The subset read: *NODE, *ELEMENT (TYPE = C3D8, C3D8H, C3D8I, C3D8R,
   C3D8RH: the 8-node brick family; jamfe solves every one with its hybrid
   element), *ELSET (lists, GENERATE, names of earlier sets) and *SURFACE
   (TYPE=ELEMENT: element or set, face S1..S6, or no face for every free face).
   Comments (**), keyword and parameter names and set names are
   case-insensitive. Everything from the first *STEP on is history data and is
   not read; other keywords (*MATERIAL, *EQUATION, *NSET, ...) are skipped
   and listed in im->skipped. One *PART at most (a flat deck is simplest).

   Bodies. jamfe's contact excludes a body's own facets in the master cell,
   so a body must be one connected piece: the bodies are the connected
   components of the elements (sharing a node). Each is named after the
   element set that contains it when the deck's sets (leaving out any set
   of all elements) partition the elements, "component k" otherwise; a set
   of two fibres gives two bodies, which therefore touch.

   Contact surfaces: with no *SURFACE, every free face off the cell boundary
   (jamfe_periodic's rule); with *SURFACEs, only the faces they name
   (jamfe_inp_surfaces).
   Errors name the file and line: "cell.inp:12: element 7: node 31 is not
   defined".
   ======================================================================== */
typedef struct jamfe_inp_mesh {
    int n_nodes, n_hex, n_bodies;
    int *node_id;          /* [n_nodes] the deck's number of each mesh node */
    int *elem_id;          /* [n_hex] the deck's number of each element */
    char (*body_name)[48]; /* [n_bodies] */
    int named_by_sets;     /* 1: body names from the deck's element sets */
    int n_surf;            /* element faces named by *SURFACE (0: none given) */
    int *surf;             /* [2 n_surf] element index, face 0..5 (S1..S6) or -1 (every face) */
    char skipped[200];     /* keywords skipped, e.g. "*MATERIAL *EQUATION" */
} jamfe_inp_mesh;

static void jamfe_inp_mesh_free(jamfe_inp_mesh *im)
{
    free(im->node_id);
    free(im->elem_id);
    free(im->body_name);
    free(im->surf);
    memset(im, 0, sizeof *im);
}

typedef struct jamfe_inp__set {
    char name[48];
    int n, cap, line, *id; /* element numbers */
} jamfe_inp__set;

typedef struct jamfe_inp__rd {
    const char *p, *end, *file;
    int line;
    char *msg;
    size_t len;
    char buf[1024];
    /* nodes: number, line, coordinates; elements: number, line, 8 nodes */
    int nn, cn, *nid, *nline, ne, ce, *eid, *eline, *enode;
    double *X;
    int ns, cs;
    jamfe_inp__set *set;
    int nsf, csf, *sfline, *sfface; /* surface entries: element number or set index (< 0: -1 - set) */
    int *sfref;
} jamfe_inp__rd;

static int jamfe_inp__err(jamfe_inp__rd *r, int line, const char *fmt, ...)
{
    va_list ap;
    int k = snprintf(r->msg, r->len, "%s:%d: ", r->file, line);
    va_start(ap, fmt);
    if (k >= 0 && (size_t)k < r->len) vsnprintf(r->msg + k, r->len - (size_t)k, fmt, ap);
    va_end(ap);
    return -1;
}

/* The next line into r->buf, trailing blanks and CR removed; 0 at the end. */
static int jamfe_inp__next(jamfe_inp__rd *r)
{
    size_t k = 0;
    if (r->p >= r->end) return 0;
    r->line++;
    while (r->p < r->end && *r->p != '\n') {
        if (k + 1 >= sizeof r->buf) return jamfe_inp__err(r, r->line, "line longer than %d characters", (int)sizeof r->buf - 2);
        if (*r->p == '\0') return jamfe_inp__err(r, r->line, "a NUL byte: not a text file");
        r->buf[k++] = *r->p++;
    }
    if (r->p < r->end) r->p++;
    while (k > 0 && (r->buf[k - 1] == '\r' || r->buf[k - 1] == ' ' || r->buf[k - 1] == '\t')) k--;
    r->buf[k] = '\0';
    return 1;
}

#define JAMFE_INP__MAXF 64 /* fields on one line (Abaqus writes at most 16) */

/* Split r->buf at commas into trimmed fields (in place); returns the count
   (which may exceed max: only max are stored).
   A trailing comma gives no empty last field (it continues the line). */
static int jamfe_inp__fields(char *b, char **f, int max)
{
    int n = 0;
    char *q = b;
    if (!*b) return 0;
    for (;;) {
        char *c = strchr(q, ','), *e;
        if (c) *c = '\0';
        while (*q == ' ' || *q == '\t') q++;
        e = q + strlen(q);
        while (e > q && (e[-1] == ' ' || e[-1] == '\t')) *--e = '\0';
        if (n < max) f[n] = q;
        n++;
        if (!c) break;
        q = c + 1;
        if (!*q) break; /* trailing comma */
    }
    return n;
}

static void jamfe_inp__upper(char *s)
{
    for (; *s; s++)
        if (*s >= 'a' && *s <= 'z') *s = (char)(*s - 'a' + 'A');
}

static int jamfe_inp__int(const char *s, int *v)
{
    char *e;
    long x;
    errno = 0;
    x = strtol(s, &e, 10);
    if (e == s || *e || errno || x < -2147483647L || x > 2147483647L) return 0;
    *v = (int)x;
    return 1;
}

static int jamfe_inp__real(const char *s, double *v)
{
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    return e != s && !*e && errno != ERANGE && isfinite(*v);
}

/* Grow an array of `size`-byte items to hold n + 1. */
static int jamfe_inp__grow(void **a, int *cap, int n, size_t size)
{
    void *b;
    int c;
    if (n < *cap) return 1;
    if (*cap > 0x3fffffff / 2) return 0;
    c = *cap ? 2 * *cap : 64;
    b = realloc(*a, (size_t)c * size);
    if (!b) return 0;
    *a = b;
    *cap = c;
    return 1;
}

/* The value of parameter `key` (upper case) on the keyword line f[1..n-1]. */
static const char *jamfe_inp__param(char **f, int n, const char *key)
{
    int i;
    size_t k = strlen(key);
    for (i = 1; i < n; i++)
        if (!strncmp(f[i], key, k)) {
            const char *v = f[i] + k;
            while (*v == ' ') v++;
            if (*v == '=') {
                v++;
                while (*v == ' ') v++;
                return v;
            }
            if (!*v) return "";
        }
    return NULL;
}

static int jamfe_inp__setidx(jamfe_inp__rd *r, const char *name, int create, int line)
{
    int i;
    for (i = 0; i < r->ns; i++)
        if (!strcmp(r->set[i].name, name)) return i;
    if (!create) return -1;
    if (strlen(name) >= sizeof r->set[0].name) return jamfe_inp__err(r, line, "set name '%.60s' too long", name), -2;
    if (!*name) return jamfe_inp__err(r, line, "empty set name"), -2;
    if (!jamfe_inp__grow((void **)&r->set, &r->cs, r->ns, sizeof *r->set)) return jamfe_inp__err(r, line, "out of memory"), -2;
    memset(r->set + r->ns, 0, sizeof *r->set);
    snprintf(r->set[r->ns].name, sizeof r->set[0].name, "%s", name);
    r->set[r->ns].line = line;
    return r->ns++;
}

static int jamfe_inp__setadd(jamfe_inp__rd *r, int s, int id)
{
    jamfe_inp__set *t = r->set + s;
    if (!jamfe_inp__grow((void **)&t->id, &t->cap, t->n, sizeof(int))) return jamfe_inp__err(r, r->line, "out of memory");
    t->id[t->n++] = id;
    return 0;
}

static int jamfe_inp__cmp2(const void *a, const void *b)
{
    const int *x = (const int *)a, *y = (const int *)b;
    return x[0] != y[0] ? (x[0] < y[0] ? -1 : 1) : (x[1] < y[1] ? -1 : x[1] > y[1]);
}

/* The (number, index) pairs of ids[0..n) sorted by number; -1 with "<what>
   N defined again (first at line M)" if a number repeats. */
static int jamfe_inp__map(jamfe_inp__rd *r, const int *ids, const int *lines, int n, int *pairs, const char *what)
{
    int i;
    for (i = 0; i < n; i++) {
        pairs[2 * i] = ids[i];
        pairs[2 * i + 1] = i;
    }
    qsort(pairs, (size_t)n, 2 * sizeof(int), jamfe_inp__cmp2);
    for (i = 1; i < n; i++) /* equal numbers sort by index: the earlier is the first definition */
        if (pairs[2 * i] == pairs[2 * i - 2])
            return jamfe_inp__err(r, lines[pairs[2 * i + 1]], "%s %d defined again (first at line %d)", what, pairs[2 * i],
                                  lines[pairs[2 * i - 1]]);
    return 0;
}

/* Index of number id in the sorted (number, index) pairs, or -1. */
static int jamfe_inp__find(const int *pairs, int n, int id)
{
    int lo = 0, hi = n - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        if (pairs[2 * mid] == id) return pairs[2 * mid + 1];
        if (pairs[2 * mid] < id) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

static int jamfe_inp__root(int *u, int a)
{
    while (u[a] != a) a = u[a] = u[u[a]];
    return a;
}

static void jamfe_inp__free_rd(jamfe_inp__rd *r)
{
    int i;
    for (i = 0; i < r->ns; i++) free(r->set[i].id);
    free(r->set);
    free(r->nid);
    free(r->nline);
    free(r->X);
    free(r->eid);
    free(r->eline);
    free(r->enode);
    free(r->sfline);
    free(r->sfface);
    free(r->sfref);
}

/* The data lines of the keyword being read, until the next keyword. */
enum {
    JAMFE_INP__SKIP, JAMFE_INP__NODE, JAMFE_INP__ELEMENT, JAMFE_INP__ELSET, JAMFE_INP__SURFACE,
    JAMFE_INP__INSTANCE, /* must have no data lines (no transformation) */
    JAMFE_INP__HEADING   /* free text */
};

/* Read the deck text[0..n) (file: the name for messages) into mesh (empty on
   entry) and im. Returns 0, or -1 with msg "file:line: what". */
static int jamfe_inp_read(const char *text, size_t n, const char *file, jamfe_mesh *mesh, jamfe_inp_mesh *im,
                          char *msg, size_t len)
{
    jamfe_inp__rd r;
    int state = JAMFE_INP__SKIP, cur_set = -1, gen = 0, n_part = 0, i, k, rc = -1, got;
    int pend = 0, pend_line = 0, pend_f[9], elset_all = -1, cont;
    int *np = NULL, *ep = NULL, *used = NULL, *uf = NULL, *comp = NULL, *body = NULL, *hex = NULL, *owner = NULL;
    double *X = NULL;
    memset(&r, 0, sizeof r);
    memset(im, 0, sizeof *im);
    r.p = text;
    r.end = text + n;
    r.file = file ? file : "deck";
    r.msg = msg;
    r.len = len;
    while ((got = jamfe_inp__next(&r)) > 0) {
        char *f[JAMFE_INP__MAXF];
        int nf;
        if (r.buf[0] == '*' && r.buf[1] == '*') continue; /* comment */
        if (r.buf[0] == '*') {
            char kw[64];
            if (pend) {
                jamfe_inp__err(&r, pend_line, "element %d has %d nodes, not 8 (C3D8 family)", pend_f[0], pend - 1);
                goto done;
            }
            jamfe_inp__upper(r.buf);
            nf = jamfe_inp__fields(r.buf, f, JAMFE_INP__MAXF);
            if (nf > JAMFE_INP__MAXF) {
                jamfe_inp__err(&r, r.line, "more than %d fields on a line", JAMFE_INP__MAXF);
                goto done;
            }
            snprintf(kw, sizeof kw, "%s", f[0]);
            state = JAMFE_INP__SKIP;
            if (!strcmp(kw, "*STEP")) break; /* history data: not the mesh */
            if (!strcmp(kw, "*NODE")) {
                state = JAMFE_INP__NODE;
            } else if (!strcmp(kw, "*ELEMENT")) {
                const char *t = jamfe_inp__param(f, nf, "TYPE"), *es = jamfe_inp__param(f, nf, "ELSET");
                if (!t || !*t) {
                    jamfe_inp__err(&r, r.line, "*ELEMENT without TYPE=");
                    goto done;
                }
                if (strcmp(t, "C3D8") && strcmp(t, "C3D8H") && strcmp(t, "C3D8I") && strcmp(t, "C3D8R") &&
                    strcmp(t, "C3D8RH")) {
                    jamfe_inp__err(&r, r.line, "element type %.20s is not read (the 8-node bricks C3D8, C3D8H, C3D8I, "
                                   "C3D8R, C3D8RH are)", t);
                    goto done;
                }
                cur_set = -1;
                if (es && (cur_set = jamfe_inp__setidx(&r, es, 1, r.line)) < 0) goto done;
                state = JAMFE_INP__ELEMENT;
            } else if (!strcmp(kw, "*ELSET")) {
                const char *es = jamfe_inp__param(f, nf, "ELSET");
                if (!es || !*es) {
                    jamfe_inp__err(&r, r.line, "*ELSET without ELSET=");
                    goto done;
                }
                if ((cur_set = jamfe_inp__setidx(&r, es, 1, r.line)) < 0) goto done;
                gen = jamfe_inp__param(f, nf, "GENERATE") != NULL;
                state = JAMFE_INP__ELSET;
            } else if (!strcmp(kw, "*SURFACE")) {
                const char *t = jamfe_inp__param(f, nf, "TYPE");
                if (t && strcmp(t, "ELEMENT")) {
                    jamfe_inp__err(&r, r.line, "*SURFACE, TYPE=%.20s is not read (TYPE=ELEMENT is)", t);
                    goto done;
                }
                state = JAMFE_INP__SURFACE;
            } else if (!strcmp(kw, "*INCLUDE")) {
                jamfe_inp__err(&r, r.line, "*INCLUDE is not read: paste the included file into the deck");
                goto done;
            } else if (!strcmp(kw, "*PART")) {
                if (++n_part > 1) {
                    jamfe_inp__err(&r, r.line, "a second *PART: write the assembly as one flat deck (no parts)");
                    goto done;
                }
            } else if (!strcmp(kw, "*INSTANCE") || !strcmp(kw, "*END PART") || !strcmp(kw, "*ASSEMBLY") ||
                       !strcmp(kw, "*END INSTANCE") || !strcmp(kw, "*END ASSEMBLY") || !strcmp(kw, "*HEADING")) {
                if (!strcmp(kw, "*INSTANCE")) state = JAMFE_INP__INSTANCE;
                if (!strcmp(kw, "*HEADING")) state = JAMFE_INP__HEADING;
            } else if (!strstr(im->skipped, kw)) {
                size_t l = strlen(im->skipped);
                if (l + strlen(kw) + 2 < sizeof im->skipped)
                    snprintf(im->skipped + l, sizeof im->skipped - l, "%s%s", l ? " " : "", kw);
            }
            continue;
        }
        if (state == JAMFE_INP__HEADING || state == JAMFE_INP__SKIP) continue;
        if (!r.buf[0]) continue;
        if (state == JAMFE_INP__INSTANCE) {
            jamfe_inp__err(&r, r.line, "*INSTANCE with a translation or rotation is not read");
            goto done;
        }
        cont = r.buf[strlen(r.buf) - 1] == ','; /* an element continued on the next line */
        nf = jamfe_inp__fields(r.buf, f, JAMFE_INP__MAXF);
        if (nf > JAMFE_INP__MAXF) {
            jamfe_inp__err(&r, r.line, "more than %d fields on a line", JAMFE_INP__MAXF);
            goto done;
        }
        if (state == JAMFE_INP__NODE) {
            double x[3] = {0, 0, 0};
            int id;
            if (nf < 2 || nf > 4) {
                jamfe_inp__err(&r, r.line, "a node line is 'number, x, y, z' (%d fields)", nf);
                goto done;
            }
            if (!jamfe_inp__int(f[0], &id) || id < 1) {
                jamfe_inp__err(&r, r.line, "node number '%.30s' is not a positive integer", f[0]);
                goto done;
            }
            for (k = 1; k < nf; k++)
                if (!jamfe_inp__real(f[k], x + k - 1)) {
                    jamfe_inp__err(&r, r.line, "node %d: coordinate '%.30s' is not a finite number", id, f[k]);
                    goto done;
                }
            if (!jamfe_inp__grow((void **)&r.nid, &r.cn, r.nn, sizeof(int)) ||
                !(r.nline = (int *)realloc(r.nline, sizeof(int) * (size_t)r.cn)) ||
                !(r.X = (double *)realloc(r.X, sizeof(double) * 3 * (size_t)r.cn))) {
                jamfe_inp__err(&r, r.line, "out of memory");
                goto done;
            }
            r.nid[r.nn] = id;
            r.nline[r.nn] = r.line;
            memcpy(r.X + 3 * (size_t)r.nn, x, sizeof x);
            r.nn++;
        } else if (state == JAMFE_INP__ELEMENT) {
            /* number and 8 nodes, possibly continued on the next lines */
            if (pend == 0) pend_line = r.line;
            for (k = 0; k < nf; k++) {
                int v;
                if (pend >= 9) {
                    jamfe_inp__err(&r, pend_line, "element %d has more than 8 nodes (C3D8 family)", pend_f[0]);
                    goto done;
                }
                if (!jamfe_inp__int(f[k], &v) || v < 1) {
                    jamfe_inp__err(&r, r.line, "'%.30s' is not a positive integer (element number and 8 nodes)", f[k]);
                    goto done;
                }
                pend_f[pend++] = v;
            }
            if (pend < 9 && cont) continue;
            if (pend != 9) {
                jamfe_inp__err(&r, pend_line, "element %d has %d nodes, not 8 (C3D8 family)", pend_f[0], pend - 1);
                goto done;
            }
            pend = 0;
            if (!jamfe_inp__grow((void **)&r.eid, &r.ce, r.ne, sizeof(int)) ||
                !(r.eline = (int *)realloc(r.eline, sizeof(int) * (size_t)r.ce)) ||
                !(r.enode = (int *)realloc(r.enode, sizeof(int) * 8 * (size_t)r.ce))) {
                jamfe_inp__err(&r, r.line, "out of memory");
                goto done;
            }
            r.eid[r.ne] = pend_f[0];
            r.eline[r.ne] = pend_line;
            memcpy(r.enode + 8 * (size_t)r.ne, pend_f + 1, 8 * sizeof(int));
            r.ne++;
            if (cur_set >= 0 && jamfe_inp__setadd(&r, cur_set, pend_f[0])) goto done;
        } else if (state == JAMFE_INP__ELSET) {
            if (gen) {
                int a, b, c = 1;
                if ((nf != 2 && nf != 3) || !jamfe_inp__int(f[0], &a) || !jamfe_inp__int(f[1], &b) ||
                    (nf == 3 && !jamfe_inp__int(f[2], &c)) || a < 1 || b < a || c < 1 || (double)(b - a) / c > 1e8) {
                    jamfe_inp__err(&r, r.line, "*ELSET, GENERATE takes 'first, last[, step]' with 1 <= first <= last");
                    goto done;
                }
                for (k = a; k <= b; k += c) {
                    if (jamfe_inp__setadd(&r, cur_set, k)) goto done;
                    if (k > 2147483647 - c) break;
                }
            } else
                for (k = 0; k < nf; k++) {
                    int v;
                    if (!*f[k]) continue;
                    if (jamfe_inp__int(f[k], &v)) {
                        if (v < 1) {
                            jamfe_inp__err(&r, r.line, "element number %d in *ELSET %s", v, r.set[cur_set].name);
                            goto done;
                        }
                        if (jamfe_inp__setadd(&r, cur_set, v)) goto done;
                    } else { /* the members of an earlier set */
                        int s, q;
                        jamfe_inp__upper(f[k]);
                        s = jamfe_inp__setidx(&r, f[k], 0, r.line);
                        if (s < 0 || s == cur_set) {
                            jamfe_inp__err(&r, r.line, "'%.40s' is neither an element number nor an earlier element set",
                                           f[k]);
                            goto done;
                        }
                        for (q = 0; q < r.set[s].n; q++)
                            if (jamfe_inp__setadd(&r, cur_set, r.set[s].id[q])) goto done;
                    }
                }
        } else if (state == JAMFE_INP__SURFACE) {
            int face = -1, ref, v;
            if (nf < 1 || nf > 2 || !*f[0]) {
                jamfe_inp__err(&r, r.line, "a *SURFACE line is 'element or element set, S1..S6'");
                goto done;
            }
            if (nf == 2) {
                jamfe_inp__upper(f[1]);
                if (f[1][0] != 'S' || f[1][1] < '1' || f[1][1] > '6' || f[1][2]) {
                    jamfe_inp__err(&r, r.line, "face '%.20s': hexahedra have faces S1..S6", f[1]);
                    goto done;
                }
                face = f[1][1] - '1';
            }
            if (jamfe_inp__int(f[0], &v)) {
                if (v < 1) {
                    jamfe_inp__err(&r, r.line, "element number %d in *SURFACE", v);
                    goto done;
                }
                ref = v;
            } else {
                jamfe_inp__upper(f[0]);
                ref = jamfe_inp__setidx(&r, f[0], 0, r.line);
                if (ref < 0) {
                    jamfe_inp__err(&r, r.line, "'%.40s' is neither an element number nor an earlier element set", f[0]);
                    goto done;
                }
                ref = -1 - ref;
            }
            if (!jamfe_inp__grow((void **)&r.sfref, &r.csf, r.nsf, sizeof(int)) ||
                !(r.sfline = (int *)realloc(r.sfline, sizeof(int) * (size_t)r.csf)) ||
                !(r.sfface = (int *)realloc(r.sfface, sizeof(int) * (size_t)r.csf))) {
                jamfe_inp__err(&r, r.line, "out of memory");
                goto done;
            }
            r.sfref[r.nsf] = ref;
            r.sfline[r.nsf] = r.line;
            r.sfface[r.nsf++] = face;
        }
    }
    if (got < 0) goto done;
    if (pend) {
        jamfe_inp__err(&r, pend_line, "element %d has %d nodes, not 8 (C3D8 family)", pend_f[0], pend - 1);
        goto done;
    }
    /* number -> index maps; duplicates are errors */
    np = (int *)malloc(sizeof(int) * 2 * (size_t)(r.nn + 1));
    ep = (int *)malloc(sizeof(int) * 2 * (size_t)(r.ne + 1));
    used = (int *)malloc(sizeof(int) * (size_t)(r.nn + 1));
    hex = (int *)malloc(sizeof(int) * 8 * (size_t)(r.ne + 1));
    if (!np || !ep || !used || !hex) {
        jamfe_inp__err(&r, r.line, "out of memory");
        goto done;
    }
    if (jamfe_inp__map(&r, r.nid, r.nline, r.nn, np, "node")) goto done;
    if (r.ne == 0) {
        jamfe_inp__err(&r, r.line, "no *ELEMENT of the C3D8 family in the deck");
        goto done;
    }
    if (jamfe_inp__map(&r, r.eid, r.eline, r.ne, ep, "element")) goto done;
    /* nodes used by elements, in the deck's order (unused ones, such as
       virtual nodes of *EQUATIONs, are dropped) */
    for (i = 0; i < r.nn; i++) used[i] = -1;
    for (i = 0; i < r.ne; i++)
        for (k = 0; k < 8; k++) {
            int q = jamfe_inp__find(np, r.nn, r.enode[8 * i + k]), a;
            if (q < 0) {
                jamfe_inp__err(&r, r.eline[i], "element %d: node %d is not defined", r.eid[i], r.enode[8 * i + k]);
                goto done;
            }
            for (a = 0; a < k; a++)
                if (r.enode[8 * i + a] == r.enode[8 * i + k]) {
                    jamfe_inp__err(&r, r.eline[i], "element %d: node %d appears twice", r.eid[i], r.enode[8 * i + k]);
                    goto done;
                }
            used[q] = 0;
            hex[8 * i + k] = q;
        }
    im->n_nodes = 0;
    for (i = 0; i < r.nn; i++)
        if (used[i] == 0) used[i] = im->n_nodes++;
    X = (double *)malloc(sizeof(double) * 3 * (size_t)im->n_nodes);
    im->node_id = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    im->elem_id = (int *)malloc(sizeof(int) * (size_t)r.ne);
    uf = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    comp = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    body = (int *)malloc(sizeof(int) * (size_t)r.ne);
    owner = (int *)malloc(sizeof(int) * (size_t)r.ne);
    if (!X || !im->node_id || !im->elem_id || !uf || !comp || !body || !owner) {
        jamfe_inp__err(&r, r.line, "out of memory");
        goto done;
    }
    for (i = 0; i < r.nn; i++)
        if (used[i] >= 0) {
            memcpy(X + 3 * (size_t)used[i], r.X + 3 * (size_t)i, 3 * sizeof(double));
            im->node_id[used[i]] = r.nid[i];
        }
    for (i = 0; i < 8 * r.ne; i++) hex[i] = used[hex[i]];
    for (i = 0; i < r.ne; i++) im->elem_id[i] = r.eid[i];
    im->n_hex = r.ne;

    /* bodies: connected components, numbered by their first element */
    for (i = 0; i < im->n_nodes; i++) uf[i] = i, comp[i] = -1;
    for (i = 0; i < r.ne; i++)
        for (k = 1; k < 8; k++) {
            int a = jamfe_inp__root(uf, hex[8 * i]), b = jamfe_inp__root(uf, hex[8 * i + k]);
            if (a != b) uf[a < b ? b : a] = a < b ? a : b;
        }
    im->n_bodies = 0;
    for (i = 0; i < r.ne; i++) {
        int a = jamfe_inp__root(uf, hex[8 * i]);
        if (comp[a] < 0) comp[a] = im->n_bodies++;
        body[i] = comp[a];
    }
    /* names: from the element sets when they (without a set of all elements) partition the elements */
    for (i = 0; i < r.ne; i++) owner[i] = -1;
    im->named_by_sets = 1;
    for (k = 0; k < r.ns && im->named_by_sets; k++) {
        int q;
        for (q = 0; q < r.set[k].n; q++) {
            int e = jamfe_inp__find(ep, r.ne, r.set[k].id[q]);
            if (e < 0) {
                jamfe_inp__err(&r, r.set[k].line, "element set %s: element %d is not defined", r.set[k].name,
                               r.set[k].id[q]);
                goto done;
            }
        }
        if (r.set[k].n >= r.ne && elset_all < 0) { /* a set of every element (say EALL) names nothing */
            int all = 1, *seen = (int *)calloc((size_t)r.ne, sizeof(int));
            if (!seen) {
                jamfe_inp__err(&r, r.line, "out of memory");
                goto done;
            }
            for (q = 0; q < r.set[k].n; q++) seen[jamfe_inp__find(ep, r.ne, r.set[k].id[q])] = 1;
            for (q = 0; q < r.ne; q++) all &= seen[q];
            free(seen);
            if (all) {
                elset_all = k;
                continue;
            }
        }
        for (q = 0; q < r.set[k].n; q++) {
            int e = jamfe_inp__find(ep, r.ne, r.set[k].id[q]);
            if (owner[e] >= 0 && owner[e] != k) im->named_by_sets = 0;
            owner[e] = k;
        }
    }
    for (i = 0; i < r.ne && im->named_by_sets; i++) /* every element in exactly one set */
        if (owner[i] < 0) im->named_by_sets = 0;
    im->body_name = (char(*)[48])calloc((size_t)im->n_bodies, sizeof *im->body_name);
    if (!im->body_name) {
        jamfe_inp__err(&r, r.line, "out of memory");
        goto done;
    }
    for (i = 0; i < r.ne; i++) {
        char *nm = im->body_name[body[i]];
        if (nm[0]) continue;
        if (im->named_by_sets) snprintf(nm, sizeof im->body_name[0], "%s", r.set[owner[i]].name);
        else snprintf(nm, sizeof im->body_name[0], "component %d", body[i]);
    }

    /* surfaces: element index and face */
    {
        size_t total = 0;
        int q, w = 0;
        for (i = 0; i < r.nsf; i++) total += r.sfref[i] >= 0 ? 1 : (size_t)r.set[-1 - r.sfref[i]].n;
        if (total > 0x3fffffff) { /* a set named again and again: more faces than an int counts */
            jamfe_inp__err(&r, r.line, "*SURFACE names %.3g faces", (double)total);
            goto done;
        }
        im->surf = (int *)malloc(sizeof(int) * 2 * (total + 1));
        if (!im->surf) {
            jamfe_inp__err(&r, r.line, "out of memory");
            goto done;
        }
        for (i = 0; i < r.nsf; i++) {
            int cnt = r.sfref[i] >= 0 ? 1 : r.set[-1 - r.sfref[i]].n;
            for (q = 0; q < cnt; q++) {
                int id = r.sfref[i] >= 0 ? r.sfref[i] : r.set[-1 - r.sfref[i]].id[q];
                int e = jamfe_inp__find(ep, r.ne, id);
                if (e < 0) {
                    jamfe_inp__err(&r, r.sfline[i], "*SURFACE: element %d is not defined", id);
                    goto done;
                }
                im->surf[2 * w] = e;
                im->surf[2 * w + 1] = r.sfface[i];
                w++;
            }
        }
        im->n_surf = w;
    }
    if (jamfe_mesh_add(mesh, im->n_nodes, X, r.ne, hex, body) != JAMFE_OK) {
        jamfe_inp__err(&r, r.line, "out of memory");
        goto done;
    }
    rc = 0;
done:
    if (rc) jamfe_inp_mesh_free(im);
    jamfe_inp__free_rd(&r);
    free(np);
    free(ep);
    free(used);
    free(hex);
    free(X);
    free(uf);
    free(comp);
    free(body);
    free(owner);
    return rc;
}

/* Keep only the contact facets that the deck's *SURFACEs name (no-op when
   it has none). *n_named receives the number of named faces that are no
   contact facet (interior, or in a cell-boundary plane). Call after
   jamfe_periodic and before jamfe_contact_setup. */
static void jamfe_inp_surfaces(jamfe_model *m, const jamfe_inp_mesh *im, int *n_unused)
{
    int i, k, w = 0, *mark;
    *n_unused = 0;
    if (im->n_surf == 0) return;
    mark = (int *)calloc(6 * (size_t)m->mesh.n_hex, sizeof(int)); /* 1 named, 2 named and a facet */
    if (!mark) return;
    for (i = 0; i < im->n_surf; i++)
        for (k = 0; k < 6; k++)
            if (im->surf[2 * i + 1] < 0 || im->surf[2 * i + 1] == k) mark[6 * im->surf[2 * i] + k] |= 1;
    for (i = 0; i < m->n_facets; i++) {
        int e = m->facet_hex[2 * i], f = m->facet_hex[2 * i + 1];
        if (!(mark[6 * e + f] & 1)) continue;
        mark[6 * e + f] |= 2;
        memmove(m->facet + 4 * w, m->facet + 4 * i, 4 * sizeof(int));
        m->facet_hex[2 * w] = e;
        m->facet_hex[2 * w + 1] = f;
        m->facet_body[w++] = m->facet_body[i];
    }
    m->n_facets = w;
    for (i = 0; i < im->n_surf; i++)
        if (im->surf[2 * i + 1] >= 0 && mark[6 * im->surf[2 * i] + im->surf[2 * i + 1]] == 1) (*n_unused)++;
    free(mark);
}

#endif /* JAMFE_INP_H */
