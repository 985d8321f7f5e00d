/* Tutorial 5 - a fibre RVE, pressurised and written to VTK for ParaView.

   The square fibre array (JAMFE_RVE_SQUARE; docs/theory.md section 4.2):
   fibres along z with a rounded-square cross-section of side 2t and corner
   radius R, on a square lattice of pitch c = 2t + delta. The cell holds
   four quarter-fibres at its corners, which the periodic ties join into
   one fibre; the prisms are uniform along z, so one element through the
   depth is exact under a homogeneous F. Two checks:
     1. the mesh: the fibres' cross-section over the cell's,
            phi = (4 t^2 - (4 - pi) R^2) / c^2,
        i.e. phi(R) = 1 - (1 - pi/4)(R/t)^2 of docs/conventions.md 5.6 with the gap;
        the curved boundary is faceted, so the mesh converges to it at
        order 2 (docs/theory.md section 4.2): 3e-2 low at 2 elements per t,
        7e-3 at the default 4 used here;
     2. Step C: pressurising closes the gap delta along x (and y):
            (1 - F^h_xx) c / delta = 1  to within the elastic strain.
        The fibre's rotation about z has no stiffness while its contacts are
        open: jamfe_rve_constrain locks it while the gaps close
        (section 7.3).
   Then the pressurised state is written as DIR/tut5_square.vtu (the master
   cell) and DIR/tut5_square_super.vtu (the 27 cells of the super-cell);
   open them in ParaView and colour by "contact_pressure" or "body".
   Usage:  build/gcc/tut5_fibres_vtk [DIR]   (default ".")
   Exit status 0 when both checks pass and both files were written. */
#include <math.h>
#include <stdio.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

int main(int argc, char **argv)
{
    const double t = 1e-3, R = 0.5 * t, delta = t / 50, p = 101e3, pi = 3.14159265358979323846;
    const char *dir = argc > 1 ? argv[1] : ".";
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts o = {0};
    jamfe_rve_info info;
    jamfe_contact_opts co = {0};
    jamfe_model m;
    jamfe_state C;
    char path[1024];
    double c = 2 * t + delta, area = 0, phi, exact = (4 * t * t - (4 - pi) * R * R) / (c * c), gap;
    int e, q, anchor, stick, slip, ok1, ok2, ok3;

    o.geometry = JAMFE_RVE_SQUARE;
    o.t = t;
    o.R = R;
    o.mesh = 4; /* elements per t (the default); the depth is one element, t/mesh */
    co.mu = 0.6;
    /* mesh, periodic ties, contact (super-cell), then the gaps, anchor and
       locks: the calls of tutorial 3 in one */
    if (jamfe_rve_model(&m, &o, &mat, &co, p, &info, &anchor) != JAMFE_OK) {
        fprintf(stderr, "tut5: %s\n", m.msg);
        return 1;
    }
    /* 1. cross-section area of the mesh: element volumes / depth */
    for (e = 0; e < m.mesh.n_hex; e++) {
        double X[24], u[24] = {0}, r[24];
        jamfe_hex_info hi;
        for (q = 0; q < 8; q++) {
            X[3 * q] = m.mesh.X[3 * m.mesh.hex[8 * e + q]];
            X[3 * q + 1] = m.mesh.X[3 * m.mesh.hex[8 * e + q] + 1];
            X[3 * q + 2] = m.mesh.X[3 * m.mesh.hex[8 * e + q] + 2];
        }
        jamfe_hex8(&mat, JAMFE_ELEMENT_HYBRID, X, u, r, NULL, &hi); /* hi.V0: reference volume */
        area += hi.V0 / info.A[8];
    }
    phi = area / (info.A[0] * info.A[4]);
    printf("square R = %g t: %d elements, %d bodies; rve_info area fraction %.6f (exact, with the gap)\n", R / t,
           m.mesh.n_hex, m.mesh.n_bodies, info.area_fraction);

    jamfe_state_init(&C, &m);
    if (jamfe_pressurise(&m, &C, p, anchor, NULL, NULL) != JAMFE_OK) {
        fprintf(stderr, "tut5: Step C: %s\n", m.msg);
        return 1;
    }
    jamfe_contact_count(&m, &C, &stick, &slip);
    gap = (1 - C.Fh[0]) * c / delta;
    printf("Step C: F^h = diag(%.7f, %.7f, %.7f); %d of %d slave nodes in contact; lock spring force %.2g N\n",
           C.Fh[0], C.Fh[4], C.Fh[8], stick + slip, m.n_slaves, jamfe_spring_force(&m, &C, 0));

    /* VTK: s = NULL would write the reference configuration instead */
    snprintf(path, sizeof path, "%s/tut5_square.vtu", dir);
    ok3 = jamfe_write_vtu(&m, &C, path, 0) == JAMFE_OK;
    snprintf(path, sizeof path, "%s/tut5_square_super.vtu", dir);
    ok3 = ok3 && jamfe_write_vtu(&m, &C, path, 1) == JAMFE_OK;
    if (ok3) printf("wrote %s/tut5_square.vtu and %s/tut5_square_super.vtu\n", dir, dir);
    else fprintf(stderr, "tut5: %s\n", m.msg);

    ok1 = fabs(phi / exact - 1) <= 1e-2;
    printf("CHECK mesh area fraction: measured %.6f, exact %.6f, error %.1e (tolerance 1e-2) %s\n", phi, exact,
           fabs(phi / exact - 1), ok1 ? "PASS" : "FAIL");
    ok2 = fabs(gap - 1) <= 0.05;
    printf("CHECK Step C (1 - F^h_xx) c / delta: measured %.5f, exact 1, error %.1e (tolerance 0.05) %s\n", gap,
           fabs(gap - 1), ok2 ? "PASS" : "FAIL");
    jamfe_state_free(&C);
    jamfe_model_free(&m);
    return ok1 && ok2 && ok3 ? 0 : 1;
}
