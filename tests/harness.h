/* Minimal test harness: every check prints one line and is counted; the
   runner's last line is "N passed, N failed". */
#ifndef JAMFE_TEST_HARNESS_H
#define JAMFE_TEST_HARNESS_H
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include "jamfe.h"

extern int th_pass, th_fail, th_quick;

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static inline int th_check(int ok, const char *name, const char *fmt, ...)
{
    va_list ap;
    printf("%s %s: ", ok ? "PASS" : "FAIL", name);
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    printf("\n");
    fflush(stdout);
    if (ok) th_pass++;
    else th_fail++;
    return ok;
}

/* |got - want| <= tol * |want| (relative), or |got| <= tol when want == 0. */
static inline int th_rel(const char *name, double got, double want, double tol)
{
    double err = want != 0 ? fabs(got - want) / fabs(want) : fabs(got);
    return th_check(isfinite(got) && err <= tol, name, "got %.12g, want %.12g, error %.3g (tol %.1g)",
                    got, want, err, tol);
}

/* got <= limit */
static inline int th_le(const char *name, double got, double limit)
{
    return th_check(isfinite(got) && got <= limit, name, "%.6g <= %.6g", got, limit);
}

static inline int th_eq_int(const char *name, int got, int want)
{
    return th_check(got == want, name, "got %d, want %d", got, want);
}

/* Deterministic pseudo-random numbers in [-1, 1) (xorshift). */
static inline double th_rand(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

#define TH_PI 3.14159265358979323846

/* A scratch file path: in $JAMFE_TMPDIR (the Makefile gives each build its
   own) or in build/, so that concurrent test runs do not share files. */
static inline const char *th_path(char *buf, size_t len, const char *name)
{
    const char *d = getenv("JAMFE_TMPDIR");
    snprintf(buf, len, "%s/%s", d && *d ? d : "build", name);
    return buf;
}

/* R = rotation by angle t about the unit axis a (Rodrigues' formula). */
static inline void th_rotation(const double a[3], double t, double R[9])
{
    double c = cos(t), s = sin(t), K[9] = {0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0};
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double kk = 0;
            for (k = 0; k < 3; k++) kk += K[3 * i + k] * K[3 * k + j];
            R[3 * i + j] = (i == j) + s * K[3 * i + j] + (1 - c) * kk;
        }
}

/* Corners of the unit cube in C3D8 order. */
static inline void th_unit_hex(double X[24])
{
    static const double c[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    int i;
    for (i = 0; i < 24; i++) X[i] = c[i];
}

/* A built-in RVE at the paper's parameters (E 2 GPa, nu 0.42, p 101 kPa,
   mu 0.6, t = 1 mm), corner radius R t, mesh elements per t, the given
   friction law and period; JAMFE_OK or the failing call's code. */
static inline jamfe_result th_paper_rve(jamfe_model *m, int geometry, double R, int mesh, int friction, int period2,
                                        jamfe_rve_info *info, int *anchor)
{
    jamfe_rve_opts ro = {0};
    jamfe_material mat = {2e9, 0.42};
    jamfe_contact_opts co = {0};
    ro.geometry = geometry;
    ro.t = 1e-3;
    ro.R = R * 1e-3;
    ro.mesh = mesh;
    ro.period2 = period2;
    co.mu = 0.6;
    co.friction = friction;
    return jamfe_rve_model(m, &ro, &mat, &co, 101e3, info, anchor);
}

/* Step C of m at the paper's p (statistics into stC, may be NULL), then mode
   to strain from it in 4 equal increments (into stD, may be NULL), both with
   the solver options so. Fh (may be NULL) receives F^h, ds (on success) the
   stress change ds = s - s^C at the end; the first failing call's code. */
static inline jamfe_result th_stepc_mode(jamfe_model *m, int anchor, const jamfe_solver_opts *so, int mode,
                                         double strain, jamfe_solver_stats *stC, jamfe_solver_stats *stD,
                                         double Fh[9], double ds[9])
{
    jamfe_solver_opts o = *so;
    jamfe_state C, W;
    jamfe_result r;
    int k;
    jamfe_state_init(&C, m);
    jamfe_state_init(&W, m);
    r = jamfe_pressurise(m, &C, 101e3, anchor, so, stC);
    if (Fh)
        for (k = 0; k < 9; k++) Fh[k] = C.Fh[k];
    if (r == JAMFE_OK) r = jamfe_state_copy(&W, &C);
    if (r == JAMFE_OK) r = jamfe_mode_begin(m, &W, mode, strain);
    o.dlam_max = 0.25;
    for (k = 1; k <= 4 && r == JAMFE_OK; k++) r = jamfe_solve_to(m, &W, 0.25 * k, &o, stD);
    if (r == JAMFE_OK) {
        double P[9];
        r = jamfe_homogenised_stress(m, &W, P);
        for (k = 0; k < 9; k++) ds[k] = P[k] - W.sC[k];
    }
    jamfe_state_free(&W);
    jamfe_state_free(&C);
    return r;
}

#endif
