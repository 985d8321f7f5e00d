/* Tutorial 3 - two blocks pressed together and sheared: yield at mu p.

   The layered RVE (JAMFE_RVE_LAYERS; docs/theory.md section 4.2) holds two
   blocks stacked in y, separated by a gap delta = t/50. Through the periodic
   boundary, block 0's bottom and block 1's top are one layer, so the cell
   is an infinite stack with one contact interface per layer. The load path:
     Step C  close the gap and apply the vacuum pressure as the nominal
             stress -p I on the virtual points (sections 7.1, 7.2);
     Step D  mode xy: F = F^d . F^h with F^d = I + a e_x (x) e_y, i.e. the
             upper layer slides over the lower one (section 7.4).
   With exact stick (augmented Lagrangian, section 6.5) the layers first
   shear elastically with slope G; once the interface shear reaches the
   Coulomb limit mu x (contact pressure) they slide and the stress stays on
   a plateau: the "yield point" of the paper. The checked number is the
   plateau over mu p. (It is mu (p - ds_yy) exactly; shearing with F_yy held
   changes the normal stress by ds_yy ~ -1.5e-5 p, hence the 1e-4 tolerance.)
   Build and run:  make && build/gcc/tut3_sliding
   Exit status 0 when the plateau is mu p to within 1e-4 and the pre-yield
   slope is G to within 1e-3. */
#include <math.h>
#include <stdio.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

/* Output points of a mode, streamed by jamfe_run_mode as each converges. */
typedef struct curve {
    int n;
    double Fd[16], sxy[16], syy[16];
} curve;

static int fail(const char *msg, int code)
{
    fprintf(stderr, "tut3: %s\n", msg);
    return code;
}

static int keep(void *user, const jamfe_point *pt)
{
    curve *c = (curve *)user;
    c->Fd[c->n] = pt->Fd;      /* F^d_xy reached */
    c->sxy[c->n] = pt->ds[1];  /* ds = s - s^C, row-major: [1] is xy */
    c->syy[c->n++] = pt->ds[4];
    return c->n >= 16; /* non-zero would stop the run */
}

int main(void)
{
    const double t = 1e-3, p = 101e3, mu = 0.6; /* the paper's values (SI) */
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts o = {0};
    jamfe_rve_info info;
    jamfe_contact_opts co = {0};
    jamfe_mesh mesh = {0};
    jamfe_model m;
    jamfe_state C, w;
    curve c = {0};
    char msg[256];
    double G = mat.E / (2 * (1 + mat.nu)), slope, plateau;
    int anchor, k, stick, slip, ok;

    o.geometry = JAMFE_RVE_LAYERS;
    o.t = t;
    o.mesh = 1; /* 1 element per t: the layers deform homogeneously, so coarse is exact */
    if (jamfe_rve_mesh(&mesh, &o, &info, msg, sizeof msg) != JAMFE_OK) return fail(msg, 1);
    if (jamfe_model_init(&m, &mesh, &mat, JAMFE_ELEMENT_HYBRID) != JAMFE_OK) return fail(m.msg, 1);
    jamfe_mesh_free(&mesh);
    jamfe_periodic(&m, info.A, 0); /* also finds the contact surfaces: the interface */

    co.mu = mu;
    co.friction = JAMFE_FRICTION_EXACT; /* default: elastic slip, the paper's penalty law */
    /* co.cell = JAMFE_CELL_SUPER (0, default): the search includes the 26 images */
    jamfe_contact_setup(&m, &co); /* before jamfe_state_init: states carry contact history */
    jamfe_rve_constrain(&m, &info, p, &anchor); /* the gap to close in Step C, the anchor node */
    printf("layers: %d elements, %d contact slave nodes, penalty eps_N = %.3g Pa/m\n", m.mesh.n_hex, m.n_slaves,
           m.eps_n);

    jamfe_state_init(&C, &m);
    jamfe_state_init(&w, &m);
    if (jamfe_pressurise(&m, &C, p, anchor, NULL, NULL) != JAMFE_OK) return fail(m.msg, 1);
    printf("Step C: F^h_yy = %.7f, s^C_yy = %.6g Pa (= -p)\n", C.Fh[4], C.sC[4]);

    /* mode xy (index 3 i + j = 1) to F^d_xy - 0 = 2e-4 in 4 output points,
       from the Step C state C (not modified; w is the working state) */
    if (jamfe_run_mode(&m, &C, jamfe_mode_parse("xy"), 2e-4, 4, NULL, keep, &c, &w) != JAMFE_OK)
        return fail(m.msg, 1);
    for (k = 0; k < c.n; k++) printf("  F^d_xy = %.5f   ds_xy / (mu p) = %.6f\n", c.Fd[k], c.sxy[k] / (mu * p));
    jamfe_contact_count(&m, &w, &stick, &slip);
    printf("at the end: %d slaves stick, %d slip\n", stick, slip);

    slope = c.sxy[0] / c.Fd[0]; /* first point is before yield: F^d < mu p / G = 8.6e-5 */
    plateau = c.sxy[c.n - 1];
    printf("pre-yield slope / G = %.6f (exact stick: G)\n", slope / G);
    printf("plateau / (mu (p - ds_yy)) = %.12f\n", plateau / (mu * (p - c.syy[c.n - 1])));
    ok = fabs(plateau / (mu * p) - 1) <= 1e-4 && fabs(slope / G - 1) <= 1e-3;
    printf("CHECK yield plateau ds_xy/(mu p): measured %.6f, exact 1, error %.1e (tolerance 1e-4) %s\n",
           plateau / (mu * p), fabs(plateau / (mu * p) - 1), ok ? "PASS" : "FAIL");
    jamfe_state_free(&C);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
    return ok ? 0 : 1;
}
