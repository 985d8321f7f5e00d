/* The exported deck's periodic images and contact pairs (cli/jamfe_inp_write.h,
   jamfe --export-inp): image nodes are the lattice copies x + L of their
   originals, tied through the node map; no two deck nodes are the same
   point of the super-cell; every interface is on one side only (one pass);
   every contact that jamfe's own run uses (Step C and a shear mode) is in
   the deck; the deck carries the fibre locks and springs and reads back as
   the master cell. CalculiX itself is not needed (crosscheck/run.sh runs it). */
#include <string.h>
#include "harness.h"
#include "cli/jamfe_inp_read.h" /* the deck read back */
#include "cli/jamfe_inp_write.h"

static int facet_has(const jamfe_model *m, int f, int node)
{
    int a;
    for (a = 0; a < 4; a++)
        if (m->facet[4 * f + a] == node) return 1;
    return 0;
}

static int group_has_facet(const jamfe_inp_images *im, int G, int f)
{
    int i;
    for (i = im->gstart[G]; i < im->gstart[G + 1]; i++)
        if (im->gfacet[i] == f) return 1;
    return 0;
}

/* The fibre instance of body b shifted by image img: its class and lattice
   offset (the axes along which the class repeats itself dropped). */
static void instance(const jamfe_inp__bclass *bc, int b, int img, double key[4])
{
    int k;
    key[0] = bc[b].cls;
    key[1] = bc[b].off[0] + img % 3 - 1;
    key[2] = bc[b].off[1] + (img / 3) % 3 - 1;
    key[3] = bc[b].off[2] + img / 9 - 1;
    for (k = 0; k < 3; k++)
        if (bc[b].mask & (1 << k)) key[1 + k] = 0;
}

static int same_instance(const double a[4], const double b[4])
{
    return fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) + fabs(a[3] - b[3]) < 1e-6;
}

/* Is the interface "slave node sn (body b) against facet f in image img" in
   the deck: as such (a group with a facet at sn has master face (f, img)),
   or as the other pass (a group holding f has a master face of the fibre
   instance of sn, seen from f's cell: b at the opposite shift 26 - img, or
   another piece of the same periodic fibre)? */
static int covered(const jamfe_model *m, const jamfe_inp_images *im, const jamfe_inp__bclass *bc, int sn, int b, int f,
                   int img)
{
    int s, i, G, q;
    double want[4], got[4];
    instance(bc, b, 26 - img, want);
    for (s = 0; s < im->n_surf; s++) {
        G = im->surf_group[s];
        for (i = im->sstart[s]; i < im->sstart[s + 1]; i++) {
            if (im->sfacet[i] == f && im->simg[i] == img) { /* as such */
                for (q = im->gstart[G]; q < im->gstart[G + 1]; q++)
                    if (facet_has(m, im->gfacet[q], sn)) return 1;
            }
            if (!group_has_facet(im, G, f)) continue;
            instance(bc, m->facet_body[im->sfacet[i]], im->simg[i], got);
            if (same_instance(want, got)) return 1;
        }
    }
    return 0;
}

/* One geometry: the image and pair invariants, and the contacts of jamfe's
   Step C and of `mode` to `strain` in 2 points. */
