/* Tutorial 1 - one hybrid hexahedron under homogeneous strain.

   The building block of every jamfe model is the 8-node hybrid hexahedron
   (Abaqus C3D8H style: trilinear displacement, one constant pressure and
   one dilatation per element, condensed; docs/theory.md section 3) filled
   with a neo-Hookean solid whose small-strain limit is Hooke's law
   (docs/theory.md section 2). This program deforms one unit cube
   homogeneously, u = H X, and checks three things:
     1. the element's mean nominal stress P equals Hooke's law at small H,
        which gives the shear modulus G = E / (2 (1 + nu)) (the checked number);
     2. at a finite strain it equals the material law P(F) exactly (a
        homogeneous deformation is reproduced: the patch test);
     3. the internal nodal forces r on the face X = 1 add up to the traction
        P e_x times the face area (r is what the solver balances).
   Build and run:  make && build/gcc/tut1_element
   Exit status 0 when every check is within its tolerance, 1 otherwise. */
#include <math.h>
#include <stdio.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

/* unit cube in the C3D8 node order: 0-3 the face z = 0 counter-clockwise
   seen from +z, 4-7 the face z = 1 above them */
static const double CUBE[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};

/* Element mean stress info.P and nodal forces r for u_a = H X_a. */
static int deform(const jamfe_material *mat, const double H[9], double r[24], jamfe_hex_info *info)
{
    double u[24];
    int a, i, k;
    for (a = 0; a < 8; a++)
        for (i = 0; i < 3; i++) {
            u[3 * a + i] = 0.0;
            for (k = 0; k < 3; k++) u[3 * a + i] += H[3 * i + k] * CUBE[3 * a + k];
        }
    /* K = NULL: we only want the residual, not the 24 x 24 tangent */
    return jamfe_hex8(mat, JAMFE_ELEMENT_HYBRID, CUBE, u, r, NULL, info) == JAMFE_OK;
}

int main(void)
{
    jamfe_material mat = {2e9, 0.42}; /* E [Pa], nu: the paper's elastomer */
    double E = mat.E, nu = mat.nu;
    double G = E / (2 * (1 + nu)), lam = E * nu / ((1 + nu) * (1 - 2 * nu));
    /* a general small displacement gradient (row-major, H[3*i+j] = H_ij) */
    double H[9] = {1.0e-6, 0.7e-6, 0.0, 0.3e-6, -0.4e-6, 0.2e-6, -0.1e-6, 0.5e-6, 0.6e-6};
    double r[24], P[9], Hbig[9], Fbig[9], hooke, err1 = 0, err2 = 0, err3 = 0, tr, Gm, eG;
    jamfe_hex_info info;
    int i, j, a, ok;

    /* 1. small strain: P = lambda tr(eps) I + 2 G eps, eps = sym(H) */
    if (!deform(&mat, H, r, &info)) return 1;
    tr = H[0] + H[4] + H[8];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            hooke = (i == j ? lam * tr : 0.0) + G * (H[3 * i + j] + H[3 * j + i]);
            err1 = fmax(err1, fabs(info.P[3 * i + j] - hooke) / (E * 1e-6));
        }
    printf("small strain |H| ~ 1e-6: max |P - Hooke| / (E |H|) = %.2e\n", err1);

    /* 3. face X = 1 (nodes 1, 2, 5, 6): sum of nodal forces = P e_x (area 1) */
    for (i = 0; i < 3; i++) {
        double f = 0;
        for (a = 0; a < 8; a++)
            if (CUBE[3 * a] == 1.0) f += r[3 * a + i];
        err3 = fmax(err3, fabs(f - info.P[3 * i]) / (E * 1e-6));
    }
    printf("face X = 1: max |sum of nodal forces - P e_x| / (E |H|) = %.2e\n", err3);

    /* 2. finite strain (the same H times 1e5: up to 10 %): element = material law */
    for (i = 0; i < 9; i++) {
        Hbig[i] = 1e5 * H[i];
        Fbig[i] = Hbig[i] + (i % 4 == 0); /* F = I + H */
    }
    if (!deform(&mat, Hbig, r, &info)) return 1;
    jamfe_material_eval(&mat, Fbig, P);
    tr = Hbig[0] + Hbig[4] + Hbig[8];
    for (i = 0; i < 9; i++) {
        hooke = (i % 4 == 0 ? lam * tr : 0.0) + G * (Hbig[i] + Hbig[3 * (i % 3) + i / 3]);
        err2 = fmax(err2, fabs(info.P[i] - P[i]) / E);
        if (i == 8) printf("finite strain |H| ~ 0.1: Hooke's P_zz would be off by %.1f %%\n",
                           100 * fabs(hooke - P[8]) / fabs(P[8]));
    }
    printf("finite strain |H| ~ 0.1: max |P_element - P(F)| / E = %.2e\n", err2);

    /* the checked number: G from the shear stress, P_xy = G (H_xy + H_yx) */
    if (!deform(&mat, H, r, &info)) return 1;
    Gm = info.P[1] / (H[1] + H[3]);
    eG = fabs(Gm / G - 1);
    ok = eG <= 1e-5 && err1 <= 1e-5 && err2 <= 1e-12 && err3 <= 1e-12;
    printf("CHECK shear modulus G/E: measured %.6f, exact 1/(2(1+nu)) = %.6f, error %.1e (tolerance 1e-5) %s\n",
           Gm / E, G / E, eG, ok ? "PASS" : "FAIL");
    return ok ? 0 : 1;
}
