/* bench/rve.c - the paper's RVEs through Step C and one Step D mode:
   where the time goes (issue 9). For each RVE and mesh: unknowns, the band
   after ordering (before and after the contact couplings widen it),
   increments, Newton iterations per increment (mean, max), the wall-time
   split (assembly with contact search, factorisation + solve, the rest)
   and the peak resident memory of the process so far.

       make bench                      # runs bench_solver, then this
       ./build/gcc/bench_rve 8         # also the 2x mesh (slow: minutes)

   Each row: Step C, then mode xy (layers, square) or zz (staggered: its
   in-plane shear stops early, docs/theory.md 12.5) to 0.002 in 4 points,
   with kept factorisations (JAMFE_NEWTON_KEEP, the default) and with full
   Newton; then the layers in xy to 0.01 in 100 points, the CalculiX
   comparison of crosscheck/ (fac: factorisations, res: solves with kept
   factors, in Step D; nnz: nonzeros of the last matrix factorised; cnt s:
   the contact part of asm s). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static const char *const kind_name[4] = {"auto", "dense", "banded", "sparse"};

static void row(int geometry, double R, int mesh, const char *name, int mode, int newton, double strain, int points)
{
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts ro = {0};
    jamfe_contact_opts co = {0};
    jamfe_model m;
    jamfe_state C, w;
    jamfe_solver_opts so = {0};
    jamfe_solver_stats sc, sd;
    struct rusage ru;
    int anchor, k, kl0;
    double t0, tc, td;
    jamfe_result r;
    ro.geometry = geometry;
    ro.t = 1e-3;
    ro.R = R * 1e-3;
    ro.delta = 0.02e-3;
    ro.mesh = mesh;
    co.mu = 0.6;
    so.clock = wall;
    so.newton = newton;
    memset(&sc, 0, sizeof sc);
    memset(&sd, 0, sizeof sd);
    r = jamfe_rve_model(&m, &ro, &mat, &co, 101e3, NULL, &anchor);
    if (r != JAMFE_OK) {
        fprintf(stderr, "%s mesh %d: %s\n", name, mesh, m.msg);
        jamfe_model_free(&m);
        return;
    }
    jamfe_state_init(&C, &m);
    jamfe_state_init(&w, &m);
    t0 = wall();
    r = jamfe_pressurise(&m, &C, 101e3, anchor, &so, &sc);
    tc = wall() - t0;
    kl0 = sc.kl;
    if (r == JAMFE_OK) {
        jamfe_state_copy(&w, &C);
        r = jamfe_mode_begin(&m, &w, mode, strain);
        so.dlam_max = 1.0 / points;
        t0 = wall();
        for (k = 1; k <= points && r == JAMFE_OK; k++) r = jamfe_solve_to(&m, &w, (double)k / points, &so, &sd);
        td = wall() - t0;
    } else
        td = 0;
    getrusage(RUSAGE_SELF, &ru);
    printf("%-14s %4d %7d %6d %8ld %6d %6d %-6s %-4s | %5.2f %4d %4d | %4d %5.1f %3d %4d %5d %7.2f %7.2f %7.2f %7.2f "
           "%7.2f | %7.1f %s\n",
           name, mesh, m.mesh.n_hex, sd.n_eq ? sd.n_eq : sc.n_eq, sd.nnz, kl0, sd.kl_end, kind_name[sd.kind_end],
           newton == JAMFE_NEWTON_FULL ? "full" : "keep", tc, sc.increments, sc.iterations, sd.increments,
           sd.increments ? (double)sd.iterations / sd.increments : 0.0, sd.max_iter_inc, sd.n_factor, sd.n_resolve, td,
           sd.t_assembly, sd.t_contact,
           sd.t_factor_solve, td - sd.t_assembly - sd.t_factor_solve, ru.ru_maxrss / 1024.0,
           r == JAMFE_OK ? "" : m.msg);
    fflush(stdout);
    jamfe_state_free(&C);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
}

int main(int argc, char **argv)
{
    int meshes[2] = {4, argc > 1 ? atoi(argv[1]) : 0}, i;
#ifdef JAMFE_UMFPACK
    const char *backend = "UMFPACK compiled in (AUTO may choose sparse)";
#else
    const char *backend = "LAPACK only";
#endif
    printf("RVEs: Step C, then 4 points to F^d - 1 = 0.002 (OPENBLAS_NUM_THREADS=%s; %s)\n",
           getenv("OPENBLAS_NUM_THREADS") ? getenv("OPENBLAS_NUM_THREADS") : "unset", backend);
    printf("%-14s %4s %7s %6s %8s %6s %6s %-6s %-4s | %5s %4s %4s | %4s %5s %3s %4s %5s %7s %7s %7s %7s %7s | %7s\n",
           "RVE", "mesh", "hex", "n_eq", "nnz", "kl", "kl_D", "solver", "nwtn", "C s", "inc", "it", "inc", "it/in", "max",
           "fac", "res", "D s", "asm s", "cnt s", "fac s", "rest s", "MB");
    for (i = 0; i < 2; i++) {
        int nw;
        if (meshes[i] < 1) continue;
        for (nw = 0; nw < 2; nw++) { /* JAMFE_NEWTON_KEEP, JAMFE_NEWTON_FULL */
            row(JAMFE_RVE_LAYERS, 0, meshes[i], "layers xy", 1, nw, 0.002, 4);
            row(JAMFE_RVE_SQUARE, 0.5, meshes[i], "square .5t xy", 1, nw, 0.002, 4);
            row(JAMFE_RVE_STAGGERED, 1, meshes[i], "stagger t zz", 8, nw, 0.002, 4);
        }
    }
    printf("the CalculiX comparison (crosscheck/): layers xy to 0.01 in 100 points\n");
    row(JAMFE_RVE_LAYERS, 0, 4, "layers xy 100", 1, JAMFE_NEWTON_KEEP, 0.01, 100);
    row(JAMFE_RVE_LAYERS, 0, 4, "layers xy 100", 1, JAMFE_NEWTON_FULL, 0.01, 100);
    return 0;
}