static void check_geometry(const char *name, int geometry, double R, int mode, double strain)
{
    jamfe_model m;
    jamfe_rve_opts ro;
    jamfe_contact_opts co;
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_info info;
    jamfe_inp_images im;
    jamfe_state C, W;
    jamfe_solver_opts so;
    char msg[256], label[160];
    int anchor, i, k, bad, r, *nbody = NULL;
    double reach;
    jamfe_inp__bclass *bc = NULL;
    memset(&ro, 0, sizeof ro);
    memset(&co, 0, sizeof co);
    memset(&so, 0, sizeof so);
    ro.geometry = geometry;
    ro.t = 1e-3;
    ro.R = R * 1e-3;
    ro.mesh = 2;
    co.mu = 0.6;
    co.surface = JAMFE_SURFACE_FACETED; /* the deck's surfaces are the facets */
    r = jamfe_rve_model(&m, &ro, &mat, &co, 101e3, &info, &anchor);
    snprintf(label, sizeof label, "inp images %s: model builds", name);
    if (!th_check(r == JAMFE_OK, label, "%s", r == JAMFE_OK ? "ok" : m.msg)) {
        jamfe_model_free(&m);
        return;
    }
    reach = jamfe_inp_reach(&m, strain);
    r = jamfe_inp_images_build(&m, reach, 0, &im, msg, sizeof msg);
    snprintf(label, sizeof label, "inp images %s: images and pairs built", name);
    if (!th_check(r == 0, label, "%s", r == 0 ? "ok" : msg)) {
        jamfe_model_free(&m);
        return;
    }
    snprintf(label, sizeof label, "inp images %s: image elements (%d) and nodes (%d), %d pairs", name, im.n_hex,
             im.n_nodes, im.n_surf);
    th_check(im.n_hex > 0 && im.n_nodes > 0 && im.n_surf > 0, label, "reach %.3g t", reach / 1e-3);

    /* image nodes: X = X_orig + L exactly; each image element is its
       original translated by L (its nodes image nodes of the same shift or
       master-cell nodes of the same independent node and offset) */
    bad = 0;
    for (i = 0; i < im.n_nodes; i++) {
        double L[3];
        jamfe_inp__shift(&m, im.img[i], L);
        for (k = 0; k < 3; k++)
            if (im.X[3 * i + k] != m.mesh.X[3 * (size_t)im.node[i] + k] + L[k]) bad++;
    }
    for (i = 0; i < im.n_hex; i++) {
        int a, e = im.hex_orig[i];
        double L[3];
        jamfe_inp__shift(&m, im.hex_img[i], L);
        for (a = 0; a < 8; a++) {
            int o = m.mesh.hex[8 * e + a], d = im.hex[8 * i + a];
            const double *X = d < m.mesh.n_nodes ? m.mesh.X + 3 * (size_t)d : im.X + 3 * (size_t)(d - m.mesh.n_nodes);
            int rd = d < m.mesh.n_nodes ? m.rep[d] : m.rep[im.node[d - m.mesh.n_nodes]];
            for (k = 0; k < 3; k++)
                if (fabs(X[k] - m.mesh.X[3 * (size_t)o + k] - L[k]) > 1e-12) bad++;
            if (rd != m.rep[o]) bad++;
        }
    }
    snprintf(label, sizeof label, "inp images %s: image nodes and elements are the lattice copies x + L", name);
    th_eq_int(label, bad, 0);

    /* no two deck nodes are one point of the super-cell (same independent
       node, same position): the surfaces join across the cell boundary */
    bad = 0;
    for (i = 0; i < im.n_nodes; i++) {
        int j;
        for (j = 0; j < m.mesh.n_nodes + i; j++) {
            const double *Y = j < m.mesh.n_nodes ? m.mesh.X + 3 * (size_t)j : im.X + 3 * (size_t)(j - m.mesh.n_nodes);
            int rj = j < m.mesh.n_nodes ? m.rep[j] : m.rep[im.node[j - m.mesh.n_nodes]];
            if (rj == m.rep[im.node[i]] && fabs(Y[0] - im.X[3 * i]) < 1e-12 && fabs(Y[1] - im.X[3 * i + 1]) < 1e-12 &&
                fabs(Y[2] - im.X[3 * i + 2]) < 1e-12)
                bad++;
        }
    }
    snprintf(label, sizeof label, "inp images %s: each super-cell point is one deck node", name);
    th_eq_int(label, bad, 0);

    /* one pass: a master face (f, img) of group G (body b) and its twin,
       a face of b at 26 - img in a group holding f, never both */
    bad = 0;
    for (i = 0; i < im.n_surf; i++) {
        int q, s2, G = im.surf_group[i];
        for (q = im.sstart[i]; q < im.sstart[i + 1]; q++)
            for (s2 = 0; s2 < im.n_surf; s2++) {
                int q2;
                if (!group_has_facet(&im, im.surf_group[s2], im.sfacet[q])) continue;
                for (q2 = im.sstart[s2]; q2 < im.sstart[s2 + 1]; q2++)
                    if (im.simg[q2] == 26 - im.simg[q] && group_has_facet(&im, G, im.sfacet[q2])) bad++;
            }
    }
    snprintf(label, sizeof label, "inp images %s: one pass (no interface on both sides)", name);
    th_eq_int(label, bad, 0);

    /* every contact of jamfe's own run is in the deck */
    bc = (jamfe_inp__bclass *)malloc(sizeof *bc * (size_t)m.mesh.n_bodies);
    nbody = (int *)malloc(sizeof(int) * (size_t)m.mesh.n_nodes);
    if (bc && nbody) {
        double Ai[9];
        jamfe_inv3(m.A, Ai);
        for (i = 0; i < m.mesh.n_hex; i++)
            for (k = 0; k < 8; k++) nbody[m.mesh.hex[8 * i + k]] = m.mesh.body[i];
        if (jamfe_inp__classes(&m, Ai, bc)) { /* out of memory: the check is skipped */
            free(bc);
            bc = NULL;
        }
    }
    if (!th_quick && bc && nbody && jamfe_state_init(&C, &m) == JAMFE_OK) {
        int n_act = 0, missed = 0, phase, stick, slip;
        jamfe_state_init(&W, &m);
        r = jamfe_pressurise(&m, &C, 101e3, anchor, &so, NULL);
        for (phase = 0; phase < 2 && r == JAMFE_OK; phase++) {
            const jamfe_state *S = phase ? &W : &C;
            if (phase == 1) {
                r = jamfe_run_mode(&m, &C, mode, strain, 2, &so, NULL, NULL, &W);
                if (r != JAMFE_OK) break;
            }
            for (k = 0; k < m.n_slaves; k++) {
                if (S->c_stat[k] == 0 || S->c_facet[k] < 0) continue;
                n_act++;
                if (!covered(&m, &im, bc, m.slave[k], nbody[m.slave[k]], S->c_facet[k], S->c_img[k])) missed++;
            }
        }
        jamfe_contact_count(&m, &W, &stick, &slip);
        snprintf(label, sizeof label, "inp images %s: jamfe's run (Step C, %s to %g) converges", name,
                 jamfe_mode_name(mode), strain);
        th_check(r == JAMFE_OK, label, "%s", r == JAMFE_OK ? "ok" : m.msg);
        snprintf(label, sizeof label, "inp images %s: every contact jamfe uses is a pair of the deck", name);
        th_check(n_act > 0 && missed == 0, label, "%d of %d contacts (Step C and %s) missing; %d stick, %d slip at the end",
                 missed, n_act, jamfe_mode_name(mode), stick, slip);
        jamfe_state_free(&W);
        jamfe_state_free(&C);
    }
    free(bc);
    free(nbody);
    jamfe_inp_images_free(&im);
    jamfe_model_free(&m);
}

