/* Tutorial 4 - the layered RVE through Step C and Step D, with a restart file.

   The paper's load path on its first geometry (docs/conventions.md 6; docs/theory.md
   sections 7.1 and 7.2):
     Step C  the gap delta = t/50 between the layers is closed under
             displacement control, then the dead nominal stress -p I is
             applied through the virtual points. Result: F^h. The cell is
             t + delta high and ends up about t high, so
                 F^h_yy - 1 = -delta / (t + delta) = -0.0196078
             to within the elastic strain of the layers (p/E = 5e-5).
     save    the Step C state goes to a restart file; every mode branches
             from it (here in the same process; the CLI's --out does the same).
     Step D  modes F = F^d . F^h from the state read back:
             xz (in-plane shear, no sliding): slope rho G, rho = t / (t + delta);
             yy < 1 (squeeze the stack):     slope M in series with the
                 normal penalty springs of the contact (section 6.2).
   Slopes are of the reported stress ds = s - s^C (docs/conventions.md 4: V0
   includes the gap, hence rho for j = x, z and 1 for j = y).
   Usage:  build/gcc/tut4_layers [DIR]   (writes DIR/tut4_stepC.state, default ".")
   Exit status 0 when F^h_yy, the xz slope (1e-4) and the yy slope against
   the series formula (1e-3) are within their tolerances. */
#include <math.h>
#include <stdio.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

static int last(void *user, const jamfe_point *pt) /* keep the last point */
{
    *(jamfe_point *)user = *pt;
    return 0;
}

int main(int argc, char **argv)
{
    const double t = 1e-3, delta = t / 50, p = 101e3, a = -1e-5;
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts o = {0};
    jamfe_rve_info info;
    jamfe_contact_opts co = {0};
    jamfe_model m;
    jamfe_state C, R, w;
    jamfe_point pt;
    char path[1024];
    double E = mat.E, nu = mat.nu, G = E / (2 * (1 + nu)), M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
    double rho = t / (t + delta), dFh, exactFh = -delta / (t + delta), xz, yy, Mser;
    int anchor, okC, okD, okY;

    snprintf(path, sizeof path, "%s/tut4_stepC.state", argc > 1 ? argv[1] : ".");
    o.geometry = JAMFE_RVE_LAYERS; /* default mesh: 4 elements per t, delta = t/50 */
    o.t = t;
    co.mu = 0.6; /* elastic-slip (penalty) friction, the paper's setting */
    /* the set-up of tutorial 3 (mesh, model, periodic cell, contact, gaps and
       anchor) in one call */
    if (jamfe_rve_model(&m, &o, &mat, &co, p, &info, &anchor) != JAMFE_OK) {
        fprintf(stderr, "tut4: building the RVE failed: %s\n", m.msg);
        return 1;
    }
    printf("layers RVE: cell %g x %g x %g m, %d elements, closure of H_yy in Step C1: %.7f\n", info.A[0], info.A[4],
           info.A[8], m.mesh.n_hex, m.closure[1]);

    /* Step C */
    jamfe_state_init(&C, &m);
    if (jamfe_pressurise(&m, &C, p, anchor, NULL, NULL) != JAMFE_OK) {
        fprintf(stderr, "tut4: Step C: %s\n", m.msg);
        return 1;
    }
    dFh = C.Fh[4] - 1;
    printf("Step C: F^h = diag(%.9f, %.9f, %.9f), s^C_yy = %g Pa\n", C.Fh[0], C.Fh[4], C.Fh[8], C.sC[4]);
    okC = fabs(dFh - exactFh) <= p / E;
    printf("CHECK Step C F^h_yy - 1: measured %.7f, exact -delta/(t+delta) = %.7f, difference %.1e (tolerance p/E = "
           "%.1e) %s\n", dFh, exactFh, dFh - exactFh, p / E, okC ? "PASS" : "FAIL");

    /* save and read back: a restart file is bound to the model that wrote it */
    jamfe_state_init(&R, &m);
    if (jamfe_state_write(&m, &C, path) != JAMFE_OK || jamfe_state_read(&m, &R, path) != JAMFE_OK) {
        fprintf(stderr, "tut4: %s\n", m.msg);
        return 1;
    }
    printf("Step C state written to %s and read back\n", path);

    /* Step D from the state read back: one output point at F^d_ij - d_ij = a */
    jamfe_state_init(&w, &m);
    if (jamfe_run_mode(&m, &R, jamfe_mode_parse("xz"), a, 1, NULL, last, &pt, &w) != JAMFE_OK) {
        fprintf(stderr, "tut4: %s\n", m.msg);
        return 1;
    }
    xz = pt.ds[2] / pt.Fd;
    if (jamfe_run_mode(&m, &R, jamfe_mode_parse("yy"), a, 1, NULL, last, &pt, &w) != JAMFE_OK) {
        fprintf(stderr, "tut4: %s\n", m.msg);
        return 1;
    }
    yy = pt.ds[4] / pt.Fd;
    /* two-pass penalty contact: each interface is a spring 2 eps_N per area,
       in series with the layer of thickness t */
    Mser = 1 / (1 / M + 1 / (2 * m.eps_n * t));
    okY = fabs(yy / Mser - 1) <= 1e-3;
    printf("yy: slope %.6g Pa; M = %.6g Pa; M in series with the penalty (2 eps_N t) = %.6g Pa, ratio %.6f "
           "(tolerance 1e-3) %s\n", yy, M, Mser, yy / Mser, okY ? "PASS" : "FAIL");
    okD = fabs(xz / (rho * G) - 1) <= 1e-4;
    printf("CHECK Step D xz slope / (rho G): measured %.7f, exact 1, error %.1e (tolerance 1e-4) %s\n", xz / (rho * G),
           fabs(xz / (rho * G) - 1), okD ? "PASS" : "FAIL");
    jamfe_state_free(&C);
    jamfe_state_free(&R);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
    return okC && okD && okY ? 0 : 1;
}
