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

#endif /* JAMFE_INP_H */
