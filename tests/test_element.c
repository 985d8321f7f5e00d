/* [S5] material and [S6] hybrid element: Hooke limit, input checks,
   consistent tangent by finite differences, energy, inversion. */
#include <string.h>
#include "harness.h"

/* A distorted hexahedron: unit cube corners moved by up to 0.15. */
static void distorted_hex(double X[24], unsigned long long *seed)
{
    int i;
    th_unit_hex(X);
    for (i = 0; i < 24; i++) X[i] += 0.15 * th_rand(seed);
}

void test_material(void)
{
    jamfe_material m = {2e9, 0.42};
    double lam = m.E * m.nu / ((1 + m.nu) * (1 - 2 * m.nu)), mu = m.E / (2 * (1 + m.nu));
    double G[9], Fp[9], Fm[9], Pp[9], Pm[9], err = 0, nrm = 0, h = 1e-6;
    unsigned long long seed = 99;
    char msg[256];
    int i;
    /* central difference of P at F = I along a random direction G equals
       Hooke's law C : G = lambda tr(G) 1 + mu (G + G^T) */
    for (i = 0; i < 9; i++) G[i] = th_rand(&seed);
    for (i = 0; i < 9; i++) {
        double d = (i % 4 == 0) ? 1.0 : 0.0;
        Fp[i] = d + h * G[i];
        Fm[i] = d - h * G[i];
    }
    jamfe_material_eval(&m, Fp, Pp);
    jamfe_material_eval(&m, Fm, Pm);
    for (i = 0; i < 9; i++) {
        int r = i / 3, c = i % 3;
        double hooke = (r == c ? lam * (G[0] + G[4] + G[8]) : 0.0) + mu * (G[i] + G[3 * c + r]);
        double fd = (Pp[i] - Pm[i]) / (2 * h);
        err += (fd - hooke) * (fd - hooke);
        nrm += hooke * hooke;
    }
    th_le("material tangent at F = I is Hooke's law (E = 2 GPa, nu = 0.42)", sqrt(err / nrm), 1e-8);
    {   /* input checks */
        jamfe_material bad[5] = {{-1, 0.3}, {0, 0.3}, {1, 0.5}, {1, 0.7}, {1, -1.0}};
        int ok = 1;
        for (i = 0; i < 5; i++) ok &= jamfe_material_check(&bad[i], msg, sizeof msg) == JAMFE_ERR_MATERIAL;
        th_check(ok, "E <= 0, nu >= 0.5, nu <= -1 refused", "last message: %s", msg);
        bad[0].E = NAN;
        bad[0].nu = 0.3;
        th_eq_int("E = NaN refused", jamfe_material_check(&bad[0], msg, sizeof msg), JAMFE_ERR_MATERIAL);
        th_check(strstr(msg, "Young") != NULL, "message names the input", "%s", msg);
        bad[0].E = 1;
        bad[0].nu = 0.5;
        jamfe_material_check(&bad[0], msg, sizeof msg);
        th_check(strstr(msg, "Poisson") != NULL && strstr(msg, "0.5") != NULL,
                 "nu = 0.5 message names nu and the bound", "%s", msg);
        th_eq_int("nu = 0.4999 accepted", jamfe_material_check(&(jamfe_material){1, 0.4999}, NULL, 0), JAMFE_OK);
    }
}

/* || K - K_fd ||_F / || K ||_F by central differences of the residual. */
static double tangent_error(const jamfe_material *m, int form, const double X[24], const double u[24],
                            double *sym_err, double *energy_err)
{
    static double K[576], Kfd[576];
    double r[24], rp[24], rm[24], up[24], um[24], h = 1e-7, e = 0, n = 0, s = 0, ge = 0, gn = 0;
    jamfe_hex_info ip, im;
    int j, i;
    jamfe_hex8(m, form, X, u, r, K, NULL);
    for (j = 0; j < 24; j++) {
        memcpy(up, u, sizeof up);
        memcpy(um, u, sizeof um);
        up[j] += h;
        um[j] -= h;
        jamfe_hex8(m, form, X, up, rp, NULL, &ip);
        jamfe_hex8(m, form, X, um, rm, NULL, &im);
        for (i = 0; i < 24; i++) Kfd[24 * i + j] = (rp[i] - rm[i]) / (2 * h);
        /* the residual is the gradient of the element energy */
        ge += pow((ip.W - im.W) / (2 * h) - r[j], 2);
        gn += r[j] * r[j];
    }
    for (i = 0; i < 576; i++) {
        e += (K[i] - Kfd[i]) * (K[i] - Kfd[i]);
        n += K[i] * K[i];
    }
    /* jamfe_hex8 copies the blocks b < a from b > a: the symmetry is the
       mechanics' (a hyperelastic tangent), so it is measured on the finite
       differences, which know nothing of that copy */
    for (i = 0; i < 24; i++)
        for (j = 0; j < 24; j++) s += pow(Kfd[24 * i + j] - Kfd[24 * j + i], 2);
    *sym_err = sqrt(s / n);
    *energy_err = sqrt(ge / gn);
    return sqrt(e / n);
}

void test_element(void)
{
    unsigned long long seed = 2024;
    double X[24], u[24], r[24], sym, en;
    int form, k, i;
    char name[160];
    distorted_hex(X, &seed);
    for (i = 0; i < 24; i++) u[i] = 0.08 * th_rand(&seed); /* finite prestrain */
    for (form = 0; form < 2; form++)
        for (k = 0; k < 2; k++) {
            jamfe_material m = {1.0, k ? 0.4999 : 0.3};
            const char *fn = form == JAMFE_ELEMENT_HYBRID ? "hybrid" : "displacement";
            double err = tangent_error(&m, form, X, u, &sym, &en);
            snprintf(name, sizeof name, "%s tangent = FD of residual (distorted, prestrained, nu = %g)", fn, m.nu);
            th_le(name, err, 1e-6);
            snprintf(name, sizeof name, "%s FD tangent symmetric (nu = %g)", fn, m.nu);
            th_le(name, sym, 1e-8);
            snprintf(name, sizeof name, "%s residual = FD of energy (nu = %g)", fn, m.nu);
            th_le(name, en, 1e-6);
        }
    {   /* F = -I inverts the element: reported, no crash */
        jamfe_material m = {1.0, 0.3};
        jamfe_hex_info info;
        for (i = 0; i < 24; i++) u[i] = -2.0 * X[i];
        th_eq_int("inverted element reported", jamfe_hex8(&m, JAMFE_ELEMENT_HYBRID, X, u, r, NULL, &info),
                  JAMFE_ERR_INVERTED);
    }
    {   /* a reference element with swapped top and bottom is refused */
        jamfe_material m = {1.0, 0.3};
        double Xs[24];
        memcpy(Xs, X + 12, 12 * sizeof(double));
        memcpy(Xs + 12, X, 12 * sizeof(double));
        memset(u, 0, sizeof u);
        th_eq_int("negative reference Jacobian refused", jamfe_hex8(&m, 0, Xs, u, r, NULL, NULL), JAMFE_ERR_MESH);
    }
}