/* The deck of the staggered cell: equations for every dependent and image
   node, the springs, the Step 1 locks, and the reader gets the master cell
   back (image copies and springs skipped). */
static void check_deck(void)
{
    jamfe_model m;
    jamfe_rve_opts ro;
    jamfe_contact_opts co;
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_info info;
    jamfe_inp_opts io;
    jamfe_inp_images im;
    jamfe_mesh me;
    jamfe_inp_mesh rm;
    char path[512], msg[256];
    int anchor, r, i, n_dep = 0, n_eq = 0, n_spring = 0, n_lock = 0, n_img = 0, n_pairs = 0, step = 0;
    FILE *f;
    static char line[1024];
    memset(&ro, 0, sizeof ro);
    memset(&co, 0, sizeof co);
    memset(&io, 0, sizeof io);
    ro.geometry = JAMFE_RVE_STAGGERED;
    ro.t = 1e-3;
    ro.R = 0.5e-3;
    ro.mesh = 2;
    co.mu = 0.6;
    r = jamfe_rve_model(&m, &ro, &mat, &co, 101e3, &info, &anchor);
    if (!th_check(r == JAMFE_OK, "inp deck staggered: model builds", "%s", r == JAMFE_OK ? "ok" : m.msg)) {
        jamfe_model_free(&m);
        return;
    }
    io.p = 101e3;
    io.mu = 0.6;
    io.mode = 1;
    io.strain = 0.002;
    io.increments = 4;
    io.anchor = anchor;
    th_path(path, sizeof path, "images_staggered.inp");
    r = jamfe_inp_write(&m, path, &io, msg, sizeof msg);
    th_check(r == 0, "inp deck staggered: written", "%s", r == 0 ? path : msg);
    if (r != 0 || jamfe_inp_images_build(&m, jamfe_inp_reach(&m, io.strain), 0, &im, msg, sizeof msg) != 0) {
        jamfe_model_free(&m);
        return;
    }
    for (i = 0; i < m.mesh.n_nodes; i++) n_dep += m.rep[i] != i;
    f = fopen(path, "r");
    while (f && fgets(line, sizeof line, f)) {
        if (!strncmp(line, "*EQUATION", 9)) n_eq++;
        if (!strncmp(line, "*SPRING,", 8)) n_spring++;
        if (!strncmp(line, "*CONTACT PAIR", 13)) n_pairs++;
        if (!strncmp(line, "*STEP", 5)) step++;
        if (step == 1 && !strncmp(line, "** lock ", 8)) n_lock++;
        if (!strncmp(line, "** image element ", 17)) n_img++;
    }
    if (f) fclose(f);
    {
        int n_aux = 0;
        for (i = 0; i < m.n_springs; i++) n_aux += m.spring_node[i][1] >= 0 && m.spring_affine[i];
        th_eq_int("inp deck staggered: 3 equations per dependent, image and spring-end node", n_eq,
                  3 * (n_dep + im.n_nodes + n_aux));
    }
    th_check(n_spring == m.n_springs && n_lock == m.n_locks && m.n_locks > 0,
             "inp deck staggered: jamfe's springs as *SPRING, its locks held in Step 1", "%d springs (%d), %d locks (%d)",
             n_spring, m.n_springs, n_lock, m.n_locks);
    th_check(n_img == im.n_hex && n_pairs == im.n_surf, "inp deck staggered: the image elements and pairs built",
             "%d image elements, %d pairs", n_img, n_pairs);
    {
        long len;
        char *text = NULL;
        f = fopen(path, "rb");
        if (f && fseek(f, 0, SEEK_END) == 0 && (len = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0 &&
            (text = (char *)malloc((size_t)len)) && fread(text, 1, (size_t)len, f) == (size_t)len) {
            memset(&me, 0, sizeof me);
            r = jamfe_inp_read(text, (size_t)len, path, &me, &rm, msg, sizeof msg);
            th_check(r == 0 && me.n_nodes == m.mesh.n_nodes && me.n_hex == m.mesh.n_hex && strstr(rm.skipped, "EIMAGE"),
                     "inp deck staggered: read back as the master cell (images and springs skipped)",
                     "%s: %d nodes %d elements, skipped %s", r ? msg : "ok", me.n_nodes, me.n_hex, r ? "-" : rm.skipped);
            if (r == 0) jamfe_inp_mesh_free(&rm);
            jamfe_mesh_free(&me);
        } else
            th_check(0, "inp deck staggered: read back", "cannot read %s", path);
        free(text);
        if (f) fclose(f);
    }
    jamfe_inp_images_free(&im);
    jamfe_model_free(&m);
}

void test_inp_images(void)
{
    /* the master side of an interface flips with the shift (one pass) */
    {
        jamfe_inp__bclass bc[2] = {{0, 4, {0, 0, 0}}, {0, 4, {1, 0, 0}}};
        int img, bad = 0;
        for (img = 0; img < 27; img++) {
            int ab = jamfe_inp__master_side(bc, 0, 1, img, 0), ba = jamfe_inp__master_side(bc, 1, 0, 26 - img, 0);
            int same = img % 3 == 0 && (img / 3) % 3 == 1; /* s = (-1, 0, any): the same instance, neither */
            if (same ? (ab || ba) : ab == ba) bad++;
        }
        th_eq_int("inp images: exactly one side of each interface is the slave", bad, 0);
    }
    check_geometry("layers", JAMFE_RVE_LAYERS, 0, 1, 0.002);
    check_geometry("square R=0", JAMFE_RVE_SQUARE, 0, 3, 0.002);
    check_geometry("square R=0.5", JAMFE_RVE_SQUARE, 0.5, 1, 0.002);
    check_geometry("staggered R=0", JAMFE_RVE_STAGGERED, 0, 6, 0.002);
    check_geometry("staggered R=0.5", JAMFE_RVE_STAGGERED, 0.5, 1, 0.002);
    check_deck();
    (void)jamfe_inp_surfaces; /* (the reader's facet filter: tests/test_cli.c) */
}
