/* Tutorial 2 - a periodic block: moduli from the virtual points.

   A periodic cell represents an infinite medium. jamfe_periodic ties every
   node on a "+" face of the cell to its partner on the "-" face,
       u(a) - u(b) = (F - I) (X(a) - X(b))          (paper Eq. 1),
   and makes the 9 components of H = F - I unknowns: the "virtual points"
   (docs/theory.md sections 5.2-5.3). Their reactions, divided by the cell
   volume V0, are exactly the homogenised nominal stress s = (1/V0) dW/dF
   (section 5.5). Here the cell is one homogeneous 2t x 2t x 2t block
   (JAMFE_RVE_BLOCK, no contact), so s must be the material's own stress:
     simple shear     F = I + g e_x (x) e_y   ->  s_xy = G g,  G = E / (2 (1 + nu))
     uniaxial strain  F = I + e e_y (x) e_y   ->  s_yy = M e,  M = E (1 - nu) / ((1 + nu)(1 - 2 nu))
   (M is the constrained, or P-wave, modulus: the stiffness of a layer
   squeezed normal to itself with no lateral expansion.)
   Build and run:  make && build/gcc/tut2_periodic
   Exit status 0 when both moduli are within 1e-5 of the exact values. */
#include <math.h>
#include <stdio.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

/* Prescribe F = I + H_end on every virtual point, solve, return s = P. */
static int strain_cell(jamfe_model *m, const double H_end[9], double s[9])
{
    jamfe_state st;
    int k, ok;
    jamfe_state_init(&st, m); /* u = 0, F = I */
    for (k = 0; k < 9; k++) m->H_end[k] = H_end[k];
    jamfe_step_begin(m, &st); /* ramp from the state's F to H_end */
    ok = jamfe_solve(m, &st, NULL, NULL) == JAMFE_OK && jamfe_homogenised_stress(m, &st, s) == JAMFE_OK;
    if (!ok) fprintf(stderr, "tut2: %s\n", m->msg);
    jamfe_state_free(&st);
    return ok;
}

static int check(const char *name, double got, double exact, double tol)
{
    double err = fabs(got / exact - 1);
    printf("CHECK %s: measured %.6f, exact %.6f, error %.1e (tolerance %.0e) %s\n", name, got, exact, err, tol,
           err <= tol ? "PASS" : "FAIL");
    return err <= tol;
}

int main(void)
{
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts o = {0}; /* zero = defaults */
    jamfe_rve_info info;
    jamfe_mesh mesh = {0};
    jamfe_model m;
    double E = mat.E, nu = mat.nu, H[9] = {0}, s[9], g = 1e-6;
    char msg[256];
    int k, n, indep = 0, ok = 1;

    o.geometry = JAMFE_RVE_BLOCK; /* one body filling the cell */
    o.t = 1e-3;                   /* t = 1 mm: the cell is 2 mm wide */
    o.mesh = 1;                   /* 1 element per t: 2 x 2 x 2 elements */
    if (jamfe_rve_mesh(&mesh, &o, &info, msg, sizeof msg) != JAMFE_OK) {
        fprintf(stderr, "tut2: %s\n", msg);
        return 1;
    }
    /* the model keeps its own copy of the mesh, which we may free now */
    if (jamfe_model_init(&m, &mesh, &mat, JAMFE_ELEMENT_HYBRID) != JAMFE_OK ||
        jamfe_periodic(&m, info.A, 0) != JAMFE_OK) { /* info.A: lattice vectors as columns */
        fprintf(stderr, "tut2: %s\n", m.msg);
        return 1;
    }
    jamfe_mesh_free(&mesh);
    for (n = 0; n < m.mesh.n_nodes; n++) indep += m.rep[n] == n; /* rep: independent partner */
    printf("cell %g x %g x %g m, V0 = %g m^3: %d nodes, %d independent after pairing\n", info.A[0], info.A[4],
           info.A[8], m.V0, m.mesh.n_nodes, indep);

    /* jamfe_periodic leaves all 9 components of F free. Prescribe them all
       (displacement control of the virtual points), and hold one node
       against translation: a periodic cell may otherwise float. Set these
       before the first solve, which numbers the unknowns. */
    for (k = 0; k < 9; k++) m.H_fixed[k] = 1;
    for (k = 0; k < 3; k++) jamfe_fix(&m, m.rep[0], k, 0.0);

    /* simple shear: H_xy = g (row-major: H[3*i+j] = H_ij, x, y, z = 0, 1, 2) */
    H[1] = g;
    if (!strain_cell(&m, H, s)) return 1;
    printf("shear %g: s_xy = %.6g Pa, s_yx = %.6g Pa (the nominal stress is not symmetric at O(g^2))\n", g, s[1], s[3]);
    ok &= check("shear modulus G/E", s[1] / g / E, 1 / (2 * (1 + nu)), 1e-5);

    /* uniaxial strain normal to y: H_yy = g */
    H[1] = 0;
    H[4] = g;
    if (!strain_cell(&m, H, s)) return 1;
    printf("uniaxial strain %g: s_yy = %.6g Pa, s_xx = s_zz = %.6g Pa (lambda g)\n", g, s[4], s[0]);
    ok &= check("constrained modulus M/E", s[4] / g / E, (1 - nu) / ((1 + nu) * (1 - 2 * nu)), 1e-5);

    jamfe_model_free(&m);
    return ok ? 0 : 1;
}
