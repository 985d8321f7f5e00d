/* jamfe.h - v0.1.0 - periodic RVEs of vacuum-jammed media, single-header C99.

   Reimplements, in the open, the finite-element method of "Numerical analysis
   of periodic laminar and fibrous media undergoing a jamming transition":
   elastic bodies meshed with hybrid hexahedra (Abaqus C3D8H style, Q1/P0),
   frictional finite-sliding contact between them, a periodic cell driven by
   the macroscopic deformation gradient F, solved by Newton-Raphson with load
   increments on LAPACK banded LU.

   USAGE
     In exactly one C file:
         #define JAMFE_IMPLEMENTATION
         #include "jamfe.h"
     Everywhere else just #include "jamfe.h". Link with -llapack -lblas -lm
     (and -lumfpack with JAMFE_UMFPACK). `make install` puts the header and a
     pkg-config file (jamfe.pc) under PREFIX.

   COMPILE-TIME OPTIONS
     #define JAMFE_IMPLEMENTATION
         in one C file, before the include: compile the implementation there.
     #define JAMFE_STATIC
         make every function static (one translation unit only).
     #define JAMFE_API ...
         the storage class of the public functions (default extern; static
         with JAMFE_STATIC).
     #define JAMFE_MALLOC(sz), JAMFE_REALLOC(p,sz), JAMFE_FREE(p)
         all three or none: route every allocation through your allocator
         (default malloc, realloc, free).
     #define JAMFE_UMFPACK
         compile in the optional sparse direct backend (SuiteSparse UMFPACK,
         #include <suitesparse/umfpack.h>, link -lumfpack); without it the
         library uses LAPACK's dense and banded LU only.
     Requirements: a C99 compiler with <complex.h> (double _Complex: the
     contact tangent is a complex-step derivative), BLAS and LAPACK.

   THE PAPER'S LOAD PATH, CALL BY CALL
     jamfe_rve_mesh(&mesh, &rve_opts, &info, msg, len);     layers/square/staggered
     jamfe_model_init(&m, &mesh, &material, JAMFE_ELEMENT_HYBRID);
     jamfe_periodic(&m, info.A, 0);                         Eq. (1), the virtual points
     jamfe_contact_setup(&m, &contact_opts);                friction, super-cell images
     jamfe_rve_constrain(&m, &info, p, &anchor);            gaps, anchor, fibre locks
       (jamfe_rve_model(&m, &rve_opts, &material, &contact_opts, p, &info, &anchor)
        makes these five calls in one)
     jamfe_state_init(&C, &m);
     jamfe_run(&m, &C, p, anchor, n, modes, strains, points, NULL, callback, user);

   CONVENTIONS
     Reference coordinates X, current x = X + u, F = dx/dX. 3x3 tensors are
     row-major double[9]: A[3*i+j] = A_ij. Axes x, y, z = 0, 1, 2.
     Units are the caller's, consistent (E in Pa and lengths in m, say).
     Every function that can fail returns a jamfe_result; objects that own a
     message buffer (jamfe_model) explain the failure in m->msg.
     Options structs are zero-initialised for defaults.
     No global mutable state: every object is owned by the caller's structs
     and released by its *_free function.

   TABLE OF CONTENTS
     Search for a section's tag in square brackets (S5 in [ ], say) to reach
     its implementation; its public declarations are under "S5 API" in the
     first half of the file.
     S1  Version, configuration, allocation, result codes
     S2  Small tensors and vectors: det, inverse, products, cross products,
         the bilinear corner table, the complex type of the contact tangent
     S3  Linear algebra: dense LU, RCM ordering (jamfe_rcm), banded LU with a
         bordered Schur solve (jamfe_linsys_factor), UMFPACK (jamfe__sparse_factor)
     S4  Mesh: blocks, transfinite patches, merging; the paper's RVEs
         (jamfe_rve_mesh; a fibre quarter with its tangent-point node: jamfe__quarter)
     S5  Material: decoupled compressible neo-Hookean (jamfe__neohooke_iso,
         jamfe_material_eval)
     S6  Hybrid element C3D8H, Q1/P0 three-field u-p-J condensed: jamfe_hex8
     S7  Model, degrees of freedom and the affine node map x = X + u_rep + H (X - X_rep)
         (jamfe_model_init, jamfe_tie, numbering and solver choice: jamfe__number)
     S8  Assembly through the node map, T^T K T (jamfe__scatter, jamfe__assemble)
     S9  Newton-Raphson: one increment (jamfe__increment), increment control
         and cutbacks (jamfe_solve_to)
     S10 Periodic cell, paper Eq. (1): lattice pairing and the virtual points
         (jamfe_periodic), the homogenised stress (jamfe_homogenised_stress)
     S11 Load path: Step C pressurisation (jamfe_pressurise), Step D modes
         F = F^d . F^h (jamfe_mode_begin, jamfe_run_mode), which of two
         mirror-image branches is reported (jamfe_mirror_axes, jamfe__branch_*;
         the Step C state reflected: jamfe_state_mirror, jamfe__stepc_branch),
         restart files (jamfe_state_write, jamfe_state_read)
     S12 Output: VTK files (jamfe_write_vtu)
     S13 Contact over the super-cell images:
           smooth master surfaces (Nagata patches): jamfe__surf_make, jamfe__surf_eval
             (their limiter where a contact zone flattened: jamfe__edge_sigma)
           closest-point search: jamfe__closest, jamfe__try_facet (slaves held
             at kinks: jamfe__held_normal)
           gap, normal law and friction of one slave: jamfe__contact_kernel
           friction return map: jamfe__friction_return_map (and the anchor
             update of elastic slip: jamfe__slip_anchor)
           complex-step tangent and assembly: jamfe__contact_assemble
           commit of a converged increment: jamfe__contact_commit
           exact laws (Uzawa): jamfe__contact_augment
           no converged state with bodies inside each other: jamfe__overlap
           the RVE's gaps, anchor and fibre locks: jamfe_rve_constrain

   The theory behind each section is in docs/theory.md, which names the
   section that implements every equation.

   LICENSE: MIT (see the end of this file).
*/
#ifndef JAMFE_H
#define JAMFE_H

/* ========================================================================
   S1 API: Version, configuration, result codes
   ======================================================================== */
#define JAMFE_VERSION_MAJOR 0
#define JAMFE_VERSION_MINOR 1
#define JAMFE_VERSION_PATCH 0
#define JAMFE_VERSION_STRING "0.1.0"

#include <stddef.h>
#include <stdio.h>

#ifndef JAMFE_API
#ifdef JAMFE_STATIC
#if defined(__GNUC__) || defined(__clang__)
#define JAMFE_API static __attribute__((unused)) /* a unit need not call them all (-Wunused-function) */
#else
#define JAMFE_API static
#endif
#else
#define JAMFE_API extern
#endif
#endif

typedef enum jamfe_result {
    JAMFE_OK = 0,
    JAMFE_ERR_ALLOC,        /* out of memory */
    JAMFE_ERR_ARG,          /* invalid argument (index out of range, bad size) */
    JAMFE_ERR_MATERIAL,     /* E <= 0, nu outside (-1, 0.5), non-finite */
    JAMFE_ERR_MESH,         /* invalid mesh: non-positive reference Jacobian */
    JAMFE_ERR_INVERTED,     /* an element inverted during the solve (J <= 0) */
    JAMFE_ERR_SINGULAR,     /* the linear system is singular */
    JAMFE_ERR_CONVERGENCE,  /* Newton did not converge at the minimum increment */
    JAMFE_ERR_LAPACK,       /* LAPACK reported an illegal argument */
    JAMFE_ERR_IO,           /* a file could not be opened, written or read */
    JAMFE_ERR_FORMAT,       /* a file is corrupt, truncated or of another version/model */
    JAMFE_RESULT_COUNT
} jamfe_result;

/* A static, human-readable name for a result code. */
JAMFE_API const char *jamfe_result_string(jamfe_result r);

/* ------------------------------------------------------------------------
   S2 API: Small tensors (public for post-processing: Cauchy stress, lattice
   coordinates)
   ------------------------------------------------------------------------ */
/* Ai = A^-1 of a row-major 3x3 matrix; returns det A (Ai untouched if 0). */
JAMFE_API double jamfe_inv3(const double A[9], double Ai[9]);

/* ------------------------------------------------------------------------
   S3 API: Linear algebra (public so that tests and other codes can use it)
   ------------------------------------------------------------------------ */
enum {
    JAMFE_LINSOLVE_AUTO = 0,   /* sparse when compiled in (JAMFE_UMFPACK) and the system is not
                                  tiny; else dense or banded, whichever needs fewer flops */
    JAMFE_LINSOLVE_DENSE = 1,  /* LAPACK dgetrf/dgetrs on the full matrix */
    JAMFE_LINSOLVE_BANDED = 2, /* LAPACK dgbtrf/dgbtrs, border by elimination */
    JAMFE_LINSOLVE_SPARSE = 3  /* UMFPACK sparse LU of the whole system: only when the
                                  implementation is compiled with -DJAMFE_UMFPACK (link
                                  -lumfpack); otherwise jamfe_linsys_init refuses it */
};

/* A square system of n "band" unknowns plus nb "border" unknowns:
       [ A  B ] [x]   [f]
       [ C  D ] [y] = [g]
   A is banded after the permutation perm (row = perm[i]); B, C, D are dense.
   The border carries the few global unknowns (the 9 components of F - I)
   that would otherwise couple every row and destroy the band. */
typedef struct jamfe_linsys {
    int n, nb, kind;   /* kind: JAMFE_LINSOLVE_DENSE or _BANDED */
    int kl, ku, ldab;  /* band half-widths in permuted numbering; leading dim */
    int *perm;         /* [n] permuted position of unknown i (owned copy; NULL when sparse) */
    double *a;         /* band storage (ldab x n) or dense (n+nb)^2, col-major */
    double *B, *C, *D; /* n x nb, nb x n, nb x nb, col-major */
    int *ipiv;         /* pivots, n+nb */
    double *work;      /* n x (nb+1) workspace */
    double flops;      /* floating-point operations of the last factorisation */
    /* JAMFE_LINSOLVE_SPARSE: entries as triplets (duplicates summed), the
       compressed columns, and UMFPACK's symbolic analysis, reused while the
       pattern stays the same (fields present in every build, so that the
       struct is the same with and without JAMFE_UMFPACK) */
    int *ti, *tj, *Ap, *Ai, *pAp, *pAi, pnz;
    double *tv, *Ax;
    size_t nnz, cap;
    void *symbolic, *numeric; /* UMFPACK: symbolic analysis; numeric factors (kept for re-solves) */
    int factored;      /* the factors of the last jamfe_linsys_factor are held (cleared by _zero) */
    double S[81];      /* banded: LU of the border's Schur complement D - C A^-1 B */
    int ipS[9];
} jamfe_linsys;

/* kl, ku: half-bandwidths of A in permuted numbering (ignored when dense).
   perm may be NULL (identity). */
JAMFE_API jamfe_result jamfe_linsys_init(jamfe_linsys *ls, int n, int nb, int kind,
                                         int kl, int ku, const int *perm);
JAMFE_API void jamfe_linsys_zero(jamfe_linsys *ls);
/* Add v to entry (i, j), 0 <= i, j < n + nb; entries outside the declared band
   return JAMFE_ERR_ARG. */
JAMFE_API jamfe_result jamfe_linsys_add(jamfe_linsys *ls, int i, int j, double v);
/* Factorise and solve in place: x holds [f; g] on entry and [x; y] on exit.
   The matrix is destroyed (refill before the next solve). Same as
   jamfe_linsys_factor then jamfe_linsys_resolve. */
JAMFE_API jamfe_result jamfe_linsys_solve(jamfe_linsys *ls, double *x);
/* Factorise the assembled matrix (in place: the entries are destroyed). */
JAMFE_API jamfe_result jamfe_linsys_factor(jamfe_linsys *ls);
/* Solve in place with the factors held (JAMFE_ERR_ARG when there are none:
   after jamfe_linsys_zero); any number of right-hand sides, one at a time. */
JAMFE_API jamfe_result jamfe_linsys_resolve(const jamfe_linsys *ls, double *x);
JAMFE_API void jamfe_linsys_free(jamfe_linsys *ls);

/* Reverse Cuthill-McKee ordering of a graph in CSR form (xadj[n+1], adj).
   On return order[k] is the vertex placed at position k. Disconnected graphs
   are handled component by component, each started from a pseudo-peripheral
   vertex (George-Liu). Returns JAMFE_ERR_ALLOC on allocation failure. */
JAMFE_API jamfe_result jamfe_rcm(int n, const int *xadj, const int *adj, int *order);

/* ------------------------------------------------------------------------
   S4 API: Mesh
   ------------------------------------------------------------------------ */
/* Hexahedra use the Abaqus C3D8 node order: 0-3 the face zeta = -1
   counter-clockwise seen from +zeta, 4-7 the face zeta = +1 above them. */
typedef struct jamfe_mesh {
    int n_nodes, n_hex, n_bodies;
    double *X;   /* [3*n_nodes] reference coordinates */
    int *hex;    /* [8*n_hex] node indices */
    int *body;   /* [n_hex] body of each element (0-based) */
    int cap_nodes, cap_hex;
} jamfe_mesh;

/* Append a structured nx x ny x nz block whose geometry is the trilinear map
   of the 8 corner points (C3D8 order) to the mesh, as body `body`. Nodes are
   numbered first-node + i + (nx+1)*(j + (ny+1)*k); they are not merged with
   earlier blocks. *first_node (may be NULL) receives the first node index. */
JAMFE_API jamfe_result jamfe_mesh_add_block(jamfe_mesh *m, int nx, int ny, int nz,
                                            const double corner[8][3], int body,
                                            int *first_node);
/* Append nn nodes X[3 nn] and ne hexahedra hex[8 ne] (C3D8 order, indices
   0..nn-1 into the nodes appended here) of bodies body[ne] (NULL: body 0):
   a mesh from any generator (cli/jamfe_inp_read.h reads Abaqus decks).
   JAMFE_ERR_ARG for an index out of range, a negative body or a
   non-finite coordinate (nothing is appended then). */
JAMFE_API jamfe_result jamfe_mesh_add(jamfe_mesh *m, int nn, const double *X, int ne, const int *hex,
                                      const int *body);
/* Convenience: an axis-aligned box [0,lx] x [0,ly] x [0,lz]. */
JAMFE_API jamfe_result jamfe_mesh_box(jamfe_mesh *m, int nx, int ny, int nz,
                                      double lx, double ly, double lz);
/* Smallest reference Jacobian determinant over all Gauss points, scaled by
   the element's mean (1 for a parallelepiped); *worst receives its element.
   Returns JAMFE_ERR_MESH (and the offending element) if any is <= 0. */
JAMFE_API jamfe_result jamfe_mesh_quality(const jamfe_mesh *m, double *min_scaled_jac,
                                          int *worst);
JAMFE_API void jamfe_mesh_free(jamfe_mesh *m);
/* Largest element aspect ratio (longest over shortest edge). */
JAMFE_API double jamfe_mesh_aspect(const jamfe_mesh *m);

/* Append a 2D patch extruded along z: a structured nu x nv quadrilateral
   patch whose four sides are given as point lists (x, y pairs; bottom and
   top with nu+1 points, left and right with nv+1, bottom and left starting
   at the same corner, the patch to the left of the bottom side), filled by
   transfinite (Coons) interpolation, then extruded over [z0, z1] in nz
   layers. Nodes are numbered first + i + (nu+1)(j + (nv+1) k). */
JAMFE_API jamfe_result jamfe_mesh_add_patch(jamfe_mesh *m, int nu, int nv, const double *bottom,
                                            const double *top, const double *left, const double *right,
                                            double z0, double z1, int nz, int body);
/* Merge the nodes of each body that lie within tol of each other (blocks
   and patches of one body become one conforming mesh); nodes of different
   bodies are never merged. Unused nodes are dropped. */
JAMFE_API jamfe_result jamfe_mesh_merge(jamfe_mesh *m, double tol);

/* The paper's RVEs (docs/conventions.md, "Geometries"), in units of the caller's t. */
enum {
    JAMFE_RVE_BLOCK = 0,     /* one homogeneous 2t x 2t x 2t body */
    JAMFE_RVE_LAYERS = 1,    /* two blocks stacked in y, gap delta */
    JAMFE_RVE_SQUARE = 2,    /* 4 quarter-fibres at the corners of a square cell */
    JAMFE_RVE_STAGGERED = 3  /* rectangular cell of the staggered array: 4 quarters + 1 fibre */
};
typedef struct jamfe_rve_opts {
    int geometry;     /* JAMFE_RVE_* */
    double t;         /* layer thickness, half the fibre side/diameter (default 1) */
    double delta;     /* gap between bodies (default t/50) */
    double R;         /* fibre corner radius, 0 <= R <= t (default 0) */
    int mesh;         /* elements per length t (default 4) */
    double depth;     /* fibre prism depth along z (default t/mesh, one element) */
    double bias;      /* grading toward contact zones: largest/smallest element (default 3) */
    int period2;      /* staggered: 0 (default) = the paper's cell: the rectangular cell's
                         second row is the image of the first by a2 = (c/2, c), so every
                         row moves alike; 1 = the two rows move independently (fluctuations
                         of period two rows) */
} jamfe_rve_opts;
typedef struct jamfe_rve_info {
    double A[9];      /* lattice vectors (columns) of the cell */
    double h_contact; /* smallest element edge on a contact surface */
    double area_fraction; /* exact body cross-section area / cell area (fibres) */
    int geometry;         /* JAMFE_RVE_* */
    double gap[3];        /* total gap to close along each axis over one cell */
    int n_fibres;         /* fibre centre lines (on z = 0) of the cell: 1 square, 2 staggered
                             (up to 8 for a user's cell, jamfe --fibre) */
    double centre[8][3];
    double t;
    double R;             /* fibre corner radius (0 for other geometries) */
    int period2;          /* staggered: the rows move independently (jamfe_rve_opts.period2) */
} jamfe_rve_info;
/* Build the RVE mesh (appended to an empty mesh) and its lattice. Returns
   JAMFE_ERR_ARG with msg naming the bad input. */
JAMFE_API jamfe_result jamfe_rve_mesh(jamfe_mesh *m, const jamfe_rve_opts *o, jamfe_rve_info *info,
                                      char *msg, size_t len);

/* ------------------------------------------------------------------------
   S5 API: Material
   ------------------------------------------------------------------------ */
/* Decoupled compressible neo-Hookean solid,
       W(F) = mu/2 (tr(bbar) - 3) + kappa/2 (J - 1)^2,  bbar = J^(-2/3) F F^T,
   with mu = E/(2(1+nu)) and kappa = E/(3(1-2nu)): its tangent at F = I is
   exactly Hooke's law with E, nu. -1 < nu < 0.5 (nu = 0.5 is refused: the
   element condenses its pressure, which needs a finite bulk modulus). */
typedef struct jamfe_material {
    double E, nu;
} jamfe_material;

/* JAMFE_OK, or JAMFE_ERR_MATERIAL with a message naming the bad input. */
JAMFE_API jamfe_result jamfe_material_check(const jamfe_material *mat, char *msg, size_t len);
/* Pointwise law (pressure from the same J): energy density and nominal stress
   P = dW/dF (P may be NULL). Requires det F > 0. */
JAMFE_API double jamfe_material_eval(const jamfe_material *mat, const double F[9], double P[9]);

/* ------------------------------------------------------------------------
   S6 API: Element
   ------------------------------------------------------------------------ */
enum {
    JAMFE_ELEMENT_HYBRID = 0,       /* C3D8H: Q1/P0 three-field u-p-J (default) */
    JAMFE_ELEMENT_DISPLACEMENT = 1  /* plain Q1, full 2x2x2 integration (locks) */
};

typedef struct jamfe_hex_info {
    double V0;    /* reference volume */
    double v;     /* current volume */
    double Jt;    /* element dilatation J~ = v / V0 (hybrid) */
    double p;     /* element pressure field p = U'(J~), positive in tension */
    double W;     /* stored energy of the element */
    double P[9];  /* (1/V0) integral of the nominal stress P over the element */
    double minJ;  /* smallest det F over the Gauss points */
} jamfe_hex_info;

/* Residual r = dW/du (the internal nodal forces, [24], node-major) and,
   when K is not NULL, the consistent tangent K = dr/du ([24*24], row-major)
   of one hexahedron with reference coordinates X[24] and displacements u[24].
   info may be NULL. Returns JAMFE_ERR_MESH for a non-positive reference
   Jacobian, JAMFE_ERR_INVERTED if det F <= 0 at a Gauss point. */
JAMFE_API jamfe_result jamfe_hex8(const jamfe_material *mat, int formulation,
                                  const double X[24], const double u[24],
                                  double r[24], double *K, jamfe_hex_info *info);

/* ------------------------------------------------------------------------
   S7 API: Model, state, boundary conditions
   ------------------------------------------------------------------------ */
/* The affine node map: node n is tied to an independent node rep[n] (itself
   when independent) and sits at
       x_n = X_n + u_rep(n) + H (X_n - X_rep(n)),   H = F - I.
   Without periodicity rep[n] = n and H is held at 0, so x_n = X_n + u_n.
   The 9 components of H are the border unknowns of the linear system. */
enum { JAMFE_CELL_SUPER = 0, JAMFE_CELL_MASTER = 1 };
enum { JAMFE_FRICTION_PENALTY = 0, JAMFE_FRICTION_EXACT = 1 };
/* Master surfaces: Nagata patches through the nodes and their surface
   normals where a body is curved (default), or the bilinear facets. */
enum { JAMFE_SURFACE_SMOOTH = 0, JAMFE_SURFACE_FACETED = 1 };
/* Normal contact: the penalty t_N = eps_N <-g> (an overclosure p / eps_N),
   or exact (augmented Lagrangian: no overclosure, at the cost of a few more
   Newton solves per increment). */
enum { JAMFE_NORMAL_PENALTY = 0, JAMFE_NORMAL_EXACT = 1 };
/* Status of a slave node (jamfe_state.c_stat, VTK "contact_status"). */
typedef enum jamfe_contact_status {
    JAMFE_CONTACT_OPEN = 0,  /* no contact (or no master facet within reach) */
    JAMFE_CONTACT_STICK = 1, /* inside the Coulomb cone */
    JAMFE_CONTACT_SLIP = 2   /* on the cone: sliding */
} jamfe_contact_status;
/* Contact options (S13); zero-initialised for defaults. */
typedef struct jamfe_contact_opts {
    double mu;        /* Coulomb friction coefficient, >= 0 (default 0) */
    double slip_tol;  /* elastic slip at the onset of sliding, fraction of the
                         contact element length h (default 5e-4 = 0.05 %) */
    double penalty;   /* normal penalty eps_N = penalty x E / h (default 10) */
    int cell;         /* JAMFE_CELL_SUPER: search the 26 images too (default);
                         JAMFE_CELL_MASTER: the master cell's surfaces only */
    int friction;     /* JAMFE_FRICTION_PENALTY (elastic slip, default) */
    int surface;      /* JAMFE_SURFACE_SMOOTH (default) or JAMFE_SURFACE_FACETED */
    int normal;       /* JAMFE_NORMAL_PENALTY (default) or JAMFE_NORMAL_EXACT */
} jamfe_contact_opts;

typedef struct jamfe_model {
    jamfe_mesh mesh;          /* owned copy */
    jamfe_material mat;
    int formulation;          /* JAMFE_ELEMENT_* */
    int *rep;                 /* [n_nodes] independent node of each node */
    int *tie;                 /* [3*n_nodes] node whose component i component i
                                 follows through the map (rep, or jamfe_tie) */
    /* The current step: prescribed components are ramped linearly from their
       value at jamfe_step_begin (u0, H0) to u_end, H_end; dead loads likewise
       from f0, P0 to f_end, P_end. */
    unsigned char *fixed;     /* [3*n_nodes] 1 = prescribed component */
    double *u_end, *u0;       /* [3*n_nodes] */
    double *f_end, *f0;       /* [3*n_nodes] nodal dead forces */
    unsigned char H_fixed[9]; /* 1 = component of F - I prescribed */
    double H_end[9], H0[9];
    double P_end[9], P0[9];   /* dead nominal stress conjugate to free H */
    double V0;                /* volume that converts P to a force on H */
    double lchar;             /* characteristic element length */
    int periodic;             /* 1 after jamfe_periodic */
    int n_facets;             /* contact surfaces: exterior faces off the cell boundary */
    int *facet;               /* [4*n_facets] nodes, counter-clockwise seen from outside */
    int *facet_body;          /* [n_facets] body of each facet */
    int *facet_hex;           /* [2 n_facets] its element and the element's face 0..5
                                 (Abaqus C3D8 faces S1..S6) */
    /* contact (S13), set by jamfe_contact_setup */
    jamfe_contact_opts copt;
    int n_slaves;             /* slaves: every node of a contact facet, one per face at sharp edges */
    int *slave;               /* [n_slaves] node of each slave */
    double *slave_area;       /* [n_slaves] tributary reference area */
    double h_contact;         /* contact element length sqrt(mean facet area) */
    double eps_n;             /* normal penalty [stress / length] */
    double s_slip;            /* elastic slip at the onset of sliding [length] */
    double closure[3];        /* Step C: H_ii prescribed first to close the gaps (0: none) */
    int n_locks, lock_node[32], lock_comp[32], lock_master[32]; /* held in Step C, released in D */
    int n_springs;            /* stabilising springs (jamfe_spring) */
    int spring_node[40][2], spring_comp[40], spring_affine[40];
    double spring_k[40];
    double A[9];              /* lattice vectors as columns: A[3*i+k] = (a_k)_i */
    char msg[384];            /* explanation of the last error */
    void *work;               /* solver workspace (private) */
} jamfe_model;

typedef struct jamfe_state {
    int n_nodes;
    double *u;      /* [3*n_nodes]; meaningful on independent nodes */
    double H[9];    /* F - I, row-major */
    double *f;      /* [3*n_nodes] dead nodal forces currently applied */
    double P[9];    /* dead nominal stress currently applied */
    double lambda;  /* progress through the current step, 0..1 */
    double dlambda; /* increment size carried between calls (0 = unset) */
    double Fh[9];   /* F^h at the end of Step C (identity before) */
    double sC[9];   /* homogenised nominal stress at the end of Step C */
    int anchor;     /* node held against translation in Steps C and D (-1: none) */
    /* contact history per slave node (converged): the master material point
       the elastic-slip spring is attached to, and the status reached */
    int n_slaves;
    int *c_facet;   /* [n_slaves] anchor facet, -1 = none */
    int *c_img;     /* [n_slaves] its image (0..26, 13 = master cell) */
    double *c_xi;   /* [2 n_slaves] its natural coordinates */
    int *c_stat;    /* [n_slaves] jamfe_contact_status: 0 open, 1 stick, 2 slip */
    double *c_tN;   /* [n_slaves] normal contact pressure of this slave's pass (two-pass
                       contact: on a matching interface each side carries about half) */
    double *c_lam;  /* [4 n_slaves] multipliers: tangential (3; exact stick, else 0) and normal
                       pressure (exact normal contact, else 0) */
    int mirror;     /* jamfe_pressurise: the Step C state is the computed one reflected by x_a -> -x_a
                       for each bit a (the branch rule of S11; -1: wanted, not possible; not saved in
                       restart files, whose state is the reported one) */
} jamfe_state;

/* Copies mesh; checks material and mesh (JAMFE_ERR_MATERIAL / _MESH). */
JAMFE_API jamfe_result jamfe_model_init(jamfe_model *m, const jamfe_mesh *mesh,
                                        const jamfe_material *mat, int formulation);
JAMFE_API void jamfe_model_free(jamfe_model *m);
JAMFE_API jamfe_result jamfe_state_init(jamfe_state *s, const jamfe_model *m);
JAMFE_API jamfe_result jamfe_state_copy(jamfe_state *dst, const jamfe_state *src);
JAMFE_API void jamfe_state_free(jamfe_state *s);

/* Boundary conditions of the current step (values at the end of the step). */
JAMFE_API jamfe_result jamfe_fix(jamfe_model *m, int node, int comp, double u_end);
JAMFE_API jamfe_result jamfe_release(jamfe_model *m, int node, int comp);
JAMFE_API jamfe_result jamfe_load(jamfe_model *m, int node, int comp, double f_end);
/* Tie component comp of an independent node to node `master` through the
   affine map: u_node,comp = u_master,comp + ((F - I)(X_node - X_master))_comp.
   (Used to remove a fibre's free rotation relative to the macroscopic
   motion without loading it.) */
JAMFE_API jamfe_result jamfe_tie(jamfe_model *m, int node, int comp, int master);
/* A linear spring of stiffness k [force/length] between component comp of
   nodes a and b (b = -1: to the ground). Used with a tiny k to remove a
   zero-energy mode (a fibre's free rotation when its contacts are open or
   all slide) while carrying a negligible force; jamfe_spring_force reports
   it. At most 40 springs. */
JAMFE_API jamfe_result jamfe_spring(jamfe_model *m, int a, int b, int comp, double k);
JAMFE_API double jamfe_spring_force(const jamfe_model *m, const jamfe_state *s, int i);
/* A zero-energy mode while the gaps are open: component comp of node is
   held while Step C closes the gaps (the bodies float until they touch)
   and released before the dead load, once the closed contacts hold the
   bodies; a spring of stiffness k stays (tiny k, its force reported by
   jamfe_spring_force). master = -1 holds it in place and springs it to the
   ground (a fibre's rotation); master >= 0 ties it to that node through the
   map, so it follows F, and springs it to the master's affine image, so the
   spring carries nothing in a homogeneous deformation (a second fibre or a
   floating layer). At most 32 (8 fibres). */
JAMFE_API jamfe_result jamfe_lock(jamfe_model *m, int node, int comp, int master, double k);
/* Start a new step from the state: records the current values as the ramp
   start and resets s->lambda to 0. Call after setting the step's targets. */
JAMFE_API void jamfe_step_begin(jamfe_model *m, jamfe_state *s);
/* Displacement of any node (dependent nodes through the affine map). */
JAMFE_API void jamfe_node_u(const jamfe_model *m, const jamfe_state *s, int node, double u[3]);

/* ------------------------------------------------------------------------
   S8 API: Assembly (public for tests and post-processing)
   ------------------------------------------------------------------------ */
/* Internal forces: fint[3*n_nodes] on independent nodes (reactions where a
   component is prescribed), fH[9] conjugate to H = F - I (V0 * nominal
   stress for a periodic cell), and the stored energy *W. Any may be NULL. */
JAMFE_API jamfe_result jamfe_internal_force(jamfe_model *m, const jamfe_state *s,
                                            double *fint, double fH[9], double *W);
/* Check the assembled tangent of the current step at state s against
   central differences (step h x element size) of the assembled residual:
   *err = max |K - K_fd| / max |K| over the free unknowns. The contact
   history stays fixed (as within an increment). For small models: costs
   2 n assemblies and an n^2 matrix. */
JAMFE_API jamfe_result jamfe_check_tangent(jamfe_model *m, const jamfe_state *s, double h, double *err);

/* ------------------------------------------------------------------------
   S9 API: Newton-Raphson solver
   ------------------------------------------------------------------------ */
enum {
    JAMFE_NEWTON_KEEP = 0, /* keep the last factorisation (also from the previous increment)
                              while each step cuts the residual by 4 or more; else
                              factorise the tangent at the current state (S9) */
    JAMFE_NEWTON_FULL = 1  /* factorise the consistent tangent at every iteration
                              (quadratic convergence; the reference) */
};
enum {
    JAMFE_LINE_SEARCH_ON = 0,  /* halve a Newton step that raises the residual or inverts an
                                  element, up to 6 times, else take it whole (default: fewer
                                  cutbacks, so the increments, and with elastic slip the
                                  answer, depend less on the solver; docs/theory.md 8.1) */
    JAMFE_LINE_SEARCH_OFF = 1  /* every Newton step taken whole */
};
typedef struct jamfe_solver_opts {
    double rtol;      /* force residual / reference force (default 1e-10) */
    double utol;      /* last correction / increment displacement (default 1e-6) */
    int max_iter;     /* Newton iterations per increment (default 25) */
    int n_inc;        /* initial increments per step (default 1) */
    int max_inc;      /* increments per step before giving up (default 10000) */
    double dlam_min;  /* smallest increment, fraction of the step (default 1e-8) */
    double dlam_max;  /* largest increment (default 1) */
    int linsolver;    /* JAMFE_LINSOLVE_* (default AUTO) */
    int newton;       /* JAMFE_NEWTON_* (default KEEP) */
    int line_search;  /* JAMFE_LINE_SEARCH_ON (default): halve a Newton step that raises |R|; or _OFF */
    FILE *log;        /* per-iteration log, or NULL for silence */
    double (*clock)(void); /* seconds, for the timing statistics; NULL = clock() */
} jamfe_solver_opts;

typedef struct jamfe_solver_stats {
    int increments, iterations, cutbacks, max_iter_inc;
    int n_assembly, n_factor;          /* assemblies, factorisations */
    int n_resolve;                     /* solves with a kept factorisation (JAMFE_NEWTON_KEEP) */
    int n_backtrack;                   /* halvings of Newton steps by the line search */
    int n_eq, n_border, kl, ku, kind;  /* system size, band and JAMFE_LINSOLVE_* after ordering */
    int kind_end, kl_end;              /* solver and half-band at the end (contact couplings widen
                                          the band; AUTO may move to dense, or off the sparse path) */
    double t_assembly, t_factor_solve, t_total;  /* seconds */
    double t_contact;                  /* of t_assembly: contact search, forces and tangent (S13) */
    long nnz;                          /* nonzero entries of the last matrix factorised (border included) */
    double flops;                      /* factorisation flops (sum) */
    double last_residual;              /* relative force residual at the end */
    double worst_accepted;             /* largest |R|/f_ref accepted at a floor (see S9) */
} jamfe_solver_stats;

/* Advance the current step from s->lambda to lambda_end (<= 1) with adaptive
   increments; the state is left at the last converged point. Returns
   JAMFE_ERR_CONVERGENCE (with m->msg saying where) when the increment falls
   below dlam_min; stats (may be NULL) accumulate over calls. */
JAMFE_API jamfe_result jamfe_solve_to(jamfe_model *m, jamfe_state *s, double lambda_end,
                                      const jamfe_solver_opts *opts,
                                      jamfe_solver_stats *stats);
JAMFE_API jamfe_result jamfe_solve(jamfe_model *m, jamfe_state *s,
                                   const jamfe_solver_opts *opts, jamfe_solver_stats *stats);


/* ------------------------------------------------------------------------
   S10 API: Periodic cell
   ------------------------------------------------------------------------ */
/* Make the mesh a periodic cell with lattice vectors a_k = column k of A
   (A[3*i+k] = (a_k)_i; any non-singular A: boxes, parallelograms, rotated
   cells). Every node on a "+" face, edge or corner is tied to the one
   independent node it reaches by subtracting lattice vectors, so that
   u_n = u_r + (F - I)(X_n - X_r) (paper Eq. 1); the 9 components of F - I
   become unknowns (all free), V0 = |det A|. tol: matching distance (<= 0:
   1e-6 x the element size). JAMFE_ERR_ARG for a singular lattice,
   JAMFE_ERR_MESH naming the first node without a partner. Also collects the
   contact surfaces (m->facet): exterior faces not in a cell-boundary plane. */
JAMFE_API jamfe_result jamfe_periodic(jamfe_model *m, const double A[9], double tol);
/* Homogenised nominal stress s = (1/V0) dW/dF = fH / V0 (the reactions of
   the virtual points) of a periodic cell. */
JAMFE_API jamfe_result jamfe_homogenised_stress(jamfe_model *m, const jamfe_state *s, double P[9]);

/* ------------------------------------------------------------------------
   S11 API: Load path: Step C (pressurise), Step D (modes), restart files
   ------------------------------------------------------------------------ */
/* Mode index 3*i + j drives F^d_ij; names "xx", "xy", ..., "zz". */
JAMFE_API int jamfe_mode_parse(const char *name);   /* -1 if unknown */
JAMFE_API const char *jamfe_mode_name(int mode);     /* "?" if out of range */

/* Step C: dead nominal stress -p I on the virtual points, the lower
   triangle of F - I held (no rigid rotation), node `anchor` held against
   translation. Leaves s->Fh = F^h and s->sC = s^C (the stress reached). */
JAMFE_API jamfe_result jamfe_pressurise(jamfe_model *m, jamfe_state *s, double p, int anchor,
                                        const jamfe_solver_opts *opts, jamfe_solver_stats *st);
/* Step D set-up: F = F^d . F^h ramped from F^h, F^d = 1 + a e_i (x) e_j
   (mode = 3 i + j), every other component of F^d held at the identity. */
JAMFE_API jamfe_result jamfe_mode_begin(jamfe_model *m, jamfe_state *s, int mode, double a);

/* One converged output point of a mode. */
typedef struct jamfe_point {
    int mode;          /* 3 i + j */
    double Fd;         /* F^d_ij - delta_ij reached */
    double ds[9];      /* s - s^C, row-major */
    double F[9];       /* macroscopic F */
    int increments, iterations; /* spent since the previous point */
    int cutbacks;               /* increments cut back (failed and retried smaller) since then */
    int mirror;  /* ds and F are those of the computed state reflected by x_a -> -x_a for each bit a
                    (0: the computed state itself): the branch rule of S11 */
    int branch;  /* non-zero: at this point the state broke the cell's mirror symmetry of the
                    reflections in these bits; component branch_comp decided which branch is reported */
    int branch_comp;
    int branch_flip; /* ... and the computed state had it negative (reflected from here on) */
    int branch_stepc; /* ... decided by: 0 this point's ds, 1 F^h of Step C, 2 s^C of Step C */
    double branch_other; /* that component on the other branch (the mirror image) */
} jamfe_point;
/* Return non-zero to stop the run (e.g. an output error). */
typedef int (*jamfe_point_fn)(void *user, const jamfe_point *pt);

/* The cell's mirror symmetries: bit a set when the periodic cell (lattice,
   nodes, elements) maps onto itself under x_a -> -x_a (0: none, or not a
   periodic cell). */
JAMFE_API int jamfe_mirror_axes(const jamfe_model *m);
/* Of those, the symmetries the discrete problem has at the Step C state C
   (its mirror image carries its mirrored stress: not so at the corners of
   square fibres); the branch rule uses these. */
JAMFE_API int jamfe_mirror_verified(jamfe_model *m, const jamfe_state *C);
/* Replace s by its mirror image under x_axis -> -x_axis (axis 0, 1, 2), an
   equilibrium of the same cell: the other branch where s broke that
   symmetry (JAMFE_ERR_ARG when the cell has no such symmetry). */
JAMFE_API jamfe_result jamfe_state_mirror(jamfe_model *m, jamfe_state *s, int axis);

/* Run one mode from the Step C state C (not modified) to F^d_ij - delta_ij =
   strain in `points` equal output steps, streaming each converged point to
   fn. `work` is a state used for the run (initialised by the caller with
   jamfe_state_init); on failure it holds the last converged point and m->msg
   says where the run stopped. Where the path breaks a mirror symmetry of the
   cell, the points report the branch the rule of S11 chooses (pt->mirror,
   pt->branch; work holds the computed state, not reflected). */
JAMFE_API jamfe_result jamfe_run_mode(jamfe_model *m, const jamfe_state *C, int mode,
                                      double strain, int points, const jamfe_solver_opts *opts,
                                      jamfe_point_fn fn, void *user, jamfe_state *work);

/* The whole load path: Step C with pressure p (anchor: see
   jamfe_pressurise; C receives the Step C state, initialised by the caller),
   then each of the n_modes modes to its strain in `points` output points,
   every one branching from C and streamed to fn. Stops at the first mode
   that fails (m->msg says where; the points before were streamed). */
JAMFE_API jamfe_result jamfe_run(jamfe_model *m, jamfe_state *C, double p, int anchor, int n_modes,
                                 const int *modes, const double *strains, int points,
                                 const jamfe_solver_opts *opts, jamfe_point_fn fn, void *user);

/* Restart files: the whole state in a versioned, checksummed binary file
   bound to the model (mesh, material, cell) that made it. Written to
   path.tmp and renamed, so an interrupted write leaves no file under path. */
JAMFE_API jamfe_result jamfe_state_write(jamfe_model *m, const jamfe_state *s, const char *path);
JAMFE_API jamfe_result jamfe_state_read(jamfe_model *m, jamfe_state *s, const char *path);

/* ------------------------------------------------------------------------
   S12 API: Output
   ------------------------------------------------------------------------ */
/* VTK XML unstructured grid (.vtu, ASCII; ParaView, meshio) of the state s
   (NULL: the reference configuration): points at x = X + u, hexahedra;
   point data "displacement" (and, with contact, "contact_status" 0 open,
   1 stick, 2 slip, "contact_pressure" and "overlap", the depth of a slave
   node inside another body: jamfe_overlap); cell data "body", "pressure" (-p of the
   element, compression positive) and "P" (element mean nominal stress).
   images = 1 writes the 27 cells of the super-cell (x + F L for the 26
   lattice shifts L; cell data "image", 13 = the master cell). Written to
   path.tmp and renamed. */
JAMFE_API jamfe_result jamfe_write_vtu(jamfe_model *m, const jamfe_state *s, const char *path, int images);

/* ------------------------------------------------------------------------
   S13 API: Contact: frictional node-to-surface contact over periodic images
   ------------------------------------------------------------------------ */
/* Turn on contact between the surfaces found by jamfe_periodic: every node
   of a contact facet is a slave (one per face at a sharp edge, such as the
   corners of square fibres) against the facets of the other bodies and,
   with JAMFE_CELL_SUPER, of all 26 images (its own body's images
   included). Call before jamfe_state_init. */
JAMFE_API jamfe_result jamfe_contact_setup(jamfe_model *m, const jamfe_contact_opts *o);
/* Steps C and D set-up of an RVE from jamfe_rve_mesh, after
   jamfe_periodic and jamfe_contact_setup: the gaps to close in Step C
   (m->closure: the gap plus half the penalty overclosure at p), the anchor
   node (*anchor, for jamfe_pressurise) and, for fibres, the locks of their
   zero-energy modes (jamfe_lock with springs of 1e-8 E h): the rotation of
   each fibre about z and the translations of the second fibre of the
   staggered cell. */
JAMFE_API jamfe_result jamfe_rve_constrain(jamfe_model *m, const jamfe_rve_info *info, double p, int *anchor);
/* The paper's RVE as a ready model, in one call: jamfe_rve_mesh,
   jamfe_model_init (hybrid element), jamfe_periodic and, for the
   geometries with gaps (all but JAMFE_RVE_BLOCK), jamfe_contact_setup(co)
   and jamfe_rve_constrain(p). *anchor receives the node for
   jamfe_pressurise, info (may be NULL) the lattice and geometry. On failure
   m->msg says why; m is overwritten (pass an unused or freed model) and
   is released with jamfe_model_free in every case. */
JAMFE_API jamfe_result jamfe_rve_model(jamfe_model *m, const jamfe_rve_opts *ro, const jamfe_material *mat,
                                       const jamfe_contact_opts *co, double p, jamfe_rve_info *info, int *anchor);
/* The free particles of a periodic cell (after jamfe_periodic): the groups
   of bodies joined through the periodic ties that do not meet their own
   image across x or y (fibres along z included), which translate and turn freely until contact holds them (Step C
   then stops at once with a singular tangent). centre[i] receives a point
   of particle i's centre line, moved into the cell (for the first max of
   them); prismatic[i] (may be NULL) is 1 when the particle is a prism along
   z, whose rotation about z jamfe_rve_constrain can lock from
   jamfe_rve_info.centre (the CLI's --fibre). Returns the number of
   particles, -1 when out of memory. */
JAMFE_API int jamfe_find_particles(const jamfe_model *m, int max, double centre[][3], int *prismatic);
/* Counts of slave nodes in contact: sticking and slipping. */
JAMFE_API void jamfe_contact_count(const jamfe_model *m, const jamfe_state *s, int *stick, int *slip);
/* Interpenetration in state s: the largest depth (m) by which a slave node
   lies inside another body, or another image of its own (the distance to
   that body's nearest contact facet); *node and *body (may be NULL) say
   where (-1: none inside). With contact holding every slave it is the
   normal law's overclosure (penalty: t_N / eps_N); the solver rejects a
   converged increment where it exceeds JAMFE_OVERLAP_MAX h_contact. */
JAMFE_API double jamfe_overlap(jamfe_model *m, const jamfe_state *s, int *node, int *body);
#define JAMFE_OVERLAP_MAX 0.05
/* Number of contact facets whose master surface is a smooth (Nagata) patch
   rather than the bilinear facet (0 with JAMFE_SURFACE_FACETED). */
JAMFE_API int jamfe_contact_smooth_facets(const jamfe_model *m);
/* The master surface of facet f (in the master cell) at natural coordinates
   xi in [-1, 1]^2 for state s: position x and unit outward normal n. */
JAMFE_API jamfe_result jamfe_contact_surface(jamfe_model *m, const jamfe_state *s, int f, const double xi[2],
                                             double x[3], double n[3]);

#endif /* JAMFE_H */

/* ======================================================================== */
/*                            IMPLEMENTATION                                */
/* ======================================================================== */
#ifdef JAMFE_IMPLEMENTATION
#ifndef JAMFE_IMPLEMENTATION_DONE
#define JAMFE_IMPLEMENTATION_DONE

#include <complex.h> /* the contact tangent is a complex-step derivative (S13) */
#include <math.h>
#include <stdarg.h>
#include <string.h>
#include <time.h>
#ifdef JAMFE_UMFPACK
#include <suitesparse/umfpack.h>
#endif

#if defined(JAMFE_MALLOC) && defined(JAMFE_REALLOC) && defined(JAMFE_FREE)
/* user allocator */
#elif !defined(JAMFE_MALLOC) && !defined(JAMFE_REALLOC) && !defined(JAMFE_FREE)
#include <stdlib.h>
#define JAMFE_MALLOC(sz) malloc(sz)
#define JAMFE_REALLOC(p, sz) realloc(p, sz)
#define JAMFE_FREE(p) free(p)
#else
#error "jamfe.h: define all of JAMFE_MALLOC, JAMFE_REALLOC, JAMFE_FREE or none"
#endif

/* ========================================================================
   [S1] Configuration, allocation, result codes
   ======================================================================== */
/* Zero-filled allocation of n items of size sz (NULL on overflow or failure). */
static void *jamfe__calloc(size_t n, size_t sz)
{
    void *p;
    if (n == 0) n = 1;
    if (sz != 0 && n > (size_t)-1 / sz) return NULL;
    p = JAMFE_MALLOC(n * sz);
    if (p) memset(p, 0, n * sz);
    return p;
}

JAMFE_API const char *jamfe_result_string(jamfe_result r)
{
    static const char *const names[JAMFE_RESULT_COUNT] = {
        "ok", "out of memory", "invalid argument", "invalid material",
        "invalid mesh", "inverted element", "singular system",
        "no convergence", "LAPACK error", "input/output error", "bad file format"};
    if ((int)r < 0 || r >= JAMFE_RESULT_COUNT) return "unknown result";
    return names[r];
}

static jamfe_result jamfe__fail(jamfe_model *m, jamfe_result r, const char *fmt, ...)
{
    if (m) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(m->msg, sizeof m->msg, fmt, ap);
        va_end(ap);
    }
    return r;
}

/* ========================================================================
   [S2] Small tensors (3x3, row-major) and vectors
   ======================================================================== */
static double jamfe__det3(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/* Inverse of A given its determinant d (caller checks d != 0). */
static void jamfe__inv3(const double A[9], double d, double Ai[9])
{
    double id = 1.0 / d;
    Ai[0] = (A[4] * A[8] - A[5] * A[7]) * id;
    Ai[1] = (A[2] * A[7] - A[1] * A[8]) * id;
    Ai[2] = (A[1] * A[5] - A[2] * A[4]) * id;
    Ai[3] = (A[5] * A[6] - A[3] * A[8]) * id;
    Ai[4] = (A[0] * A[8] - A[2] * A[6]) * id;
    Ai[5] = (A[2] * A[3] - A[0] * A[5]) * id;
    Ai[6] = (A[3] * A[7] - A[4] * A[6]) * id;
    Ai[7] = (A[1] * A[6] - A[0] * A[7]) * id;
    Ai[8] = (A[0] * A[4] - A[1] * A[3]) * id;
}

JAMFE_API double jamfe_inv3(const double A[9], double Ai[9])
{
    double d = jamfe__det3(A);
    if (d != 0) jamfe__inv3(A, d, Ai);
    return d;
}

/* C = A B^T */
static void jamfe__mul3t(const double A[9], const double B[9], double C[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] +
                           A[3 * i + 2] * B[3 * j + 2];
}

/* o = a x b */
static void jamfe__cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double jamfe__norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* The complex numbers of the contact tangent: S13 evaluates its forces with
   x + i h e_j and reads the derivative from the imaginary part (complex-step
   differentiation, exact to round-off for h = 1e-30). */
typedef double _Complex jamfe__cx;

static jamfe__cx jamfe__cdot(const jamfe__cx a[3], const jamfe__cx b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void jamfe__ccross(const jamfe__cx a[3], const jamfe__cx b[3], jamfe__cx o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* Natural coordinates (xi_1, xi_2) of the corners of a bilinear quadrilateral
   (a facet), counter-clockwise: N_a = (1 + c_a1 xi_1)(1 + c_a2 xi_2) / 4. */
static const double jamfe__quad_corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};

/* ========================================================================
   [S3] Linear algebra
   Theory: the tangent of a structured mesh couples only neighbouring nodes,
   so after a bandwidth-reducing ordering (reverse Cuthill-McKee) the matrix
   is banded and LAPACK's banded LU costs O(n kl (kl+ku)) instead of O(n^3).
   The few global unknowns (F - I) couple to every periodic node; keeping them
   as a dense border and eliminating them through a Schur complement,
       S = D - C A^-1 B,  S y = g - C A^-1 f,  x = A^-1 (f - B y),
   costs nb+1 extra banded solves and keeps the band narrow.
   A pivot below 1e-13 times the largest diagonal entry is reported as
   singular: in floating point a rigid-body mode rarely gives an exact zero.
   Contact couples nodes far apart in any ordering (the two sides of a gap
   belong to one fibre, joined only through the periodic ties), and then the
   band fills. The optional sparse backend (-DJAMFE_UMFPACK, SuiteSparse's
   UMFPACK) factorises the whole system, border included, with a
   fill-reducing ordering of its own (COLAMD/AMD), at a cost that depends
   on the couplings and not on how far apart they are numbered. Its
   symbolic analysis is kept while the pattern is unchanged; its memory
   comes from SuiteSparse's allocator, not JAMFE_MALLOC.
   ======================================================================== */
/* LAPACK prototypes, declared here so that no LAPACK header is needed. */
extern void dgbtrf_(const int *m, const int *n, const int *kl, const int *ku, double *ab,
                    const int *ldab, int *ipiv, int *info);
extern void dgbtrs_(const char *trans, const int *n, const int *kl, const int *ku,
                    const int *nrhs, const double *ab, const int *ldab, const int *ipiv,
                    double *b, const int *ldb, int *info, size_t trans_len);
extern void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv, int *info);
extern void dgetrs_(const char *trans, const int *n, const int *nrhs, const double *a, const int *lda,
                    const int *ipiv, double *b, const int *ldb, int *info, size_t trans_len);

#define JAMFE__PIVOT_TOL 1e-13

JAMFE_API void jamfe_linsys_free(jamfe_linsys *ls)
{
    if (!ls) return;
    JAMFE_FREE(ls->perm);
    JAMFE_FREE(ls->a);
    JAMFE_FREE(ls->B);
    JAMFE_FREE(ls->C);
    JAMFE_FREE(ls->D);
    JAMFE_FREE(ls->ipiv);
    JAMFE_FREE(ls->work);
    JAMFE_FREE(ls->ti);
    JAMFE_FREE(ls->tj);
    JAMFE_FREE(ls->tv);
    JAMFE_FREE(ls->Ap);
    JAMFE_FREE(ls->Ai);
    JAMFE_FREE(ls->Ax);
    JAMFE_FREE(ls->pAp);
    JAMFE_FREE(ls->pAi);
#ifdef JAMFE_UMFPACK
    if (ls->symbolic) umfpack_di_free_symbolic(&ls->symbolic);
    if (ls->numeric) umfpack_di_free_numeric(&ls->numeric);
#endif
    memset(ls, 0, sizeof *ls);
}

JAMFE_API jamfe_result jamfe_linsys_init(jamfe_linsys *ls, int n, int nb, int kind, int kl,
                                         int ku, const int *perm)
{
    size_t na, nt;
    int i;
    memset(ls, 0, sizeof *ls);
    if (n < 0 || nb < 0 || nb > 9 || n + nb == 0) return JAMFE_ERR_ARG;
#ifdef JAMFE_UMFPACK
    if (kind != JAMFE_LINSOLVE_DENSE && kind != JAMFE_LINSOLVE_BANDED && kind != JAMFE_LINSOLVE_SPARSE)
        return JAMFE_ERR_ARG;
#else
    if (kind != JAMFE_LINSOLVE_DENSE && kind != JAMFE_LINSOLVE_BANDED) return JAMFE_ERR_ARG;
#endif
    if (kind == JAMFE_LINSOLVE_BANDED && n == 0) kind = JAMFE_LINSOLVE_DENSE;
    ls->n = n;
    ls->nb = nb;
    ls->kind = kind;
    nt = (size_t)n + (size_t)nb;
    if (kind == JAMFE_LINSOLVE_SPARSE) { /* triplets grow as entries are added */
        ls->cap = 64 * nt;
        ls->ti = (int *)jamfe__calloc(ls->cap, sizeof(int));
        ls->tj = (int *)jamfe__calloc(ls->cap, sizeof(int));
        ls->tv = (double *)jamfe__calloc(ls->cap, sizeof(double));
        ls->Ap = (int *)jamfe__calloc(nt + 1, sizeof(int));
        ls->work = (double *)jamfe__calloc(nt, sizeof(double));
        if (!ls->ti || !ls->tj || !ls->tv || !ls->Ap || !ls->work) goto oom;
        return JAMFE_OK; /* no permutation: UMFPACK orders the unknowns itself */
    }
    if (kind == JAMFE_LINSOLVE_BANDED) {
        if (kl < 0 || ku < 0) return JAMFE_ERR_ARG;
        if (kl > n - 1) kl = n - 1;
        if (ku > n - 1) ku = n - 1;
        ls->kl = kl;
        ls->ku = ku;
        ls->ldab = 2 * kl + ku + 1;
        na = (size_t)ls->ldab * (size_t)n;
        ls->B = (double *)jamfe__calloc((size_t)n * (size_t)nb, sizeof(double));
        ls->C = (double *)jamfe__calloc((size_t)n * (size_t)nb, sizeof(double));
        ls->D = (double *)jamfe__calloc((size_t)nb * (size_t)nb, sizeof(double));
        ls->work = (double *)jamfe__calloc((size_t)n * (size_t)(nb + 1), sizeof(double));
        if (!ls->B || !ls->C || !ls->D || !ls->work) goto oom;
    } else {
        na = nt * nt;
        ls->work = (double *)jamfe__calloc(nt, sizeof(double));
        if (!ls->work) goto oom;
    }
    ls->a = (double *)jamfe__calloc(na, sizeof(double));
    ls->ipiv = (int *)jamfe__calloc(nt, sizeof(int));
    ls->perm = (int *)jamfe__calloc((size_t)n, sizeof(int));
    if (!ls->a || !ls->ipiv || !ls->perm) goto oom;
    for (i = 0; i < n; i++) ls->perm[i] = perm ? perm[i] : i;
    return JAMFE_OK;
oom:
    jamfe_linsys_free(ls);
    return JAMFE_ERR_ALLOC;
}

JAMFE_API void jamfe_linsys_zero(jamfe_linsys *ls)
{
    size_t nt = (size_t)ls->n + (size_t)ls->nb;
    ls->factored = 0; /* the entries (dense, banded) or the compressed columns (sparse) go */
    if (ls->kind == JAMFE_LINSOLVE_SPARSE) {
        ls->nnz = 0;
    } else if (ls->kind == JAMFE_LINSOLVE_BANDED) {
        memset(ls->a, 0, sizeof(double) * (size_t)ls->ldab * (size_t)ls->n);
        memset(ls->B, 0, sizeof(double) * (size_t)ls->n * (size_t)ls->nb);
        memset(ls->C, 0, sizeof(double) * (size_t)ls->n * (size_t)ls->nb);
        memset(ls->D, 0, sizeof(double) * (size_t)ls->nb * (size_t)ls->nb);
    } else {
        memset(ls->a, 0, sizeof(double) * nt * nt);
    }
}

JAMFE_API jamfe_result jamfe_linsys_add(jamfe_linsys *ls, int i, int j, double v)
{
    int n = ls->n, nt = ls->n + ls->nb;
    if (i < 0 || j < 0 || i >= nt || j >= nt) return JAMFE_ERR_ARG;
    if (ls->kind == JAMFE_LINSOLVE_SPARSE) {
        if (ls->nnz == ls->cap) {
            size_t c = 2 * ls->cap;
            int *a = (int *)JAMFE_REALLOC(ls->ti, c * sizeof(int)), *b;
            double *v;
            if (!a) return JAMFE_ERR_ALLOC;
            ls->ti = a;
            b = (int *)JAMFE_REALLOC(ls->tj, c * sizeof(int));
            if (!b) return JAMFE_ERR_ALLOC;
            ls->tj = b;
            v = (double *)JAMFE_REALLOC(ls->tv, c * sizeof(double));
            if (!v) return JAMFE_ERR_ALLOC;
            ls->tv = v;
            ls->cap = c;
            JAMFE_FREE(ls->Ai); /* the compressed columns follow the capacity at the next solve */
            JAMFE_FREE(ls->Ax);
            ls->Ai = NULL;
            ls->Ax = NULL;
        }
        ls->ti[ls->nnz] = i;
        ls->tj[ls->nnz] = j;
        ls->tv[ls->nnz++] = v;
    } else if (ls->kind == JAMFE_LINSOLVE_DENSE) {
        int pi = i < n ? ls->perm[i] : i, pj = j < n ? ls->perm[j] : j;
        ls->a[(size_t)pj * (size_t)nt + (size_t)pi] += v;
    } else if (i < n && j < n) {
        int pi = ls->perm[i], pj = ls->perm[j], d = pi - pj;
        if (d > ls->kl || -d > ls->ku) return JAMFE_ERR_ARG;
        /* LAPACK band storage for dgbtrf: AB(kl+ku+i-j, j), 0-based */
        ls->a[(size_t)pj * (size_t)ls->ldab + (size_t)(ls->kl + ls->ku + d)] += v;
    } else if (i < n) {
        ls->B[(size_t)(j - n) * (size_t)n + (size_t)ls->perm[i]] += v;
    } else if (j < n) {
        ls->C[(size_t)ls->perm[j] * (size_t)ls->nb + (size_t)(i - n)] += v;
    } else {
        ls->D[(size_t)(j - n) * (size_t)ls->nb + (size_t)(i - n)] += v;
    }
    return JAMFE_OK;
}

/* Largest |diagonal| of a column-major matrix with stride ld+1 (before LU)
   against the smallest |pivot| (after): is the matrix numerically singular? */
static double jamfe__maxdiag(const double *a, int n, size_t step)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++)
        if (fabs(a[(size_t)i * step]) > s) s = fabs(a[(size_t)i * step]);
    return s;
}

static int jamfe__tiny_pivot(const double *a, int n, size_t step, double scale)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(fabs(a[(size_t)i * step]) > JAMFE__PIVOT_TOL * scale)) return 1;
    return 0;
}

#ifdef JAMFE_UMFPACK
static void jamfe__umf_control(double *control)
{
    umfpack_di_defaults(control);
    control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC; /* FE tangents: structurally symmetric, AMD on A + A^T */
    /* partial pivoting, as dgesv: the default thresholds (0.001 on the
       diagonal) lose digits on the penalty contact systems, and Newton then
       stalls at |R|/f_ref ~ 1e-8 (staggered R = t in zx: 189 increments
       instead of 23) */
    control[UMFPACK_SYM_PIVOT_TOLERANCE] = 1.0;
    control[UMFPACK_PIVOT_TOLERANCE] = 1.0;
}
#endif

#ifdef JAMFE_UMFPACK
/* UMFPACK: compress the triplets (summing duplicates), analyse the pattern
   when it differs from the last one, factorise; the numeric factors are
   kept for jamfe_linsys_resolve. */
static jamfe_result jamfe__sparse_factor(jamfe_linsys *ls)
{
    int nt = ls->n + ls->nb, st, same;
    double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
    if (ls->numeric) umfpack_di_free_numeric(&ls->numeric);
    ls->numeric = NULL;
    if (!ls->Ai) { /* sized with the triplets' capacity: allocated again only when they grow */
        ls->Ai = (int *)JAMFE_MALLOC(ls->cap * sizeof(int));
        ls->Ax = (double *)JAMFE_MALLOC(ls->cap * sizeof(double));
    }
    if (!ls->Ai || !ls->Ax || ls->nnz > 0x7fffffff) return JAMFE_ERR_ALLOC;
    jamfe__umf_control(control);
    st = umfpack_di_triplet_to_col(nt, nt, (int)ls->nnz, ls->ti, ls->tj, ls->tv, ls->Ap, ls->Ai, ls->Ax, NULL);
    if (st != UMFPACK_OK) return st == UMFPACK_ERROR_out_of_memory ? JAMFE_ERR_ALLOC : JAMFE_ERR_ARG;
    same = ls->symbolic && ls->pnz == ls->Ap[nt] && !memcmp(ls->pAp, ls->Ap, sizeof(int) * ((size_t)nt + 1)) &&
           !memcmp(ls->pAi, ls->Ai, sizeof(int) * (size_t)ls->Ap[nt]);
    if (!same) {
        if (ls->symbolic) umfpack_di_free_symbolic(&ls->symbolic);
        ls->symbolic = NULL;
        st = umfpack_di_symbolic(nt, nt, ls->Ap, ls->Ai, ls->Ax, &ls->symbolic, control, info);
        if (st != UMFPACK_OK) return st == UMFPACK_ERROR_out_of_memory ? JAMFE_ERR_ALLOC : JAMFE_ERR_SINGULAR;
        JAMFE_FREE(ls->pAp);
        JAMFE_FREE(ls->pAi);
        ls->pAp = (int *)jamfe__calloc((size_t)nt + 1, sizeof(int));
        ls->pAi = (int *)jamfe__calloc((size_t)ls->Ap[nt], sizeof(int));
        if (!ls->pAp || !ls->pAi) return JAMFE_ERR_ALLOC;
        memcpy(ls->pAp, ls->Ap, sizeof(int) * ((size_t)nt + 1));
        memcpy(ls->pAi, ls->Ai, sizeof(int) * (size_t)ls->Ap[nt]);
        ls->pnz = ls->Ap[nt];
    }
    st = umfpack_di_numeric(ls->Ap, ls->Ai, ls->Ax, ls->symbolic, &ls->numeric, control, info);
    ls->flops = info[UMFPACK_FLOPS] > 0 ? info[UMFPACK_FLOPS] : 0;
    /* singular, or a pivot ratio below the tolerance of the LAPACK paths */
    if (st != UMFPACK_OK || !(info[UMFPACK_RCOND] > JAMFE__PIVOT_TOL)) {
        if (ls->numeric) umfpack_di_free_numeric(&ls->numeric);
        ls->numeric = NULL;
        return st == UMFPACK_ERROR_out_of_memory ? JAMFE_ERR_ALLOC : JAMFE_ERR_SINGULAR;
    }
    return JAMFE_OK;
}
#endif

JAMFE_API jamfe_result jamfe_linsys_factor(jamfe_linsys *ls)
{
    int n = ls->n, nb = ls->nb, nt = n + nb, info = 0, i, j, k;
    double scale;
    jamfe_result r = JAMFE_OK;
    ls->factored = 0;
    if (ls->kind == JAMFE_LINSOLVE_SPARSE) {
#ifdef JAMFE_UMFPACK
        r = jamfe__sparse_factor(ls);
#else
        r = JAMFE_ERR_ARG;
#endif
    } else if (ls->kind == JAMFE_LINSOLVE_DENSE) {
        scale = jamfe__maxdiag(ls->a, nt, (size_t)nt + 1);
        dgetrf_(&nt, &nt, ls->a, &nt, ls->ipiv, &info);
        ls->flops = 2.0 / 3.0 * (double)nt * nt * nt;
        if (info < 0) return JAMFE_ERR_LAPACK;
        if (info > 0 || jamfe__tiny_pivot(ls->a, nt, (size_t)nt + 1, scale)) return JAMFE_ERR_SINGULAR;
    } else {
        /* A = LU, then W = A^-1 B (kept in work) and the Schur complement
           S = D - C W, factorised in turn */
        double *W = ls->work;
        size_t dstep = (size_t)ls->ldab;
        const double *diag = ls->a + ls->kl + ls->ku;
        scale = jamfe__maxdiag(diag, n, dstep);
        dgbtrf_(&n, &n, &ls->kl, &ls->ku, ls->a, &ls->ldab, ls->ipiv, &info);
        ls->flops = 2.0 * (double)n * ls->kl * ls->ku; /* without row interchanges */
        if (info < 0) return JAMFE_ERR_LAPACK;
        if (info > 0 || jamfe__tiny_pivot(diag, n, dstep, scale)) return JAMFE_ERR_SINGULAR;
        if (nb > 0) {
            memcpy(W, ls->B, sizeof(double) * (size_t)n * (size_t)nb);
            dgbtrs_("N", &n, &ls->kl, &ls->ku, &nb, ls->a, &ls->ldab, ls->ipiv, W, &n, &info, 1);
            if (info != 0) return JAMFE_ERR_LAPACK;
            for (j = 0; j < nb; j++)
                for (i = 0; i < nb; i++) {
                    double s = ls->D[(size_t)j * nb + i];
                    const double *c = ls->C + i, *w = W + (size_t)j * n;
                    for (k = 0; k < n; k++) s -= c[(size_t)k * nb] * w[k];
                    ls->S[j * nb + i] = s;
                }
            scale = jamfe__maxdiag(ls->S, nb, (size_t)nb + 1);
            dgetrf_(&nb, &nb, ls->S, &nb, ls->ipS, &info);
            if (info < 0) return JAMFE_ERR_LAPACK;
            if (info > 0 || jamfe__tiny_pivot(ls->S, nb, (size_t)nb + 1, scale)) return JAMFE_ERR_SINGULAR;
        }
    }
    if (r == JAMFE_OK) ls->factored = 1;
    return r;
}

JAMFE_API jamfe_result jamfe_linsys_resolve(const jamfe_linsys *ls, double *x)
{
    int n = ls->n, nb = ls->nb, nt = n + nb, info = 0, one = 1, i, j, k;
    if (!ls->factored) return JAMFE_ERR_ARG;
    if (ls->kind == JAMFE_LINSOLVE_SPARSE) {
#ifdef JAMFE_UMFPACK
        double control[UMFPACK_CONTROL], info2[UMFPACK_INFO];
        jamfe__umf_control(control);
        if (umfpack_di_solve(UMFPACK_A, ls->Ap, ls->Ai, ls->Ax, ls->work, x, ls->numeric, control, info2) !=
            UMFPACK_OK)
            return JAMFE_ERR_SINGULAR;
        memcpy(x, ls->work, sizeof(double) * (size_t)nt);
        return JAMFE_OK;
#else
        return JAMFE_ERR_ARG;
#endif
    } else if (ls->kind == JAMFE_LINSOLVE_DENSE) {
        double *b = ls->work; /* right-hand side in matrix numbering */
        for (i = 0; i < nt; i++) b[i < n ? ls->perm[i] : i] = x[i];
        dgetrs_("N", &nt, &one, ls->a, &nt, ls->ipiv, b, &nt, &info, 1);
        if (info != 0) return JAMFE_ERR_LAPACK;
        for (i = 0; i < nt; i++) x[i] = b[i < n ? ls->perm[i] : i];
    } else {
        /* z = A^-1 f, y = S^-1 (g - C z), x = z - W y */
        const double *W = ls->work;
        double *z = ls->work + (size_t)n * (size_t)nb, g[9];
        for (i = 0; i < n; i++) z[ls->perm[i]] = x[i];
        dgbtrs_("N", &n, &ls->kl, &ls->ku, &one, ls->a, &ls->ldab, ls->ipiv, z, &n, &info, 1);
        if (info != 0) return JAMFE_ERR_LAPACK;
        if (nb > 0) {
            for (i = 0; i < nb; i++) {
                double s = x[n + i];
                for (k = 0; k < n; k++) s -= ls->C[(size_t)k * nb + i] * z[k];
                g[i] = s;
            }
            dgetrs_("N", &nb, &one, ls->S, &nb, ls->ipS, g, &nb, &info, 1);
            if (info != 0) return JAMFE_ERR_LAPACK;
            for (j = 0; j < nb; j++) {
                const double *w = W + (size_t)j * n;
                for (k = 0; k < n; k++) z[k] -= w[k] * g[j];
            }
            for (i = 0; i < nb; i++) x[n + i] = g[i];
        }
        for (i = 0; i < n; i++) x[i] = z[ls->perm[i]];
    }
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_linsys_solve(jamfe_linsys *ls, double *x)
{
    jamfe_result r = jamfe_linsys_factor(ls);
    return r == JAMFE_OK ? jamfe_linsys_resolve(ls, x) : r;
}

/* Breadth-first level structure from root over the unvisited vertices of its
   component; fills order[] from position start. Returns the number of
   levels; the last level is [*last_begin, *end). */
static int jamfe__bfs(const int *xadj, const int *adj, int root, int *level, int *order,
                      int start, int *end, int *last_begin)
{
    int head = start, tail = start, depth = 0, i, k;
    order[tail++] = root;
    level[root] = 0;
    while (head < tail) {
        int v = order[head++];
        for (k = xadj[v]; k < xadj[v + 1]; k++) {
            int w = adj[k];
            if (level[w] < 0) {
                level[w] = level[v] + 1;
                if (level[w] > depth) depth = level[w];
                order[tail++] = w;
            }
        }
    }
    for (i = start; i < tail && level[order[i]] != depth; i++) {
    }
    *end = tail;
    *last_begin = i;
    return depth + 1;
}

JAMFE_API jamfe_result jamfe_rcm(int n, const int *xadj, const int *adj, int *order)
{
    int *level = (int *)jamfe__calloc((size_t)n, sizeof(int));
    int *deg = (int *)jamfe__calloc((size_t)n, sizeof(int));
    int pos = 0, v, i, k;
    if (!level || !deg) {
        JAMFE_FREE(level);
        JAMFE_FREE(deg);
        return JAMFE_ERR_ALLOC;
    }
    for (v = 0; v < n; v++) {
        deg[v] = xadj[v + 1] - xadj[v];
        level[v] = -1;
    }
    for (v = 0; v < n; v++) {
        int root = v, nlev, end, lb, it, head, tail;
        if (level[v] >= 0) continue;
        /* pseudo-peripheral root: restart from a minimum-degree vertex of
           the last level while the eccentricity grows (George-Liu) */
        nlev = jamfe__bfs(xadj, adj, root, level, order, pos, &end, &lb);
        for (it = 0; it < 8; it++) {
            int best = order[lb], nl2, e2, lb2;
            for (i = lb; i < end; i++)
                if (deg[order[i]] < deg[best]) best = order[i];
            for (i = pos; i < end; i++) level[order[i]] = -1;
            nl2 = jamfe__bfs(xadj, adj, best, level, order, pos, &e2, &lb2);
            if (nl2 <= nlev) break;
            root = best;
            nlev = nl2;
            end = e2;
            lb = lb2;
        }
        /* Cuthill-McKee from root: unvisited neighbours in increasing degree */
        for (i = pos; i < end; i++) level[order[i]] = -1;
        head = tail = pos;
        order[tail++] = root;
        level[root] = 0;
        while (head < tail) {
            int u = order[head++], first = tail;
            for (k = xadj[u]; k < xadj[u + 1]; k++) {
                int w = adj[k];
                if (level[w] < 0) {
                    level[w] = 0;
                    order[tail++] = w;
                }
            }
            for (i = first + 1; i < tail; i++) { /* insertion sort by degree */
                int x = order[i], j = i - 1;
                while (j >= first && deg[order[j]] > deg[x]) {
                    order[j + 1] = order[j];
                    j--;
                }
                order[j + 1] = x;
            }
        }
        for (i = pos, k = tail - 1; i < k; i++, k--) { /* reverse the component */
            int t = order[i];
            order[i] = order[k];
            order[k] = t;
        }
        pos = tail;
    }
    JAMFE_FREE(level);
    JAMFE_FREE(deg);
    return JAMFE_OK;
}

/* ========================================================================
   [S4] Mesh
   Theory: a structured block is the image of the unit cube [-1,1]^3 under
   the trilinear map X(xi) = sum_a N_a(xi) X_a of its 8 corners; nodes sit
   on a regular grid in xi. Quality: the scaled Jacobian at a corner is the
   determinant of its three unit edge vectors (1 for a box, <= 0 inverted).
   ======================================================================== */
/* natural coordinates of the 8 corners, C3D8 order */
static const double jamfe__xi[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                       {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

JAMFE_API void jamfe_mesh_free(jamfe_mesh *m)
{
    if (!m) return;
    JAMFE_FREE(m->X);
    JAMFE_FREE(m->hex);
    JAMFE_FREE(m->body);
    memset(m, 0, sizeof *m);
}

/* Grow the arrays to hold nn nodes and ne elements. */
static jamfe_result jamfe__mesh_reserve(jamfe_mesh *m, int nn, int ne)
{
    if (nn > m->cap_nodes) {
        int cap = nn > 2 * m->cap_nodes ? nn : 2 * m->cap_nodes;
        double *X = (double *)JAMFE_REALLOC(m->X, sizeof(double) * 3 * (size_t)cap);
        if (!X) return JAMFE_ERR_ALLOC;
        m->X = X;
        m->cap_nodes = cap;
    }
    if (ne > m->cap_hex) {
        int cap = ne > 2 * m->cap_hex ? ne : 2 * m->cap_hex;
        int *h = (int *)JAMFE_REALLOC(m->hex, sizeof(int) * 8 * (size_t)cap);
        int *b;
        if (!h) return JAMFE_ERR_ALLOC;
        m->hex = h;
        b = (int *)JAMFE_REALLOC(m->body, sizeof(int) * (size_t)cap);
        if (!b) return JAMFE_ERR_ALLOC;
        m->body = b;
        m->cap_hex = cap;
    }
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_mesh_add_block(jamfe_mesh *m, int nx, int ny, int nz,
                                            const double corner[8][3], int body,
                                            int *first_node)
{
    int n0 = m->n_nodes, e0 = m->n_hex, i, j, k, a, c;
    double nnodes = (double)(nx + 1) * (ny + 1) * (nz + 1);
    jamfe_result r;
    if (nx < 1 || ny < 1 || nz < 1 || body < 0) return JAMFE_ERR_ARG;
    if (nnodes + n0 > 2e9 / 3.0 || (double)nx * ny * nz + e0 > 2e9 / 8.0) return JAMFE_ERR_ARG;
    r = jamfe__mesh_reserve(m, n0 + (int)nnodes, e0 + nx * ny * nz);
    if (r != JAMFE_OK) return r;
    for (k = 0; k <= nz; k++)
        for (j = 0; j <= ny; j++)
            for (i = 0; i <= nx; i++) {
                double xi[3], *X = m->X + 3 * (size_t)(n0 + i + (nx + 1) * (j + (ny + 1) * k));
                xi[0] = -1.0 + 2.0 * i / nx;
                xi[1] = -1.0 + 2.0 * j / ny;
                xi[2] = -1.0 + 2.0 * k / nz;
                X[0] = X[1] = X[2] = 0.0;
                for (a = 0; a < 8; a++) {
                    double N = 0.125 * (1 + jamfe__xi[a][0] * xi[0]) *
                               (1 + jamfe__xi[a][1] * xi[1]) * (1 + jamfe__xi[a][2] * xi[2]);
                    for (c = 0; c < 3; c++) X[c] += N * corner[a][c];
                }
            }
    for (k = 0; k < nz; k++)
        for (j = 0; j < ny; j++)
            for (i = 0; i < nx; i++) {
                int e = e0 + i + nx * (j + ny * k), *h = m->hex + 8 * (size_t)e;
                for (a = 0; a < 8; a++) {
                    int di = jamfe__xi[a][0] > 0, dj = jamfe__xi[a][1] > 0,
                        dk = jamfe__xi[a][2] > 0;
                    h[a] = n0 + (i + di) + (nx + 1) * ((j + dj) + (ny + 1) * (k + dk));
                }
                m->body[e] = body;
            }
    m->n_nodes = n0 + (int)nnodes;
    m->n_hex = e0 + nx * ny * nz;
    if (body + 1 > m->n_bodies) m->n_bodies = body + 1;
    if (first_node) *first_node = n0;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_mesh_add(jamfe_mesh *m, int nn, const double *X, int ne, const int *hex,
                                      const int *body)
{
    int n0 = m->n_nodes, e0 = m->n_hex, i;
    jamfe_result r;
    if (nn < 0 || ne < 0 || (nn > 0 && !X) || (ne > 0 && !hex)) return JAMFE_ERR_ARG;
    for (i = 0; i < 3 * nn; i++)
        if (!isfinite(X[i])) return JAMFE_ERR_ARG;
    for (i = 0; i < 8 * ne; i++)
        if (hex[i] < 0 || hex[i] >= nn) return JAMFE_ERR_ARG;
    for (i = 0; body && i < ne; i++)
        if (body[i] < 0) return JAMFE_ERR_ARG;
    if ((double)n0 + nn > 2147483647.0 / 3 || (double)e0 + ne > 2147483647.0 / 8) return JAMFE_ERR_ARG; /* int indices */
    if ((r = jamfe__mesh_reserve(m, n0 + nn, e0 + ne)) != JAMFE_OK) return r;
    memcpy(m->X + 3 * (size_t)n0, X, sizeof(double) * 3 * (size_t)nn);
    for (i = 0; i < 8 * ne; i++) m->hex[8 * (size_t)e0 + i] = n0 + hex[i];
    for (i = 0; i < ne; i++) {
        m->body[e0 + i] = body ? body[i] : 0;
        if (m->body[e0 + i] + 1 > m->n_bodies) m->n_bodies = m->body[e0 + i] + 1;
    }
    m->n_nodes = n0 + nn;
    m->n_hex = e0 + ne;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_mesh_box(jamfe_mesh *m, int nx, int ny, int nz, double lx,
                                      double ly, double lz)
{
    double c[8][3];
    int a;
    for (a = 0; a < 8; a++) {
        c[a][0] = jamfe__xi[a][0] > 0 ? lx : 0.0;
        c[a][1] = jamfe__xi[a][1] > 0 ? ly : 0.0;
        c[a][2] = jamfe__xi[a][2] > 0 ? lz : 0.0;
    }
    return jamfe_mesh_add_block(m, nx, ny, nz, (const double(*)[3])c, 0, NULL);
}

JAMFE_API jamfe_result jamfe_mesh_quality(const jamfe_mesh *m, double *min_scaled_jac,
                                          int *worst)
{
    double qmin = 1e300;
    int e, a, d, c, b, we = -1;
    for (e = 0; e < m->n_hex; e++) {
        const int *h = m->hex + 8 * (size_t)e;
        for (a = 0; a < 8; a++) {
            double E[9], q;
            for (d = 0; d < 3; d++) {
                /* neighbour across direction d: the corner with xi_d flipped,
                   edge oriented towards +xi_d */
                double len = 0, sgn = -jamfe__xi[a][d];
                int nb = a;
                for (b = 0; b < 8; b++)
                    if (jamfe__xi[b][d] == -jamfe__xi[a][d] &&
                        jamfe__xi[b][(d + 1) % 3] == jamfe__xi[a][(d + 1) % 3] &&
                        jamfe__xi[b][(d + 2) % 3] == jamfe__xi[a][(d + 2) % 3])
                        nb = b;
                for (c = 0; c < 3; c++) {
                    E[3 * c + d] = sgn * (m->X[3 * (size_t)h[nb] + c] - m->X[3 * (size_t)h[a] + c]);
                    len += E[3 * c + d] * E[3 * c + d];
                }
                len = sqrt(len);
                for (c = 0; c < 3; c++) E[3 * c + d] = len > 0 ? E[3 * c + d] / len : 0.0;
            }
            q = jamfe__det3(E);
            if (q < qmin) {
                qmin = q;
                we = e;
            }
        }
    }
    if (min_scaled_jac) *min_scaled_jac = qmin;
    if (worst) *worst = we;
    return qmin > 0 ? JAMFE_OK : JAMFE_ERR_MESH;
}

JAMFE_API double jamfe_mesh_aspect(const jamfe_mesh *m)
{
    static const int ed[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    double worst = 1.0;
    int e, k, c;
    for (e = 0; e < m->n_hex; e++) {
        double lo = 1e300, hi = 0;
        for (k = 0; k < 12; k++) {
            const double *a = m->X + 3 * (size_t)m->hex[8 * e + ed[k][0]], *b = m->X + 3 * (size_t)m->hex[8 * e + ed[k][1]];
            double l = 0;
            for (c = 0; c < 3; c++) l += (a[c] - b[c]) * (a[c] - b[c]);
            l = sqrt(l);
            if (l < lo) lo = l;
            if (l > hi) hi = l;
        }
        if (lo > 0 && hi / lo > worst) worst = hi / lo;
    }
    return worst;
}

/* Normalised arc-length fractions of a polyline of n+1 points (x, y pairs). */
static void jamfe__fractions(const double *p, int n, double *f)
{
    int i;
    f[0] = 0.0;
    for (i = 1; i <= n; i++) f[i] = f[i - 1] + hypot(p[2 * i] - p[2 * i - 2], p[2 * i + 1] - p[2 * i - 1]);
    for (i = 1; i <= n; i++) f[i] = f[n] > 0 ? f[i] / f[n] : (double)i / n;
}

JAMFE_API jamfe_result jamfe_mesh_add_patch(jamfe_mesh *m, int nu, int nv, const double *bottom,
                                            const double *top, const double *left, const double *right,
                                            double z0, double z1, int nz, int body)
{
    int n0 = m->n_nodes, e0 = m->n_hex, i, j, k, a;
    double *fb, *ft, *fl, *fr;
    jamfe_result r;
    if (nu < 1 || nv < 1 || nz < 1 || body < 0 || !(z1 > z0)) return JAMFE_ERR_ARG;
    if ((double)(nu + 1) * (nv + 1) * (nz + 1) + n0 > 2e9 / 3.0) return JAMFE_ERR_ARG;
    r = jamfe__mesh_reserve(m, n0 + (nu + 1) * (nv + 1) * (nz + 1), e0 + nu * nv * nz);
    if (r != JAMFE_OK) return r;
    fb = (double *)jamfe__calloc(2 * (size_t)(nu + nv + 2), sizeof(double));
    if (!fb) return JAMFE_ERR_ALLOC;
    ft = fb + nu + 1;
    fl = ft + nu + 1;
    fr = fl + nv + 1;
    jamfe__fractions(bottom, nu, fb);
    jamfe__fractions(top, nu, ft);
    jamfe__fractions(left, nv, fl);
    jamfe__fractions(right, nv, fr);
    for (j = 0; j <= nv; j++)
        for (i = 0; i <= nu; i++) {
            /* Coons patch; parameters from the arc length of opposite sides */
            double u0 = 0.5 * (fb[i] + ft[i]), v0 = 0.5 * (fl[j] + fr[j]);
            double u = (1 - v0) * fb[i] + v0 * ft[i], v = (1 - u0) * fl[j] + u0 * fr[j], xy[2];
            int c;
            for (c = 0; c < 2; c++)
                xy[c] = (1 - v) * bottom[2 * i + c] + v * top[2 * i + c] + (1 - u) * left[2 * j + c] +
                        u * right[2 * j + c] -
                        ((1 - u) * (1 - v) * bottom[c] + u * (1 - v) * bottom[2 * nu + c] + (1 - u) * v * top[c] +
                         u * v * top[2 * nu + c]);
            for (k = 0; k <= nz; k++) {
                double *X = m->X + 3 * (size_t)(n0 + i + (nu + 1) * (j + (nv + 1) * k));
                X[0] = xy[0];
                X[1] = xy[1];
                X[2] = z0 + (z1 - z0) * k / nz;
            }
        }
    JAMFE_FREE(fb);
    for (k = 0; k < nz; k++)
        for (j = 0; j < nv; j++)
            for (i = 0; i < nu; i++) {
                int e = e0 + i + nu * (j + nv * k), *h = m->hex + 8 * (size_t)e;
                for (a = 0; a < 8; a++)
                    h[a] = n0 + (i + (jamfe__xi[a][0] > 0)) +
                           (nu + 1) * ((j + (jamfe__xi[a][1] > 0)) + (nv + 1) * (k + (jamfe__xi[a][2] > 0)));
                m->body[e] = body;
            }
    m->n_nodes = n0 + (nu + 1) * (nv + 1) * (nz + 1);
    m->n_hex = e0 + nu * nv * nz;
    if (body + 1 > m->n_bodies) m->n_bodies = body + 1;
    return JAMFE_OK;
}

typedef struct jamfe__key {
    int body, idx;
    double x[3];
} jamfe__key;

static int jamfe__keycmp(const void *pa, const void *pb)
{
    const jamfe__key *a = (const jamfe__key *)pa, *b = (const jamfe__key *)pb;
    int c;
    if (a->body != b->body) return a->body < b->body ? -1 : 1;
    for (c = 0; c < 3; c++)
        if (a->x[c] != b->x[c]) return a->x[c] < b->x[c] ? -1 : 1;
    return a->idx - b->idx;
}

JAMFE_API jamfe_result jamfe_mesh_merge(jamfe_mesh *m, double tol)
{
    int nn = m->n_nodes, n, e, a, i, j, cnt = 0;
    int *nbody = (int *)jamfe__calloc((size_t)nn, sizeof(int)), *map = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    jamfe__key *k = (jamfe__key *)jamfe__calloc((size_t)nn, sizeof(jamfe__key));
    double *X;
    if (!nbody || !map || !k) {
        JAMFE_FREE(nbody);
        JAMFE_FREE(map);
        JAMFE_FREE(k);
        return JAMFE_ERR_ALLOC;
    }
    for (n = 0; n < nn; n++) nbody[n] = -1;
    for (e = 0; e < m->n_hex; e++)
        for (a = 0; a < 8; a++) nbody[m->hex[8 * e + a]] = m->body[e];
    for (n = 0; n < nn; n++) {
        k[n].body = nbody[n];
        k[n].idx = n;
        memcpy(k[n].x, m->X + 3 * (size_t)n, 3 * sizeof(double));
        map[n] = -1;
    }
    qsort(k, (size_t)nn, sizeof *k, jamfe__keycmp);
    /* sweep: nodes of one body within tol in x are candidates */
    for (i = 0; i < nn; i++) {
        int root = k[i].idx;
        if (k[i].body < 0 || map[root] >= 0) continue;
        map[root] = root;
        for (j = i + 1; j < nn && k[j].body == k[i].body && k[j].x[0] - k[i].x[0] <= tol; j++) {
            int q = k[j].idx;
            if (map[q] < 0 && fabs(k[j].x[1] - k[i].x[1]) <= tol && fabs(k[j].x[2] - k[i].x[2]) <= tol) map[q] = root;
        }
    }
    /* compact: new numbers for the roots in their old order */
    for (n = 0; n < nn; n++) nbody[n] = -1;
    for (n = 0; n < nn; n++)
        if (map[n] == n) nbody[n] = cnt++;
    X = (double *)jamfe__calloc(3 * (size_t)(cnt > 0 ? cnt : 1), sizeof(double));
    if (!X) {
        JAMFE_FREE(nbody);
        JAMFE_FREE(map);
        JAMFE_FREE(k);
        return JAMFE_ERR_ALLOC;
    }
    for (n = 0; n < nn; n++)
        if (map[n] == n) memcpy(X + 3 * (size_t)nbody[n], m->X + 3 * (size_t)n, 3 * sizeof(double));
    for (e = 0; e < 8 * m->n_hex; e++) m->hex[e] = nbody[map[m->hex[e]]];
    JAMFE_FREE(m->X);
    m->X = X;
    m->n_nodes = m->cap_nodes = cnt;
    JAMFE_FREE(nbody);
    JAMFE_FREE(map);
    JAMFE_FREE(k);
    return JAMFE_OK;
}

/* Fractions 0 = f_0 < ... < f_n = 1 whose steps grow geometrically from the
   start, the last step `bias` times the first (bias = 1: uniform). */
static void jamfe__graded(int n, double bias, double *f)
{
    double q = n > 1 ? pow(bias, 1.0 / (n - 1)) : 1.0, s = 0, h = 1;
    int i;
    f[0] = 0;
    for (i = 1; i <= n; i++) {
        s += h;
        f[i] = s;
        h *= q;
    }
    for (i = 1; i <= n; i++) f[i] /= s;
}

/* Point at arc length s along the outer boundary of the quadrant of a
   rounded square (half-side t, corner radius R, centre at the origin),
   from (t, 0) up the flat side and around the corner arc to 45 degrees. */
static void jamfe__outer(double t, double R, double s, double p[2])
{
    if (s <= t - R || R <= 0) {
        p[0] = t;
        p[1] = s;
    } else {
        double phi = (s - (t - R)) / R;
        p[0] = t - R + R * cos(phi);
        p[1] = t - R + R * sin(phi);
    }
}

/* Quarter of a rounded-square fibre (half-side t, corner radius R) centred
   at (cx, cy), in the quadrant turned by rot x 90 degrees from +x+y,
   extruded over [0, depth]. R = 0: one n x n block. R > 0: an inner square
   [0, t/2]^2 and two curved patches between it and the outer boundary,
   which carries na elements on each half (split at the 45-degree point of
   the arc), graded toward the contact zones: radially toward the surface
   and, for R > t/2 (near-circular, contact near the axes), along the
   surface toward the axis. */
static jamfe_result jamfe__quarter(jamfe_mesh *m, double cx, double cy, int rot, double t, double R, int n,
                                   double depth, double bias, int body)
{
    double a = 0.5 * t, Lh = (t - R) + 0.7853981633974483 * R, *buf, *B, *T, *L, *Rt, *fr, *fc;
    int na = (int)ceil(n * Lh / t - 1e-9), nr = (int)ceil(n * (t - a) / t - 1e-9), i, n0 = m->n_nodes, p;
    jamfe_result r = JAMFE_OK;
    if (na < 1) na = 1;
    if (na < 2 && R > 0 && R < t) na = 2; /* room for the tangent-point node */
    if (nr < 1) nr = 1;
    if (R <= 0) {
        double c[8][3];
        int q;
        for (q = 0; q < 8; q++) {
            c[q][0] = jamfe__xi[q][0] > 0 ? t : 0;
            c[q][1] = jamfe__xi[q][1] > 0 ? t : 0;
            c[q][2] = jamfe__xi[q][2] > 0 ? depth : 0;
        }
        r = jamfe_mesh_add_block(m, n, n, 1, (const double(*)[3])c, body, NULL);
    } else {
        int nmax = (na > nr ? na : nr) + 1;
        buf = (double *)jamfe__calloc(10 * (size_t)nmax, sizeof(double));
        if (!buf) return JAMFE_ERR_ALLOC;
        B = buf;
        T = B + 2 * nmax;
        L = T + 2 * nmax;
        Rt = L + 2 * nmax;
        fr = Rt + 2 * nmax;
        fc = fr + nmax;
        jamfe__graded(nr, bias, fr);             /* radial: fine at the surface (reversed below) */
        jamfe__graded(na, R > 0.5 * t ? bias : 1.0, fc); /* along the surface: fine at the axis */
        if (R < t && na >= 2) {
            /* a node at the tangent point s = t - R where the flat side meets
               the arc: without it a chord spans the junction, slopes where the
               exact surface is level, and neighbouring rows nest on it. The
               node nearest that point moves onto it and each part is stretched
               linearly (the grading pattern is kept). */
            double sf = (t - R) / Lh, fk;
            int kf = 0;
            for (i = 1; i <= na; i++)
                if (fabs(fc[i] - sf) < fabs(fc[kf] - sf)) kf = i;
            fk = fc[kf];
            /* (a flat or an arc shorter than half an element keeps the
               distribution: the junction is then that close to a node) */
            if (kf > 0 && kf < na)
                for (i = 1; i < na; i++) fc[i] = i <= kf ? sf * fc[i] / fk : sf + (1 - sf) * (fc[i] - fk) / (1 - fk);
        }
        {
            double P45[2], x0[2] = {a, 0}, x1[2] = {t, 0}, d0[2] = {a, a};
            jamfe__outer(t, R, Lh, P45);
            /* patch 2 (right): bottom (a,0)->(t,0), top (a,a)->P45, left x = a, right the outer curve */
            for (i = 0; i <= nr; i++) {
                double s = 1.0 - fr[nr - i];
                B[2 * i] = x0[0] + s * (x1[0] - x0[0]);
                B[2 * i + 1] = 0;
                T[2 * i] = d0[0] + s * (P45[0] - d0[0]);
                T[2 * i + 1] = d0[1] + s * (P45[1] - d0[1]);
            }
            for (i = 0; i <= na; i++) {
                L[2 * i] = a;
                L[2 * i + 1] = a * i / na;
                jamfe__outer(t, R, fc[i] * Lh, Rt + 2 * i);
            }
            /* snap the shared corners exactly */
            Rt[0] = t;
            Rt[1] = 0;
            Rt[2 * na] = P45[0];
            Rt[2 * na + 1] = P45[1];
            for (p = 0; p < 2; p++) {
                /* p = 1: patch 3 (top) is patch 2 reflected in y = x with u and v swapped */
                double *b2 = p ? L : B, *t2 = p ? Rt : T, *l2 = p ? B : L, *r2 = p ? T : Rt;
                int nu = p ? na : nr, nv = p ? nr : na, q;
                if (p == 1)
                    for (q = 0; q < 2 * nmax; q += 2) {
                        double sw;
                        sw = B[q], B[q] = B[q + 1], B[q + 1] = sw;
                        sw = T[q], T[q] = T[q + 1], T[q + 1] = sw;
                        sw = L[q], L[q] = L[q + 1], L[q + 1] = sw;
                        sw = Rt[q], Rt[q] = Rt[q + 1], Rt[q + 1] = sw;
                    }
                r = jamfe_mesh_add_patch(m, nu, nv, b2, t2, l2, r2, 0.0, depth, 1, body);
                if (r != JAMFE_OK) break;
            }
        }
        JAMFE_FREE(buf);
        if (r == JAMFE_OK) {
            double c[8][3];
            int q;
            for (q = 0; q < 8; q++) {
                c[q][0] = jamfe__xi[q][0] > 0 ? a : 0;
                c[q][1] = jamfe__xi[q][1] > 0 ? a : 0;
                c[q][2] = jamfe__xi[q][2] > 0 ? depth : 0;
            }
            r = jamfe_mesh_add_block(m, na, na, 1, (const double(*)[3])c, body, NULL);
        }
    }
    if (r != JAMFE_OK) return r;
    for (i = n0; i < m->n_nodes; i++) { /* turn into the quadrant and move to the centre */
        double *X = m->X + 3 * (size_t)i, x = X[0], y = X[1];
        switch (rot & 3) {
        case 1: X[0] = -y, X[1] = x; break;
        case 2: X[0] = -x, X[1] = -y; break;
        case 3: X[0] = y, X[1] = -x; break;
        default: break;
        }
        X[0] += cx;
        X[1] += cy;
    }
    return JAMFE_OK;
}

static jamfe_result jamfe__arg(char *msg, size_t len, const char *fmt, double v)
{
    if (msg && len) snprintf(msg, len, fmt, v);
    return JAMFE_ERR_ARG;
}

JAMFE_API jamfe_result jamfe_rve_mesh(jamfe_mesh *m, const jamfe_rve_opts *o, jamfe_rve_info *info,
                                      char *msg, size_t len)
{
    jamfe_rve_opts d = *o;
    jamfe_result r = JAMFE_OK;
    double c, fib;
    int q, n;
    if (d.t == 0) d.t = 1.0;
    if (d.mesh == 0) d.mesh = 4;
    if (d.delta == 0) d.delta = d.t / 50;
    if (d.bias == 0) d.bias = 3.0;
    if (!(d.t > 0) || !isfinite(d.t)) return jamfe__arg(msg, len, "t must be a finite number > 0 (got %g)", d.t);
    if (!(d.delta > 0) || !(d.delta < d.t)) return jamfe__arg(msg, len, "delta must satisfy 0 < delta < t (got %g)", d.delta);
    if (!(d.R >= 0) || !(d.R <= d.t)) return jamfe__arg(msg, len, "R must satisfy 0 <= R <= t (got %g)", d.R);
    if (d.mesh < 1 || d.mesh > 1000) return jamfe__arg(msg, len, "mesh (elements per t) must be 1..1000 (got %g)", d.mesh);
    if (!(d.bias >= 1) || !isfinite(d.bias)) return jamfe__arg(msg, len, "bias must be >= 1 (got %g)", d.bias);
    if (d.depth == 0) d.depth = d.t / d.mesh;
    if (!(d.depth > 0)) return jamfe__arg(msg, len, "depth must be > 0 (got %g)", d.depth);
    if (m->n_nodes != 0) return jamfe__arg(msg, len, "the mesh must be empty (has %g nodes)", m->n_nodes);
    n = d.mesh;
    memset(info, 0, sizeof *info);
    c = 2 * d.t + d.delta;
    fib = 4 * d.t * d.t - (4 - 3.14159265358979323846) * d.R * d.R; /* rounded-square area */
    switch (d.geometry) {
    case JAMFE_RVE_BLOCK:
        r = jamfe_mesh_box(m, 2 * n, 2 * n, 2 * n, 2 * d.t, 2 * d.t, 2 * d.t);
        info->A[0] = info->A[4] = info->A[8] = 2 * d.t;
        info->area_fraction = 1.0;
        break;
    case JAMFE_RVE_LAYERS: {
        double h = 0.5 * d.t, b[8][3];
        int k, ny = n / 2 > 0 ? (n + 1) / 2 : 1;
        for (k = 0; k < 2 && r == JAMFE_OK; k++) {
            for (q = 0; q < 8; q++) {
                b[q][0] = jamfe__xi[q][0] > 0 ? 2 * d.t : 0;
                b[q][1] = (k ? h + d.delta : 0) + (jamfe__xi[q][1] > 0 ? h : 0);
                b[q][2] = jamfe__xi[q][2] > 0 ? 2 * d.t : 0;
            }
            r = jamfe_mesh_add_block(m, 2 * n, ny, 2 * n, (const double(*)[3])b, k, NULL);
        }
        info->A[0] = info->A[8] = 2 * d.t;
        info->A[4] = d.t + d.delta;
        info->area_fraction = d.t / (d.t + d.delta);
        break;
    }
    case JAMFE_RVE_SQUARE:
        for (q = 0; q < 4 && r == JAMFE_OK; q++)
            r = jamfe__quarter(m, (q == 1 || q == 2) ? c : 0, q >= 2 ? c : 0, q, d.t, d.R, n, d.depth, d.bias, q);
        info->A[0] = info->A[4] = c;
        info->A[8] = d.depth;
        info->area_fraction = fib / (c * c);
        break;
    case JAMFE_RVE_STAGGERED:
        /* rectangular cell c x 2c of the staggered array (two fibres): its
           boundary cuts the corner fibres through their centres and passes
           through gaps elsewhere, so it carries no contact surface */
        for (q = 0; q < 4 && r == JAMFE_OK; q++)
            r = jamfe__quarter(m, (q == 1 || q == 2) ? c : 0, q >= 2 ? 2 * c : 0, q, d.t, d.R, n, d.depth, d.bias, q);
        for (q = 0; q < 4 && r == JAMFE_OK; q++) r = jamfe__quarter(m, 0.5 * c, c, q, d.t, d.R, n, d.depth, d.bias, 4);
        info->A[0] = c;
        info->A[4] = 2 * c;
        info->A[8] = d.depth;
        info->area_fraction = fib / (c * c);
        break;
    default:
        return jamfe__arg(msg, len, "unknown geometry %g", d.geometry);
    }
    info->geometry = d.geometry;
    info->t = d.t;
    if (d.geometry == JAMFE_RVE_SQUARE || d.geometry == JAMFE_RVE_STAGGERED) info->R = d.R;
    info->period2 = d.geometry == JAMFE_RVE_STAGGERED && d.period2;
    if (d.geometry == JAMFE_RVE_LAYERS) info->gap[1] = d.delta;
    if (d.geometry == JAMFE_RVE_SQUARE || d.geometry == JAMFE_RVE_STAGGERED) {
        info->gap[0] = d.delta;
        info->gap[1] = d.geometry == JAMFE_RVE_SQUARE ? d.delta : 2 * d.delta; /* two rows per cell */
        info->n_fibres = d.geometry == JAMFE_RVE_SQUARE ? 1 : 2;
        info->centre[1][0] = 0.5 * c;
        info->centre[1][1] = c;
    }
    if (r == JAMFE_OK) r = jamfe_mesh_merge(m, 1e-9 * d.t);
    if (r != JAMFE_OK) return jamfe__arg(msg, len, "building the mesh failed (%g)", r);
    {   /* smallest element edge: with grading, at the contact zones */
        static const int ed[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                      {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
        int e, k2;
        info->h_contact = 1e300;
        for (e = 0; e < m->n_hex; e++)
            for (k2 = 0; k2 < 12; k2++) {
                const double *x = m->X + 3 * (size_t)m->hex[8 * e + ed[k2][0]], *y = m->X + 3 * (size_t)m->hex[8 * e + ed[k2][1]];
                double l = sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]));
                if (l < info->h_contact) info->h_contact = l;
            }
    }
    return JAMFE_OK;
}

/* ========================================================================
   [S5] Material: decoupled compressible neo-Hookean
   Theory (docs/theory.md, "Material"):
       W = mu/2 (I1bar - 3) + U(J),  I1bar = tr(bbar),  bbar = J^(-2/3) b,
       U(J) = kappa/2 (J - 1)^2,  p = U'(J) = kappa (J - 1),  U'' = kappa.
   Kirchhoff stress tau = mu dev(bbar) + J p 1; nominal stress P = tau F^-T.
   Linearised at F = I: sigma = 2 mu dev(eps) + kappa tr(eps) 1, which is
   Hooke's law when mu = E/(2(1+nu)), kappa = E/(3(1-2nu)).
   ======================================================================== */
static void jamfe__lame(const jamfe_material *mat, double *mu, double *kappa)
{
    *mu = mat->E / (2.0 * (1.0 + mat->nu));
    *kappa = mat->E / (3.0 * (1.0 - 2.0 * mat->nu));
}

JAMFE_API jamfe_result jamfe_material_check(const jamfe_material *mat, char *msg, size_t len)
{
    const char *why = NULL;
    if (!mat) why = "no material given";
    else if (!isfinite(mat->E) || !(mat->E > 0)) why = "Young's modulus E must be a finite number > 0";
    else if (!isfinite(mat->nu) || !(mat->nu > -1.0) || !(mat->nu < 0.5))
        why = "Poisson's ratio nu must satisfy -1 < nu < 0.5 (nu = 0.5 is not supported: "
              "the hybrid element condenses a finite bulk modulus)";
    if (!why) return JAMFE_OK;
    if (msg && len) {
        if (mat) snprintf(msg, len, "%s (got E = %g, nu = %g)", why, mat->E, mat->nu);
        else snprintf(msg, len, "%s", why);
    }
    return JAMFE_ERR_MATERIAL;
}

/* det(1 + Hu) - 1 from the invariants of the displacement gradient Hu, free of
   the cancellation in det F - 1 at small strain. */
static double jamfe__Jm1(const double Hu[9])
{
    double I1 = Hu[0] + Hu[4] + Hu[8], trHH = 0.0;
    int i, k;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++) trHH += Hu[3 * i + k] * Hu[3 * k + i];
    return I1 + 0.5 * (I1 * I1 - trHH) + jamfe__det3(Hu);
}

/* Isochoric Kirchhoff stress tau_iso = mu dev(bbar) and tr(bbar) - 3 from
   Hu = F - I and Jm1 = J - 1. b - 1 = Hu + Hu^T + Hu Hu^T is formed without
   subtracting 1, so the stress keeps full relative precision at strains of
   1e-6 (a reference oracle must not lose digits to cancellation). */
static void jamfe__neohooke_iso(double mu, const double Hu[9], double Jm1, double tau_iso[9],
                                double *trbm3)
{
    double bm1[9], lnJ = log1p(Jm1), c = exp(-2.0 / 3.0 * lnJ), cm1 = expm1(-2.0 / 3.0 * lnJ), tr;
    int i;
    jamfe__mul3t(Hu, Hu, bm1);
    for (i = 0; i < 9; i++) bm1[i] += Hu[i] + Hu[3 * (i % 3) + i / 3];
    tr = bm1[0] + bm1[4] + bm1[8];
    for (i = 0; i < 9; i++) tau_iso[i] = mu * c * bm1[i];
    for (i = 0; i < 9; i += 4) tau_iso[i] -= mu * c * tr / 3.0;
    *trbm3 = c * tr + 3.0 * cm1;
}

JAMFE_API double jamfe_material_eval(const jamfe_material *mat, const double F[9], double P[9])
{
    double mu, kappa, tau[9], trbm3, Hu[9], Jm1, J, Fi[9];
    int i;
    jamfe__lame(mat, &mu, &kappa);
    for (i = 0; i < 9; i++) Hu[i] = F[i] - (i % 4 == 0 ? 1.0 : 0.0);
    Jm1 = jamfe__Jm1(Hu);
    J = 1.0 + Jm1;
    jamfe__neohooke_iso(mu, Hu, Jm1, tau, &trbm3);
    if (P) {
        for (i = 0; i < 9; i += 4) tau[i] += J * kappa * Jm1;
        jamfe__inv3(F, J, Fi);
        jamfe__mul3t(tau, Fi, P); /* P = tau F^-T: P_ij = tau_ik Fi_jk */
    }
    return 0.5 * mu * trbm3 + 0.5 * kappa * Jm1 * Jm1;
}

/* ========================================================================
   [S6] Hybrid element C3D8H: Q1/P0 three-field u-p-J~, condensed
   Theory (docs/theory.md, "Hybrid element"; Simo, Taylor & Pister 1985;
   deal.II step-44). Fields: trilinear u, and per element a constant
   pressure p and dilatation J~. The three-field energy
       Pi = int [ W_iso(bbar) + U(J~) + p (J - J~) ] dV
   is stationary in p and J~ when
       J~ = v / V0 (current over reference element volume),  p = U'(J~),
   both element constants, so they are condensed exactly at element level and
   the element is a displacement element with the energy
       W_e(u) = int W_iso dV + V0 U(v(u)/V0).
   Residual (Kirchhoff tau = mu dev(bbar) + J p 1, g_a = grad_x N_a):
       r_a = sum_gp tau g_a w,          w = Gauss weight * det(dX/dxi)
   Tangent, per node pair (a, b), 3x3 block (i, k):
       K = sum_gp [ g_a.c.g_b + (g_a . tau g_b) 1 ] w
           + U''(J~)/V0 (sum_gp J g_a w) (x) (sum_gp J g_b w)
   with the spatial moduli (Lie derivative of tau) at fixed p
       c = (2/3) mu tr(bbar) (I - 1/3 1(x)1) - 2/3 (1(x)tau_iso + tau_iso(x)1)
           + J p (1(x)1 - 2 I).
   The last line of K is the condensed pressure: rank one per element, which
   is why the element does not lock as nu -> 0.5. The plain displacement
   element (JAMFE_ELEMENT_DISPLACEMENT) instead uses p = U'(J) pointwise and
   the term U''(J) J^2 g_a (x) g_b at every Gauss point.
   ======================================================================== */
JAMFE_API jamfe_result jamfe_hex8(const jamfe_material *mat, int formulation,
                                  const double X[24], const double u[24], double r[24],
                                  double *K, jamfe_hex_info *info)
{
    static const double gq = 0.57735026918962576451; /* 1/sqrt(3) */
    double mu, kappa, g[8][8][3], Jg[8], Jm1g[8], wg[8], tiso[8][9], trbm3[8], Fg[8][9];
    double V0 = 0, dv = 0, Jt, p = 0, W = 0, minJ = 1e300, Jg_a[8][3];
    int q, a, b, i, k, hybrid = formulation != JAMFE_ELEMENT_DISPLACEMENT;
    jamfe__lame(mat, &mu, &kappa);
    memset(Jg_a, 0, sizeof Jg_a);
    /* pass 1: kinematics at the 8 Gauss points */
    for (q = 0; q < 8; q++) {
        double xi = gq * jamfe__xi[q][0], eta = gq * jamfe__xi[q][1], ze = gq * jamfe__xi[q][2];
        double dN[8][3], J0[9] = {0}, J0i[9], d0, Hu[9] = {0}, F[9], Fi[9], J, Jm1;
        for (a = 0; a < 8; a++) {
            double sx = jamfe__xi[a][0], sy = jamfe__xi[a][1], sz = jamfe__xi[a][2];
            dN[a][0] = 0.125 * sx * (1 + sy * eta) * (1 + sz * ze);
            dN[a][1] = 0.125 * sy * (1 + sx * xi) * (1 + sz * ze);
            dN[a][2] = 0.125 * sz * (1 + sx * xi) * (1 + sy * eta);
            for (i = 0; i < 3; i++)
                for (k = 0; k < 3; k++) J0[3 * i + k] += X[3 * a + i] * dN[a][k];
        }
        d0 = jamfe__det3(J0);
        if (!(d0 > 0)) return JAMFE_ERR_MESH;
        jamfe__inv3(J0, d0, J0i);
        for (a = 0; a < 8; a++) {
            double gX[3];
            for (k = 0; k < 3; k++)
                gX[k] = dN[a][0] * J0i[k] + dN[a][1] * J0i[3 + k] + dN[a][2] * J0i[6 + k];
            for (i = 0; i < 3; i++)
                for (k = 0; k < 3; k++) Hu[3 * i + k] += u[3 * a + i] * gX[k];
            memcpy(g[q][a], gX, sizeof gX);
        }
        for (i = 0; i < 9; i++) F[i] = Hu[i] + (i % 4 == 0 ? 1.0 : 0.0);
        Jm1 = jamfe__Jm1(Hu); /* J - 1 without cancellation */
        J = 1.0 + Jm1;
        if (J < minJ) minJ = J;
        if (!(J > 0)) {
            if (info) info->minJ = J;
            return JAMFE_ERR_INVERTED;
        }
        jamfe__inv3(F, J, Fi);
        /* spatial gradients g = gX F^-1 */
        for (a = 0; a < 8; a++) {
            double gx[3], *gX = g[q][a];
            for (k = 0; k < 3; k++) gx[k] = gX[0] * Fi[k] + gX[1] * Fi[3 + k] + gX[2] * Fi[6 + k];
            memcpy(g[q][a], gx, sizeof gx);
        }
        memcpy(Fg[q], F, sizeof F);
        Jg[q] = J;
        Jm1g[q] = Jm1;
        wg[q] = d0; /* Gauss weights are 1 */
        V0 += d0;
        dv += Jm1 * d0;
        jamfe__neohooke_iso(mu, Hu, Jm1, tiso[q], &trbm3[q]);
        W += 0.5 * mu * trbm3[q] * d0;
        for (a = 0; a < 8; a++)
            for (i = 0; i < 3; i++) Jg_a[a][i] += J * g[q][a][i] * d0;
    }
    Jt = 1.0 + dv / V0;
    if (hybrid) {
        p = kappa * dv / V0;
        W += 0.5 * kappa * dv * dv / V0;
    }
    if (info) {
        memset(info->P, 0, sizeof info->P);
        info->V0 = V0;
        info->v = V0 + dv;
        info->Jt = Jt;
        info->minJ = minJ;
    }
    memset(r, 0, sizeof(double) * 24);
    if (K) memset(K, 0, sizeof(double) * 576);
    /* pass 2: stress, residual, tangent */
    for (q = 0; q < 8; q++) {
        double J = Jg[q], w = wg[q], pq = hybrid ? p : kappa * Jm1g[q], pJ = pq * J;
        double tau[9], *T = tiso[q], alpha = 2.0 / 3.0 * mu * (trbm3[q] + 3.0);
        memcpy(tau, T, sizeof tau);
        tau[0] += pJ;
        tau[4] += pJ;
        tau[8] += pJ;
        if (!hybrid) W += 0.5 * kappa * Jm1g[q] * Jm1g[q] * w;
        if (info) {
            double Fi[9], P[9];
            jamfe__inv3(Fg[q], J, Fi);
            jamfe__mul3t(tau, Fi, P);
            for (i = 0; i < 9; i++) info->P[i] += P[i] * w;
        }
        for (a = 0; a < 8; a++) {
            const double *ga = g[q][a];
            for (i = 0; i < 3; i++)
                r[3 * a + i] += (tau[3 * i] * ga[0] + tau[3 * i + 1] * ga[1] + tau[3 * i + 2] * ga[2]) * w;
        }
        if (!K) continue;
        for (a = 0; a < 8; a++) {
            const double *ga = g[q][a];
            double Tga[3];
            for (i = 0; i < 3; i++) Tga[i] = T[3 * i] * ga[0] + T[3 * i + 1] * ga[1] + T[3 * i + 2] * ga[2];
            for (b = a; b < 8; b++) { /* K is symmetric: the blocks b >= a, mirrored below */
                const double *gb = g[q][b];
                double Tgb[3], gab = ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2], gtg = 0;
                double diag, volq = hybrid ? 0.0 : kappa * J * J;
                for (i = 0; i < 3; i++) {
                    Tgb[i] = T[3 * i] * gb[0] + T[3 * i + 1] * gb[1] + T[3 * i + 2] * gb[2];
                    gtg += ga[i] * (tau[3 * i] * gb[0] + tau[3 * i + 1] * gb[1] + tau[3 * i + 2] * gb[2]);
                }
                diag = 0.5 * alpha * gab - pJ * gab + gtg;
                for (i = 0; i < 3; i++)
                    for (k = 0; k < 3; k++) {
                        double kik = 0.5 * alpha * ga[k] * gb[i] - alpha / 3.0 * ga[i] * gb[k] -
                                     2.0 / 3.0 * (ga[i] * Tgb[k] + Tga[i] * gb[k]) +
                                     pJ * (ga[i] * gb[k] - ga[k] * gb[i]) + volq * ga[i] * gb[k];
                        if (i == k) kik += diag;
                        K[(3 * a + i) * 24 + 3 * b + k] += kik * w;
                    }
            }
        }
    }
    if (K && hybrid) {
        double c = kappa / V0;
        for (a = 0; a < 8; a++)
            for (i = 0; i < 3; i++)
                for (b = a; b < 8; b++)
                    for (k = 0; k < 3; k++) K[(3 * a + i) * 24 + 3 * b + k] += c * Jg_a[a][i] * Jg_a[b][k];
    }
    if (K)
        for (a = 0; a < 8; a++)
            for (b = a + 1; b < 8; b++)
                for (i = 0; i < 3; i++)
                    for (k = 0; k < 3; k++) K[(3 * b + k) * 24 + 3 * a + i] = K[(3 * a + i) * 24 + 3 * b + k];
    if (info) {
        for (i = 0; i < 9; i++) info->P[i] /= V0;
        info->p = kappa * dv / V0; /* = volume mean of the pointwise p for Q1 */
        info->W = W;
    }
    return JAMFE_OK;
}

/* ========================================================================
   [S7] Model, state and degrees of freedom
   Theory: every point the solver touches is an independent node plus an
   affine offset (docs/conventions.md, "Periodic images"):
       x_n = X_n + u_r + H D_n,   r = rep[n],  D_n = X_n - X_r,  H = F - I.
   The unknowns are the free components of u on independent nodes (the
   banded block, numbered node by node in RCM order) and the free components
   of H (the border). A local quantity at node n therefore depends on u_r
   with coefficient 1 and on H_ij with coefficient D_n,j: that linear map
   and its transpose are all that assembly needs (S8).
   ======================================================================== */
typedef struct jamfe__work {
    int n_eq, nb, kind, kl, ku, dirty;
    int req_kind;     /* the solver kind the numbering was made for */
    int K_end;        /* w->ls holds the tangent (unfactorised) at the last converged state */
    double (*clock)(void); /* the solver's clock (NULL: clock()), for t_contact */
    double t_contact; /* seconds in contact assembly, accumulated over the model's life */
    int keep_wait, keep_backoff; /* JAMFE_NEWTON_KEEP: increments left in full Newton, and their
                                    number after the next failure of kept factors (S9) */
    int it_near;         /* the iteration of the last increment at which |R| first fell to
                            JAMFE__NEAR f_ref (-1: never): its effort for the increment control */
    double sparse_flops; /* AUTO: flops of the last sparse factorisation (0: none yet) */
    int mirror;          /* the cell's mirror symmetries (bit a: x_a -> -x_a; -1: not yet known; S11) */
    int mirror_ok;       /* those the contact has at the Step C state keyed by mirror_key (-1: none yet) */
    double mirror_key[18]; /* that state's F^h and s^C */
    int *eq;          /* [3*n_nodes] equation of a free independent component, else -1 */
    int heq[9];       /* border index of a free component of H, else -1 */
    jamfe_linsys ls;
    double *R, *dx;   /* [n_eq + nb] residual, correction */
    double *fint;     /* [3*n_nodes] internal forces on independent nodes */
    double fH[9];     /* internal force conjugate to H */
    double *dup;      /* [3*n_nodes] prescribed increments (predictor) */
    double *ubak;     /* [3*n_nodes] state backup for cutbacks */
    double *v, vH[9];   /* KEEP predictor: [3*n_nodes], [9] change of u, H over the last */
    double v_dl, v_lambda; /* increment, of size v_dl, ending at v_lambda in the state */
    const jamfe_state *v_state; /* v_state (NULL: none) */
    void *contact;    /* contact workspace (S13) */
} jamfe__work;

struct jamfe__cwork;
static void jamfe__cwork_free(struct jamfe__cwork *c);

static void jamfe__work_free(jamfe__work *w)
{
    if (!w) return;
    jamfe__cwork_free((struct jamfe__cwork *)w->contact);
    JAMFE_FREE(w->eq);
    jamfe_linsys_free(&w->ls);
    JAMFE_FREE(w->R);
    JAMFE_FREE(w->dx);
    JAMFE_FREE(w->fint);
    JAMFE_FREE(w->dup);
    JAMFE_FREE(w->ubak);
    JAMFE_FREE(w->v);
    JAMFE_FREE(w);
}

JAMFE_API void jamfe_model_free(jamfe_model *m)
{
    if (!m) return;
    jamfe_mesh_free(&m->mesh);
    JAMFE_FREE(m->rep);
    JAMFE_FREE(m->tie);
    JAMFE_FREE(m->fixed);
    JAMFE_FREE(m->u_end);
    JAMFE_FREE(m->u0);
    JAMFE_FREE(m->f_end);
    JAMFE_FREE(m->f0);
    jamfe__work_free((jamfe__work *)m->work);
    JAMFE_FREE(m->facet);
    JAMFE_FREE(m->facet_body);
    JAMFE_FREE(m->facet_hex);
    JAMFE_FREE(m->slave);
    JAMFE_FREE(m->slave_area);
    memset(m, 0, sizeof *m);
}

JAMFE_API jamfe_result jamfe_model_init(jamfe_model *m, const jamfe_mesh *mesh,
                                        const jamfe_material *mat, int formulation)
{
    size_t nn, i;
    jamfe__work *w;
    double q;
    int worst, e;
    jamfe_result r;
    memset(m, 0, sizeof *m);
    if (!mesh || mesh->n_nodes < 1 || mesh->n_hex < 1)
        return jamfe__fail(m, JAMFE_ERR_ARG, "empty mesh");
    if (formulation != JAMFE_ELEMENT_HYBRID && formulation != JAMFE_ELEMENT_DISPLACEMENT)
        return jamfe__fail(m, JAMFE_ERR_ARG, "unknown element formulation %d", formulation);
    r = jamfe_material_check(mat, m->msg, sizeof m->msg);
    if (r != JAMFE_OK) return r;
    for (e = 0; e < 8 * mesh->n_hex; e++)
        if (mesh->hex[e] < 0 || mesh->hex[e] >= mesh->n_nodes)
            return jamfe__fail(m, JAMFE_ERR_MESH, "element %d refers to node %d (mesh has %d)",
                               e / 8, mesh->hex[e], mesh->n_nodes);
    if (jamfe_mesh_quality(mesh, &q, &worst) != JAMFE_OK)
        return jamfe__fail(m, JAMFE_ERR_MESH,
                           "element %d has a non-positive Jacobian (scaled %.3g): inverted or "
                           "degenerate", worst, q);
    nn = (size_t)mesh->n_nodes;
    m->mat = *mat;
    m->formulation = formulation;
    m->mesh.n_nodes = mesh->n_nodes;
    m->mesh.n_hex = mesh->n_hex;
    m->mesh.n_bodies = mesh->n_bodies;
    m->mesh.cap_nodes = mesh->n_nodes;
    m->mesh.cap_hex = mesh->n_hex;
    m->mesh.X = (double *)jamfe__calloc(3 * nn, sizeof(double));
    m->mesh.hex = (int *)jamfe__calloc(8 * (size_t)mesh->n_hex, sizeof(int));
    m->mesh.body = (int *)jamfe__calloc((size_t)mesh->n_hex, sizeof(int));
    m->rep = (int *)jamfe__calloc(nn, sizeof(int));
    m->tie = (int *)jamfe__calloc(3 * nn, sizeof(int));
    m->fixed = (unsigned char *)jamfe__calloc(3 * nn, 1);
    m->u_end = (double *)jamfe__calloc(3 * nn, sizeof(double));
    m->u0 = (double *)jamfe__calloc(3 * nn, sizeof(double));
    m->f_end = (double *)jamfe__calloc(3 * nn, sizeof(double));
    m->f0 = (double *)jamfe__calloc(3 * nn, sizeof(double));
    w = (jamfe__work *)jamfe__calloc(1, sizeof *w);
    m->work = w;
    if (!m->mesh.X || !m->mesh.hex || !m->mesh.body || !m->rep || !m->tie || !m->fixed || !m->u_end ||
        !m->u0 || !m->f_end || !m->f0 || !w)
        goto oom;
    memcpy(m->mesh.X, mesh->X, sizeof(double) * 3 * nn);
    memcpy(m->mesh.hex, mesh->hex, sizeof(int) * 8 * (size_t)mesh->n_hex);
    memcpy(m->mesh.body, mesh->body, sizeof(int) * (size_t)mesh->n_hex);
    for (i = 0; i < nn; i++) m->rep[i] = m->tie[3 * i] = m->tie[3 * i + 1] = m->tie[3 * i + 2] = (int)i;
    for (i = 0; i < 9; i++) m->H_fixed[i] = 1; /* no periodicity: F = I */
    w->eq = (int *)jamfe__calloc(3 * nn, sizeof(int));
    w->fint = (double *)jamfe__calloc(3 * nn, sizeof(double));
    w->dup = (double *)jamfe__calloc(3 * nn, sizeof(double));
    w->ubak = (double *)jamfe__calloc(3 * nn, sizeof(double));
    w->v = (double *)jamfe__calloc(3 * nn, sizeof(double));
    if (!w->eq || !w->fint || !w->dup || !w->ubak || !w->v) goto oom;
    w->dirty = 1;
    w->mirror = w->mirror_ok = -1;
    /* reference volume and characteristic length */
    for (e = 0; e < mesh->n_hex; e++) {
        double Xe[24], ue[24] = {0}, re[24];
        jamfe_hex_info info;
        int a;
        for (a = 0; a < 8; a++) memcpy(Xe + 3 * a, mesh->X + 3 * (size_t)mesh->hex[8 * e + a], 3 * sizeof(double));
        if (jamfe_hex8(mat, formulation, Xe, ue, re, NULL, &info) != JAMFE_OK) {
            jamfe_model_free(m);
            return jamfe__fail(m, JAMFE_ERR_MESH, "element %d: non-positive Jacobian at a Gauss point", e);
        }
        m->V0 += info.V0;
    }
    m->lchar = cbrt(m->V0 / mesh->n_hex);
    return JAMFE_OK;
oom:
    jamfe_model_free(m);
    return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory building the model");
}

JAMFE_API void jamfe_state_free(jamfe_state *s)
{
    if (!s) return;
    JAMFE_FREE(s->u);
    JAMFE_FREE(s->f);
    JAMFE_FREE(s->c_facet);
    JAMFE_FREE(s->c_img);
    JAMFE_FREE(s->c_xi);
    JAMFE_FREE(s->c_stat);
    JAMFE_FREE(s->c_tN);
    JAMFE_FREE(s->c_lam);
    memset(s, 0, sizeof *s);
}

JAMFE_API jamfe_result jamfe_state_init(jamfe_state *s, const jamfe_model *m)
{
    int i;
    memset(s, 0, sizeof *s);
    s->n_nodes = m->mesh.n_nodes;
    s->u = (double *)jamfe__calloc(3 * (size_t)s->n_nodes, sizeof(double));
    s->f = (double *)jamfe__calloc(3 * (size_t)s->n_nodes, sizeof(double));
    s->n_slaves = m->n_slaves;
    s->c_facet = (int *)jamfe__calloc((size_t)s->n_slaves, sizeof(int));
    s->c_img = (int *)jamfe__calloc((size_t)s->n_slaves, sizeof(int));
    s->c_xi = (double *)jamfe__calloc(2 * (size_t)s->n_slaves, sizeof(double));
    s->c_stat = (int *)jamfe__calloc((size_t)s->n_slaves, sizeof(int));
    s->c_tN = (double *)jamfe__calloc((size_t)s->n_slaves, sizeof(double));
    s->c_lam = (double *)jamfe__calloc(4 * (size_t)s->n_slaves, sizeof(double));
    if (!s->u || !s->f || !s->c_facet || !s->c_img || !s->c_xi || !s->c_stat || !s->c_tN || !s->c_lam) {
        jamfe_state_free(s);
        return JAMFE_ERR_ALLOC;
    }
    for (i = 0; i < s->n_slaves; i++) s->c_facet[i] = -1;
    s->Fh[0] = s->Fh[4] = s->Fh[8] = 1.0;
    s->anchor = -1;
    return JAMFE_OK;
}

/* Resize *p to n items of size sz (n may be 0). */
static int jamfe__resize(void **p, size_t n, size_t sz)
{
    void *q = JAMFE_REALLOC(*p, (n ? n : 1) * sz);
    if (!q) return 0;
    *p = q;
    return 1;
}

JAMFE_API jamfe_result jamfe_state_copy(jamfe_state *dst, const jamfe_state *src)
{
    size_t n = 3 * (size_t)src->n_nodes, ns = (size_t)src->n_slaves;
    if (dst == src) return JAMFE_OK;
    if (!jamfe__resize((void **)&dst->u, n, sizeof(double)) || !jamfe__resize((void **)&dst->f, n, sizeof(double)) ||
        !jamfe__resize((void **)&dst->c_facet, ns, sizeof(int)) || !jamfe__resize((void **)&dst->c_img, ns, sizeof(int)) ||
        !jamfe__resize((void **)&dst->c_xi, 2 * ns, sizeof(double)) ||
        !jamfe__resize((void **)&dst->c_stat, ns, sizeof(int)) || !jamfe__resize((void **)&dst->c_tN, ns, sizeof(double)) ||
        !jamfe__resize((void **)&dst->c_lam, 4 * ns, sizeof(double)))
        return JAMFE_ERR_ALLOC;
    dst->n_nodes = src->n_nodes;
    dst->n_slaves = src->n_slaves;
    memcpy(dst->u, src->u, sizeof(double) * n);
    memcpy(dst->f, src->f, sizeof(double) * n);
    if (ns) {
        memcpy(dst->c_facet, src->c_facet, sizeof(int) * ns);
        memcpy(dst->c_img, src->c_img, sizeof(int) * ns);
        memcpy(dst->c_xi, src->c_xi, sizeof(double) * 2 * ns);
        memcpy(dst->c_stat, src->c_stat, sizeof(int) * ns);
        memcpy(dst->c_tN, src->c_tN, sizeof(double) * ns);
        memcpy(dst->c_lam, src->c_lam, sizeof(double) * 4 * ns);
    }
    memcpy(dst->H, src->H, sizeof dst->H);
    memcpy(dst->P, src->P, sizeof dst->P);
    memcpy(dst->Fh, src->Fh, sizeof dst->Fh);
    memcpy(dst->sC, src->sC, sizeof dst->sC);
    dst->lambda = src->lambda;
    dst->dlambda = src->dlambda;
    dst->anchor = src->anchor;
    dst->mirror = src->mirror;
    return JAMFE_OK;
}

static jamfe_result jamfe__check_dof(jamfe_model *m, int node, int comp)
{
    if (node < 0 || node >= m->mesh.n_nodes || comp < 0 || comp > 2)
        return jamfe__fail(m, JAMFE_ERR_ARG, "no degree of freedom (node %d, component %d)", node, comp);
    if (m->tie[3 * node + comp] != node)
        return jamfe__fail(m, JAMFE_ERR_ARG, "component %d of node %d is dependent (tied to node %d)", comp, node,
                           m->tie[3 * node + comp]);
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_fix(jamfe_model *m, int node, int comp, double u_end)
{
    jamfe_result r = jamfe__check_dof(m, node, comp);
    if (r != JAMFE_OK) return r;
    if (!isfinite(u_end)) return jamfe__fail(m, JAMFE_ERR_ARG, "prescribed value is not finite");
    if (!m->fixed[3 * node + comp]) ((jamfe__work *)m->work)->dirty = 1;
    m->fixed[3 * node + comp] = 1;
    m->u_end[3 * node + comp] = u_end;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_release(jamfe_model *m, int node, int comp)
{
    jamfe_result r = jamfe__check_dof(m, node, comp);
    if (r != JAMFE_OK) return r;
    if (m->fixed[3 * node + comp]) ((jamfe__work *)m->work)->dirty = 1;
    m->fixed[3 * node + comp] = 0;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_load(jamfe_model *m, int node, int comp, double f_end)
{
    jamfe_result r = jamfe__check_dof(m, node, comp);
    if (r != JAMFE_OK) return r;
    if (!isfinite(f_end)) return jamfe__fail(m, JAMFE_ERR_ARG, "load is not finite");
    m->f_end[3 * node + comp] = f_end;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_tie(jamfe_model *m, int node, int comp, int master)
{
    jamfe_result r = jamfe__check_dof(m, node, comp);
    if (r != JAMFE_OK) return r;
    if (master < 0 || master >= m->mesh.n_nodes || m->tie[3 * master + comp] != master || master == node)
        return jamfe__fail(m, JAMFE_ERR_ARG, "tie: node %d is not an independent node for component %d", master, comp);
    {   /* everything that followed node now follows master (no chains) */
        int n;
        for (n = 0; n < m->mesh.n_nodes; n++)
            if (m->tie[3 * n + comp] == node) m->tie[3 * n + comp] = master;
    }
    m->fixed[3 * node + comp] = 0;
    ((jamfe__work *)m->work)->dirty = 1;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_spring(jamfe_model *m, int a, int b, int comp, double k)
{
    jamfe_result r = jamfe__check_dof(m, a, comp);
    if (r != JAMFE_OK) return r;
    if (b >= 0 && (r = jamfe__check_dof(m, b, comp)) != JAMFE_OK) return r;
    if (!(k > 0) || !isfinite(k)) return jamfe__fail(m, JAMFE_ERR_ARG, "spring stiffness must be > 0 (got %g)", k);
    if (m->n_springs >= 40) return jamfe__fail(m, JAMFE_ERR_ARG, "at most 40 springs");
    m->spring_node[m->n_springs][0] = a;
    m->spring_node[m->n_springs][1] = b;
    m->spring_comp[m->n_springs] = comp;
    m->spring_k[m->n_springs++] = k;
    ((jamfe__work *)m->work)->dirty = 1;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_lock(jamfe_model *m, int node, int comp, int master, double k)
{
    jamfe_result r;
    if (m->n_locks >= 32) return jamfe__fail(m, JAMFE_ERR_ARG, "at most 32 locks");
    r = jamfe_spring(m, node, master, comp, k);
    if (r != JAMFE_OK) return r;
    m->spring_affine[m->n_springs - 1] = master >= 0;
    m->lock_node[m->n_locks] = node;
    m->lock_master[m->n_locks] = master;
    m->lock_comp[m->n_locks++] = comp;
    return JAMFE_OK;
}

JAMFE_API double jamfe_spring_force(const jamfe_model *m, const jamfe_state *s, int i)
{
    int a, b, c, j;
    double d;
    if (i < 0 || i >= m->n_springs) return 0.0;
    a = m->spring_node[i][0];
    b = m->spring_node[i][1];
    c = m->spring_comp[i];
    d = s->u[3 * (size_t)a + c] - (b >= 0 ? s->u[3 * (size_t)b + c] : 0.0);
    if (b >= 0 && m->spring_affine[i]) /* relative to b's affine image at a */
        for (j = 0; j < 3; j++) d -= s->H[3 * c + j] * (m->mesh.X[3 * (size_t)a + j] - m->mesh.X[3 * (size_t)b + j]);
    return m->spring_k[i] * d;
}

/* Seconds on the caller's clock, or CPU seconds (clock()) without one. */
static double jamfe__clock(double (*clk)(void))
{
    return clk ? clk() : (double)clock() / CLOCKS_PER_SEC;
}

/* The solver keeps nothing from an earlier step or numbering: no factors,
   no tangent, no back-off, no last increment to extrapolate (S9, KEEP). */
static void jamfe__forget(jamfe__work *w)
{
    w->ls.factored = w->K_end = w->keep_wait = w->keep_backoff = 0;
    w->v_state = NULL;
}

JAMFE_API void jamfe_step_begin(jamfe_model *m, jamfe_state *s)
{
    size_t n = 3 * (size_t)m->mesh.n_nodes;
    memcpy(m->u0, s->u, sizeof(double) * n);
    memcpy(m->f0, s->f, sizeof(double) * n);
    memcpy(m->H0, s->H, sizeof m->H0);
    memcpy(m->P0, s->P, sizeof m->P0);
    s->lambda = 0.0;
    if (m->work) jamfe__forget((jamfe__work *)m->work); /* a new step */
}

JAMFE_API void jamfe_node_u(const jamfe_model *m, const jamfe_state *s, int node, double u[3])
{
    const double *X = m->mesh.X;
    int i, k;
    for (i = 0; i < 3; i++) {
        int r = m->tie[3 * node + i];
        u[i] = s->u[3 * (size_t)r + i];
        for (k = 0; k < 3; k++) u[i] += s->H[3 * i + k] * (X[3 * (size_t)node + k] - X[3 * (size_t)r + k]);
    }
}

/* Number the free components node by node in the given order (skipping
   dependent nodes and nodes of no element) and return the half-bandwidth of
   the element couplings in that numbering. */
static int jamfe__band(jamfe_model *m, const int *order, const int *ecount, int *neq_out)
{
    jamfe__work *w = (jamfe__work *)m->work;
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, k, n, i, e, a, neq = 0, bw = 0;
    for (i = 0; i < 3 * nn; i++) w->eq[i] = -1;
    for (k = 0; k < nn; k++) {
        n = order[k];
        if (ecount[n + 1] == ecount[n]) continue;
        for (i = 0; i < 3; i++)
            if (m->tie[3 * n + i] == n && !m->fixed[3 * n + i]) w->eq[3 * n + i] = neq++;
    }
    for (e = 0; e < me->n_hex; e++) {
        const int *h = me->hex + 8 * (size_t)e;
        int lo = neq, hi = -1;
        for (a = 0; a < 8; a++)
            for (i = 0; i < 3; i++) {
                int p = w->eq[3 * m->tie[3 * h[a] + i] + i];
                if (p < 0) continue;
                if (p < lo) lo = p;
                if (p > hi) hi = p;
            }
        if (hi - lo > bw) bw = hi - lo;
    }
    *neq_out = neq;
    return bw;
}

/* UMFPACK's frontal updates run about 10x below LAPACK's dense rate on
   these systems (2 GF/s against 25 GF/s, one thread): AUTO leaves the
   sparse path when its flops exceed a tenth of the LAPACK path's. */
#define JAMFE__SPARSE_RATE 0.1

/* JAMFE_LINSOLVE_AUTO for neq band unknowns of half-bandwidth bw and nb
   border unknowns, given the flops of the last UMFPACK factorisation of
   this numbering (sparse_flops, 0: none yet). With UMFPACK compiled in and
   beyond tiny systems: sparse until measured, then while it costs less
   than JAMFE__SPARSE_RATE of the LAPACK estimate. Otherwise the LAPACK path
   of fewer flops (dense up to 4000 unknowns). */
static int jamfe__auto_kind(int neq, int nb, int bw, double sparse_flops)
{
    double nt = neq + nb, dense = 2.0 / 3.0 * nt * nt * nt;
    double banded = 2.0 * neq * bw * (bw + 1.0) + 2.0 * neq * bw * 3.0 * (nb + 1.0);
    int dense_wins = nt <= 64 || (dense < banded && nt <= 4000);
#ifdef JAMFE_UMFPACK
    if (nt > 64 && !(sparse_flops > JAMFE__SPARSE_RATE * (dense_wins ? dense : banded))) return JAMFE_LINSOLVE_SPARSE;
#endif
    (void)sparse_flops;
    return dense_wins ? JAMFE_LINSOLVE_DENSE : JAMFE_LINSOLVE_BANDED;
}

/* Number the unknowns: independent nodes in RCM order of the element graph,
   their free components in turn; then the free components of H. The band
   half-width is measured on the element couplings in that numbering. */
static jamfe_result jamfe__number(jamfe_model *m, const jamfe_solver_opts *o)
{
    jamfe__work *w = (jamfe__work *)m->work;
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, ne = me->n_hex, n, e, a, i, k, neq = 0, nb = 0, bw = 0;
    int *xadj = NULL, *adj = NULL, *ecount = NULL, *eadj = NULL, *mark = NULL, *order = NULL;
    int kind = o->linsolver;
    jamfe_result r = JAMFE_ERR_ALLOC;
    jamfe__forget(w); /* a new system (jamfe_linsys_init below drops the factors too) */
    ecount = (int *)jamfe__calloc((size_t)nn + 1, sizeof(int));
    mark = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    xadj = (int *)jamfe__calloc((size_t)nn + 1, sizeof(int));
    order = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    if (!ecount || !mark || !xadj || !order) goto done;
    /* node -> elements (through rep), CSR */
    /* an element touches the nodes its components are tied to: 8 for an
       interior element, more through jamfe_tie (each counted once here) */
    for (k = 0; k < 2; k++) {
        for (n = 0; n < nn; n++) mark[n] = -1;
        for (e = 0; e < ne; e++)
            for (a = 0; a < 24; a++) {
                int v = m->tie[3 * me->hex[8 * e + a / 3] + a % 3];
                if (mark[v] == e) continue;
                mark[v] = e;
                if (k == 0) ecount[v + 1]++;
                else eadj[ecount[v] + xadj[v]++] = e;
            }
        if (k == 0) {
            for (n = 0; n < nn; n++) ecount[n + 1] += ecount[n];
            eadj = (int *)jamfe__calloc((size_t)ecount[nn] + 1, sizeof(int));
            if (!eadj) goto done;
        }
    }
    for (n = 0; n <= nn; n++) xadj[n] = 0;
    /* node graph: two passes, count then fill, with a marker per node */
    for (n = 0; n < nn; n++) mark[n] = -1;
    for (k = 0; k < 2; k++) {
        int cnt = 0;
        for (n = 0; n < nn; n++) {
            if (k == 0) xadj[n] = cnt;
            for (i = ecount[n]; i < ecount[n + 1]; i++) {
                const int *h = me->hex + 8 * (size_t)eadj[i];
                for (a = 0; a < 24; a++) {
                    int v = m->tie[3 * h[a / 3] + a % 3];
                    if (v == n || mark[v] == n + k * nn) continue;
                    mark[v] = n + k * nn;
                    if (k == 1) adj[cnt] = v;
                    cnt++;
                }
            }
        }
        if (k == 0) {
            xadj[nn] = cnt;
            adj = (int *)jamfe__calloc((size_t)cnt, sizeof(int));
            if (!adj) goto done;
        }
    }
    r = jamfe_rcm(nn, xadj, adj, order);
    if (r != JAMFE_OK) goto done;
    /* RCM starts from a pseudo-peripheral node: on a box that is a corner and
       its fronts are diagonal, so the mesh's own (layer) numbering can be
       narrower. Keep whichever gives the smaller band. */
    {
        int bw_rcm = jamfe__band(m, order, ecount, &neq), bw_nat;
        for (k = 0; k < nn; k++) mark[k] = k;
        bw_nat = jamfe__band(m, mark, ecount, &neq);
        bw = bw_nat;
        if (bw_rcm < bw_nat) bw = jamfe__band(m, order, ecount, &neq);
    }
    for (i = 0; i < 9; i++) w->heq[i] = m->H_fixed[i] ? -1 : nb++;
    /* each numbering starts afresh (no sparse measurement, the element band):
       a step's result must not depend on the steps run before it in this
       process (a restart file gives the same rows bit for bit) */
    w->sparse_flops = 0;
    w->n_eq = neq;
    w->nb = nb;
    w->kl = w->ku = bw;
    if (kind == JAMFE_LINSOLVE_AUTO) kind = jamfe__auto_kind(neq, nb, bw, 0);
    w->req_kind = o->linsolver;
    w->kind = kind;
    JAMFE_FREE(w->R);
    JAMFE_FREE(w->dx);
    jamfe_linsys_free(&w->ls);
    w->R = (double *)jamfe__calloc((size_t)neq + (size_t)nb, sizeof(double));
    w->dx = (double *)jamfe__calloc((size_t)neq + (size_t)nb, sizeof(double));
    r = JAMFE_ERR_ALLOC;
    if (!w->R || !w->dx) goto done;
    r = JAMFE_OK;
    if (neq + nb > 0) r = jamfe_linsys_init(&w->ls, neq, nb, kind, bw, bw, NULL);
    if (r == JAMFE_OK) w->dirty = 0;
done:
    JAMFE_FREE(ecount);
    JAMFE_FREE(eadj);
    JAMFE_FREE(mark);
    JAMFE_FREE(xadj);
    JAMFE_FREE(adj);
    JAMFE_FREE(order);
    return r;
}

/* ========================================================================
   [S8] Assembly through the node map
   Theory: with x_n = X_n + u_r + H D_n, a local force f on node n does the
   virtual work f . (du_r + dH D_n): it adds f to node r and f_i D_n,j to the
   H_ij equation. A local stiffness block is scattered twice through the same
   map (T^T K T). Prescribed components are left out of the system; their
   increment du_p enters the first Newton iteration as K_fp du_p
   (the consistent predictor), computed element by element.
   ======================================================================== */
/* Points of a smooth contact patch (S13: a 4 x 4 node patch) and the most
   local points one assembly kernel couples (a contact slave, its master
   patch and its anchor's patch). */
#define JAMFE__PMAX 16
#define JAMFE__NLMAX (1 + 2 * JAMFE__PMAX)

typedef struct jamfe__tgt {
    int n, idx[4];
    double c[4];
} jamfe__tgt;

/* Unknowns (and coefficients) that component i of a point tied to node r
   with offset D depends on. */
static void jamfe__targets(const jamfe__work *w, int r, const double D[3], int i, jamfe__tgt *t)
{
    int j;
    t->n = 0;
    if (w->eq[3 * r + i] >= 0) {
        t->idx[t->n] = w->eq[3 * r + i];
        t->c[t->n++] = 1.0;
    }
    for (j = 0; j < 3; j++)
        if (w->heq[3 * i + j] >= 0 && D[j] != 0.0) {
            t->idx[t->n] = w->n_eq + w->heq[3 * i + j];
            t->c[t->n++] = D[j];
        }
}

/* Scatter a local residual re[3 nl] and (if want_K) stiffness Ke[3nl x 3nl]
   of nl points whose component l = 3 a + i is tied to node rn[l] with offset
   D[l] through the node map.
   With dH != NULL adds the predictor K_fp du_p. Returns JAMFE_ERR_ARG when a
   coupling falls outside the band (*need receives the half-width needed). */
static jamfe_result jamfe__scatter(jamfe_model *m, int nl, const int *rn, const double (*D)[3], const double *re,
                                   const double *Ke, int want_K, const double *dH, int *need)
{
    jamfe__work *w = (jamfe__work *)m->work;
    int nd = 3 * nl, l1, l2, i, j, t, nt = w->n_eq + w->nb;
    jamfe__tgt tg[3 * JAMFE__NLMAX];
    for (l1 = 0; l1 < nd; l1++) {
        i = l1 % 3;
        w->fint[3 * (size_t)rn[l1] + i] += re[l1];
        for (j = 0; j < 3; j++) w->fH[3 * i + j] += re[l1] * D[l1][j];
    }
    if (nt == 0) return JAMFE_OK;
    for (l1 = 0; l1 < nd; l1++) jamfe__targets(w, rn[l1], D[l1], l1 % 3, &tg[l1]);
    if (want_K && w->kind == JAMFE_LINSOLVE_BANDED) { /* band check first: contact couples far nodes */
        int lo = w->n_eq, hi = -1;
        for (l1 = 0; l1 < nd; l1++)
            if (tg[l1].n > 0 && tg[l1].idx[0] < w->n_eq) {
                if (tg[l1].idx[0] < lo) lo = tg[l1].idx[0];
                if (tg[l1].idx[0] > hi) hi = tg[l1].idx[0];
            }
        if (hi - lo > w->ls.kl) {
            if (hi - lo > *need) *need = hi - lo;
            return JAMFE_ERR_ARG;
        }
    }
    if (dH) {
        double v[3 * JAMFE__NLMAX], any = 0.0;
        for (l1 = 0; l1 < nd; l1++) {
            i = l1 % 3;
            v[l1] = m->fixed[3 * rn[l1] + i] ? w->dup[3 * rn[l1] + i] : 0.0;
            for (j = 0; j < 3; j++)
                if (m->H_fixed[3 * i + j]) v[l1] += dH[3 * i + j] * D[l1][j];
            any += fabs(v[l1]);
        }
        if (any > 0.0)
            for (l1 = 0; l1 < nd; l1++) {
                double kv = 0.0;
                for (l2 = 0; l2 < nd; l2++) kv += Ke[nd * l1 + l2] * v[l2];
                for (t = 0; t < tg[l1].n; t++) w->R[tg[l1].idx[t]] += tg[l1].c[t] * kv;
            }
    }
    if (want_K)
        for (l1 = 0; l1 < nd; l1++)
            for (l2 = 0; l2 < nd; l2++) {
                double k = Ke[nd * l1 + l2];
                int t1, t2;
                if (k == 0.0) continue;
                for (t1 = 0; t1 < tg[l1].n; t1++)
                    for (t2 = 0; t2 < tg[l2].n; t2++)
                        jamfe_linsys_add(&w->ls, tg[l1].idx[t1], tg[l2].idx[t2], tg[l1].c[t1] * tg[l2].c[t2] * k);
            }
    return JAMFE_OK;
}

static jamfe_result jamfe__contact_assemble(jamfe_model *m, const jamfe_state *s, int want_K, const double *dH,
                                            double *W, int *need);
static void jamfe__contact_commit(jamfe_model *m, jamfe_state *s);
static void jamfe__contact_switching(const jamfe_model *m, char *why, size_t wl);
static void jamfe__contact_reset_hints(jamfe_model *m);
static int jamfe__contact_augment(jamfe_model *m, jamfe_state *s, double *slip_prev);
static double jamfe__overlap(jamfe_model *m, const jamfe_state *s, int *node, int *body, double *depth);

/* Assemble fint, fH, the residual w->R (free unknowns) and, if want_K, the
   tangent into w->ls: elements, then contact. With dH != NULL, adds the
   predictor K_fp du_p where du_p = w->dup (nodes) and dH (prescribed
   components of H). A contact coupling outside the band widens the band
   (same numbering) and the assembly is repeated. */
static jamfe_result jamfe__assemble(jamfe_model *m, const jamfe_state *s, int want_K,
                                    const double *dH, double *W_out, int *bad)
{
    jamfe__work *w = (jamfe__work *)m->work;
    const jamfe_mesh *me = &m->mesh;
    int e, a, i, nn = me->n_nodes, nt = w->n_eq + w->nb, pass;
    double W = 0.0, Ke[576], re[24], Xe[24], ue[24], D[24][3];
    int rn[24];
    for (pass = 0; pass < 3; pass++) {
        int need = -1;
        jamfe_result r;
        W = 0.0;
        memset(w->fint, 0, sizeof(double) * 3 * (size_t)nn);
        memset(w->fH, 0, sizeof w->fH);
        if (nt > 0) memset(w->R, 0, sizeof(double) * (size_t)nt);
        if (want_K && nt > 0) jamfe_linsys_zero(&w->ls);
        for (e = 0; e < me->n_hex; e++) {
            const int *h = me->hex + 8 * (size_t)e;
            jamfe_hex_info info;
            for (a = 0; a < 24; a++) {
                int n = h[a / 3], c = a % 3, rr = m->tie[3 * n + c], k;
                rn[a] = rr;
                Xe[a] = me->X[3 * (size_t)n + c];
                for (k = 0; k < 3; k++) D[a][k] = me->X[3 * (size_t)n + k] - me->X[3 * (size_t)rr + k];
                ue[a] = s->u[3 * (size_t)rr + c] + s->H[3 * c] * D[a][0] + s->H[3 * c + 1] * D[a][1] +
                        s->H[3 * c + 2] * D[a][2];
            }
            r = jamfe_hex8(&m->mat, m->formulation, Xe, ue, re, (want_K || dH) ? Ke : NULL, &info);
            if (r != JAMFE_OK) {
                if (bad) *bad = e;
                return r;
            }
            W += info.W;
            if (jamfe__scatter(m, 8, rn, (const double(*)[3])D, re, Ke, want_K, dH, &need) != JAMFE_OK)
                return JAMFE_ERR_ARG; /* an element outside the band: a bug */
        }
        for (e = 0; e < m->n_springs; e++) { /* stabilising springs: independent components */
            int c = m->spring_comp[e], rs[6] = {0}, nl = m->spring_node[e][1] >= 0 ? 2 : 1, nd = 3 * nl, q, j2;
            double Ds[6][3], rs_[6] = {0}, Ks[36] = {0}, f = jamfe_spring_force(m, s, e), k = m->spring_k[e];
            memset(Ds, 0, sizeof Ds);
            for (q = 0; q < nd; q++) rs[q] = m->spring_node[e][q / 3];
            if (nl == 2 && m->spring_affine[e]) /* the second end is b's affine image at a */
                for (q = 3; q < 6; q++)
                    for (j2 = 0; j2 < 3; j2++)
                        Ds[q][j2] = m->mesh.X[3 * (size_t)rs[0] + j2] - m->mesh.X[3 * (size_t)rs[3] + j2];
            rs_[c] = f; /* K is nd x nd: +k on the ends' diagonals, -k across */
            Ks[nd * c + c] = k;
            if (nl == 2) {
                rs_[3 + c] = -f;
                Ks[nd * c + 3 + c] = Ks[nd * (3 + c) + c] = -k;
                Ks[nd * (3 + c) + 3 + c] = k;
            }
            W += 0.5 * f * f / k;
            if (jamfe__scatter(m, nl, rs, (const double(*)[3])Ds, rs_, Ks, want_K, dH, &need) != JAMFE_OK &&
                need < 0) /* outside the band: widen it, as for contact */
                return JAMFE_ERR_ARG;
        }
        if (m->n_slaves > 0) {
            double t0 = jamfe__clock(w->clock);
            r = jamfe__contact_assemble(m, s, want_K, dH, &W, &need);
            w->t_contact += jamfe__clock(w->clock) - t0;
            if (r == JAMFE_ERR_ALLOC || (r != JAMFE_OK && need < 0)) return r;
        }
        if (need < 0) break;
        /* widen the band for the contact couplings and assemble again (AUTO:
           dense instead, once the band is wide enough for that to be cheaper) */
        jamfe_linsys_free(&w->ls);
        need += need / 8 + 3; /* margin: the couplings move as the bodies slide */
        if (need > w->n_eq - 1) need = w->n_eq - 1;
        /* (a sparse path left on the narrow band comes back if it now costs less) */
        if (w->req_kind == JAMFE_LINSOLVE_AUTO) w->kind = jamfe__auto_kind(w->n_eq, w->nb, need, w->sparse_flops);
        r = jamfe_linsys_init(&w->ls, w->n_eq, w->nb, w->kind, need, need, NULL);
        if (r != JAMFE_OK) return r;
        w->kl = w->ku = need;
    }
    /* residual = internal - external on the free unknowns */
    for (i = 0; i < 3 * nn; i++)
        if (w->eq[i] >= 0) w->R[w->eq[i]] += w->fint[i] - s->f[i];
    for (i = 0; i < 9; i++)
        if (w->heq[i] >= 0) w->R[w->n_eq + w->heq[i]] += w->fH[i] - m->V0 * s->P[i];
    if (W_out) *W_out = W;
    return JAMFE_OK;
}

static void jamfe__defaults(const jamfe_solver_opts *in, jamfe_solver_opts *o)
{
    static const jamfe_solver_opts zero;
    *o = in ? *in : zero;
    if (!(o->rtol > 0)) o->rtol = 1e-10;
    if (!(o->utol > 0)) o->utol = 1e-6;
    if (o->max_iter <= 0) o->max_iter = 25;
    if (o->n_inc <= 0) o->n_inc = 1;
    if (o->max_inc <= 0) o->max_inc = 10000;
    if (!(o->dlam_min > 0)) o->dlam_min = 1e-8;
    if (!(o->dlam_max > 0) || o->dlam_max > 1) o->dlam_max = 1.0;
}

JAMFE_API jamfe_result jamfe_internal_force(jamfe_model *m, const jamfe_state *s, double *fint,
                                            double fH[9], double *W)
{
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe_result r;
    int bad = -1;
    if (w->dirty) {
        jamfe_solver_opts o;
        jamfe__defaults(NULL, &o);
        r = jamfe__number(m, &o);
        if (r != JAMFE_OK) return jamfe__fail(m, r, "numbering the unknowns: %s", jamfe_result_string(r));
    }
    r = jamfe__assemble(m, s, 0, NULL, W, &bad);
    if (r != JAMFE_OK) return jamfe__fail(m, r, "element %d: %s", bad, jamfe_result_string(r));
    if (fint) memcpy(fint, w->fint, sizeof(double) * 3 * (size_t)m->mesh.n_nodes);
    if (fH) memcpy(fH, w->fH, sizeof w->fH);
    return JAMFE_OK;
}


JAMFE_API jamfe_result jamfe_check_tangent(jamfe_model *m, const jamfe_state *s, double h, double *err)
{
    jamfe__work *w;
    jamfe_solver_opts o;
    jamfe_state t;
    jamfe_result r;
    double *K = NULL, *Rp = NULL, kmax = 0, dmax = 0;
    int n, j, i, c, bad;
    jamfe__defaults(NULL, &o);
    o.linsolver = JAMFE_LINSOLVE_DENSE;
    r = jamfe__number(m, &o);
    if (r != JAMFE_OK) return jamfe__fail(m, r, "numbering failed");
    w = (jamfe__work *)m->work;
    n = w->n_eq + w->nb;
    if (n == 0) {
        *err = 0;
        return JAMFE_OK;
    }
    K = (double *)jamfe__calloc((size_t)n * (size_t)n, sizeof(double));
    Rp = (double *)jamfe__calloc((size_t)n, sizeof(double));
    r = jamfe_state_init(&t, m);
    if (!K || !Rp || r != JAMFE_OK) {
        JAMFE_FREE(K);
        JAMFE_FREE(Rp);
        jamfe_state_free(&t);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    r = jamfe__assemble(m, s, 1, NULL, NULL, &bad);
    if (r == JAMFE_OK) memcpy(K, w->ls.a, sizeof(double) * (size_t)n * (size_t)n); /* dense, column-major */
    for (j = 0; j < n && r == JAMFE_OK; j++) {
        int sg;
        double step = h * (j < w->n_eq ? m->lchar : 1.0);
        for (sg = 0; sg < 2 && r == JAMFE_OK; sg++) {
            jamfe_state_copy(&t, s);
            for (c = 0; c < 3 * m->mesh.n_nodes; c++)
                if (w->eq[c] == j) t.u[c] += sg ? -step : step;
            for (c = 0; c < 9; c++)
                if (w->heq[c] >= 0 && w->n_eq + w->heq[c] == j) t.H[c] += sg ? -step : step;
            r = jamfe__assemble(m, &t, 0, NULL, NULL, &bad);
            for (i = 0; i < n; i++) Rp[i] = sg ? (Rp[i] - w->R[i]) / (2 * step) : w->R[i];
        }
        for (i = 0; i < n; i++) {
            double k = K[(size_t)j * n + i];
            if (fabs(k) > kmax) kmax = fabs(k);
            if (fabs(k - Rp[i]) > dmax) dmax = fabs(k - Rp[i]);
        }
    }
    *err = kmax > 0 ? dmax / kmax : dmax;
    JAMFE_FREE(K);
    JAMFE_FREE(Rp);
    jamfe_state_free(&t);
    w->dirty = 1;
    return r == JAMFE_OK ? JAMFE_OK : jamfe__fail(m, r, "assembly failed in the tangent check");
}

/* ========================================================================
   [S9] Newton-Raphson with load increments and cutbacks
   Theory: each increment lambda_n -> lambda_n+1 solves R(u) = 0 by
       K(u_k) du = -R(u_k),  u_k+1 = u_k + du,
   starting from the consistent predictor (prescribed increments applied
   through K_fp). Converged when |R| <= rtol f_ref and |du| <= utol |u - u_n|
   with f_ref the larger of the internal/reaction and applied force norms,
   or when the correction has fallen to round-off with a small residual:
   the state cannot be improved in double precision, and
   stats->last_residual reports the floor reached. With contact, a small
   residual that no longer falls (slaves flipping between stick and slip,
   or facets at an edge) is accepted too, the worst such floor reported in
   stats->worst_accepted. A failed increment (iteration limit, inverted
   element, non-finite residual) is restored and retried smaller; easy
   increments let the next one grow.
   The code reads in three parts: the Newton iteration of one increment
   (jamfe__increment), the factor-reuse policy that decides when it
   refactorises (jamfe__reuse_*, JAMFE_NEWTON_KEEP, the default;
   docs/theory.md, "Kept factorisations"), and the increment control
   (jamfe_solve_to). With JAMFE_NEWTON_FULL the policy always says
   "factorise" and jamfe__increment is the textbook iteration.
   ======================================================================== */
/* Convergence and failure tests of one increment */
#define JAMFE__DU_ROUNDOFF 1e-12 /* |du| <= this x |u|: the correction no longer changes u's last digits ... */
#define JAMFE__R_ROUNDOFF 1e-6   /* ... and |R| <= this x f_ref, stalled: converged at the round-off floor (nu -> 0.5) */
#define JAMFE__FLOOR_ITER 8      /* contact switching floor: from this iteration on, ... */
#define JAMFE__FLOOR_R 1e-7      /* ... a stalled residual below this x f_ref is accepted */
#define JAMFE__FLOOR_STALL 0.1   /* stalled: |R| fell by less than this factor in the last iteration */
#define JAMFE__DIVERGED 1e10     /* |R| above this x max(|R_0|, f_ref): the iterates have diverged */
#define JAMFE__FREF_MIN 1e-6     /* f_ref >= this x E l^2: a force scale for an unloaded state */
#define JAMFE__UREF_REL 1e-9     /* |Du| >= this x |u| and ... */
#define JAMFE__UREF_ABS 1e-12    /* ... >= this x l: a displacement scale for a null increment */
/* Increment control */
#define JAMFE__LAMBDA_TOL 1e-12  /* an increment within this x its size of lambda_end ends there */
#define JAMFE__CUTBACK 0.25      /* a failed increment is retried at this fraction of its size */
#define JAMFE__GROW 1.5          /* after an easy increment the next grows by this factor ... */
#define JAMFE__EASY 4            /* ... easy: at most this many iterations, */
#define JAMFE__EASY_KEPT 8       /* or this many when kept factors were used (cheap iterations) */
#define JAMFE__HARD 12           /* at least this many iterations: the next shrinks ... */
#define JAMFE__NEAR 1e-7         /* iterations counted to |R| <= this x f_ref: those after it only win
                                    digits at the floor, and how many it takes depends on rounding */
#define JAMFE__SHRINK 0.7        /* ... by this factor */
#define JAMFE__AUG_MAX 40        /* exact contact laws: at most this many multiplier updates */
#define JAMFE__LS_HALVINGS 6     /* line search: a Newton step that raises |R| is halved at most this many times */
/* Factor reuse (JAMFE_NEWTON_KEEP) */
#define JAMFE__KEEP_CONTRACT 0.25 /* a step with kept factors must cut |R| by 4 (a Newton step cuts it far more) */
#define JAMFE__KEEP_STEPS 8       /* at most this many such steps in one increment */
#define JAMFE__KEEP_RTOL 1e-3     /* rtol x this after one: a chord step lands just below the tolerance */
#define JAMFE__KEEP_NEAR 1e-6     /* kept factors that stop contracting below this x f_ref: Newton finishes */
#define JAMFE__KEEP_BACKOFF 32    /* after failures of kept factors, full Newton for 1, 2, 4 ... this many increments */
/* Confirmed Newton: Step C's mode (jamfe__pressurise_steps). Newton, except
   that the step after one that converged to the floor's neighbourhood reuses
   its factors: that step only confirms the state (a correction of the order
   of the round-off), and a tangent for it would cost two thirds of the
   layers' Step C. */
#define JAMFE__NEWTON_CONFIRM 2
#define JAMFE__CONFIRM_CONTRACT 1e-3 /* a Newton step that cut |R| by this and brought it below JAMFE__NEAR
                                        f_ref: the step that only confirms it reuses its factors */

static double jamfe__now(const jamfe_solver_opts *o)
{
    return jamfe__clock(o->clock);
}

static double jamfe__norm(const double *v, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) s += v[i] * v[i];
    return sqrt(s);
}

/* Nonzero entries of an assembled (not yet factorised) dense or banded
   system, border included (the sparse path's count is its compressed
   columns, known after the factorisation: jamfe__factor). */
static long jamfe__nnz(const jamfe_linsys *ls)
{
    size_t i, n = (size_t)ls->n, nb = (size_t)ls->nb, len;
    long c = 0;
    int j, d;
    if (ls->kind == JAMFE_LINSOLVE_DENSE) {
        len = (n + nb) * (n + nb);
        for (i = 0; i < len; i++) c += ls->a[i] != 0.0;
        return c;
    }
    for (j = 0; j < ls->n; j++) /* the band: rows kl .. 2 kl + ku of each column */
        for (d = ls->kl; d < ls->ldab; d++) c += ls->a[(size_t)j * (size_t)ls->ldab + (size_t)d] != 0.0;
    for (i = 0; i < n * nb; i++) c += (ls->B[i] != 0.0) + (ls->C[i] != 0.0);
    for (i = 0; i < nb * nb; i++) c += ls->D[i] != 0.0;
    return c;
}

/* Factorise the assembled tangent, timed and counted. */
static jamfe_result jamfe__factor(jamfe_model *m, const jamfe_solver_opts *o, jamfe_solver_stats *st)
{
    jamfe__work *w = (jamfe__work *)m->work;
    double t = jamfe__now(o);
    long nnz = w->ls.kind == JAMFE_LINSOLVE_SPARSE ? 0 : jamfe__nnz(&w->ls);
    jamfe_result r = jamfe_linsys_factor(&w->ls);
    if (st) {
        st->t_factor_solve += jamfe__now(o) - t;
        st->flops += w->ls.flops;
        st->n_factor++;
        st->nnz = w->ls.kind == JAMFE_LINSOLVE_SPARSE && w->ls.Ap ? (long)w->ls.Ap[w->ls.n + w->ls.nb] : nnz;
    }
    return r;
}

/* jamfe__assemble, timed and counted; a failure is explained in why[]. */
static jamfe_result jamfe__assemble_timed(jamfe_model *m, const jamfe_state *s, int want_K, const double *dH,
                                          const jamfe_solver_opts *o, jamfe_solver_stats *st, char *why, size_t wl)
{
    int bad = -1;
    double t = jamfe__now(o);
    jamfe_result r = jamfe__assemble(m, s, want_K, dH, NULL, &bad);
    if (st) {
        st->t_assembly += jamfe__now(o) - t;
        st->n_assembly++;
    }
    if (r != JAMFE_OK)
        snprintf(why, wl, "element %d %s", bad, r == JAMFE_ERR_INVERTED ? "inverted (det F <= 0)" : jamfe_result_string(r));
    return r;
}

/* ---- The factor-reuse policy (JAMFE_NEWTON_KEEP) ----
   Within an increment: the factors held (those of the last Newton step,
   across increments too) are reused while each step with them cuts |R| by
   JAMFE__KEEP_CONTRACT, at most JAMFE__KEEP_STEPS times. When they stop
   contracting near the solution (a contact switched, the state stiffened),
   Newton finishes the increment from there; farther off the iterates may be
   lost, and the increment is repeated with full Newton (jamfe_solve_to),
   the next 1, 2, 4 ... JAMFE__KEEP_BACKOFF increments too. */
typedef struct jamfe__reuse {
    int keep;      /* the policy is on (JAMFE_NEWTON_KEEP) */
    int confirm;   /* JAMFE__NEWTON_CONFIRM: Newton, but a converged residual is confirmed with its factors */
    int newton;    /* kept factors stopped contracting near the solution: Newton to the end */
    int n_chord;   /* steps taken with kept factors that contracted */
    double r_step; /* |R| before the last step */
} jamfe__reuse;

/* Assemble and factorise the tangent at this iteration? */
static int jamfe__reuse_tangent(const jamfe__reuse *p, int factored, int it)
{
    if (!factored) return 1;
    if (p->keep) return p->newton;
    return !p->confirm || it == 0; /* CONFIRM: the residual first, the tangent once it is wanted */
}

/* After a step with kept factors, at residual rn: 0 go on with them,
   1 assemble the tangent here and continue with Newton, -1 give up (the
   increment is repeated with full Newton). */
static int jamfe__reuse_verdict(jamfe__reuse *p, double rn, double fref)
{
    if (!(rn > JAMFE__KEEP_CONTRACT * p->r_step || ++p->n_chord > JAMFE__KEEP_STEPS)) return 0;
    if (rn > JAMFE__KEEP_NEAR * fref) return -1;
    p->newton = 1;
    return 1;
}

/* Across increments: the Newton mode of the next increment (full for a
   while after kept factors failed), and the bookkeeping of a failure or a
   success of kept factors. */
static int jamfe__reuse_mode(jamfe__work *w, int newton)
{
    if (newton == JAMFE_NEWTON_KEEP && w->keep_wait > 0) {
        w->keep_wait--;
        return JAMFE_NEWTON_FULL;
    }
    return newton;
}

static void jamfe__reuse_failed(jamfe__work *w)
{
    w->keep_backoff = w->keep_backoff > 0 ? (w->keep_backoff < JAMFE__KEEP_BACKOFF ? 2 * w->keep_backoff
                                                                                   : JAMFE__KEEP_BACKOFF)
                                          : 1;
    w->keep_wait = w->keep_backoff;
}

/* Force scale of the convergence test: internal/reaction forces, applied
   nodal loads and the virtual points' loads V0 P. */
static double jamfe__fref(const jamfe_model *m, const jamfe__work *w, const jamfe_state *s)
{
    int nn = m->mesh.n_nodes, c, k;
    double fref, fe = 0.0, fp = 0.0;
    for (c = 0; c < 3 * nn; c++) fe += s->f[c] * s->f[c];
    for (k = 0; k < 9; k++) fp += m->V0 * m->V0 * s->P[k] * s->P[k];
    fref = jamfe__norm(w->fint, 3 * nn);
    fref = sqrt(fref * fref + fe + fp + jamfe__norm(w->fH, 9) * jamfe__norm(w->fH, 9));
    if (fref < JAMFE__FREF_MIN * m->mat.E * m->lchar * m->lchar) fref = JAMFE__FREF_MIN * m->mat.E * m->lchar * m->lchar;
    return fref;
}

/* Displacement scale: |u - u_n| (H scaled by l), bounded below; *unorm = |u|. */
static double jamfe__uref(const jamfe_model *m, const jamfe__work *w, const jamfe_state *s, const double Hn[9],
                          double *unorm)
{
    int nn = m->mesh.n_nodes, c, k;
    double du = 0.0, tot = 0.0, uref;
    for (c = 0; c < 3 * nn; c++) {
        double d = s->u[c] - w->ubak[c];
        du += d * d;
        tot += s->u[c] * s->u[c];
    }
    for (k = 0; k < 9; k++) {
        double d = (s->H[k] - Hn[k]) * m->lchar;
        du += d * d;
    }
    uref = sqrt(du);
    *unorm = sqrt(tot);
    if (uref < JAMFE__UREF_REL * *unorm) uref = JAMFE__UREF_REL * *unorm;
    if (uref < JAMFE__UREF_ABS * m->lchar) uref = JAMFE__UREF_ABS * m->lchar;
    return uref;
}

/* Solve K dx = -R (factorising first when want_K), timed; with AUTO, a
   sparse factorisation slower than LAPACK's switches the solver until the
   next numbering (3D cells with wide separators). */
static jamfe_result jamfe__newton_solve(jamfe_model *m, const jamfe_solver_opts *o, jamfe_solver_stats *st, int want_K)
{
    jamfe__work *w = (jamfe__work *)m->work;
    int c, nt = w->n_eq + w->nb;
    jamfe_result res;
    for (c = 0; c < nt; c++) w->dx[c] = -w->R[c];
    res = want_K ? jamfe__factor(m, o, st) : JAMFE_OK;
    if (res == JAMFE_OK) {
        double t = jamfe__now(o);
        res = jamfe_linsys_resolve(&w->ls, w->dx);
        if (st) {
            st->t_factor_solve += jamfe__now(o) - t;
            st->n_resolve += !want_K;
        }
    }
    if (res == JAMFE_OK && want_K && w->req_kind == JAMFE_LINSOLVE_AUTO && w->kind == JAMFE_LINSOLVE_SPARSE) {
        int k2;
        w->sparse_flops = w->ls.flops;
        k2 = jamfe__auto_kind(w->n_eq, w->nb, w->kl, w->sparse_flops);
        if (k2 != JAMFE_LINSOLVE_SPARSE) {
            jamfe_linsys_free(&w->ls);
            w->kind = k2;
            res = jamfe_linsys_init(&w->ls, w->n_eq, w->nb, k2, w->kl, w->ku, NULL);
        }
    }
    return res;
}

/* One increment to lambda: the Newton iteration. On failure the state is
   garbage (the caller restores it) and why[] says what went wrong; *iters
   = 0 on a failure of the very first factorisation. extrapolate: with kept
   factors, the free unknowns start along the last increment. */
static jamfe_result jamfe__increment(jamfe_model *m, jamfe_state *s, double lambda,
                                     const jamfe_solver_opts *o, jamfe_solver_stats *st,
                                     int inc, int *iters, char *why, size_t wl, int extrapolate)
{
    jamfe__work *w = (jamfe__work *)m->work;
    int nn = m->mesh.n_nodes, nt = w->n_eq + w->nb, c, k, it;
    double dH[9], Hn[9], r0 = 0.0, dnorm = 0.0, rprev = 1e300, rlast = 1e300;
    int chord = 0; /* the last correction came from kept factors */
    int confirming = 0; /* the last correction confirmed a Newton step with its factors (CONFIRM) */
    jamfe__reuse pol = {0, 0, 0, 0, 1e300};
    jamfe_result res;
    int n_half = 0;                   /* line search: halvings of the last Newton step */
    double alpha = 1.0, r_step = 1e300, dnorm_full = 0.0; /* its length as a fraction, |R| before it, |du| */
    pol.keep = o->newton == JAMFE_NEWTON_KEEP;
    pol.confirm = o->newton == JAMFE__NEWTON_CONFIRM;
    /* the prescribed increments (displacements, F) and the loads at lambda */
    for (c = 0; c < 3 * nn; c++) {
        w->dup[c] = m->fixed[c] ? m->u0[c] + lambda * (m->u_end[c] - m->u0[c]) - s->u[c] : 0.0;
        s->f[c] = m->f0[c] + lambda * (m->f_end[c] - m->f0[c]);
    }
    for (k = 0; k < 9; k++) {
        dH[k] = m->H_fixed[k] ? m->H0[k] + lambda * (m->H_end[k] - m->H0[k]) - s->H[k] : 0.0;
        s->P[k] = m->P0[k] + lambda * (m->P_end[k] - m->P0[k]);
        Hn[k] = s->H[k];
    }
    *iters = 0;
    w->it_near = -1;
    jamfe__contact_reset_hints(m); /* facet hints live within one increment: reproducible */
    /* KEEP: the tangent the last converged increment assembled at its end,
       not yet factorised (a failure leaves no factors: assembled below) */
    if (!pol.keep || (!w->ls.factored && w->K_end && jamfe__factor(m, o, st) != JAMFE_OK)) w->ls.factored = 0;
    w->K_end = 0;
    for (it = 0;; it++) {
        double rn, fref, uref, unorm;
        int conv, floor, want_K = it < o->max_iter && jamfe__reuse_tangent(&pol, w->ls.factored, it);
        /* the predictor: with a fresh tangent, its linear part K_fp du_p is
           assembled at u_n (element by element); with kept factors the
           prescribed increments are applied first and the residual at
           u_n + du_p, which contains K_fp du_p to first order, drives the
           first correction (no element tangents needed) */
        int linear_pred = it == 0 && want_K;
        if (it == 0 && !linear_pred) {
            /* and the free unknowns continue along the last increment, scaled
               to this one (a predictor only: the convergence test is the same) */
            double a = extrapolate && w->v_state == s && w->v_lambda == s->lambda ? (lambda - s->lambda) / w->v_dl : 0.0;
            for (c = 0; c < 3 * nn; c++) s->u[c] += m->fixed[c] ? w->dup[c] : a * w->v[c];
            for (k = 0; k < 9; k++) s->H[k] += m->H_fixed[k] ? dH[k] : a * w->vH[k];
        }
        res = jamfe__assemble_timed(m, s, want_K, linear_pred ? dH : NULL, o, st, why, wl);
        rn = res == JAMFE_OK && nt > 0 ? jamfe__norm(w->R, nt) : 0.0;
        if (o->line_search == JAMFE_LINE_SEARCH_ON && it > 0 && !chord && !confirming && n_half >= 0 &&
            (res == JAMFE_ERR_INVERTED || (res == JAMFE_OK && rn > r_step))) {
            /* the line search: a Newton step that raised |R| (or inverted an
               element) is halved, and the residual taken again there; when
               no halving helps, the whole step is taken after all (a contact
               that must switch before |R| can fall). Not after kept factors
               (they contract slowly by design) nor after a confirmation (its
               correction is round-off: halving it cannot lower |R|) */
            double back = n_half < JAMFE__LS_HALVINGS ? 0.5 * alpha : alpha - 1.0;
            for (c = 0; c < 3 * nn; c++)
                if (w->eq[c] >= 0) s->u[c] -= back * w->dx[w->eq[c]];
            for (k = 0; k < 9; k++)
                if (w->heq[k] >= 0) s->H[k] -= back * w->dx[w->n_eq + w->heq[k]];
            alpha -= back;
            dnorm = alpha * dnorm_full;
            n_half = n_half < JAMFE__LS_HALVINGS ? n_half + 1 : -1; /* -1: given up, the whole step stands */
            if (st) st->n_backtrack++;
            if (o->log) fprintf(o->log, "  inc %d lambda %.9g iter %d  line search: step x %.4g\n", inc, lambda, it, alpha);
            it--; /* the same iteration, at the shorter step */
            continue;
        }
        if (res != JAMFE_OK) return res;
        w->K_end = want_K; /* should the increment converge here, a tangent at its end state */
        if (linear_pred) { /* the predictor has been assembled: apply du_p */
            for (c = 0; c < 3 * nn; c++) s->u[c] += w->dup[c];
            for (k = 0; k < 9; k++) s->H[k] += dH[k];
        }
        fref = jamfe__fref(m, w, s);
        if (!isfinite(rn)) {
            snprintf(why, wl, "non-finite residual at iteration %d", it);
            return JAMFE_ERR_CONVERGENCE;
        }
        if (it == 0) r0 = rn;
        if (it > 0) rprev = rlast; /* the residual one iteration back (at iteration 1, the predictor's) */
        rlast = rn;
        if (it > 0 || nt == 0) {
            uref = jamfe__uref(m, w, s, Hn, &unorm);
            if (o->log)
                fprintf(o->log, "  inc %d lambda %.9g iter %d  |R|/f_ref %.3e  |du|/|Du| %.3e%s\n", inc,
                        lambda, it, rn / fref, dnorm / uref, chord ? "  (kept LU)" : confirming ? "  (confirmed)" : "");
            if (st) st->last_residual = rn / fref;
            if (w->it_near < 0 && rn <= JAMFE__NEAR * fref) w->it_near = it;
            /* converged; or stalled at round-off: the residual is small and
               has stopped falling, and the correction no longer changes u in
               its last digits. While |R| falls, the digits it gains are the
               solution's: stopping at the first tiny correction instead left
               the answer dependent on the iteration path (keep vs full) to
               1e-6. Kept factors converge slowest in the soft modes (sliding
               rows, turning fibres), which a small residual does not show:
               their round-off test measures the correction against the
               increment, not u. */
            if (chord)
                conv = (rn <= JAMFE__KEEP_RTOL * o->rtol * fref && dnorm <= o->utol * uref) ||
                       (dnorm <= JAMFE__DU_ROUNDOFF * uref && rn <= JAMFE__R_ROUNDOFF * fref && rn > JAMFE__KEEP_CONTRACT * rprev);
            else
                conv = nt == 0 || (rn <= o->rtol * fref && dnorm <= o->utol * uref) ||
                       (dnorm <= JAMFE__DU_ROUNDOFF * unorm && rn <= JAMFE__R_ROUNDOFF * fref && rn > JAMFE__FLOOR_STALL * rprev);
            /* the contact switching floor: a small residual that has stopped
               falling comes from slaves flipping between stick and slip or
               between facets at an edge; the state is accepted and the floor
               reported (after a Newton step only: a step with kept factors
               contracts slowly by design) */
            floor = !conv && m->n_slaves > 0 && it >= JAMFE__FLOOR_ITER && !chord && rn <= JAMFE__FLOOR_R * fref &&
                    rn > JAMFE__FLOOR_STALL * rprev;
            if (conv || floor) {
                if (floor && st && rn / fref > st->worst_accepted) st->worst_accepted = rn / fref;
                *iters = it;
                return JAMFE_OK;
            }
            if (it >= o->max_iter) {
                snprintf(why, wl, "no convergence in %d iterations (|R|/f_ref = %.3e)", it, rn / fref);
                jamfe__contact_switching(m, why, wl);
                return JAMFE_ERR_CONVERGENCE;
            }
            if (rn > JAMFE__DIVERGED * (r0 > fref ? r0 : fref)) {
                snprintf(why, wl, "residual diverged at iteration %d (|R|/f_ref = %.3e)", it, rn / fref);
                jamfe__contact_switching(m, why, wl);
                return JAMFE_ERR_CONVERGENCE;
            }
            if (!want_K && pol.confirm) {
                /* a Newton step that brought |R| from far to the floor's
                   neighbourhood is followed by one that only confirms it:
                   the factors of that step give the same small correction
                   (the tangent has not changed in any digit that matters);
                   after a confirmation that did not converge, Newton */
                int confirm = !confirming && rn <= JAMFE__NEAR * fref && rn <= JAMFE__CONFIRM_CONTRACT * rprev;
                if (!confirm) {
                    want_K = 1;
                    res = jamfe__assemble_timed(m, s, 1, NULL, o, st, why, wl);
                    if (res != JAMFE_OK) return res;
                }
            } else if (!want_K) {
                int v = jamfe__reuse_verdict(&pol, rn, fref);
                if (v < 0) {
                    snprintf(why, wl, "the kept factorisation did not contract the residual at iteration %d (|R|/f_ref = %.3e)",
                             it, rn / fref);
                    jamfe__contact_switching(m, why, wl);
                    return JAMFE_ERR_CONVERGENCE;
                }
                if (v > 0) { /* Newton from here: the tangent at this state (the same residual) */
                    want_K = 1;
                    res = jamfe__assemble_timed(m, s, 1, NULL, o, st, why, wl);
                    if (res != JAMFE_OK) return res;
                    w->K_end = 1;
                }
            }
        }
        pol.r_step = r_step = rn;
        alpha = 1.0;
        n_half = 0;
        res = jamfe__newton_solve(m, o, st, want_K);
        chord = !want_K && pol.keep;
        confirming = !want_K && pol.confirm;
        if (res != JAMFE_OK) {
            snprintf(why, wl, "linear solve at iteration %d: %s%s", it, jamfe_result_string(res),
                     res == JAMFE_ERR_SINGULAR ? " (an unconstrained rigid-body mode?)" : "");
            if (it > 0) jamfe__contact_switching(m, why, wl);
            *iters = it;
            return res;
        }
        for (c = 0; c < 3 * nn; c++)
            if (w->eq[c] >= 0) s->u[c] += w->dx[w->eq[c]];
        for (k = 0; k < 9; k++)
            if (w->heq[k] >= 0) s->H[k] += w->dx[w->n_eq + w->heq[k]];
        dnorm = 0.0;
        for (c = 0; c < w->n_eq; c++) dnorm += w->dx[c] * w->dx[c];
        for (c = w->n_eq; c < nt; c++) dnorm += w->dx[c] * w->dx[c] * m->lchar * m->lchar;
        dnorm = dnorm_full = sqrt(dnorm);
        if (st) st->iterations++;
    }
}

/* Back to the increment's start: u from w->ubak, f, H, P from the copies. */
static void jamfe__restore(const jamfe__work *w, jamfe_state *s, size_t n3, const double *fb, const double Hb[9],
                           const double Pb[9])
{
    memcpy(s->u, w->ubak, sizeof(double) * n3);
    memcpy(s->f, fb, sizeof(double) * n3);
    memcpy(s->H, Hb, sizeof(double) * 9);
    memcpy(s->P, Pb, sizeof(double) * 9);
}

JAMFE_API jamfe_result jamfe_solve_to(jamfe_model *m, jamfe_state *s, double lambda_end,
                                      const jamfe_solver_opts *opts, jamfe_solver_stats *stats)
{
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe_solver_opts o;
    jamfe_solver_stats dummy = {0};
    jamfe_solver_stats *st = stats ? stats : &dummy;
    size_t n3 = 3 * (size_t)m->mesh.n_nodes;
    double t0, tc0, Hb[9], Pb[9], *fb;
    int steps = 0, newton, k;
    size_t c;
    jamfe_result r = JAMFE_OK;
    char why[320];
    jamfe__defaults(opts, &o);
    newton = o.newton;
    t0 = jamfe__now(&o);
    w->clock = o.clock;
    tc0 = w->t_contact;
    if (!(lambda_end <= 1.0) || !(lambda_end >= s->lambda))
        return jamfe__fail(m, JAMFE_ERR_ARG, "lambda_end %g outside [lambda = %g, 1]", lambda_end, s->lambda);
    if (w->dirty || w->req_kind != o.linsolver) {
        r = jamfe__number(m, &o);
        if (r != JAMFE_OK) return jamfe__fail(m, r, "numbering the unknowns: %s", jamfe_result_string(r));
    }
    st->n_eq = w->n_eq;
    st->n_border = w->nb;
    st->kl = w->kl; /* the ordering's band (also when the solver is dense or sparse) */
    st->ku = w->ku;
    st->kind = w->kind;
    fb = (double *)jamfe__calloc(n3, sizeof(double));
    if (!fb) return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    if (!(s->dlambda > 0)) s->dlambda = 1.0 / o.n_inc;
    if (s->dlambda > o.dlam_max) s->dlambda = o.dlam_max;
    while (s->lambda < lambda_end) {
        double dl = s->dlambda, target;
        int its = 0, its_aug = 0, truncated = 0, resolves0 = st->n_resolve, near;
        if (s->lambda + dl >= lambda_end - JAMFE__LAMBDA_TOL * dl) {
            dl = lambda_end - s->lambda;
            truncated = 1;
        }
        target = truncated ? lambda_end : s->lambda + dl;
        if (++steps > o.max_inc) {
            r = jamfe__fail(m, JAMFE_ERR_CONVERGENCE, "more than %d increments before lambda = %g",
                            o.max_inc, lambda_end);
            break;
        }
        memcpy(w->ubak, s->u, sizeof(double) * n3);
        memcpy(fb, s->f, sizeof(double) * n3);
        memcpy(Hb, s->H, sizeof Hb);
        memcpy(Pb, s->P, sizeof Pb);
        o.newton = jamfe__reuse_mode(w, newton);
        r = jamfe__increment(m, s, target, &o, st, st->increments + 1, &its, why, sizeof why, 1);
        if (r != JAMFE_OK && o.newton == JAMFE_NEWTON_KEEP &&
            (r == JAMFE_ERR_CONVERGENCE || r == JAMFE_ERR_SINGULAR || r == JAMFE_ERR_INVERTED)) {
            /* kept factors can lead the iterates where full Newton would not
               go (contacts opened: a singular tangent): the same increment
               once more with a tangent at every iteration before cutting back */
            if (o.log) fprintf(o.log, "  retry with full Newton at lambda %.9g: %s\n", s->lambda, why);
            jamfe__restore(w, s, n3, fb, Hb, Pb);
            w->K_end = 0;
            jamfe__reuse_failed(w);
            o.newton = JAMFE_NEWTON_FULL;
            r = jamfe__increment(m, s, target, &o, st, st->increments + 1, &its, why, sizeof why, 0);
        } else if (r == JAMFE_OK && o.newton == JAMFE_NEWTON_KEEP) {
            w->keep_backoff = 0;
        }
        o.newton = newton;
        near = w->it_near; /* (before the repeats of the exact laws) */
        if (r == JAMFE_OK && m->n_slaves > 0 &&
            (m->copt.friction == JAMFE_FRICTION_EXACT || m->copt.normal == JAMFE_NORMAL_EXACT)) {
            /* exact stick or normal contact (augmented Lagrangian, Uzawa):
               the multipliers take the converged tractions and Newton is
               repeated until they no longer change (S13 jamfe__contact_augment) */
            int aug, it2 = 0;
            double slip_prev = HUGE_VAL;
            for (aug = 0; aug < JAMFE__AUG_MAX && r == JAMFE_OK; aug++) {
                if (jamfe__contact_augment(m, s, &slip_prev)) break;
                r = jamfe__increment(m, s, target, &o, st, st->increments + 1, &it2, why, sizeof why, 0);
                its_aug += it2; /* (not counted for the increment size: a cost of the law, not of the step) */
            }
            if (r == JAMFE_OK && aug == JAMFE__AUG_MAX) {
                snprintf(why, sizeof why, "augmented Lagrangian: the multipliers did not settle in %d updates",
                         JAMFE__AUG_MAX);
                r = JAMFE_ERR_CONVERGENCE;
            }
        }
        if (r == JAMFE_OK && m->n_slaves > 0) {
            /* a converged state is an answer only if no body is inside
               another: a slave that no contact holds (its projection failed,
               or it lies beyond any facet that faces it) lets Newton converge
               to interpenetrated states (docs/theory.md 6.8) */
            int nd, bd;
            double d = jamfe__overlap(m, s, &nd, &bd, NULL);
            if (d > JAMFE_OVERLAP_MAX * m->h_contact) {
                snprintf(why, sizeof why, "interpenetration: node %d lies %.3g h_contact inside body %d", nd,
                         d / m->h_contact, bd);
                r = JAMFE_ERR_CONVERGENCE;
            }
        }
        if (r == JAMFE_OK) {
            for (c = 0; c < n3; c++) w->v[c] = s->u[c] - w->ubak[c];
            for (k = 0; k < 9; k++) w->vH[k] = s->H[k] - Hb[k];
            w->v_dl = target - s->lambda;
            w->v_lambda = target;
            w->v_state = s;
            s->lambda = target;
            st->increments++;
            jamfe__contact_commit(m, s); /* friction history: the return map's anchors */
            if (its + its_aug > st->max_iter_inc) st->max_iter_inc = its + its_aug;
            if (!truncated || dl >= s->dlambda) {
                int effort = near >= 0 ? near : its;
                if (effort <= (st->n_resolve > resolves0 ? JAMFE__EASY_KEPT : JAMFE__EASY)) s->dlambda = dl * JAMFE__GROW;
                else if (effort >= JAMFE__HARD) s->dlambda = dl * JAMFE__SHRINK;
                if (s->dlambda > o.dlam_max) s->dlambda = o.dlam_max;
            }
            continue;
        }
        jamfe__restore(w, s, n3, fb, Hb, Pb);
        if (r == JAMFE_ERR_SINGULAR && its == 0) { /* the converged tangent itself: no cure */
            r = jamfe__fail(m, r, "at lambda = %.9g: %s", s->lambda, why);
            break;
        }
        if (r == JAMFE_ERR_ARG || r == JAMFE_ERR_ALLOC || r == JAMFE_ERR_LAPACK) {
            r = jamfe__fail(m, r, "at lambda = %.9g: %s", s->lambda, why);
            break;
        }
        st->cutbacks++;
        w->ls.factored = w->K_end = 0; /* factors of a state that failed: the retry starts from its tangent */
        w->v_state = NULL;             /* and from u_n */
        if (o.log) fprintf(o.log, "  cutback at lambda %.9g (increment %.3g): %s\n", s->lambda, dl, why);
        s->dlambda = JAMFE__CUTBACK * dl;
        if (s->dlambda < o.dlam_min) {
            r = jamfe__fail(m, JAMFE_ERR_CONVERGENCE,
                            "stopped at lambda = %.9g: increment fell below %g (%s)", s->lambda,
                            o.dlam_min, why);
            break;
        }
        r = JAMFE_OK;
    }
    JAMFE_FREE(fb);
    st->t_total += jamfe__now(&o) - t0;
    st->t_contact += w->t_contact - tc0;
    st->kind_end = w->kind; /* contact may have widened the band or AUTO changed the solver */
    st->kl_end = w->kl;
    return r;
}

JAMFE_API jamfe_result jamfe_solve(jamfe_model *m, jamfe_state *s, const jamfe_solver_opts *opts,
                                   jamfe_solver_stats *stats)
{
    return jamfe_solve_to(m, s, 1.0, opts, stats);
}


/* ========================================================================
   [S10] Periodic cell: lattice pairing, virtual-point F, homogenised stress
   Theory (paper Eq. 1; docs/theory.md, "Periodic cell"): with lattice vectors a_k (columns of
   A) a node on the "+" face of direction k sits one period from a node on
   the "-" face. In fractional coordinates xi = A^-1 X the cell spans
   [lo_k, lo_k + 1]; a node with xi_k = lo_k + 1 (within tol) is shifted by
   -a_k, and a node on an edge or a corner by the sum of its shifts, so each
   dependent node reaches its independent partner r in one step (never a
   chain through another dependent node: the corner/edge pitfall). Then
       u_n = u_r + H (X_n - X_r),   X_n - X_r = sum_k s_k a_k,  s_k in {0,1},
   which is Eq. (1). The 9 components of H = F - I are the virtual points'
   DOFs: virtual point j carries the vector H e_j (column j of H), and its
   reaction component i is fH_ij = sum_n f_n,i D_n,j.
   The virtual work of the internal forces is fint . du + fH : dH; at
   equilibrium fint = 0 on free nodes, so
       s = P = (1/V0) dW/dF = fH / V0,   V0 = |det A|  (gaps included),
   exactly, for any mesh: that is why H itself (not a displacement of
   virtual nodes scaled by a length) is the unknown.
   ======================================================================== */
/* Contact surfaces: the exterior faces of the mesh (faces of one element
   only) that do not lie in a plane of the cell boundary. Faces use the
   outward node order of the C3D8 element, so the facet normal
   (x1 - x0) x (x3 - x0) points out of its body. */
typedef struct jamfe__face {
    int key[4], e, f;
} jamfe__face;

static int jamfe__facecmp(const void *pa, const void *pb)
{
    const jamfe__face *a = (const jamfe__face *)pa, *b = (const jamfe__face *)pb;
    int i;
    for (i = 0; i < 4; i++)
        if (a->key[i] != b->key[i]) return a->key[i] < b->key[i] ? -1 : 1;
    return 0;
}

static const int jamfe__hexface[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                         {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

static jamfe_result jamfe__surfaces(jamfe_model *m, const double *xi, const double lo[3], const double ftol[3])
{
    int ne = m->mesh.n_hex, i, j, k, nf = 0, cnt = 0;
    jamfe__face *F = (jamfe__face *)jamfe__calloc(6 * (size_t)ne, sizeof *F);
    if (!F) return JAMFE_ERR_ALLOC;
    for (i = 0; i < ne; i++)
        for (j = 0; j < 6; j++) {
            jamfe__face *f = F + nf++;
            for (k = 0; k < 4; k++) f->key[k] = m->mesh.hex[8 * i + jamfe__hexface[j][k]];
            for (k = 1; k < 4; k++) { /* sort the key */
                int x = f->key[k], q = k - 1;
                while (q >= 0 && f->key[q] > x) {
                    f->key[q + 1] = f->key[q];
                    q--;
                }
                f->key[q + 1] = x;
            }
            f->e = i;
            f->f = j;
        }
    qsort(F, (size_t)nf, sizeof *F, jamfe__facecmp);
    JAMFE_FREE(m->facet);
    JAMFE_FREE(m->facet_body);
    JAMFE_FREE(m->facet_hex);
    m->facet = (int *)jamfe__calloc(4 * (size_t)nf, sizeof(int));
    m->facet_body = (int *)jamfe__calloc((size_t)nf, sizeof(int));
    m->facet_hex = (int *)jamfe__calloc(2 * (size_t)nf, sizeof(int));
    if (!m->facet || !m->facet_body || !m->facet_hex) {
        JAMFE_FREE(F);
        return JAMFE_ERR_ALLOC;
    }
    for (i = 0; i < nf; i = j) {
        int on_plane = 0, d;
        for (j = i + 1; j < nf && jamfe__facecmp(F + i, F + j) == 0; j++) {
        }
        if (j - i != 1) continue; /* shared by two elements: interior */
        for (d = 0; d < 3 && !on_plane; d++) {
            int lo_all = 1, hi_all = 1;
            for (k = 0; k < 4; k++) {
                double x = xi[3 * (size_t)F[i].key[k] + d];
                lo_all &= fabs(x - lo[d]) <= ftol[d];
                hi_all &= fabs(x - lo[d] - 1.0) <= ftol[d];
            }
            on_plane = lo_all || hi_all;
        }
        if (on_plane) continue;
        for (k = 0; k < 4; k++) m->facet[4 * cnt + k] = m->mesh.hex[8 * F[i].e + jamfe__hexface[F[i].f][k]];
        m->facet_hex[2 * cnt] = F[i].e;
        m->facet_hex[2 * cnt + 1] = F[i].f;
        m->facet_body[cnt++] = m->mesh.body[F[i].e];
    }
    m->n_facets = cnt;
    JAMFE_FREE(F);
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_periodic(jamfe_model *m, const double A[9], double tol)
{
    const double *X = m->mesh.X;
    int nn = m->mesh.n_nodes, n, k, i, nbk[3], nbuck, *start = NULL, *list = NULL;
    double det = jamfe__det3(A), Ai[9], lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    double ftol[3], bmin[3] = {1e300, 1e300, 1e300}, bmax[3] = {-1e300, -1e300, -1e300}, bs, *xi = NULL;
    double len[3];
    jamfe_result r = JAMFE_OK;
    for (k = 0; k < 3; k++) len[k] = sqrt(A[k] * A[k] + A[3 + k] * A[3 + k] + A[6 + k] * A[6 + k]);
    if (!(fabs(det) > 1e-12 * len[0] * len[1] * len[2]))
        return jamfe__fail(m, JAMFE_ERR_ARG, "singular lattice: det A = %g for lattice vectors of length %g, %g, %g",
                           det, len[0], len[1], len[2]);
    if (!(tol > 0)) tol = 1e-6 * m->lchar;
    jamfe__inv3(A, det, Ai);
    for (k = 0; k < 3; k++) { /* fractional tolerance: tol over the cell height along a_k */
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double c0 = A[3 * 1 + a] * A[3 * 2 + b] - A[3 * 2 + a] * A[3 * 1 + b];
        double c1 = A[3 * 2 + a] * A[b] - A[a] * A[3 * 2 + b];
        double c2 = A[a] * A[3 * 1 + b] - A[3 * 1 + a] * A[b];
        ftol[k] = tol * sqrt(c0 * c0 + c1 * c1 + c2 * c2) / fabs(det);
    }
    xi = (double *)jamfe__calloc(3 * (size_t)nn, sizeof(double));
    if (!xi) return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    for (n = 0; n < nn; n++)
        for (k = 0; k < 3; k++) {
            const double *x = X + 3 * (size_t)n;
            xi[3 * n + k] = Ai[3 * k] * x[0] + Ai[3 * k + 1] * x[1] + Ai[3 * k + 2] * x[2];
            if (xi[3 * n + k] < lo[k]) lo[k] = xi[3 * n + k];
            if (xi[3 * n + k] > hi[k]) hi[k] = xi[3 * n + k];
            if (x[k] < bmin[k]) bmin[k] = x[k];
            if (x[k] > bmax[k]) bmax[k] = x[k];
        }
    for (k = 0; k < 3; k++)
        if (fabs(hi[k] - lo[k] - 1.0) > ftol[k]) {
            r = jamfe__fail(m, JAMFE_ERR_MESH, "the mesh spans %.9g periods along lattice vector a%d, not 1: "
                            "mesh and lattice do not match", hi[k] - lo[k], k + 1);
            goto done;
        }
    /* bucket grid over the bounding box for the partner search */
    bs = m->lchar > 4 * tol ? m->lchar : 4 * tol;
    nbuck = 1;
    for (k = 0; k < 3; k++) {
        nbk[k] = (int)((bmax[k] - bmin[k]) / bs) + 1;
        if (nbk[k] > 1024) nbk[k] = 1024;
        nbuck *= nbk[k];
    }
    start = (int *)jamfe__calloc((size_t)nbuck + 1, sizeof(int));
    list = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    if (!start || !list) {
        r = jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
        goto done;
    }
#define JAMFE__BUCKET(x, c) ((int)fmin(fmax(((x) - bmin[c]) / (bmax[c] - bmin[c] + 1e-300) * nbk[c], 0.0), nbk[c] - 1.0))
    for (n = 0; n < nn; n++) {
        const double *x = X + 3 * (size_t)n;
        start[JAMFE__BUCKET(x[0], 0) + nbk[0] * (JAMFE__BUCKET(x[1], 1) + nbk[1] * JAMFE__BUCKET(x[2], 2)) + 1]++;
    }
    for (i = 0; i < nbuck; i++) start[i + 1] += start[i];
    {
        int *fill = (int *)jamfe__calloc((size_t)nbuck, sizeof(int));
        if (!fill) {
            r = jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
            goto done;
        }
        for (n = 0; n < nn; n++) {
            const double *x = X + 3 * (size_t)n;
            int b = JAMFE__BUCKET(x[0], 0) + nbk[0] * (JAMFE__BUCKET(x[1], 1) + nbk[1] * JAMFE__BUCKET(x[2], 2));
            list[start[b] + fill[b]++] = n;
        }
        JAMFE_FREE(fill);
    }
    for (n = 0; n < nn; n++) {
        double t[3], best = tol;
        int sft[3], b0[3], b1[3], bx, by, bz, found = -1, dep = 0;
        for (k = 0; k < 3; k++) {
            sft[k] = xi[3 * n + k] > lo[k] + 1.0 - ftol[k];
            dep |= sft[k];
        }
        m->rep[n] = n;
        if (!dep) continue;
        for (i = 0; i < 3; i++)
            t[i] = X[3 * (size_t)n + i] - sft[0] * A[3 * i] - sft[1] * A[3 * i + 1] - sft[2] * A[3 * i + 2];
        for (k = 0; k < 3; k++) {
            b0[k] = JAMFE__BUCKET(t[k] - tol, k);
            b1[k] = JAMFE__BUCKET(t[k] + tol, k);
        }
        for (bz = b0[2]; bz <= b1[2]; bz++)
            for (by = b0[1]; by <= b1[1]; by++)
                for (bx = b0[0]; bx <= b1[0]; bx++) {
                    int b = bx + nbk[0] * (by + nbk[1] * bz), q;
                    for (q = start[b]; q < start[b + 1]; q++) {
                        const double *y = X + 3 * (size_t)list[q];
                        double d = sqrt((y[0] - t[0]) * (y[0] - t[0]) + (y[1] - t[1]) * (y[1] - t[1]) +
                                        (y[2] - t[2]) * (y[2] - t[2]));
                        if (d <= best) {
                            best = d;
                            found = list[q];
                        }
                    }
                }
        if (found < 0) {
            r = jamfe__fail(m, JAMFE_ERR_MESH,
                            "the mesh is not periodic: node %d at (%.9g, %.9g, %.9g) has no partner at "
                            "(%.9g, %.9g, %.9g) within %.3g",
                            n, X[3 * (size_t)n], X[3 * (size_t)n + 1], X[3 * (size_t)n + 2], t[0], t[1], t[2], tol);
            goto done;
        }
        m->rep[n] = found;
    }
#undef JAMFE__BUCKET
    for (n = 0; n < nn; n++)
        for (k = 0; k < 3; k++) {
            m->tie[3 * n + k] = m->rep[n];
            if (m->rep[n] != n) m->fixed[3 * n + k] = 0;
        }
    for (k = 0; k < 9; k++) m->H_fixed[k] = 0;
    memcpy(m->A, A, sizeof m->A);
    m->V0 = fabs(det);
    m->periodic = 1;
    ((jamfe__work *)m->work)->mirror = ((jamfe__work *)m->work)->mirror_ok = -1;
    if (jamfe__surfaces(m, xi, lo, ftol) != JAMFE_OK) r = jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    ((jamfe__work *)m->work)->dirty = 1;
done:
    if (r != JAMFE_OK)
        for (n = 0; n < nn; n++) m->rep[n] = m->tie[3 * n] = m->tie[3 * n + 1] = m->tie[3 * n + 2] = n;
    JAMFE_FREE(xi);
    JAMFE_FREE(start);
    JAMFE_FREE(list);
    return r;
}

JAMFE_API jamfe_result jamfe_homogenised_stress(jamfe_model *m, const jamfe_state *s, double P[9])
{
    double fH[9];
    int k;
    jamfe_result r = jamfe_internal_force(m, s, NULL, fH, NULL);
    if (r != JAMFE_OK) return r;
    for (k = 0; k < 9; k++) P[k] = fH[k] / m->V0;
    return JAMFE_OK;
}

/* ========================================================================
   [S11] Load path: Step C, Step D, mirror-image branches, restart files
   Theory (paper section 2, Steps C and D; docs/conventions.md, "Load path"):
   Step C applies the nominal stress s^h = -p 1 literally, as a dead load on
   the virtual points: the force conjugate to H_ij is -p V0 delta_ij. The
   lower triangle of H is held at 0 (a rotation would otherwise be free:
   the energy is unchanged by F -> Q F) and one node holds the translation.
   Step D prescribes all of F = F^d . F^h with F^d = 1 + a e_i (x) e_j; as F
   is linear in a, ramping lambda in [0, 1] ramps F^d_ij - delta_ij = lambda a
   exactly. Reported stress: ds = s - s^C (docs/conventions.md, "Stress measure").
   ======================================================================== */
JAMFE_API int jamfe_mode_parse(const char *name)
{
    static const char ax[3] = {'x', 'y', 'z'};
    int i, j;
    if (!name || strlen(name) != 2) return -1;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (name[0] == ax[i] && name[1] == ax[j]) return 3 * i + j;
    return -1;
}

JAMFE_API const char *jamfe_mode_name(int mode)
{
    static const char *const names[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
    return mode >= 0 && mode < 9 ? names[mode] : "?";
}

static jamfe_result jamfe__pressurise_steps(jamfe_model *m, jamfe_state *s, double p, const jamfe_solver_opts *opts,
                                            jamfe_solver_stats *st, int phase);
static int jamfe__stepc_branch(jamfe_model *m, jamfe_state *s);

JAMFE_API jamfe_result jamfe_pressurise(jamfe_model *m, jamfe_state *s, double p, int anchor,
                                        const jamfe_solver_opts *opts, jamfe_solver_stats *st)
{
    jamfe_result r;
    int k;
    if (!m->periodic) return jamfe__fail(m, JAMFE_ERR_ARG, "pressurise: the model is not a periodic cell");
    if (!isfinite(p) || p < 0) return jamfe__fail(m, JAMFE_ERR_ARG, "pressure p must be finite and >= 0 (got %g)", p);
    if (anchor < 0 || anchor >= m->mesh.n_nodes || m->tie[3 * anchor] != anchor || m->tie[3 * anchor + 1] != anchor ||
        m->tie[3 * anchor + 2] != anchor)
        return jamfe__fail(m, JAMFE_ERR_ARG, "anchor node %d is not an independent node", anchor);
    for (k = 0; k < 3; k++) {
        r = jamfe_fix(m, anchor, k, s->u[3 * anchor + k]);
        if (r != JAMFE_OK) return r;
    }
    for (k = 0; k < m->n_locks; k++) {
        if (m->lock_master[k] >= 0) continue;
        r = jamfe_fix(m, m->lock_node[k], m->lock_comp[k], s->u[3 * m->lock_node[k] + m->lock_comp[k]]);
        if (r != JAMFE_OK) return r;
    }
    if (m->n_locks > 0) { /* locks: held (fix) or tied to their master through the map while the
           gaps close (C1), released before the dead load (C2), when the closed
           contacts hold the bodies; their springs stay */
        int *saved = (int *)jamfe__calloc(3 * (size_t)m->mesh.n_nodes, sizeof(int)), q;
        if (!saved) return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
        memcpy(saved, m->tie, sizeof(int) * 3 * (size_t)m->mesh.n_nodes);
        r = JAMFE_OK;
        for (k = 0; k < m->n_locks && r == JAMFE_OK; k++)
            if (m->lock_master[k] >= 0) r = jamfe_tie(m, m->lock_node[k], m->lock_comp[k], m->lock_master[k]);
        if (r == JAMFE_OK) r = jamfe__pressurise_steps(m, s, p, opts, st, 1);
        for (q = 0; q < m->mesh.n_nodes; q++) /* untie, keeping every node where the ties put it */
            for (k = 0; k < 3; k++)
                if (m->tie[3 * q + k] != saved[3 * q + k] && saved[3 * q + k] == q) {
                    double u[3];
                    jamfe_node_u(m, s, q, u);
                    s->u[3 * q + k] = u[k];
                }
        memcpy(m->tie, saved, sizeof(int) * 3 * (size_t)m->mesh.n_nodes);
        JAMFE_FREE(saved);
        for (k = 0; k < m->n_locks; k++)
            if (m->lock_master[k] < 0) jamfe_release(m, m->lock_node[k], m->lock_comp[k]);
        ((jamfe__work *)m->work)->dirty = 1;
        if (r != JAMFE_OK) return r;
    } else {
        r = jamfe__pressurise_steps(m, s, p, opts, st, 1);
        if (r != JAMFE_OK) return r;
    }
    r = jamfe__pressurise_steps(m, s, p, opts, st, 2);
    if (r != JAMFE_OK) return r;
    s->anchor = anchor;
    for (k = 0; k < 9; k++) s->Fh[k] = s->H[k] + (k % 4 == 0 ? 1.0 : 0.0);
    r = jamfe_homogenised_stress(m, s, s->sC);
    if (r != JAMFE_OK) return r;
    s->mirror = jamfe__stepc_branch(m, s); /* the branch rule (S11, "Mirror-image branches") */
    if (s->mirror > 0) { /* the reflected state's own stress (the reflected s^C, to rounding), searched
                              afresh: the facet hints are the computed state's */
        jamfe__contact_reset_hints(m);
        r = jamfe_homogenised_stress(m, s, s->sC);
    }
    return r;
}

/* Step C1 (phase 1: gap closure) or C2 (phase 2: dead load -p I).
   Both run in JAMFE__STEPC_INC equal increments (or the caller's, if more).
   The friction springs record the path of the pressurisation: a path set
   by where Newton happens to fail gave each solver its own Step C state
   (staggered R = 0: 2 increments with full Newton or LAPACK, 5 to 8 with
   UMFPACK and kept factors, whose xy plateaus then differed by 0.6 % of
   mu p). With equal steps that need no cutback, every solver follows one
   path. And always in full Newton: the staggered cells end these
   increments on the contact switching floor, where the state accepted
   depends on the iterations that reached it (kept factors and full Newton
   ended 4e-6 apart in F^h; docs/theory.md 7.2). */
#define JAMFE__STEPC_INC 10
static jamfe_result jamfe__pressurise_steps(jamfe_model *m, jamfe_state *s, double p, const jamfe_solver_opts *opts,
                                            jamfe_solver_stats *st, int phase)
{
    jamfe_result r;
    jamfe_solver_opts own, eq; /* full Newton (above) in the caller's steps (the C1' search), and in equal steps */
    int i, j, k;
    jamfe__defaults(opts, &own);
    own.newton = JAMFE__NEWTON_CONFIRM;
    eq = own;
    if (eq.n_inc < JAMFE__STEPC_INC) eq.n_inc = JAMFE__STEPC_INC;
    if (eq.dlam_max > 1.0 / eq.n_inc) eq.dlam_max = 1.0 / eq.n_inc;
    if (phase == 1) jamfe__contact_commit(m, s); /* anchors of the friction springs at the start */
    if (phase == 1 && (m->closure[0] != 0 || m->closure[1] != 0 || m->closure[2] != 0)) {
        /* C1: close the gaps under displacement control (the cell has no
           stiffness across an open gap, so force control would be singular),
           to a slight overclosure */
        for (k = 0; k < 9; k++) {
            m->H_fixed[k] = 1;
            m->H_end[k] = s->H[k] + (k % 4 == 0 ? m->closure[k / 4] : 0.0);
        }
        ((jamfe__work *)m->work)->dirty = 1;
        jamfe_step_begin(m, s);
        s->dlambda = 0.0; /* start at 1 / n_inc */
        r = jamfe_solve(m, s, &eq, st);
        if (r != JAMFE_OK) return r;
        r = jamfe_homogenised_stress(m, s, s->P);
        if (r != JAMFE_OK) return r;
        /* C1': where the nominal closure left a direction without contact
           (faceted curved surfaces, or rows that must rearrange, as in the
           staggered circular array), close further: steps growing by 1.5
           until the stress along it reaches -p/100, then bisect back while
           it exceeds -10 p. */
        for (k = 0; k < 3; k++) {
            double lo = s->H[4 * k], hi = 0, step = m->closure[k];
            int it, found = 0;
            jamfe_state back;
            if (m->closure[k] == 0 || !(p > 0) || s->P[4 * k] < -0.01 * p) continue;
            if (jamfe_state_init(&back, m) != JAMFE_OK) return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
            for (it = 0; it < 60; it++) {
                double target = found ? 0.5 * (lo + hi) : lo + step;
                jamfe_state_copy(&back, s);
                m->H_end[4 * k] = target;
                jamfe_step_begin(m, s);
                r = jamfe_solve(m, s, &own, st);
                if (r == JAMFE_OK) r = jamfe_homogenised_stress(m, s, s->P);
                if (r != JAMFE_OK || s->P[4 * k] < -10 * p) { /* too far: back off */
                    jamfe_state_copy(s, &back);
                    hi = target;
                    found = 1;
                    continue;
                }
                if (s->P[4 * k] < -0.01 * p) break; /* in contact */
                lo = target;
                if (found) continue;
                step *= 1.5;
                /* no step may carry a surface past the search radius (tunnelling) */
                if (fabs(step) * fabs(m->A[4 * k]) > 0.2 * m->h_contact) step = -0.2 * m->h_contact / fabs(m->A[4 * k]);
            }
            jamfe_state_free(&back);
            if (!(s->P[4 * k] < -0.01 * p))
                return jamfe__fail(m, JAMFE_ERR_CONVERGENCE, "Step C: no contact found along axis %d while closing the gaps", k);
        }
    }
    if (phase == 1) return JAMFE_OK;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            m->H_fixed[3 * i + j] = i > j; /* lower triangle held: no rotation */
            m->H_end[3 * i + j] = s->H[3 * i + j];
            m->P_end[3 * i + j] = i == j ? -p : 0.0;
        }
    ((jamfe__work *)m->work)->dirty = 1;
    jamfe_step_begin(m, s);
    s->dlambda = 0.0;
    return jamfe_solve(m, s, &eq, st);
}

JAMFE_API jamfe_result jamfe_mode_begin(jamfe_model *m, jamfe_state *s, int mode, double a)
{
    int i, j, k, mi = mode / 3, mj = mode % 3;
    if (!m->periodic) return jamfe__fail(m, JAMFE_ERR_ARG, "mode: the model is not a periodic cell");
    if (mode < 0 || mode > 8) return jamfe__fail(m, JAMFE_ERR_ARG, "unknown mode %d (0..8: xx, xy, ..., zz)", mode);
    if (!isfinite(a) || a <= -1.0)
        return jamfe__fail(m, JAMFE_ERR_ARG, "mode %s: strain %g must be finite and > -1", jamfe_mode_name(mode), a);
    if (s->anchor < 0 || s->anchor >= m->mesh.n_nodes)
        return jamfe__fail(m, JAMFE_ERR_ARG, "mode %s: the state has no Step C (run jamfe_pressurise first)",
                           jamfe_mode_name(mode));
    for (k = 0; k < 3; k++) jamfe_fix(m, s->anchor, k, s->u[3 * s->anchor + k]);
    for (k = 0; k < m->n_locks; k++)
        if (m->lock_master[k] < 0) jamfe_release(m, m->lock_node[k], m->lock_comp[k]);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            k = 3 * i + j;
            m->H_fixed[k] = 1;
            m->H_end[k] = s->Fh[k] - (i == j ? 1.0 : 0.0) + (i == mi ? a * s->Fh[3 * mj + j] : 0.0);
            m->P_end[k] = s->P[k];
        }
    ((jamfe__work *)m->work)->dirty = 1;
    jamfe_step_begin(m, s);
    s->dlambda = 0.0;
    return JAMFE_OK;
}

/* ---- Mirror-image branches ----
   A cell that maps onto itself under the reflection x_a -> -x_a (through
   the centre of its nodes' box, its lattice included), loaded by a mode
   whose component is even under it (i = a and j = a, or neither) from a
   Step C state that is even too, has with every solution path its mirror
   image: the components with exactly one index a change sign. Where the
   path breaks the symmetry (a buckling row, a rotating fibre), rounding
   picks the branch, and builds picked differently (square R = t in xx
   compression: s_xy = +-0.0012 mu p). The rule: the first component
   (in the order xx, xy, ..., zz) that some remaining reflection can
   change and that exceeds JAMFE__BRANCH_TOL x max(|ds|, mu p) is made
   positive, by reporting the mirror image of the computed state where it
   is negative; the reflections that change it are then spent, and later
   components are decided by the others. Below the tolerance the rows are
   as computed (their odd components are round-off). */
#define JAMFE__BRANCH_TOL 1e-7

static int jamfe__cmp_first(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

/* Is the point set P[n] (3 each) invariant under x_a -> 2 c_a - x_a modulo
   the lattice? f[4 n] is workspace; match (NULL: not wanted) receives for
   each point the index of its image, or -2 where that image is a point
   only modulo a lattice vector. Sorted by the first fractional coordinate,
   each image is looked up in a window of that coordinate. */
static int jamfe__mirror_points(const double *P, int n, int a, const double c[3], const double A[9],
                                const double Ai[9], double tol, double *f, int *match)
{
    double eps = 0;
    int i, j, k;
    for (k = 0; k < 3; k++) eps += fabs(Ai[k]) * tol; /* a length tol along any axis, in units of a_1 */
    for (i = 0; i < n; i++) {
        f[4 * i] = Ai[0] * P[3 * i] + Ai[1] * P[3 * i + 1] + Ai[2] * P[3 * i + 2];
        f[4 * i] -= floor(f[4 * i]);
        f[4 * i + 3] = i;
    }
    qsort(f, (size_t)n, 4 * sizeof(double), jamfe__cmp_first);
    for (i = 0; i < n; i++) {
        double y[3], g0;
        int found = -1, wrap;
        for (k = 0; k < 3; k++) y[k] = P[3 * i + k];
        y[a] = 2 * c[a] - y[a];
        g0 = Ai[0] * y[0] + Ai[1] * y[1] + Ai[2] * y[2];
        g0 -= floor(g0);
        for (wrap = -1; wrap <= 1 && found < 0; wrap++) {
            int b = 0, e = n;
            while (b < e) { /* first row with f_1 >= g0 + wrap - eps */
                int mid = (b + e) / 2;
                if (f[4 * mid] < g0 + wrap - eps) b = mid + 1;
                else e = mid;
            }
            for (j = b; j < n && f[4 * j] <= g0 + wrap + eps && found < 0; j++) {
                double d[3], fr[3], len = 0;
                int r = (int)f[4 * j + 3], shifted = 0;
                for (k = 0; k < 3; k++) d[k] = y[k] - P[3 * r + k];
                for (k = 0; k < 3; k++) {
                    double sh;
                    fr[k] = Ai[3 * k] * d[0] + Ai[3 * k + 1] * d[1] + Ai[3 * k + 2] * d[2];
                    sh = floor(fr[k] + 0.5); /* modulo the lattice */
                    fr[k] -= sh;
                    shifted |= sh != 0;
                }
                for (k = 0; k < 3; k++) {
                    double x = A[3 * k] * fr[0] + A[3 * k + 1] * fr[1] + A[3 * k + 2] * fr[2];
                    len += x * x;
                }
                if (len > tol * tol) continue;
                if (!shifted || !match) found = r;
                else match[i] = -2; /* its image modulo the lattice only: keep looking for the point itself */
            }
        }
        if (found < 0 && !(match && match[i] == -2)) return 0;
        if (match && found >= 0) match[i] = found;
    }
    return 1;
}

/* The frame of the reflection x_a -> -x_a: the centre c of the nodes'
   box, A^-1 and N = A^-1 R A, the map of image shifts in lattice
   coordinates. Returns 0 when the lattice does not map onto itself (N not
   integer) or the cell is not periodic. */
static int jamfe__mirror_frame(const jamfe_model *m, int a, double c[3], double Ai[9], double N[9])
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}, det = jamfe__det3(m->A);
    int i, j, k, ok = 1;
    if (!m->periodic || !(fabs(det) > 0) || m->mesh.n_nodes == 0) return 0;
    jamfe__inv3(m->A, det, Ai);
    for (i = 0; i < m->mesh.n_nodes; i++)
        for (k = 0; k < 3; k++) {
            if (m->mesh.X[3 * i + k] < lo[k]) lo[k] = m->mesh.X[3 * i + k];
            if (m->mesh.X[3 * i + k] > hi[k]) hi[k] = m->mesh.X[3 * i + k];
        }
    for (k = 0; k < 3; k++) c[k] = 0.5 * (lo[k] + hi[k]);
    for (i = 0; i < 3; i++) /* R = diag(1, .., -1 (at a), .., 1) */
        for (k = 0; k < 3; k++) {
            double x = 0;
            for (j = 0; j < 3; j++) x += Ai[3 * i + j] * (j == a ? -1.0 : 1.0) * m->A[3 * j + k];
            N[3 * i + k] = floor(x + 0.5);
            ok &= fabs(x - N[3 * i + k]) < 1e-9;
        }
    return ok;
}

/* The cell's mirror symmetries, bit a for x_a -> -x_a: the lattice maps
   onto itself (A^-1 R A integer), and so do the nodes and the element
   centroids, to 1e-6 of the element length (computed once per model). */
static int jamfe__mirror_axes(const jamfe_model *m)
{
    jamfe__work *w = (jamfe__work *)m->work;
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, ne = me->n_hex, n = nn > ne ? nn : ne, a, i, k, e;
    double c[3], Ai[9], N[9];
    double *f, *cen, tol = 1e-6 * m->lchar;
    if (w->mirror >= 0) return w->mirror;
    w->mirror = 0;
    if (!m->periodic || nn == 0) return 0;
    f = (double *)jamfe__calloc(4 * (size_t)n, sizeof(double));
    cen = (double *)jamfe__calloc(3 * (size_t)(ne > 0 ? ne : 1), sizeof(double));
    if (!f || !cen) {
        JAMFE_FREE(f);
        JAMFE_FREE(cen);
        w->mirror = -1;
        return 0;
    }
    for (e = 0; e < ne; e++)
        for (i = 0; i < 8; i++)
            for (k = 0; k < 3; k++) cen[3 * e + k] += 0.125 * me->X[3 * me->hex[8 * e + i] + k];
    for (a = 0; a < 3; a++) {
        if (jamfe__mirror_frame(m, a, c, Ai, N) && jamfe__mirror_points(me->X, nn, a, c, m->A, Ai, tol, f, NULL) &&
            jamfe__mirror_points(cen, ne, a, c, m->A, Ai, tol, f, NULL))
            w->mirror |= 1 << a;
    }
    JAMFE_FREE(f);
    JAMFE_FREE(cen);
    return w->mirror;
}

/* The sign of component c (3 i + j) under the reflections in bits g. */
static int jamfe__mirror_sign(int g, int c)
{
    int a, sg = 1;
    for (a = 0; a < 3; a++)
        if ((g >> a & 1) && ((c / 3 == a) != (c % 3 == a))) sg = -sg;
    return sg;
}

/* The branch rule's state for one mode run (see above). */
typedef struct jamfe__branch {
    int group[8], n;  /* the reflections (bit sets) still free to choose a branch */
    int applied;      /* the reflection the rows report */
    int decided;      /* bit c: component c's sign is settled */
    double mup;       /* mu p (p from the Step C state), the floor of the scale */
    int c_h, c_comp, c_flip, c_src; /* Step C's own decision (jamfe__branch_decide; c_src 1: F^h, 2: s^C) */
    double c_other;   /* for the first point: the component decided on the other branch */
} jamfe__branch;

/* Settle the components of v (scale: the tolerance's) that exceed the
   tolerance and that a reflection still free changes: each is made
   positive (b->applied), and the reflections that change it are spent.
   The first decision is returned in *h (the reflection, 0: none), *comp
   and *flip (the computed value was negative). */
static void jamfe__branch_decide(jamfe__branch *b, const double v0[9], double scale, int *h, int *comp, int *flip)
{
    int c, i, k;
    *h = *flip = 0;
    *comp = -1;
    for (c = 0; c < 9; c++) {
        int g = -1;
        double v = jamfe__mirror_sign(b->applied, c) * v0[c];
        if ((b->decided >> c & 1) || !(fabs(v) > JAMFE__BRANCH_TOL * scale)) continue;
        b->decided |= 1 << c;
        for (i = 0; i < b->n && g < 0; i++)
            if (jamfe__mirror_sign(b->group[i], c) < 0) g = b->group[i];
        if (g < 0) continue; /* even under every reflection left */
        if (*comp < 0) {
            *h = g;
            *comp = c;
            *flip = v < 0;
        }
        if (v < 0) b->applied ^= g;
        for (i = k = 0; i < b->n; i++) /* keep the reflections that leave c alone */
            if (jamfe__mirror_sign(b->group[i], c) > 0) b->group[k++] = b->group[i];
        b->n = k;
    }
}

static int jamfe__mirror_verified(jamfe_model *m, const jamfe_state *C);

/* The reflections of the cell that keep the mode's component (mode < 0:
   every one, for Step C itself); a Step C state that already broke one of
   them (F^h, then s^C) is settled first. */
static void jamfe__branch_begin(jamfe_model *m, const jamfe_state *C, int mode, jamfe__branch *b)
{
    int axes = jamfe__mirror_verified(m, C), a, g, c, h, k, f;
    double scale = 0;
    memset(b, 0, sizeof *b);
    for (a = 0; a < 3; a++)
        if (mode >= 0 && jamfe__mirror_sign(1 << a, mode) < 0) axes &= ~(1 << a);
    for (g = 0; g < 8; g++)
        if ((g & axes) == g) b->group[b->n++] = g;
    for (c = 0; c < 9; c++)
        if (fabs(C->sC[c]) > scale) scale = fabs(C->sC[c]);
    b->mup = m->copt.mu * scale;
    if (!(b->mup > 1e-9 * m->mat.E)) b->mup = 1e-9 * m->mat.E;
    jamfe__branch_decide(b, C->Fh, 1.0, &b->c_h, &b->c_comp, &b->c_flip);
    b->c_src = 1;
    if (b->c_h) b->c_other = -fabs(C->Fh[b->c_comp]);
    jamfe__branch_decide(b, C->sC, scale, &h, &k, &f);
    if (b->c_h == 0 && h) {
        b->c_h = h;
        b->c_comp = k;
        b->c_flip = f;
        b->c_src = 2;
        b->c_other = -fabs(C->sC[k]);
    }
}

/* Settle the components this point decides and reflect ds, F to the branch
   reported. */
static void jamfe__branch_point(jamfe__branch *b, jamfe_point *pt)
{
    double scale = b->mup;
    int c;
    for (c = 0; c < 9; c++)
        if (fabs(pt->ds[c]) > scale) scale = fabs(pt->ds[c]);
    jamfe__branch_decide(b, pt->ds, scale, &pt->branch, &pt->branch_comp, &pt->branch_flip);
    pt->branch_stepc = 0;
    pt->branch_other = pt->branch ? -fabs(pt->ds[pt->branch_comp]) : 0.0;
    if (b->c_h) { /* Step C's decision, reported with the first point */
        pt->branch = b->c_h;
        pt->branch_comp = b->c_comp;
        pt->branch_flip = b->c_flip;
        pt->branch_stepc = b->c_src;
        pt->branch_other = b->c_other;
        b->c_h = 0;
    }
    pt->mirror = b->applied;
    for (c = 0; c < 9; c++) {
        int sg = jamfe__mirror_sign(b->applied, c);
        pt->ds[c] *= sg;
        pt->F[c] *= sg;
    }
}

static int jamfe__facet_slave(const jamfe_model *m, int f, int corner);

/* The state reflected by x_a -> -x_a through the centre of the nodes' box,
   in place: the mirror image of an equilibrium, an equilibrium of the
   same cell (up to rounding and the fibres' weak springs, which the next
   increment's Newton absorbs). Nodes map to nodes (each to the one at its
   mirror position), slaves to slaves, facets to facets with their natural
   coordinates turned by the square's symmetry that maps the corners, and
   images to images. Returns 0 and changes nothing when any of those maps
   is not exact (a point whose image is another point only modulo a
   lattice vector, a slave or facet without one). */
static int jamfe__mirror_state(const jamfe_model *m, jamfe_state *s, int a)
{
    const jamfe_mesh *me = &m->mesh;
    const double(*qc)[2] = jamfe__quad_corner;
    int nn = me->n_nodes, ns = m->n_slaves, nf = m->n_facets, i, k, f, ok = 0;
    int *pi = NULL, *fill = NULL, *fmap = NULL, *T = NULL, *cm = NULL, *nstart = NULL, *nlist = NULL, *ci = NULL;
    int *ch = NULL;
    double *wk = NULL, *u2 = NULL, *x2 = NULL, c[3], Ai[9], N[9];
    if (!jamfe__mirror_frame(m, a, c, Ai, N)) return 0;
    pi = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    fill = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    fmap = (int *)jamfe__calloc((size_t)nf + 1, sizeof(int));
    T = (int *)jamfe__calloc((size_t)nf + 1, sizeof(int));
    cm = (int *)jamfe__calloc(4 * (size_t)nf + 1, sizeof(int));
    nstart = (int *)jamfe__calloc((size_t)nn + 1, sizeof(int));
    nlist = (int *)jamfe__calloc(4 * (size_t)nf + 1, sizeof(int));
    ci = (int *)jamfe__calloc((size_t)ns + 1, sizeof(int));
    ch = (int *)jamfe__calloc(3 * (size_t)ns + 1, sizeof(int));
    wk = (double *)jamfe__calloc(4 * (size_t)nn, sizeof(double));
    u2 = (double *)jamfe__calloc(6 * (size_t)nn, sizeof(double));
    x2 = (double *)jamfe__calloc(7 * (size_t)ns + 1, sizeof(double));
    if (!pi || !fill || !fmap || !T || !cm || !nstart || !nlist || !ci || !ch || !wk || !u2 || !x2) goto done;
    for (i = 0; i < nn; i++) pi[i] = -1;
    if (!jamfe__mirror_points(me->X, nn, a, c, m->A, Ai, 1e-6 * m->lchar, wk, pi)) goto done;
    for (i = 0; i < nn; i++)
        if (pi[i] < 0) goto done;
    /* facets: node -> facets incidence, then the facet with the mirrored corners */
    for (f = 0; f < nf; f++)
        for (k = 0; k < 4; k++) nstart[m->facet[4 * f + k] + 1]++;
    for (i = 0; i < nn; i++) nstart[i + 1] += nstart[i];
    for (i = 0; i < nn; i++) fill[i] = nstart[i];
    for (f = 0; f < nf; f++)
        for (k = 0; k < 4; k++) nlist[fill[m->facet[4 * f + k]]++] = f;
    for (f = 0; f < nf; f++) {
        int n0 = pi[m->facet[4 * f]], q, t;
        fmap[f] = -1;
        for (q = nstart[n0]; q < nstart[n0 + 1] && fmap[f] < 0; q++) {
            int g = nlist[q], corner[4], all = 1;
            for (k = 0; k < 4 && all; k++) { /* corner k of f goes to corner corner[k] of g */
                int j;
                corner[k] = -1;
                for (j = 0; j < 4; j++)
                    if (m->facet[4 * g + j] == pi[m->facet[4 * f + k]]) corner[k] = j;
                all = corner[k] >= 0;
            }
            if (!all) continue;
            for (t = 0; t < 8 && fmap[f] < 0; t++) { /* the square's symmetry xi' = T xi that maps them */
                int swap = t & 1, s0 = t & 2 ? -1 : 1, s1 = t & 4 ? -1 : 1, fits = 1;
                for (k = 0; k < 4; k++) {
                    double x0 = swap ? qc[k][1] : qc[k][0], x1 = swap ? qc[k][0] : qc[k][1];
                    fits &= s0 * x0 == qc[corner[k]][0] && s1 * x1 == qc[corner[k]][1];
                }
                if (fits) {
                    fmap[f] = g;
                    T[f] = t;
                    memcpy(cm + 4 * f, corner, sizeof corner);
                }
            }
        }
        if (fmap[f] < 0) goto done;
    }
    /* slaves: a node at a sharp edge has one slave per face, so slave k
       goes to the slave at the mirrored corner of the mirrored facet (every
       facet of k must agree) */
    for (k = 0; k < ns; k++) ci[k] = -1;
    for (f = 0; f < nf; f++)
        for (k = 0; k < 4; k++) {
            int sl = jamfe__facet_slave(m, f, k), to = jamfe__facet_slave(m, fmap[f], cm[4 * f + k]);
            if (sl < 0 || to < 0 || (ci[sl] >= 0 && ci[sl] != to)) goto done;
            ci[sl] = to;
        }
    for (k = 0; k < ns; k++)
        if (ci[k] < 0) goto done;
    /* the new state: displacements and forces at the mirrored nodes */
    for (i = 0; i < nn; i++) {
        double un[3];
        jamfe_node_u(m, s, i, un);
        for (k = 0; k < 3; k++) {
            u2[3 * pi[i] + k] = (k == a ? -1 : 1) * un[k];
            u2[3 * (size_t)nn + 3 * pi[i] + k] = (k == a ? -1 : 1) * s->f[3 * i + k];
        }
    }
    for (k = 0; k < ns; k++) { /* the friction history of slave k goes to slave ci[k] */
        int f0 = s->c_facet[k], j = ci[k], q;
        double *o = x2 + 7 * (size_t)j;
        ch[3 * j] = -1;
        ch[3 * j + 1] = s->c_img[k];
        if (f0 >= 0) {
            int t = T[f0], sh[3], sh2[3];
            double x0 = s->c_xi[2 * k], x1 = s->c_xi[2 * k + 1];
            sh[0] = s->c_img[k] % 3 - 1;
            sh[1] = (s->c_img[k] / 3) % 3 - 1;
            sh[2] = s->c_img[k] / 9 - 1;
            for (q = 0; q < 3; q++) {
                sh2[q] = (int)(N[3 * q] * sh[0] + N[3 * q + 1] * sh[1] + N[3 * q + 2] * sh[2]);
                if (sh2[q] < -1 || sh2[q] > 1) goto done;
            }
            ch[3 * j] = fmap[f0];
            ch[3 * j + 1] = (sh2[0] + 1) + 3 * (sh2[1] + 1) + 9 * (sh2[2] + 1);
            o[0] = (t & 2 ? -1 : 1) * (t & 1 ? x1 : x0);
            o[1] = (t & 4 ? -1 : 1) * (t & 1 ? x0 : x1);
        }
        ch[3 * j + 2] = s->c_stat[k];
        o[2] = s->c_tN[k];
        for (q = 0; q < 4; q++) o[3 + q] = (q == a ? -1 : 1) * s->c_lam[4 * k + q];
    }
    /* every map is exact: write it */
    memcpy(s->u, u2, sizeof(double) * 3 * (size_t)nn);
    memcpy(s->f, u2 + 3 * (size_t)nn, sizeof(double) * 3 * (size_t)nn);
    for (k = 0; k < 9; k++) {
        int sg = jamfe__mirror_sign(1 << a, k);
        s->H[k] *= sg;
        s->P[k] *= sg;
        s->Fh[k] *= sg;
        s->sC[k] *= sg;
    }
    for (k = 0; k < ns; k++) {
        const double *o = x2 + 7 * (size_t)k;
        s->c_facet[k] = ch[3 * k];
        s->c_img[k] = ch[3 * k + 1];
        s->c_stat[k] = ch[3 * k + 2];
        s->c_xi[2 * k] = o[0];
        s->c_xi[2 * k + 1] = o[1];
        s->c_tN[k] = o[2];
        for (i = 0; i < 4; i++) s->c_lam[4 * k + i] = o[3 + i];
    }
    ok = 1;
done:
    JAMFE_FREE(pi);
    JAMFE_FREE(fill);
    JAMFE_FREE(fmap);
    JAMFE_FREE(T);
    JAMFE_FREE(cm);
    JAMFE_FREE(nstart);
    JAMFE_FREE(nlist);
    JAMFE_FREE(ci);
    JAMFE_FREE(ch);
    JAMFE_FREE(wk);
    JAMFE_FREE(u2);
    JAMFE_FREE(x2);
    return ok;
}

/* The cell's mirror symmetries that the discrete problem has at the Step
   C state C: the mirror image of C, its contacts searched afresh, carries
   the mirrored stress of C (to JAMFE__MIRROR_EQ x max|s^C|). The geometry
   can be symmetric while the discrete problem is not (a contact rule that
   depends on the numbering, such as the ties of jamfe__closest, could make
   it so); measured, every built-in cell passes at mesh 4. */
#define JAMFE__MIRROR_EQ 1e-6
static int jamfe__mirror_verified(jamfe_model *m, const jamfe_state *C)
{
    jamfe__work *w = (jamfe__work *)m->work;
    int axes = jamfe__mirror_axes(m), ok = 0, a, k;
    double scale = 0, P[9], key[18];
    jamfe_state D;
    /* Step C, the CLI's metadata and every mode ask about the same state:
       measured once (the state is known by its F^h and s^C) */
    memcpy(key, C->Fh, sizeof C->Fh);
    memcpy(key + 9, C->sC, sizeof C->sC);
    for (k = 0; k < 18 && w->mirror_ok >= 0 && key[k] == w->mirror_key[k]; k++) continue;
    if (w->mirror_ok >= 0 && k == 18) return w->mirror_ok;
    if (!axes || jamfe_state_init(&D, m) != JAMFE_OK) return 0;
    for (k = 0; k < 9; k++)
        if (fabs(C->sC[k]) > scale) scale = fabs(C->sC[k]);
    for (a = 0; a < 3; a++) {
        double d = 0;
        if (!(axes >> a & 1) || jamfe_state_copy(&D, C) != JAMFE_OK || !jamfe__mirror_state(m, &D, a)) continue;
        jamfe__contact_reset_hints(m);
        if (jamfe_homogenised_stress(m, &D, P) != JAMFE_OK) continue;
        for (k = 0; k < 9; k++) d = fmax(d, fabs(P[k] - jamfe__mirror_sign(1 << a, k) * C->sC[k]));
        if (d <= JAMFE__MIRROR_EQ * scale) ok |= 1 << a;
    }
    jamfe__contact_reset_hints(m);
    jamfe_state_free(&D);
    memcpy(w->mirror_key, key, sizeof key);
    w->mirror_ok = ok;
    return ok;
}

/* Step C's branch (section "Mirror-image branches"): where the Step C
   state broke a mirror symmetry of the cell (its F^h, then its s^C, has an
   odd component above the tolerance), the state is replaced by its mirror
   image if that makes the first such component positive, so that every
   mode starts from the same state whichever branch rounding took. Returns
   the reflections applied (bit a), or -1 if one was wanted but its maps
   are not exact (the state is then left as computed). */
static int jamfe__stepc_branch(jamfe_model *m, jamfe_state *s)
{
    jamfe__branch b;
    int a, done = 0;
    jamfe__branch_begin(m, s, -1, &b);
    for (a = 0; a < 3; a++)
        if (b.applied >> a & 1) {
            if (!jamfe__mirror_state(m, s, a)) return -1;
            done |= 1 << a;
        }
    return done;
}

JAMFE_API int jamfe_mirror_axes(const jamfe_model *m) { return m->work ? jamfe__mirror_axes(m) : 0; }

JAMFE_API int jamfe_mirror_verified(jamfe_model *m, const jamfe_state *C)
{
    return m->work && C->n_slaves == m->n_slaves ? jamfe__mirror_verified(m, C) : 0;
}

JAMFE_API jamfe_result jamfe_state_mirror(jamfe_model *m, jamfe_state *s, int axis)
{
    if (axis < 0 || axis > 2 || !(jamfe_mirror_axes(m) >> axis & 1))
        return jamfe__fail(m, JAMFE_ERR_ARG, "mirror: the cell is not its own image under axis %d -> -%d", axis, axis);
    if (!jamfe__mirror_state(m, s, axis))
        return jamfe__fail(m, JAMFE_ERR_ARG, "mirror: a node, slave or facet has no exact mirror image");
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_run_mode(jamfe_model *m, const jamfe_state *C, int mode,
                                      double strain, int points, const jamfe_solver_opts *opts,
                                      jamfe_point_fn fn, void *user, jamfe_state *work)
{
    jamfe_solver_opts o;
    jamfe_result r;
    jamfe__branch br;
    int k, i;
    if (points < 1) return jamfe__fail(m, JAMFE_ERR_ARG, "points must be >= 1 (got %d)", points);
    r = jamfe_state_copy(work, C);
    if (r != JAMFE_OK) return jamfe__fail(m, r, "out of memory");
    r = jamfe_mode_begin(m, work, mode, strain);
    if (r != JAMFE_OK) return r;
    jamfe__defaults(opts, &o);
    jamfe__branch_begin(m, C, mode, &br);
    /* at least one increment per output point */
    if (o.dlam_max > 1.0 / points) o.dlam_max = 1.0 / points;
    for (k = 1; k <= points; k++) {
        jamfe_solver_stats st;
        jamfe_point pt;
        memset(&st, 0, sizeof st);
        r = jamfe_solve_to(m, work, k == points ? 1.0 : (double)k / points, &o, &st);
        if (r != JAMFE_OK) {
            char why[sizeof m->msg];
            memcpy(why, m->msg, sizeof why);
            jamfe__fail(m, r, "mode %s stopped at F^d - 1 = %.6g (target %.6g): %.300s", jamfe_mode_name(mode),
                        work->lambda * strain, strain, why);
            return r;
        }
        if (st.increments > 0) { /* the increment's last assembly was at this converged state */
            const jamfe__work *w = (const jamfe__work *)m->work;
            for (i = 0; i < 9; i++) pt.ds[i] = w->fH[i] / m->V0;
        } else {
            r = jamfe_homogenised_stress(m, work, pt.ds);
            if (r != JAMFE_OK) return r;
        }
        for (i = 0; i < 9; i++) {
            pt.ds[i] -= C->sC[i];
            pt.F[i] = work->H[i] + (i % 4 == 0 ? 1.0 : 0.0);
        }
        pt.mode = mode;
        pt.Fd = work->lambda * strain;
        pt.increments = st.increments;
        pt.iterations = st.iterations;
        pt.cutbacks = st.cutbacks;
        jamfe__branch_point(&br, &pt);
        if (fn && fn(user, &pt)) return jamfe__fail(m, JAMFE_ERR_IO, "mode %s: stopped by the caller", jamfe_mode_name(mode));
    }
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_run(jamfe_model *m, jamfe_state *C, double p, int anchor, int n_modes,
                                 const int *modes, const double *strains, int points,
                                 const jamfe_solver_opts *opts, jamfe_point_fn fn, void *user)
{
    jamfe_state w;
    jamfe_result r = jamfe_pressurise(m, C, p, anchor, opts, NULL);
    int i;
    if (r != JAMFE_OK) return r;
    r = jamfe_state_init(&w, m);
    if (r != JAMFE_OK) return jamfe__fail(m, r, "out of memory");
    for (i = 0; i < n_modes && r == JAMFE_OK; i++)
        r = jamfe_run_mode(m, C, modes[i], strains[i], points, opts, fn, user, &w);
    jamfe_state_free(&w);
    return r;
}

/* Restart file layout (all little/big endian as the host; a marker double
   detects a foreign byte order):
     "JAMFE-STATE\n" | int32 version | int32 n_nodes | uint64 model hash |
     double 1.0 marker | u, f [3 n_nodes] | H, P, Fh, sC [9] | lambda, dlambda |
     int32 anchor | int32 n_slaves | contact history (facet, image, xi,
     status, pressure per slave) | uint64 FNV-1a checksum of all before it. */
#define JAMFE__STATE_MAGIC "JAMFE-STATE\n"
#define JAMFE__STATE_VERSION 4

static unsigned long long jamfe__fnv(unsigned long long h, const void *p, size_t n)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= c[i];
        h *= 1099511628211ULL;
    }
    return h;
}

/* Fingerprint of what a state belongs to: mesh, map, material, cell. */
static unsigned long long jamfe__model_hash(const jamfe_model *m)
{
    unsigned long long h = 14695981039346656037ULL;
    h = jamfe__fnv(h, &m->mesh.n_nodes, sizeof(int));
    h = jamfe__fnv(h, &m->mesh.n_hex, sizeof(int));
    h = jamfe__fnv(h, m->mesh.X, sizeof(double) * 3 * (size_t)m->mesh.n_nodes);
    h = jamfe__fnv(h, m->mesh.hex, sizeof(int) * 8 * (size_t)m->mesh.n_hex);
    h = jamfe__fnv(h, m->rep, sizeof(int) * (size_t)m->mesh.n_nodes);
    h = jamfe__fnv(h, m->tie, sizeof(int) * 3 * (size_t)m->mesh.n_nodes);
    h = jamfe__fnv(h, &m->mat, sizeof m->mat);
    h = jamfe__fnv(h, &m->formulation, sizeof(int));
    h = jamfe__fnv(h, &m->n_slaves, sizeof(int));
    h = jamfe__fnv(h, &m->n_springs, sizeof(int));
    h = jamfe__fnv(h, m->spring_k, sizeof m->spring_k);
    h = jamfe__fnv(h, &m->n_locks, sizeof(int));
    h = jamfe__fnv(h, &m->copt, sizeof m->copt);
    return jamfe__fnv(h, m->A, sizeof m->A);
}

typedef struct jamfe__io {
    FILE *f;
    unsigned long long h;
    int err;
} jamfe__io;

static void jamfe__put(jamfe__io *io, const void *p, size_t n)
{
    if (io->err) return;
    io->h = jamfe__fnv(io->h, p, n);
    if (fwrite(p, 1, n, io->f) != n) io->err = 1;
}

static void jamfe__get(jamfe__io *io, void *p, size_t n)
{
    if (io->err) return;
    if (fread(p, 1, n, io->f) != n) io->err = 1;
    else io->h = jamfe__fnv(io->h, p, n);
}

JAMFE_API jamfe_result jamfe_state_write(jamfe_model *m, const jamfe_state *s, const char *path)
{
    char tmp[1024];
    jamfe__io io;
    int version = JAMFE__STATE_VERSION, nn = s->n_nodes;
    unsigned long long mh = jamfe__model_hash(m);
    double one = 1.0;
    size_t n3 = 3 * (size_t)nn;
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return jamfe__fail(m, JAMFE_ERR_ARG, "restart path too long");
    io.f = fopen(tmp, "wb");
    io.h = 14695981039346656037ULL;
    io.err = 0;
    if (!io.f) return jamfe__fail(m, JAMFE_ERR_IO, "cannot create restart file %s", tmp);
    jamfe__put(&io, JAMFE__STATE_MAGIC, strlen(JAMFE__STATE_MAGIC));
    jamfe__put(&io, &version, sizeof version);
    jamfe__put(&io, &nn, sizeof nn);
    jamfe__put(&io, &mh, sizeof mh);
    jamfe__put(&io, &one, sizeof one);
    jamfe__put(&io, s->u, sizeof(double) * n3);
    jamfe__put(&io, s->f, sizeof(double) * n3);
    jamfe__put(&io, s->H, sizeof s->H);
    jamfe__put(&io, s->P, sizeof s->P);
    jamfe__put(&io, s->Fh, sizeof s->Fh);
    jamfe__put(&io, s->sC, sizeof s->sC);
    jamfe__put(&io, &s->lambda, sizeof(double));
    jamfe__put(&io, &s->dlambda, sizeof(double));
    jamfe__put(&io, &s->anchor, sizeof(int));
    jamfe__put(&io, &s->n_slaves, sizeof(int));
    if (s->n_slaves > 0) {
        size_t ns = (size_t)s->n_slaves;
        jamfe__put(&io, s->c_facet, sizeof(int) * ns);
        jamfe__put(&io, s->c_img, sizeof(int) * ns);
        jamfe__put(&io, s->c_xi, sizeof(double) * 2 * ns);
        jamfe__put(&io, s->c_stat, sizeof(int) * ns);
        jamfe__put(&io, s->c_tN, sizeof(double) * ns);
        jamfe__put(&io, s->c_lam, sizeof(double) * 4 * ns);
    }
    mh = io.h;
    if (!io.err && fwrite(&mh, sizeof mh, 1, io.f) != 1) io.err = 1;
    if (fclose(io.f) != 0) io.err = 1;
    if (io.err) {
        remove(tmp);
        return jamfe__fail(m, JAMFE_ERR_IO, "error writing restart file %s", tmp);
    }
    if (rename(tmp, path) != 0) {
        remove(tmp);
        return jamfe__fail(m, JAMFE_ERR_IO, "cannot rename %s to %s", tmp, path);
    }
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_state_read(jamfe_model *m, jamfe_state *s, const char *path)
{
    jamfe__io io;
    char magic[sizeof JAMFE__STATE_MAGIC];
    int version = 0, nn = 0;
    unsigned long long mh = 0, sum = 0;
    double one = 0;
    jamfe_state t;
    jamfe_result r;
    size_t n3;
    io.f = fopen(path, "rb");
    io.h = 14695981039346656037ULL;
    io.err = 0;
    if (!io.f) return jamfe__fail(m, JAMFE_ERR_IO, "cannot open restart file %s", path);
    memset(magic, 0, sizeof magic);
    jamfe__get(&io, magic, strlen(JAMFE__STATE_MAGIC));
    jamfe__get(&io, &version, sizeof version);
    jamfe__get(&io, &nn, sizeof nn);
    jamfe__get(&io, &mh, sizeof mh);
    jamfe__get(&io, &one, sizeof one);
    if (io.err || strcmp(magic, JAMFE__STATE_MAGIC) != 0) {
        fclose(io.f);
        return jamfe__fail(m, JAMFE_ERR_FORMAT, "%s is not a jamfe restart file", path);
    }
    if (version != JAMFE__STATE_VERSION || one != 1.0) {
        fclose(io.f);
        return jamfe__fail(m, JAMFE_ERR_FORMAT, "%s: restart format version %d (this jamfe reads %d)%s", path,
                           version, JAMFE__STATE_VERSION, one != 1.0 ? " or foreign byte order" : "");
    }
    if (nn != m->mesh.n_nodes || mh != jamfe__model_hash(m)) {
        fclose(io.f);
        return jamfe__fail(m, JAMFE_ERR_FORMAT, "%s was written for another model (mesh, material or cell differ)", path);
    }
    r = jamfe_state_init(&t, m);
    if (r != JAMFE_OK) {
        fclose(io.f);
        return jamfe__fail(m, r, "out of memory");
    }
    n3 = 3 * (size_t)nn;
    jamfe__get(&io, t.u, sizeof(double) * n3);
    jamfe__get(&io, t.f, sizeof(double) * n3);
    jamfe__get(&io, t.H, sizeof t.H);
    jamfe__get(&io, t.P, sizeof t.P);
    jamfe__get(&io, t.Fh, sizeof t.Fh);
    jamfe__get(&io, t.sC, sizeof t.sC);
    jamfe__get(&io, &t.lambda, sizeof(double));
    jamfe__get(&io, &t.dlambda, sizeof(double));
    jamfe__get(&io, &t.anchor, sizeof(int));
    {
        int ns = -1;
        jamfe__get(&io, &ns, sizeof(int));
        if (!io.err && ns != t.n_slaves) io.err = 3;
        if (!io.err && ns > 0) {
            jamfe__get(&io, t.c_facet, sizeof(int) * (size_t)ns);
            jamfe__get(&io, t.c_img, sizeof(int) * (size_t)ns);
            jamfe__get(&io, t.c_xi, sizeof(double) * 2 * (size_t)ns);
            jamfe__get(&io, t.c_stat, sizeof(int) * (size_t)ns);
            jamfe__get(&io, t.c_tN, sizeof(double) * (size_t)ns);
            jamfe__get(&io, t.c_lam, sizeof(double) * 4 * (size_t)ns);
        }
    }
    mh = io.h;
    if (!io.err && fread(&sum, sizeof sum, 1, io.f) != 1) io.err = 1;
    if (!io.err && fgetc(io.f) != EOF) io.err = 2;
    fclose(io.f);
    if (io.err || sum != mh) {
        jamfe_state_free(&t);
        return jamfe__fail(m, JAMFE_ERR_FORMAT, "%s is corrupt (%s)", path,
                           io.err == 1 ? "truncated" : io.err == 2 ? "trailing bytes" :
                           io.err == 3 ? "contact history of another size" : "checksum mismatch");
    }
    r = jamfe_state_copy(s, &t);
    jamfe_state_free(&t);
    return r == JAMFE_OK ? JAMFE_OK : jamfe__fail(m, r, "out of memory");
}


/* ========================================================================
   [S12] Output: VTK unstructured grids
   The super-cell images are the same affine map as the periodic ties
   (docs/conventions.md, "Periodic images"): image L of node n sits at x_n + F L.
   ======================================================================== */
JAMFE_API jamfe_result jamfe_write_vtu(jamfe_model *m, const jamfe_state *s, const char *path, int images)
{
    const jamfe_mesh *me = &m->mesh;
    int nn = me->n_nodes, ne = me->n_hex, ni = images ? 27 : 1, im, n, e, a, i, bad = 0;
    double F[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, *u = NULL, *ep = NULL;
    char tmp[1024];
    FILE *f;
    if (images && !m->periodic) return jamfe__fail(m, JAMFE_ERR_ARG, "vtu: images need a periodic cell");
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) return jamfe__fail(m, JAMFE_ERR_ARG, "path too long");
    u = (double *)jamfe__calloc(3 * (size_t)nn, sizeof(double));
    ep = (double *)jamfe__calloc(10 * (size_t)ne, sizeof(double));
    if (!u || !ep) {
        JAMFE_FREE(u);
        JAMFE_FREE(ep);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    if (s) {
        for (n = 0; n < nn; n++) jamfe_node_u(m, s, n, u + 3 * (size_t)n);
        for (i = 0; i < 9; i++) F[i] += s->H[i];
    }
    for (e = 0; e < ne; e++) {
        double Xe[24], ue[24], r[24];
        jamfe_hex_info info;
        for (a = 0; a < 8; a++)
            for (i = 0; i < 3; i++) {
                Xe[3 * a + i] = me->X[3 * (size_t)me->hex[8 * e + a] + i];
                ue[3 * a + i] = u[3 * (size_t)me->hex[8 * e + a] + i];
            }
        if (jamfe_hex8(&m->mat, m->formulation, Xe, ue, r, NULL, &info) != JAMFE_OK) bad = 1;
        ep[10 * (size_t)e] = -info.p;
        memcpy(ep + 10 * (size_t)e + 1, info.P, sizeof info.P);
    }
    f = fopen(tmp, "w");
    if (!f) {
        JAMFE_FREE(u);
        JAMFE_FREE(ep);
        return jamfe__fail(m, JAMFE_ERR_IO, "cannot create %s", tmp);
    }
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "<UnstructuredGrid>\n<Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n", nn * ni, ne * ni);
    fprintf(f, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++) {
        double L[3] = {0, 0, 0}, FL[3];
        if (images) {
            int sh[3] = {im % 3 - 1, (im / 3) % 3 - 1, im / 9 - 1};
            for (i = 0; i < 3; i++) L[i] = sh[0] * m->A[3 * i] + sh[1] * m->A[3 * i + 1] + sh[2] * m->A[3 * i + 2];
        }
        for (i = 0; i < 3; i++) FL[i] = F[3 * i] * L[0] + F[3 * i + 1] * L[1] + F[3 * i + 2] * L[2];
        for (n = 0; n < nn; n++)
            fprintf(f, "%.12g %.12g %.12g\n", me->X[3 * (size_t)n] + u[3 * (size_t)n] + FL[0],
                    me->X[3 * (size_t)n + 1] + u[3 * (size_t)n + 1] + FL[1],
                    me->X[3 * (size_t)n + 2] + u[3 * (size_t)n + 2] + FL[2]);
    }
    fprintf(f, "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++)
        for (e = 0; e < ne; e++) {
            for (a = 0; a < 8; a++) fprintf(f, "%d ", me->hex[8 * e + a] + im * nn);
            fputc('\n', f);
        }
    fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    for (e = 1; e <= ne * ni; e++) fprintf(f, "%d\n", 8 * e);
    fprintf(f, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (e = 0; e < ne * ni; e++) fprintf(f, "12\n");
    fprintf(f, "</DataArray>\n</Cells>\n<PointData Vectors=\"displacement\">\n"
               "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++)
        for (n = 0; n < nn; n++) fprintf(f, "%.12g %.12g %.12g\n", u[3 * (size_t)n], u[3 * (size_t)n + 1], u[3 * (size_t)n + 2]);
    fprintf(f, "</DataArray>\n");
    if (s && m->n_slaves > 0 && s->n_slaves == m->n_slaves) {
        /* contact status (0 open, 1 stick, 2 slip) and pressure of slave nodes */
        int *st = (int *)jamfe__calloc((size_t)nn, sizeof(int)), nd, bd;
        double *pc = (double *)jamfe__calloc((size_t)nn, sizeof(double));
        double *ov = (double *)jamfe__calloc((size_t)nn, sizeof(double));
        if (st && pc && ov) {
            jamfe__overlap(m, s, &nd, &bd, ov);
            for (i = 0; i < m->n_slaves; i++) { /* a node with a slave per face: the largest */
                if (s->c_stat[i] > st[m->slave[i]]) st[m->slave[i]] = s->c_stat[i];
                if (s->c_tN[i] > pc[m->slave[i]]) pc[m->slave[i]] = s->c_tN[i];
            }
            fprintf(f, "<DataArray type=\"Int32\" Name=\"contact_status\" format=\"ascii\">\n");
            for (im = 0; im < ni; im++)
                for (n = 0; n < nn; n++) fprintf(f, "%d\n", st[n]);
            fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"contact_pressure\" format=\"ascii\">\n");
            for (im = 0; im < ni; im++)
                for (n = 0; n < nn; n++) fprintf(f, "%.12g\n", pc[n]);
            fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"overlap\" format=\"ascii\">\n");
            for (im = 0; im < ni; im++)
                for (n = 0; n < nn; n++) fprintf(f, "%.12g\n", ov[n]);
            fprintf(f, "</DataArray>\n");
        }
        JAMFE_FREE(st);
        JAMFE_FREE(pc);
        JAMFE_FREE(ov);
    }
    fprintf(f, "</PointData>\n<CellData Scalars=\"body\">\n<DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++)
        for (e = 0; e < ne; e++) fprintf(f, "%d\n", me->body[e]);
    fprintf(f, "</DataArray>\n");
    if (images) {
        fprintf(f, "<DataArray type=\"Int32\" Name=\"image\" format=\"ascii\">\n");
        for (im = 0; im < ni; im++)
            for (e = 0; e < ne; e++) fprintf(f, "%d\n", im);
        fprintf(f, "</DataArray>\n");
    }
    fprintf(f, "<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++)
        for (e = 0; e < ne; e++) fprintf(f, "%.12g\n", ep[10 * (size_t)e]);
    fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"P\" NumberOfComponents=\"9\" format=\"ascii\">\n");
    for (im = 0; im < ni; im++)
        for (e = 0; e < ne; e++) {
            for (i = 1; i <= 9; i++) fprintf(f, "%.12g ", ep[10 * (size_t)e + i]);
            fputc('\n', f);
        }
    fprintf(f, "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    JAMFE_FREE(u);
    JAMFE_FREE(ep);
    if (ferror(f) | fclose(f)) {
        remove(tmp);
        return jamfe__fail(m, JAMFE_ERR_IO, "error writing %s", tmp);
    }
    if (rename(tmp, path) != 0) {
        remove(tmp);
        return jamfe__fail(m, JAMFE_ERR_IO, "cannot rename %s to %s", tmp, path);
    }
    return bad ? jamfe__fail(m, JAMFE_ERR_INVERTED, "vtu written, but some elements are inverted") : JAMFE_OK;
}


/* ========================================================================
   [S13] Contact: frictional node-to-surface contact over periodic images
   Theory (docs/theory.md, "Contact"):
   Every node of a contact facet is a slave, tested against the bilinear
   master facets of the other bodies in the master cell and, in the
   super-cell, in the 26 images x + F L as well (its own body's images
   too): an image facet is the same node map with D + L (S7), so images
   carry no DOFs and their forces land on master-cell nodes and on F.
   Closest point: x_c = sum N_a(xi) x_a with (x_s - x_c) . x,xi_k = 0
   (Newton in xi); normal n = x,xi1 x x,xi2 / |.| (out of the master body);
   gap g = (x_s - x_c) . n.
   Normal law (penalty): t_N = eps_N <-g>, eps_N = penalty E / h.
   Friction (Coulomb, elastic slip as in Abaqus): the slave is tied by a
   tangential spring to an anchor, a material point of the master surface
   stored at the last converged increment; with g_T the tangential part of
   x_s - x_anchor, the trial traction t_tr = (mu t_N / s) g_T reaches the
   Coulomb limit mu t_N exactly at |g_T| = s (the slip tolerance); return
   map: stick if |g_T| <= s, else t_T = mu t_N g_T / |g_T| (slip), and at
   convergence the anchor moves to x_s - s g_T / |g_T| (projected on the
   master surface), so the elastic slip stays s.
   Forces (tributary area A of the slave): on the slave -A t_N n + A t_T,
   on the master points their opposites, distributed with N_a.
   The tangent of these forces is formed by complex-step differentiation
   (Squire & Trapp 1998): K e_j = Im r(x + i h e_j) / h with h = 1e-30,
   exact to round-off (no subtractive cancellation), including the
   variation of xi, n and the return map, and non-symmetric as friction is.
   ======================================================================== */

/* The same iteration in real arithmetic, for real points (the contact
   search, the overlap check, the residual): its results are the complex
   iteration's to the last bit (with zero imaginary parts complex products,
   sums and quotients round as real ones), at a quarter of the cost. */
static int jamfe__project_real(const double x[4][3], const double p[3], double xi[2])
{
    const double(*c)[2] = jamfe__quad_corner;
    int it, a, k, conv = 0;
    for (it = 0; it < 30; it++) {
        double N, d0, d1_, xc[3] = {0, 0, 0}, t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0}, t12[3] = {0, 0, 0};
        double r1 = 0, r2 = 0, a11 = 0, a12 = 0, a22 = 0, det, d1, d2;
        for (a = 0; a < 4; a++) {
            N = 0.25 * (1 + c[a][0] * xi[0]) * (1 + c[a][1] * xi[1]);
            d0 = 0.25 * c[a][0] * (1 + c[a][1] * xi[1]);
            d1_ = 0.25 * c[a][1] * (1 + c[a][0] * xi[0]);
            for (k = 0; k < 3; k++) {
                xc[k] += N * x[a][k];
                t1[k] += d0 * x[a][k];
                t2[k] += d1_ * x[a][k];
                t12[k] += 0.25 * c[a][0] * c[a][1] * x[a][k];
            }
        }
        for (k = 0; k < 3; k++) {
            double e = xc[k] - p[k];
            r1 += e * t1[k];
            r2 += e * t2[k];
            a11 += t1[k] * t1[k];
            a22 += t2[k] * t2[k];
            a12 += t1[k] * t2[k] + e * t12[k];
        }
        det = a11 * a22 - a12 * a12;
        if (det == 0) return 0;
        d1 = (a22 * r1 - a12 * r2) / det;
        d2 = (a11 * r2 - a12 * r1) / det;
        xi[0] -= d1;
        xi[1] -= d2;
        for (k = 0; k < 2; k++) xi[k] = xi[k] > 3 ? 3 : xi[k] < -3 ? -3 : xi[k];
        if (conv || fabs(d1) + fabs(d2) < 1e-12) {
            if (++conv >= 3) return 1;
        }
    }
    return 0;
}

/* Closest-point projection of p on the facet x[4][3] (complex, so that the
   derivative of xi is carried along): Newton on (x(xi) - p) . x,xi_k = 0.
   Returns 1 when the real part converged. */
static int jamfe__project(const jamfe__cx x[4][3], const jamfe__cx p[3], jamfe__cx xi[2])
{
    const double(*c)[2] = jamfe__quad_corner;
    int it, a, k, conv = 0, real = cimag(xi[0]) == 0 && cimag(xi[1]) == 0;
    for (k = 0; k < 3; k++) real &= cimag(p[k]) == 0 && cimag(x[0][k]) == 0 && cimag(x[1][k]) == 0 &&
                                    cimag(x[2][k]) == 0 && cimag(x[3][k]) == 0;
    if (real) {
        double xr[4][3], pr[3], xir[2] = {creal(xi[0]), creal(xi[1])};
        for (k = 0; k < 3; k++) {
            pr[k] = creal(p[k]);
            for (a = 0; a < 4; a++) xr[a][k] = creal(x[a][k]);
        }
        conv = jamfe__project_real((const double(*)[3])xr, pr, xir);
        xi[0] = xir[0];
        xi[1] = xir[1];
        return conv;
    }
    for (it = 0; it < 30; it++) {
        jamfe__cx N[4], d[4][2], xc[3] = {0, 0, 0}, t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0}, t12[3] = {0, 0, 0};
        jamfe__cx r1 = 0, r2 = 0, a11 = 0, a12 = 0, a22 = 0, det, d1, d2;
        for (a = 0; a < 4; a++) {
            N[a] = 0.25 * (1 + c[a][0] * xi[0]) * (1 + c[a][1] * xi[1]);
            d[a][0] = 0.25 * c[a][0] * (1 + c[a][1] * xi[1]);
            d[a][1] = 0.25 * c[a][1] * (1 + c[a][0] * xi[0]);
            for (k = 0; k < 3; k++) {
                xc[k] += N[a] * x[a][k];
                t1[k] += d[a][0] * x[a][k];
                t2[k] += d[a][1] * x[a][k];
                t12[k] += 0.25 * c[a][0] * c[a][1] * x[a][k];
            }
        }
        for (k = 0; k < 3; k++) {
            jamfe__cx e = xc[k] - p[k];
            r1 += e * t1[k];
            r2 += e * t2[k];
            a11 += t1[k] * t1[k];
            a22 += t2[k] * t2[k];
            a12 += t1[k] * t2[k] + e * t12[k];
        }
        det = a11 * a22 - a12 * a12;
        if (creal(det) == 0) return 0;
        d1 = (a22 * r1 - a12 * r2) / det;
        d2 = (a11 * r2 - a12 * r1) / det;
        xi[0] -= d1;
        xi[1] -= d2;
        if (creal(xi[0]) > 3) xi[0] = 3;
        if (creal(xi[0]) < -3) xi[0] = -3;
        if (creal(xi[1]) > 3) xi[1] = 3;
        if (creal(xi[1]) < -3) xi[1] = -3;
        /* converged to round-off (the residual carries |x| eps, so xi cannot
           get closer than ~1e-15 h/|x|); two more steps carry the complex part */
        if (conv || fabs(creal(d1)) + fabs(creal(d2)) < 1e-12) {
            if (++conv >= 3) return 1;
        }
    }
    return 0;
}

/* ---- Smooth master surfaces: Nagata patches ----
   On a curved body each master facet is replaced by the Nagata patch
   (T. Nagata, Comput. Aided Geom. Des. 22, 2005) through its corners x_a
   with the surface normals n_a there; in u = (1+xi1)/2, v = (1+xi2)/2,
       x(u,v) = sum_a N_a x_a - u(1-u)[(1-v) c_0 + v c_2] - v(1-v)[(1-u) c_3 + u c_1],
   c_e the curvature vector of edge e (0: corner 0->1, 1: 1->2, 2: 3->2,
   3: 0->3). The edge a->b is the curve x_a + (d - c) s + c s^2, d = x_b - x_a,
   tangent at both ends to the planes normal to n_a and n_b:
   n_a.c = n_a.d, n_b.c = -n_b.d, c in span(n_a, n_b); with m = (n_a+n_b)/2,
   e = (n_b-n_a)/2 (m.e = 0 for unit normals)
       c = -(e.d)/|m|^2 m - (m.d)/(|e|^2 + eta^2) e,
   where eta = 1e-8 only keeps c bounded when the normals are parallel and
   the chord is tilted against them (there no smooth edge exists); for the
   normals of curved facets, |e| >= 1e-3, that is Nagata's c to 1e-10. Neighbouring patches share their
   edge curve (the surface is continuous) and the normals at the nodes; on
   prismatic surfaces (fibres) the tangent plane is continuous along every
   edge too. The nodal normal n_a is the normalised sum of w_f nu_f over the
   facets f of the same face at that surface point, periodic continuations
   across the cell boundary included, nu_f the facet's current unit normal
   and w_f fixed in the reference configuration (jamfe__contact_patches).
   Where the reference nodal normals all equal the facet's normal (a flat
   facet in a flat neighbourhood) c = 0 and the bilinear facet is kept. */
#define JAMFE__CAMAX 8 /* facets weighted at one patch corner */
#define JAMFE__UZAWA 1e-2 /* exact normal law: settled when the contact forces change by this x their sum */
#define JAMFE__UZAWA_T 1e-4 /* exact stick: settled when every sticking slave's elastic slip is below this x s, */
#define JAMFE__UZAWA_T_FLOOR 1e-2 /* or below this x s and no longer halving per update (Newton's own floor) */

typedef struct jamfe__surf {
    jamfe__cx x[4][3]; /* corners */
    jamfe__cx c[4][3]; /* edge curvature vectors (smooth only) */
    jamfe__cx n[4][3]; /* nodal normals (smooth only) */
    jamfe__cx sl[4];   /* |sum w_f nu_f| at each corner (smooth only) */
    int smooth;
    int limited;       /* bit j: edge j's curvature vector is limited (jamfe__edge_sigma) */
} jamfe__surf;

static const int jamfe__edge[4][2] = {{0, 1}, {1, 2}, {3, 2}, {0, 3}};
#define JAMFE__ETA2 1e-16
#define JAMFE__NAGATA_R1 0.25  /* the tangential term of c is exact up to this x |d| (curved sections: ~0), */
#define JAMFE__NAGATA_RMAX 0.5 /* and never longer than this x |d|: the edge's speed stays >= |d|/2 */
#define JAMFE__HOLD_XI 1.25    /* a point held on a patch's edge projected at most this far out, */
#define JAMFE__HOLD_DEPTH 0.05 /* and lies within this x the patch's size of it (jamfe__try_facet) */

/* The patch of facet f from its points P (P[0..3] its corners, then the
   points of the neighbouring facets that the nodal normals need). */
static void jamfe__surf_make(const struct jamfe__cwork *cw, int f, const jamfe__cx (*P)[3], jamfe__surf *S);

/* Position, first and second derivatives of the patch at xi (NULL: not wanted). */
static void jamfe__surf_eval(const jamfe__surf *S, const jamfe__cx xi[2], jamfe__cx x[3], jamfe__cx t1[3],
                             jamfe__cx t2[3], jamfe__cx t11[3], jamfe__cx t22[3], jamfe__cx t12[3])
{
    const double(*cc)[2] = jamfe__quad_corner;
    jamfe__cx u = 0.5 * (1 + xi[0]), v = 0.5 * (1 + xi[1]);
    int a, k;
    for (k = 0; k < 3; k++) {
        jamfe__cx X = 0, X1 = 0, X2 = 0, X12 = 0, A, B;
        for (a = 0; a < 4; a++) {
            X += 0.25 * (1 + cc[a][0] * xi[0]) * (1 + cc[a][1] * xi[1]) * S->x[a][k];
            X1 += 0.25 * cc[a][0] * (1 + cc[a][1] * xi[1]) * S->x[a][k];
            X2 += 0.25 * cc[a][1] * (1 + cc[a][0] * xi[0]) * S->x[a][k];
            X12 += 0.25 * cc[a][0] * cc[a][1] * S->x[a][k];
        }
        A = B = 0;
        if (S->smooth) {
            jamfe__cx dA, dB;
            A = (1 - v) * S->c[0][k] + v * S->c[2][k]; /* blend of the edges along u */
            B = (1 - u) * S->c[3][k] + u * S->c[1][k]; /* and along v */
            dA = S->c[2][k] - S->c[0][k];              /* dA/dv */
            dB = S->c[1][k] - S->c[3][k];              /* dB/du */
            X -= u * (1 - u) * A + v * (1 - v) * B;
            X1 -= 0.5 * ((1 - 2 * u) * A + v * (1 - v) * dB);
            X2 -= 0.5 * (u * (1 - u) * dA + (1 - 2 * v) * B);
            X12 -= 0.25 * ((1 - 2 * u) * dA + (1 - 2 * v) * dB);
        }
        if (x) x[k] = X;
        if (t1) t1[k] = X1;
        if (t2) t2[k] = X2;
        if (t11) t11[k] = 0.5 * A;
        if (t22) t22[k] = 0.5 * B;
        if (t12) t12[k] = X12;
    }
}

/* Closest-point projection of p on the patch: Newton on (x(xi) - p).x,xi_k = 0
   (complex, so that the derivative of xi is carried along). Returns 1 when
   the real part converged. (It failed, the Hessian a_ij = t_i.t_j + e.t_ij
   indefinite half a patch away, on edges whose curve had stopped at one end:
   the limiter of jamfe__edge_sigma removes them, docs/theory.md 6.7.) Bit k
   of hold: xi_k stays at its value (a point held on an edge of the patch,
   jamfe__try_facet). */
static int jamfe__surf_project(const jamfe__surf *S, const jamfe__cx p[3], jamfe__cx xi[2], int hold)
{
    int it, k, conv = 0;
    for (it = 0; it < 30; it++) {
        jamfe__cx x[3], t1[3], t2[3], t11[3], t22[3], t12[3], e[3], r1, r2, a11, a12, a22, det, d1, d2;
        jamfe__surf_eval(S, xi, x, t1, t2, t11, t22, t12);
        for (k = 0; k < 3; k++) e[k] = x[k] - p[k];
        r1 = jamfe__cdot(e, t1);
        r2 = jamfe__cdot(e, t2);
        a11 = jamfe__cdot(t1, t1) + jamfe__cdot(e, t11);
        a22 = jamfe__cdot(t2, t2) + jamfe__cdot(e, t22);
        a12 = jamfe__cdot(t1, t2) + jamfe__cdot(e, t12);
        if (hold & 1) { /* xi_1 held on an edge of the patch: Newton in xi_2 alone */
            a12 = r1 = 0;
            a11 = 1;
        }
        if (hold & 2) {
            a12 = r2 = 0;
            a22 = 1;
        }
        det = a11 * a22 - a12 * a12;
        if (creal(det) == 0) return 0;
        d1 = (a22 * r1 - a12 * r2) / det;
        d2 = (a11 * r2 - a12 * r1) / det;
        xi[0] -= d1;
        xi[1] -= d2;
        for (k = 0; k < 2; k++) {
            if (creal(xi[k]) > 3) xi[k] = 3;
            if (creal(xi[k]) < -3) xi[k] = -3;
        }
        if (conv || fabs(creal(d1)) + fabs(creal(d2)) < 1e-12) {
            if (++conv >= 3) return 1;
        }
    }
    return 0;
}

/* The normal at a point held on an edge of a smooth patch (jamfe__try_facet):
   the corners' nodal normals interpolated along the edge, normalised. Both
   patches at a kink have the same nodal normals there, so the contact
   force does not depend on which of them holds the slave (the patches' own
   normals differ by the kink). */
static void jamfe__held_normal(const jamfe__surf *S, const jamfe__cx xi[2], jamfe__cx n[3])
{
    const double(*cc)[2] = jamfe__quad_corner;
    jamfe__cx l;
    int a, k;
    for (k = 0; k < 3; k++) {
        n[k] = 0;
        for (a = 0; a < 4; a++) n[k] += 0.25 * (1 + cc[a][0] * xi[0]) * (1 + cc[a][1] * xi[1]) * S->n[a][k];
    }
    l = csqrt(jamfe__cdot(n, n));
    for (k = 0; k < 3; k++) n[k] /= l;
}

/* The share of a force s v applied at the surface point x(xi) that each
   patch point takes: g_i += s (d x(xi; P) / d P_i)^T v at fixed xi (the
   virtual work s v . dx). Bilinear: s N_a v. On a smooth patch x also
   depends on the corners through the curvature vectors c_e(d, n_a, n_b) and
   on the neighbours through the nodal normals; the chain rule is written
   out below (complex, so that the complex-step tangent differentiates it). */
static void jamfe__surf_force(const struct jamfe__cwork *cw, int f, const jamfe__surf *S, const jamfe__cx (*P)[3],
                              const jamfe__cx xi[2], jamfe__cx s, const jamfe__cx v[3], jamfe__cx *g);

struct jamfe__cwork {
    int *cell_start;   /* [ncell + 1] grid CSR */
    int *cell_list;    /* entries: facet * 27 + image */
    int *cell_fill;    /* [ncell] binning counters */
    size_t cap_start, cap_list, cap_fill; /* their capacities (kept between assemblies) */
    int ncell, nb[3];
    int binned;        /* the grid is binned for the current positions */
    int oom;           /* a binning ran out of memory */
    double lo[3], hs;  /* grid origin and cell size */
    double F[9], rad;  /* F and search radius of the current positions */
    double *x;         /* [3 n_nodes] current positions X + u (the search) */
    double *u;         /* [3 n_nodes] displacements u (the contact forces: jamfe__patch_x) */
    int *cur_f, *cur_i;/* [n_slaves] current pairing */
    double *cur_xi;    /* [2 n_slaves] */
    unsigned char *cur_hold; /* [n_slaves] held xi components of the pairing (jamfe__try_facet) */
    int *stat;         /* [n_slaves] jamfe_contact_status of the last assembly */
    int n_switch[2], first_switch; /* slaves whose status the last assembly changed: opened or
                                      closed, stick <-> slip; the first of them (-1: none) */
    double *tN;        /* [n_slaves] pressure of the last assembly */
    double *ns;        /* [3 n_slaves] current outward normal of the slave's own surface */
    double *te;        /* [3 n_slaves] at a sharp edge: unit direction along the slave's face,
                          away from the edge (reference); 0 elsewhere */
    double *tlen;      /* [n_slaves] at a sharp edge: its tributary strip's length along te */
    int *sbody;        /* [n_slaves] body of each slave */
    int *root;         /* [n_nodes] the independent node of each node's periodic tie (itself if none):
                          two facets with a common root meet at an edge or across a periodic seam */
    double *tT;        /* [4 n_slaves] tangential traction and elastic slip of the last assembly */
    int *fslave;       /* [4 n_facets] slave of each facet corner */
    /* smooth master patches (jamfe__contact_patches) */
    int *pn;           /* [n_facets] points of the facet's Nagata patch; 0: bilinear facet */
    int *pnode;        /* [JAMFE__PMAX n_facets] node of each patch point (the facet's corners first) */
    unsigned char *cn; /* [4 n_facets] facets weighted in the normal at each corner */
    unsigned char *cq; /* [4 JAMFE__CAMAX 4 n_facets] their corners, as patch points */
    double *cw;        /* [4 JAMFE__CAMAX n_facets] their weights */
    int n_smooth;      /* facets with a Nagata patch */
    double *Ke;        /* [(3 JAMFE__NLMAX)^2] local contact tangent */
};
typedef struct jamfe__cwork jamfe__cwork;

/* The slave at corner `corner` of facet f (-1 before jamfe_contact_setup). */
static int jamfe__facet_slave(const jamfe_model *m, int f, int corner)
{
    const jamfe__cwork *c = m->work ? (const jamfe__cwork *)((const jamfe__work *)m->work)->contact : NULL;
    return c && c->fslave ? c->fslave[4 * f + corner] : -1;
}

static void jamfe__cwork_free(struct jamfe__cwork *c)
{
    if (!c) return;
    JAMFE_FREE(c->cell_start);
    JAMFE_FREE(c->cell_list);
    JAMFE_FREE(c->cell_fill);
    JAMFE_FREE(c->x);
    JAMFE_FREE(c->u);
    JAMFE_FREE(c->cur_f);
    JAMFE_FREE(c->cur_i);
    JAMFE_FREE(c->cur_xi);
    JAMFE_FREE(c->cur_hold);
    JAMFE_FREE(c->stat);
    JAMFE_FREE(c->tN);
    JAMFE_FREE(c->ns);
    JAMFE_FREE(c->sbody);
    JAMFE_FREE(c->root);
    JAMFE_FREE(c->tT);
    JAMFE_FREE(c->fslave);
    JAMFE_FREE(c->te);
    JAMFE_FREE(c->tlen);
    JAMFE_FREE(c->pn);
    JAMFE_FREE(c->pnode);
    JAMFE_FREE(c->cn);
    JAMFE_FREE(c->cq);
    JAMFE_FREE(c->cw);
    JAMFE_FREE(c->Ke);
    JAMFE_FREE(c);
}

static void jamfe__image_shift(const jamfe_model *m, int im, double L[3])
{
    int s0 = im % 3 - 1, s1 = (im / 3) % 3 - 1, s2 = im / 9 - 1, i;
    for (i = 0; i < 3; i++) L[i] = s0 * m->A[3 * i] + s1 * m->A[3 * i + 1] + s2 * m->A[3 * i + 2];
}

/* Edge j of the patch: chord d, mean and half-difference of the end
   normals m, e, and the products the curvature vector is made of. */
static void jamfe__edge_geom(const jamfe__surf *S, int j, jamfe__cx d[3], jamfe__cx mv[3], jamfe__cx e[3], jamfe__cx q[4])
{
    const int a0 = jamfe__edge[j][0], b0 = jamfe__edge[j][1];
    int k;
    for (k = 0; k < 3; k++) {
        d[k] = S->x[b0][k] - S->x[a0][k];
        mv[k] = 0.5 * (S->n[a0][k] + S->n[b0][k]);
        e[k] = 0.5 * (S->n[b0][k] - S->n[a0][k]);
    }
    q[0] = jamfe__cdot(mv, mv); /* |m|^2 */
    q[1] = jamfe__cdot(e, e);   /* |e|^2 */
    q[2] = jamfe__cdot(e, d);
    q[3] = jamfe__cdot(mv, d);
}

/* The diagonals' cross product z of the facet whose corners are patch
   points q[0..3], and its length. */
static jamfe__cx jamfe__facet_z(const jamfe__cx (*P)[3], const unsigned char q[4], jamfe__cx d1[3], jamfe__cx d2[3],
                                jamfe__cx z[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        d1[k] = P[q[2]][k] - P[q[0]][k];
        d2[k] = P[q[3]][k] - P[q[1]][k];
    }
    jamfe__ccross(d1, d2, z);
    return csqrt(jamfe__cdot(z, z));
}

/* Nagata's curvature vector of an edge (m, e and q of jamfe__edge_geom): c = -(e.d)/|m|^2 m - (m.d)/(|e|^2 + eta^2) e. */
static void jamfe__edge_c(const jamfe__cx mv[3], const jamfe__cx e[3], const jamfe__cx q[4], jamfe__cx c[3])
{
    int k;
    for (k = 0; k < 3; k++) c[k] = -q[2] / q[0] * mv[k] - q[3] / (q[1] + JAMFE__ETA2) * e[k];
}

/* The limiter of an edge's curvature vector c: r = |c.d| / |d|^2 is its
   part along the chord, which only moves the parameter along the edge (0 by
   symmetry on every edge of a circle's patches). Where a contact zone has
   flattened between two curved nodes the chord lies in one end's tangent
   plane while the other end's normal keeps its tilt; no parabola is
   tangent at both ends, c tends to -d and the curve stops at that end
   (r -> 1, speed |d + c| -> 0): the projection on the patch fails
   (docs/theory.md 6.7, "Limiter"). Above r1 the whole c is scaled by
   sigma = S(r)/r, S = r1 + w tanh((r - r1)/w), w = rmax - r1: smooth (C2),
   S < rmax, and c keeps its direction (no bulge off the chord appears).
   Returns sigma; dsig = dsigma/dr (0 where sigma = 1) and sg = the sign of
   c.d, for the chain rule. */
static jamfe__cx jamfe__edge_sigma(const jamfe__cx d[3], const jamfe__cx c[3], jamfe__cx *dsig, double *sg)
{
    const double w = JAMFE__NAGATA_RMAX - JAMFE__NAGATA_R1;
    jamfe__cx cd = jamfe__cdot(c, d), r, th, S;
    *sg = creal(cd) < 0 ? -1.0 : 1.0;
    r = *sg * cd / jamfe__cdot(d, d);
    *dsig = 0;
    if (!(creal(r) > JAMFE__NAGATA_R1)) return 1;
    th = ctanh((r - JAMFE__NAGATA_R1) / w);
    S = JAMFE__NAGATA_R1 + w * th;
    *dsig = ((1 - th * th) * r - S) / (r * r);
    return S / r;
}

/* The derivatives of w.c (Nagata's c, fixed w) in d, m and e: g[0], g[1],
   g[2] (jamfe__surf_force: the chain rule to the points and normals). */
static void jamfe__edge_grad(const jamfe__cx d[3], const jamfe__cx mv[3], const jamfe__cx e[3], const jamfe__cx q[4],
                             const jamfe__cx w[3], jamfe__cx g[3][3])
{
    jamfe__cx mm = q[0], ed = q[2], md = q[3], den = q[1] + JAMFE__ETA2, wm = jamfe__cdot(w, mv), we = jamfe__cdot(w, e);
    int k;
    for (k = 0; k < 3; k++) {
        g[0][k] = -wm / mm * e[k] - we / den * mv[k];
        g[1][k] = -ed * (w[k] / mm - 2 * wm * mv[k] / (mm * mm)) - d[k] * we / den;
        g[2][k] = -d[k] * wm / mm - md * (w[k] / den - 2 * we * e[k] / (den * den));
    }
}

static void jamfe__surf_make(const struct jamfe__cwork *cw, int f, const jamfe__cx (*P)[3], jamfe__surf *S)
{
    int a, j, k;
    memcpy(S->x, P, sizeof S->x);
    S->smooth = cw->pn[f] > 0;
    S->limited = 0;
    if (!S->smooth) return;
    for (a = 0; a < 4; a++) { /* nodal normals: weighted sum of the unit normals around the corner */
        jamfe__cx sm[3] = {0, 0, 0};
        for (j = 0; j < cw->cn[4 * f + a]; j++) {
            size_t slot = JAMFE__CAMAX * (4 * (size_t)f + a) + j;
            const unsigned char *q = cw->cq + 4 * slot;
            jamfe__cx d1[3], d2[3], z[3], zl = jamfe__facet_z(P, q, d1, d2, z);
            for (k = 0; k < 3; k++) sm[k] += cw->cw[slot] * z[k] / zl;
        }
        S->sl[a] = csqrt(jamfe__cdot(sm, sm));
        for (k = 0; k < 3; k++) S->n[a][k] = sm[k] / S->sl[a];
    }
    for (j = 0; j < 4; j++) { /* curvature vector of each edge */
        jamfe__cx d[3], mv[3], e[3], q[4], dsig, sig;
        double sg;
        jamfe__edge_geom(S, j, d, mv, e, q);
        jamfe__edge_c(mv, e, q, S->c[j]);
        sig = jamfe__edge_sigma(d, S->c[j], &dsig, &sg);
        if (dsig != 0) S->limited |= 1 << j;
        for (k = 0; k < 3; k++) S->c[j][k] *= sig;
    }
}

static void jamfe__surf_force(const struct jamfe__cwork *cw, int f, const jamfe__surf *S, const jamfe__cx (*P)[3],
                              const jamfe__cx xi[2], jamfe__cx s, const jamfe__cx v[3], jamfe__cx *g)
{
    const double(*cc)[2] = jamfe__quad_corner;
    jamfe__cx u, w, beta[4], Gn[4][3];
    int a, j, k;
    for (a = 0; a < 4; a++) {
        jamfe__cx N = 0.25 * (1 + cc[a][0] * xi[0]) * (1 + cc[a][1] * xi[1]);
        for (k = 0; k < 3; k++) g[3 * a + k] += s * N * v[k];
    }
    if (!S->smooth) return;
    u = 0.5 * (1 + xi[0]);
    w = 0.5 * (1 + xi[1]);
    beta[0] = u * (1 - u) * (1 - w); /* x = bilinear - sum_e beta_e c_e */
    beta[1] = w * (1 - w) * u;
    beta[2] = u * (1 - u) * w;
    beta[3] = w * (1 - w) * (1 - u);
    memset(Gn, 0, sizeof Gn); /* d(v . x)/d n_a */
    for (j = 0; j < 4; j++) {
        /* w.c = -(e.d)(w.m)/|m|^2 - (m.d)(w.e)/den, den = |e|^2 + eta^2,
           and its derivatives in d, m, e for w = v (jamfe__edge_grad); the
           limited c = sigma(r) c adds v.c sigma' dr, r = |c.d|/|d|^2 (its
           derivatives: the same with w = d, plus c through d itself) */
        const int a0 = jamfe__edge[j][0], b0 = jamfe__edge[j][1];
        jamfe__cx d[3], mv[3], e[3], q4[4], sb, cf[3], sig, dsig, gv[3][3], gw[3][3], vc = 0, dd = 0;
        double sg;
        jamfe__edge_geom(S, j, d, mv, e, q4);
        jamfe__edge_c(mv, e, q4, cf);
        sig = jamfe__edge_sigma(d, cf, &dsig, &sg);
        sb = -s * beta[j];
        jamfe__edge_grad(d, mv, e, q4, v, gv);
        if (dsig != 0) {
            jamfe__cx r;
            jamfe__edge_grad(d, mv, e, q4, d, gw);
            dd = jamfe__cdot(d, d);
            vc = jamfe__cdot(v, cf);
            r = sg * jamfe__cdot(cf, d) / dd;
            for (k = 0; k < 3; k++) { /* gw: dr/d(d, m, e) */
                gw[0][k] = sg * (gw[0][k] + cf[k]) / dd - 2 * r * d[k] / dd;
                gw[1][k] = sg * gw[1][k] / dd;
                gw[2][k] = sg * gw[2][k] / dd;
            }
        }
        for (k = 0; k < 3; k++) {
            jamfe__cx qd = sig * gv[0][k], qm = sig * gv[1][k], qe = sig * gv[2][k];
            if (dsig != 0) {
                qd += vc * dsig * gw[0][k];
                qm += vc * dsig * gw[1][k];
                qe += vc * dsig * gw[2][k];
            }
            g[3 * b0 + k] += sb * qd;
            g[3 * a0 + k] -= sb * qd;
            Gn[a0][k] += sb * 0.5 * (qm - qe);
            Gn[b0][k] += sb * 0.5 * (qm + qe);
        }
    }
    for (a = 0; a < 4; a++) { /* through n_a = sum/|sum| to the facets' normals and their points */
        jamfe__cx gn = jamfe__cdot(Gn[a], S->n[a]), gh[3];
        for (k = 0; k < 3; k++) gh[k] = (Gn[a][k] - gn * S->n[a][k]) / S->sl[a];
        for (j = 0; j < cw->cn[4 * f + a]; j++) {
            size_t slot = JAMFE__CAMAX * (4 * (size_t)f + a) + j;
            const unsigned char *q = cw->cq + 4 * slot;
            jamfe__cx d1[3], d2[3], z[3], zl = jamfe__facet_z(P, q, d1, d2, z), nu[3], hn, h[3], c1[3], c2[3];
            for (k = 0; k < 3; k++) nu[k] = z[k] / zl;
            hn = jamfe__cdot(gh, nu);
            for (k = 0; k < 3; k++) h[k] = cw->cw[slot] * (gh[k] - hn * nu[k]) / zl;
            jamfe__ccross(d2, h, c1); /* d(h.(d1 x d2))/d d1 */
            jamfe__ccross(h, d1, c2); /* and / d d2 */
            for (k = 0; k < 3; k++) {
                g[3 * q[2] + k] += c1[k];
                g[3 * q[0] + k] -= c1[k];
                g[3 * q[3] + k] += c2[k];
                g[3 * q[1] + k] -= c2[k];
            }
        }
    }
}

/* Lattice vector L = A s of the integer shift s. */
static void jamfe__shift_L(const jamfe_model *m, const int s[3], double L[3])
{
    int i;
    for (i = 0; i < 3; i++) L[i] = s[0] * m->A[3 * i] + s[1] * m->A[3 * i + 1] + s[2] * m->A[3 * i + 2];
}

/* Local point: tie node and offset of each component of node n shifted by
   the lattice vector A sh (sh = 0: the master cell). */
static void jamfe__local(const jamfe_model *m, int n, const int sh[3], int r[3], double D[3][3])
{
    double L[3];
    int i, k;
    jamfe__shift_L(m, sh, L);
    for (i = 0; i < 3; i++) {
        r[i] = m->tie[3 * n + i];
        for (k = 0; k < 3; k++) D[i][k] = m->mesh.X[3 * (size_t)n + k] - m->mesh.X[3 * (size_t)r[i] + k] + L[k];
    }
}

/* The lattice shift of image im (0..26, 13 = the master cell). */
static void jamfe__img_shift(int im, int s[3])
{
    s[0] = im % 3 - 1;
    s[1] = (im / 3) % 3 - 1;
    s[2] = im / 9 - 1;
}

/* Number of points of facet f's master patch. */
static int jamfe__npatch(const jamfe__cwork *c, int f) { return c->pn[f] > 0 ? c->pn[f] : 4; }

/* Node of patch point i of facet f (its corners first). */
static int jamfe__pnode(const jamfe_model *m, const jamfe__cwork *c, int f, int i)
{
    return c->pn[f] > 0 ? c->pnode[JAMFE__PMAX * (size_t)f + i] : m->facet[4 * f + i];
}

/* Current (complex) positions of facet f's patch points in image img (the
   neighbours' points move with the image too: they enter only through
   differences), relative to the point O of the reference configuration:
   x - O = ((X - O) + L) + (u + (F - I) L), L the image's lattice shift.
   Why relative: the gap is a difference of nearly equal positions. Formed
   from absolute positions (|x| up to twice the cell, with the images) it
   carries a rounding of 1e-16 |x| ~ 4e-19 m that changes with every
   correction of u; eps_N turns it into a force noise that sets Newton's
   floor (|R|/f_ref ~ 3e-8 on the square R = 0 array, with stresses then
   known to ~1e-6 only, through the sliding rows' soft modes). With O the
   slave's reference position, X - O + L is rounded once (a fixed
   perturbation of the geometry, no noise) and the changing part is u,
   some 100 times smaller than |x|: the floor drops to ~5e-10. */
static void jamfe__patch_x(const jamfe_model *m, const jamfe__cwork *c, const double F[9], int f, int img,
                           const double O[3], jamfe__cx (*P)[3])
{
    int i, k, np = jamfe__npatch(c, f), s[3];
    double L[3], HL[3];
    jamfe__img_shift(img, s);
    jamfe__shift_L(m, s, L);
    for (k = 0; k < 3; k++) HL[k] = (F[3 * k] - (k == 0)) * L[0] + (F[3 * k + 1] - (k == 1)) * L[1] + (F[3 * k + 2] - (k == 2)) * L[2];
    for (i = 0; i < np; i++) {
        size_t n = (size_t)jamfe__pnode(m, c, f, i);
        const double *X = m->mesh.X + 3 * n, *u = c->u + 3 * n;
        for (k = 0; k < 3; k++) P[i][k] = ((X[k] - O[k]) + L[k]) + (u[k] + HL[k]);
    }
}

/* Tie nodes and offsets (jamfe__local) of facet f's patch points in image img. */
static void jamfe__patch_local(const jamfe_model *m, const jamfe__cwork *c, int f, int img, int *rn, double (*D)[3])
{
    int i, np = jamfe__npatch(c, f), s[3];
    jamfe__img_shift(img, s);
    for (i = 0; i < np; i++) jamfe__local(m, jamfe__pnode(m, c, f, i), s, rn + 3 * i, D + 3 * i);
}

/* The patch of facet f in image img at the current positions. */
static void jamfe__patch(const jamfe_model *m, const jamfe__cwork *c, const double F[9], int f, int img, jamfe__surf *S)
{
    static const double origin[3] = {0, 0, 0};
    jamfe__cx P[JAMFE__PMAX][3];
    jamfe__patch_x(m, c, F, f, img, origin, P);
    jamfe__surf_make(c, f, (const jamfe__cx(*)[3])P, S);
}

/* Contact forces of one slave (local point 0) against the master patch of
   facet fc (local points 1..npc) and, when has_anchor, the anchor facet fa
   (the next npa points) with the anchor at natural coordinates xa. r[3 nl]
   receives the forces (internal force convention, the residual's sign).
   force = 1 or 2 imposes stick or slip (0: the return map decides; the
   tangent's complex-step evaluations pass the status found).
   Returns the status (0 open, 1 stick, 2 slip) and the normal pressure. */
typedef struct jamfe__cpar {
    double A, eps_n, mu, s;
    double kT; /* exact stick: the tangential penalty of the augmented Lagrangian (0: elastic slip) */
    int hold;  /* the contact point is held on an edge of a smooth patch (jamfe__try_facet) */
} jamfe__cpar;

/* ---- Coulomb friction: the return map ----
   The tangential traction of a slave in contact is a spring between the
   slave and its anchor (the point of the master surface where it stuck),
   plus, for exact stick, the multiplier lambda_T of the augmented
   Lagrangian: the trial traction tr. The return map projects it on the
   Coulomb cone |t_T| <= mu t_N:
       |tr| <= mu t_N:  stick, t_T = tr
       |tr| >  mu t_N:  slip,  t_T = mu t_N tr / |tr|   (back along the trial
                                                        direction onto the cone)
   force (JAMFE_CONTACT_STICK or _SLIP, 0: decide) imposes the branch: the
   complex-step evaluations of the tangent follow the branch the real
   evaluation took, so the tangent is that of one smooth branch. */
static jamfe_contact_status jamfe__friction_return_map(const jamfe__cx tr[3], jamfe__cx mu_tN, int force,
                                                       jamfe__cx tT[3])
{
    jamfe__cx tt = 0, tl;
    int k;
    for (k = 0; k < 3; k++) tt += tr[k] * tr[k];
    if (force ? force == JAMFE_CONTACT_STICK : creal(tt) <= creal(mu_tN) * creal(mu_tN)) {
        for (k = 0; k < 3; k++) tT[k] = tr[k];
        return JAMFE_CONTACT_STICK;
    }
    tl = csqrt(tt);
    for (k = 0; k < 3; k++) tT[k] = mu_tN * tr[k] / tl;
    return JAMFE_CONTACT_SLIP;
}

/* The anchor update of a slip, for the elastic-slip law (the spring of
   stiffness mu t_N / s reaches the cone at the length s): after a converged
   increment the anchor moves to s behind the slave along the slip direction,
   so the spring stays at the cone, L = p - s g_T / |g_T|, g_T the slave's
   offset p - x_anchor projected on the tangent plane of the contact normal
   n (jamfe__contact_commit; exact stick moves the anchor to the slave and
   keeps the traction in the multiplier instead). */
static void jamfe__slip_anchor(const double p[3], const double xan[3], const double n[3], double s, double L[3])
{
    double gT[3], dn = 0, gl = 0;
    int i;
    for (i = 0; i < 3; i++) dn += (p[i] - xan[i]) * n[i];
    for (i = 0; i < 3; i++) {
        gT[i] = p[i] - xan[i] - dn * n[i];
        gl += gT[i] * gT[i];
    }
    gl = sqrt(gl);
    for (i = 0; i < 3; i++) L[i] = p[i] - s * gT[i] / gl;
}

static jamfe_contact_status jamfe__contact_kernel(const jamfe__cpar *cp, const jamfe__cwork *cw, int fc, int fa, const jamfe__cx (*x)[3],
                                 const double xi0[2], int has_anchor, const double xa[2], const double lam[4], int force,
                                 jamfe__cx *r, double *tN_out, double xi_out[2], double *W, double tT_out[4])
{
    jamfe__surf S;
    jamfe__cx xi[2], t1[3], t2[3], xc[3], n[3], nn, g = 0, tN, A;
    jamfe_contact_status st = JAMFE_CONTACT_STICK;
    int k, npc = jamfe__npatch(cw, fc), nl = 1 + npc + (has_anchor ? jamfe__npatch(cw, fa) : 0);
    memset(r, 0, sizeof(jamfe__cx) * 3 * (size_t)nl);
    xi[0] = xi0[0];
    xi[1] = xi0[1];
    *tN_out = 0;
    jamfe__surf_make(cw, fc, x + 1, &S);
    if (S.smooth) jamfe__surf_project(&S, x[0], xi, cp->hold);
    else jamfe__project(x + 1, x[0], xi);
    if (xi_out) {
        xi_out[0] = creal(xi[0]);
        xi_out[1] = creal(xi[1]);
    }
    jamfe__surf_eval(&S, xi, xc, t1, t2, NULL, NULL, NULL);
    jamfe__ccross(t1, t2, n);
    nn = csqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (k = 0; k < 3; k++) n[k] /= nn;
    if (cp->hold && S.smooth) jamfe__held_normal(&S, xi, n);
    for (k = 0; k < 3; k++) g += (x[0][k] - xc[k]) * n[k];
    /* normal law: t_N = <lambda_N - eps_N g>, the penalty with lambda_N = 0 */
    tN = lam[3] - cp->eps_n * g;
    if (!(creal(tN) > 0)) return JAMFE_CONTACT_OPEN;
    *tN_out = creal(tN);
    A = cp->A;
    if (W) *W += 0.5 * creal(A) * creal(tN) * creal(tN) / cp->eps_n; /* penalty energy */
    for (k = 0; k < 3; k++) r[k] -= A * tN * n[k];
    jamfe__surf_force(cw, fc, &S, x + 1, xi, A * tN, n, r + 3);
    if (has_anchor && cp->mu > 0) {
        jamfe__surf Sa;
        jamfe__cx xan[3], gT[3], dn = 0, g2 = 0, tT[3], xia[2], tr[3], ln = 0;
        xia[0] = xa[0];
        xia[1] = xa[1];
        jamfe__surf_make(cw, fa, x + 1 + npc, &Sa);
        jamfe__surf_eval(&Sa, xia, xan, NULL, NULL, NULL, NULL, NULL);
        for (k = 0; k < 3; k++) dn += (x[0][k] - xan[k]) * n[k];
        for (k = 0; k < 3; k++) {
            gT[k] = x[0][k] - xan[k] - dn * n[k];
            g2 += gT[k] * gT[k];
        }
        /* trial traction: the multiplier (exact stick) plus the spring; the
           multiplier is kept in the tangent plane of the current contact */
        for (k = 0; k < 3; k++) ln += lam[k] * n[k];
        for (k = 0; k < 3; k++) tr[k] = lam[k] - ln * n[k] + (cp->kT > 0 ? cp->kT * gT[k] : cp->mu * tN / cp->s * gT[k]);
        st = jamfe__friction_return_map(tr, cp->mu * tN, force, tT);
        if (W && st == JAMFE_CONTACT_STICK) /* elastic slip energy */
            *W += 0.5 * creal(A) * (cp->kT > 0 ? cp->kT : cp->mu * creal(tN) / cp->s) * creal(g2);
        else if (W) /* the spring at its limit */
            *W += cp->kT > 0 ? 0.5 * creal(A) * cp->mu * creal(tN) * cp->mu * creal(tN) / cp->kT
                             : 0.5 * creal(A) * cp->mu * creal(tN) * cp->s;
        if (tT_out) {
            for (k = 0; k < 3; k++) tT_out[k] = creal(tT[k]);
            tT_out[3] = sqrt(creal(g2)); /* elastic slip */
        }
        for (k = 0; k < 3; k++) r[k] += A * tT[k];
        jamfe__surf_force(cw, fa, &Sa, x + 1 + npc, xia, -A, tT, r + 3 + 3 * npc);
    }
    return st;
}

/* The smooth master patches (see "Smooth master surfaces" above): for each
   facet, the points its Nagata patch depends on and, at each corner, the
   facets whose normals make the nodal normal, with their weights.
   Surface points are grouped through the periodic ties: the facet corners
   at one independent node (rep) whose facets face within 60 degrees of each
   other are one point of one face, so the normal where a fibre's surface
   crosses the cell boundary includes the facets on the other side (moved by
   their lattice shift). Weights in the reference configuration: 1/|z_f|
   (z_f the facet's diagonal cross product, twice its area), which makes the
   sum exact on any circle however the nodes are spaced (the chords' normals
   deviate by half their angle, in proportion to their length); or, with
   Nex (exact reference normals per node, NULL: none), the least change of
   those weights that makes the sum point along Nex, where that needs no
   negative weight (the flat side's normal at the point where it meets a
   corner arc). A facet whose corner normals all equal its own normal stays
   bilinear. */
static jamfe_result jamfe__contact_patches(jamfe_model *m, jamfe__cwork *c, const double *Nex)
{
    int nf = m->n_facets, nn = m->mesh.n_nodes, f, k, i, j, q, ng = 0, fail = 0;
    int *head = NULL, *gnext = NULL, *grp = NULL, *gstart = NULL, *gmem = NULL;
    double *gsum = NULL, *nu = NULL, *zl = NULL, *wm = NULL;
    jamfe_result r = JAMFE_ERR_ALLOC;
    c->n_smooth = 0;
    if (nf == 0) return JAMFE_OK;
    JAMFE_FREE(c->pn);
    JAMFE_FREE(c->pnode);
    JAMFE_FREE(c->cn);
    JAMFE_FREE(c->cq);
    JAMFE_FREE(c->cw);
    c->pn = (int *)jamfe__calloc((size_t)nf, sizeof(int));
    c->pnode = (int *)jamfe__calloc(JAMFE__PMAX * (size_t)nf, sizeof(int));
    c->cn = (unsigned char *)jamfe__calloc(4 * (size_t)nf, 1);
    c->cq = (unsigned char *)jamfe__calloc(16 * JAMFE__CAMAX * (size_t)nf, 1);
    c->cw = (double *)jamfe__calloc(4 * JAMFE__CAMAX * (size_t)nf, sizeof(double));
    if (!c->pn || !c->pnode || !c->cn || !c->cq || !c->cw) return JAMFE_ERR_ALLOC;
    if (m->copt.surface == JAMFE_SURFACE_FACETED) return JAMFE_OK;
    head = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    gnext = (int *)jamfe__calloc(4 * (size_t)nf, sizeof(int));
    grp = (int *)jamfe__calloc(4 * (size_t)nf, sizeof(int));
    gstart = (int *)jamfe__calloc(4 * (size_t)nf + 1, sizeof(int));
    gmem = (int *)jamfe__calloc(4 * (size_t)nf, sizeof(int));
    gsum = (double *)jamfe__calloc(12 * (size_t)nf, sizeof(double));
    nu = (double *)jamfe__calloc(3 * (size_t)nf, sizeof(double));
    zl = (double *)jamfe__calloc((size_t)nf, sizeof(double));
    wm = (double *)jamfe__calloc(4 * (size_t)nf, sizeof(double));
    if (!head || !gnext || !grp || !gstart || !gmem || !gsum || !nu || !zl || !wm) goto done;
    for (i = 0; i < nn; i++) head[i] = -1;
    for (f = 0; f < nf; f++) { /* reference unit normals and sizes */
        const int *fq = m->facet + 4 * f;
        double d1[3], d2[3], z[3];
        for (k = 0; k < 3; k++) {
            d1[k] = m->mesh.X[3 * (size_t)fq[2] + k] - m->mesh.X[3 * (size_t)fq[0] + k];
            d2[k] = m->mesh.X[3 * (size_t)fq[3] + k] - m->mesh.X[3 * (size_t)fq[1] + k];
        }
        jamfe__cross3(d1, d2, z);
        zl[f] = jamfe__norm3(z);
        for (k = 0; k < 3; k++) nu[3 * f + k] = zl[f] > 0 ? z[k] / zl[f] : 0;
    }
    for (f = 0; f < nf; f++) /* group the corners into surface points */
        for (k = 0; k < 4; k++) {
            int rp = m->rep[m->facet[4 * f + k]], g;
            const double *v = nu + 3 * f;
            for (g = head[rp]; g >= 0; g = gnext[g]) {
                const double *gs = gsum + 3 * (size_t)g;
                if (gs[0] * v[0] + gs[1] * v[1] + gs[2] * v[2] > 0.5 * sqrt(gs[0] * gs[0] + gs[1] * gs[1] + gs[2] * gs[2]))
                    break;
            }
            if (g < 0) {
                g = ng++;
                gnext[g] = head[rp];
                head[rp] = g;
            }
            for (i = 0; i < 3; i++) gsum[3 * (size_t)g + i] += v[i];
            grp[4 * f + k] = g;
            gstart[g + 1]++;
        }
    for (i = 0; i < ng; i++) gstart[i + 1] += gstart[i];
    for (i = 0; i < ng; i++) gnext[i] = gstart[i]; /* fill pointers */
    for (i = 0; i < 4 * nf; i++) gmem[gnext[grp[i]]++] = i;
    for (i = 0; i < ng; i++) { /* weights of each surface point */
        int a0 = gstart[i], a1 = gstart[i + 1], rp = m->rep[m->facet[gmem[a0]]];
        double avg[3] = {0, 0, 0}, l, wmax = 0;
        for (j = a0; j < a1; j++) {
            f = gmem[j] / 4;
            wm[gmem[j]] = zl[f] > 0 ? 1.0 / zl[f] : 0;
            for (k = 0; k < 3; k++) avg[k] += wm[gmem[j]] * nu[3 * f + k];
        }
        l = sqrt(avg[0] * avg[0] + avg[1] * avg[1] + avg[2] * avg[2]);
        if (Nex && l > 0) {
            const double *N = Nex + 3 * (size_t)rp;
            double e1[3], e2[3], el, M[4], rr[2], det, y[2], nw[4 * JAMFE__CAMAX], mn = 0;
            int nm = a1 - a0, ok = nm <= 4 * JAMFE__CAMAX;
            if (ok && (N[0] * avg[0] + N[1] * avg[1] + N[2] * avg[2]) > 0.5 * l) {
                /* least-norm change dw with (sum (w + dw) nu) x N = 0: the two
                   components in the tangent plane (e1, e2) of N vanish */
                for (k = 0; k < 3; k++) e1[k] = avg[k] / l - N[k] * (avg[0] * N[0] + avg[1] * N[1] + avg[2] * N[2]) / l;
                el = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
                if (el < 1e-14) continue; /* the average is already N */
                for (k = 0; k < 3; k++) e1[k] /= el;
                e2[0] = N[1] * e1[2] - N[2] * e1[1];
                e2[1] = N[2] * e1[0] - N[0] * e1[2];
                e2[2] = N[0] * e1[1] - N[1] * e1[0];
                M[0] = M[1] = M[3] = rr[0] = rr[1] = 0;
                for (j = a0; j < a1; j++) {
                    const double *v = nu + 3 * (gmem[j] / 4);
                    double p1 = v[0] * e1[0] + v[1] * e1[1] + v[2] * e1[2], p2 = v[0] * e2[0] + v[1] * e2[1] + v[2] * e2[2];
                    M[0] += p1 * p1;
                    M[1] += p1 * p2;
                    M[3] += p2 * p2;
                    rr[0] += p1 * wm[gmem[j]];
                    rr[1] += p2 * wm[gmem[j]];
                }
                M[0] += 1e-12 * (M[0] + M[3]);
                M[3] += 1e-12 * (M[0] + M[3]) + 1e-300;
                det = M[0] * M[3] - M[1] * M[1];
                y[0] = (M[3] * rr[0] - M[1] * rr[1]) / det;
                y[1] = (M[0] * rr[1] - M[1] * rr[0]) / det;
                for (j = a0; j < a1; j++) {
                    const double *v = nu + 3 * (gmem[j] / 4);
                    double p1 = v[0] * e1[0] + v[1] * e1[1] + v[2] * e1[2], p2 = v[0] * e2[0] + v[1] * e2[1] + v[2] * e2[2];
                    nw[j - a0] = wm[gmem[j]] - p1 * y[0] - p2 * y[1];
                    if (nw[j - a0] > wmax) wmax = nw[j - a0];
                    if (nw[j - a0] < mn) mn = nw[j - a0];
                }
                if (mn >= -1e-9 * wmax) /* else keep 1/|z_f|: Nex lies outside the facets' cone */
                    for (j = a0; j < a1; j++) wm[gmem[j]] = nw[j - a0] > 1e-12 * wmax ? nw[j - a0] : 0.0;
            }
        }
    }
    for (f = 0; f < nf; f++) { /* the patch of each facet */
        int np = 4, flat = 1;
        int *pnode = c->pnode + JAMFE__PMAX * (size_t)f;
        for (k = 0; k < 4; k++) pnode[k] = m->facet[4 * f + k];
        for (k = 0; k < 4 && !fail; k++) {
            int g = grp[4 * f + k], a0 = gstart[g], a1 = gstart[g + 1], nc = 0, cfac[JAMFE__CAMAX];
            double sum[3] = {0, 0, 0}, l;
            for (j = a0; j < a1; j++) {
                /* a member facet enters through its unit normal, which only
                   differences of its corners make: its own (master-cell)
                   corners serve whatever lattice shift brings it to this
                   corner, and a facet met twice (its copies above and below
                   a periodic z boundary) once, with both weights */
                int f2 = gmem[j] / 4, e;
                size_t slot;
                if (wm[gmem[j]] == 0) continue;
                for (i = 0; i < 3; i++) sum[i] += wm[gmem[j]] * nu[3 * f2 + i];
                for (e = 0; e < nc; e++)
                    if (cfac[e] == f2) break;
                slot = JAMFE__CAMAX * (4 * (size_t)f + k) + e;
                if (e < nc) {
                    c->cw[slot] += wm[gmem[j]];
                    continue;
                }
                if (nc == JAMFE__CAMAX) {
                    fail = 1;
                    break;
                }
                for (q = 0; q < 4; q++) { /* f2's corners as patch points */
                    int node = m->facet[4 * f2 + q], p;
                    for (p = 0; p < np; p++)
                        if (pnode[p] == node) break;
                    if (p == np) {
                        if (np == JAMFE__PMAX) {
                            fail = 1;
                            break;
                        }
                        pnode[np++] = node;
                    }
                    c->cq[4 * slot + q] = (unsigned char)p;
                }
                cfac[nc] = f2;
                c->cw[slot] = wm[gmem[j]];
                nc++;
            }
            c->cn[4 * f + k] = (unsigned char)nc;
            l = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
            for (i = 0; i < 3; i++)
                if (!(l > 0) || fabs(sum[i] / l - nu[3 * f + i]) > 1e-10) flat = 0;
        }
        if (fail) { /* more points than a patch holds: this facet stays bilinear */
            fail = 0;
            flat = 1;
        }
        c->pn[f] = flat ? 0 : np;
        c->n_smooth += !flat;
    }
    r = JAMFE_OK;
done:
    JAMFE_FREE(head);
    JAMFE_FREE(gnext);
    JAMFE_FREE(grp);
    JAMFE_FREE(gstart);
    JAMFE_FREE(gmem);
    JAMFE_FREE(gsum);
    JAMFE_FREE(nu);
    JAMFE_FREE(zl);
    JAMFE_FREE(wm);
    return r;
}

JAMFE_API jamfe_result jamfe_contact_setup(jamfe_model *m, const jamfe_contact_opts *o)
{
    int *mark, *next, *fsl, *cnt, f, k, i, ns = 0;
    double *nsum, *te, *tlen;
    double area = 0;
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe__cwork *c;
    if (!m->periodic) return jamfe__fail(m, JAMFE_ERR_ARG, "contact: call jamfe_periodic first (it finds the surfaces)");
    if (!o || !(o->mu >= 0) || !isfinite(o->mu)) return jamfe__fail(m, JAMFE_ERR_ARG, "contact: mu must be >= 0");
    if (o->slip_tol < 0 || !isfinite(o->slip_tol) || o->slip_tol >= 1)
        return jamfe__fail(m, JAMFE_ERR_ARG, "contact: slip tolerance must be 0 < f < 1 (got %g)", o->slip_tol);
    if (o->penalty < 0 || !isfinite(o->penalty)) return jamfe__fail(m, JAMFE_ERR_ARG, "contact: penalty must be > 0");
    if (o->friction != JAMFE_FRICTION_PENALTY && o->friction != JAMFE_FRICTION_EXACT)
        return jamfe__fail(m, JAMFE_ERR_ARG, "contact: unknown friction law %d", o->friction);
    if (o->normal != JAMFE_NORMAL_PENALTY && o->normal != JAMFE_NORMAL_EXACT)
        return jamfe__fail(m, JAMFE_ERR_ARG, "contact: unknown normal law %d", o->normal);
    if (o->cell != JAMFE_CELL_SUPER && o->cell != JAMFE_CELL_MASTER) return jamfe__fail(m, JAMFE_ERR_ARG, "contact: unknown cell mode");
    if (o->surface != JAMFE_SURFACE_SMOOTH && o->surface != JAMFE_SURFACE_FACETED)
        return jamfe__fail(m, JAMFE_ERR_ARG, "contact: unknown surface %d", o->surface);
    m->copt = *o;
    if (m->copt.slip_tol == 0) m->copt.slip_tol = 5e-4;
    if (m->copt.penalty == 0) m->copt.penalty = 10.0;
    /* Slaves: one per node and face. A node on a sharp edge of a body (the
       corners of square fibres) gets one slave for each face, with that
       face's normal and tributary area; facets meet in one face when their
       normals are within 60 degrees (curved, faceted surfaces stay one face).
       A single slave there would have a diagonal normal, match the faces of
       both neighbours and press its whole area on whichever the search met
       first. */
    mark = (int *)jamfe__calloc((size_t)m->mesh.n_nodes + 4 * (size_t)m->n_facets, sizeof(int));
    fsl = (int *)jamfe__calloc(4 * (size_t)m->n_facets + 1, sizeof(int));
    nsum = (double *)jamfe__calloc(12 * (size_t)m->n_facets + 1, sizeof(double));
    te = (double *)jamfe__calloc(12 * (size_t)m->n_facets + 1, sizeof(double));
    if (!mark || !fsl || !nsum || !te) {
        JAMFE_FREE(mark);
        JAMFE_FREE(fsl);
        JAMFE_FREE(nsum);
        JAMFE_FREE(te);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    next = mark + m->mesh.n_nodes; /* [4 n_facets] next slave of the same node */
    for (k = 0; k < m->mesh.n_nodes; k++) mark[k] = -1;
    JAMFE_FREE(m->slave);
    JAMFE_FREE(m->slave_area);
    m->slave = (int *)jamfe__calloc(4 * (size_t)m->n_facets, sizeof(int));
    m->slave_area = (double *)jamfe__calloc(4 * (size_t)m->n_facets, sizeof(double));
    if (!m->slave || !m->slave_area) {
        JAMFE_FREE(mark);
        JAMFE_FREE(fsl);
        JAMFE_FREE(nsum);
        JAMFE_FREE(te);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    for (f = 0; f < m->n_facets; f++) {
        const int *q = m->facet + 4 * f;
        const double *x0 = m->mesh.X + 3 * (size_t)q[0], *x1 = m->mesh.X + 3 * (size_t)q[1],
                     *x2 = m->mesh.X + 3 * (size_t)q[2], *x3 = m->mesh.X + 3 * (size_t)q[3];
        double d1[3], d2[3], cr[3], A;
        for (k = 0; k < 3; k++) {
            d1[k] = x2[k] - x0[k];
            d2[k] = x3[k] - x1[k];
        }
        jamfe__cross3(d1, d2, cr);
        A = 0.5 * jamfe__norm3(cr); /* planar quad: half the diagonals' cross */
        area += A;
        for (k = 0; k < 4; k++) {
            int sl, a;
            for (sl = mark[q[k]]; sl >= 0; sl = next[sl]) { /* a face of this node within 60 degrees */
                const double *v = nsum + 3 * (size_t)sl;
                double dot = v[0] * cr[0] + v[1] * cr[1] + v[2] * cr[2];
                if (dot > 0.5 * jamfe__norm3(v) * 2 * A) break; /* |cr| = 2 A */
            }
            if (sl < 0) {
                sl = ns++;
                m->slave[sl] = q[k];
                next[sl] = mark[q[k]];
                mark[q[k]] = sl;
            }
            for (i = 0; i < 3; i++) nsum[3 * (size_t)sl + i] += cr[i];
            for (a = 0; a < 4; a++) /* toward the centroid of the face's facets, for te below */
                for (i = 0; i < 3; i++)
                    te[3 * (size_t)sl + i] += 0.25 * (m->mesh.X[3 * (size_t)q[a] + i] - m->mesh.X[3 * (size_t)q[k] + i]);
            m->slave_area[sl] += 0.25 * A;
            fsl[4 * f + k] = sl;
        }
    }
    /* slaves at a sharp edge: the direction along their face away from the
       edge, te = (centroid of the face's facets at the node - node) with
       its component along the edge (n_a x n_b, the two faces' normals)
       removed; 0 for a node with one face. jamfe__try_facet keeps such a
       slave off master faces that lie on the other side of the edge (the
       four corners of square fibres meet at one point once the gaps close:
       a corner's x-face must pair with the fibre of its own row, not the
       diagonal one) */
    for (k = 0; k < ns; k++) {
        int other = mark[m->slave[k]] == k ? next[k] : mark[m->slave[k]];
        const double *na = nsum + 3 * (size_t)k, *nb = nsum + 3 * (size_t)(other < 0 ? k : other);
        double *t = te + 3 * (size_t)k, e[3], el, d = 0, tl = 0;
        if (other < 0) {
            t[0] = t[1] = t[2] = 0;
            continue;
        }
        jamfe__cross3(na, nb, e);
        el = jamfe__norm3(e);
        for (i = 0; i < 3; i++) d += t[i] * (el > 0 ? e[i] / el : 0);
        for (i = 0; i < 3; i++) {
            t[i] -= d * (el > 0 ? e[i] / el : 0);
            tl += t[i] * t[i];
        }
        for (i = 0; i < 3; i++) t[i] = tl > 0 ? t[i] / sqrt(tl) : 0;
    }
    /* and the length of its tributary strip along te: the mean distance
       along te from the node to the centroids of its facets (half a facet) */
    tlen = (double *)jamfe__calloc((size_t)ns + 1, sizeof(double));
    cnt = (int *)jamfe__calloc((size_t)ns + 1, sizeof(int));
    if (!tlen || !cnt) {
        JAMFE_FREE(tlen);
        JAMFE_FREE(cnt);
        JAMFE_FREE(mark);
        JAMFE_FREE(nsum);
        JAMFE_FREE(fsl);
        JAMFE_FREE(te);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    for (f = 0; f < m->n_facets; f++)
        for (k = 0; k < 4; k++) {
            int sl = fsl[4 * f + k], a;
            const double *t = te + 3 * (size_t)sl;
            for (a = 0; a < 4; a++)
                for (i = 0; i < 3; i++)
                    tlen[sl] += 0.25 * (m->mesh.X[3 * (size_t)m->facet[4 * f + a] + i] - m->mesh.X[3 * (size_t)m->slave[sl] + i]) * t[i];
            cnt[sl]++;
        }
    for (k = 0; k < ns; k++) tlen[k] = cnt[k] > 0 ? tlen[k] / cnt[k] : 0;
    JAMFE_FREE(cnt);
    JAMFE_FREE(mark);
    JAMFE_FREE(nsum);
    m->n_slaves = ns;
    m->h_contact = m->n_facets > 0 ? sqrt(area / m->n_facets) : m->lchar;
    m->eps_n = m->copt.penalty * m->mat.E / m->h_contact;
    m->s_slip = m->copt.slip_tol * m->h_contact;
    /* exact stick: the multiplier carries the traction (augmented Lagrangian)
       with a tangential penalty eps_N that does not depend on the pressure,
       so the elastic slip is driven to zero; s/100 sets its tolerance */
    if (m->copt.friction == JAMFE_FRICTION_EXACT) m->s_slip *= 0.01;
    c = (jamfe__cwork *)jamfe__calloc(1, sizeof *c);
    if (!c) {
        JAMFE_FREE(fsl);
        JAMFE_FREE(te);
        JAMFE_FREE(tlen);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    c->fslave = fsl;
    c->te = te;
    c->tlen = tlen;
    c->x = (double *)jamfe__calloc(3 * (size_t)m->mesh.n_nodes, sizeof(double));
    c->u = (double *)jamfe__calloc(3 * (size_t)m->mesh.n_nodes, sizeof(double));
    c->cur_f = (int *)jamfe__calloc((size_t)ns, sizeof(int));
    c->cur_i = (int *)jamfe__calloc((size_t)ns, sizeof(int));
    c->cur_xi = (double *)jamfe__calloc(2 * (size_t)ns, sizeof(double));
    c->cur_hold = (unsigned char *)jamfe__calloc((size_t)ns, 1);
    c->stat = (int *)jamfe__calloc((size_t)ns, sizeof(int));
    c->tN = (double *)jamfe__calloc((size_t)ns, sizeof(double));
    c->ns = (double *)jamfe__calloc(3 * (size_t)ns, sizeof(double));
    c->sbody = (int *)jamfe__calloc((size_t)ns, sizeof(int));
    c->root = (int *)jamfe__calloc((size_t)m->mesh.n_nodes + 1, sizeof(int));
    c->tT = (double *)jamfe__calloc(4 * (size_t)ns, sizeof(double));
    c->Ke = (double *)jamfe__calloc(9 * JAMFE__NLMAX * JAMFE__NLMAX, sizeof(double));
    if (!c->x || !c->u || !c->cur_f || !c->cur_i || !c->cur_xi || !c->cur_hold || !c->stat || !c->tN || !c->ns || !c->sbody || !c->root || !c->tT || !c->Ke ||

        jamfe__contact_patches(m, c, NULL) != JAMFE_OK) {
        jamfe__cwork_free(c);
        return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    }
    for (k = 0; k < ns; k++) c->cur_f[k] = -1;
    for (f = 0; f < m->n_facets; f++)
        for (k = 0; k < 4; k++) c->sbody[c->fslave[4 * f + k]] = m->facet_body[f];
    for (k = 0; k < m->mesh.n_nodes; k++) c->root[k] = m->tie[3 * k]; /* (the periodic ties: no locks yet) */
    jamfe__cwork_free((jamfe__cwork *)w->contact);
    w->contact = c;
    w->dirty = 1;
    return JAMFE_OK;
}

/* Current F, positions and outward normals of the slaves' surfaces, and the
   search radius (half an element); the search grid is binned later, on the
   first search that needs it (a slave whose facet of the last iteration
   still holds it does not search). */
static void jamfe__contact_grid(jamfe_model *m, const jamfe_state *s, jamfe__cwork *c)
{
    int nn = m->mesh.n_nodes, n, f, k;
    for (k = 0; k < 9; k++) c->F[k] = s->H[k] + (k % 4 == 0);
    for (n = 0; n < nn; n++) {
        double u[3];
        jamfe_node_u(m, s, n, u);
        for (k = 0; k < 3; k++) {
            c->x[3 * (size_t)n + k] = m->mesh.X[3 * (size_t)n + k] + u[k];
            c->u[3 * (size_t)n + k] = u[k];
        }
    }
    /* outward normals of the slaves' own surfaces (facet normals summed) */
    memset(c->ns, 0, sizeof(double) * 3 * (size_t)m->n_slaves);
    for (f = 0; f < m->n_facets; f++) {
        const int *q = m->facet + 4 * f;
        double d1[3], d2[3], cr[3];
        for (k = 0; k < 3; k++) {
            d1[k] = c->x[3 * (size_t)q[2] + k] - c->x[3 * (size_t)q[0] + k];
            d2[k] = c->x[3 * (size_t)q[3] + k] - c->x[3 * (size_t)q[1] + k];
        }
        jamfe__cross3(d1, d2, cr);
        for (n = 0; n < 4; n++)
            for (k = 0; k < 3; k++) c->ns[3 * (size_t)c->fslave[4 * f + n] + k] += cr[k];
    }
    for (k = 0; k < m->n_slaves; k++) {
        double *v = c->ns + 3 * (size_t)k, l = jamfe__norm3(v);
        if (l > 0)
            for (n = 0; n < 3; n++) v[n] /= l;
    }
    c->rad = 0.5 * m->h_contact;
    c->binned = 0;
}

/* Grow an int array to at least n entries (capacity kept between calls). */
static int jamfe__grow_int(int **a, size_t *cap, size_t n)
{
    int *b;
    if (n <= *cap) return 1;
    b = (int *)JAMFE_REALLOC(*a, n * sizeof(int));
    if (!b) return 0;
    *a = b;
    *cap = n;
    return 1;
}

/* The search grid: each (facet, image) listed in the cells its bounding box,
   grown by the search radius, overlaps; cost linear in the number of facets. */
static jamfe_result jamfe__contact_bins(jamfe_model *m, jamfe__cwork *c)
{
    int f, im, k, n, pass, nim = m->copt.cell == JAMFE_CELL_MASTER ? 1 : 27;
    double hi[3] = {-1e300, -1e300, -1e300}, rad = c->rad;
    const double *F = c->F;
    for (k = 0; k < 3; k++) c->lo[k] = 1e300;
    for (k = 0; k < m->n_slaves; k++) {
        const double *x = c->x + 3 * (size_t)m->slave[k];
        for (n = 0; n < 3; n++) {
            if (x[n] < c->lo[n]) c->lo[n] = x[n];
            if (x[n] > hi[n]) hi[n] = x[n];
        }
    }
    c->hs = 2 * m->h_contact > rad ? 2 * m->h_contact : rad;
    c->ncell = 1;
    for (k = 0; k < 3; k++) {
        c->lo[k] -= rad;
        hi[k] += rad;
        c->nb[k] = (int)((hi[k] - c->lo[k]) / c->hs) + 1;
        if (c->nb[k] > 512) c->nb[k] = 512;
        c->ncell *= c->nb[k];
    }
    if (!jamfe__grow_int(&c->cell_start, &c->cap_start, (size_t)c->ncell + 1) ||
        !jamfe__grow_int(&c->cell_fill, &c->cap_fill, (size_t)c->ncell))
        return JAMFE_ERR_ALLOC;
    memset(c->cell_start, 0, sizeof(int) * ((size_t)c->ncell + 1));
    memset(c->cell_fill, 0, sizeof(int) * (size_t)c->ncell);
    for (pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            for (k = 0; k < c->ncell; k++) c->cell_start[k + 1] += c->cell_start[k];
            if (!jamfe__grow_int(&c->cell_list, &c->cap_list, (size_t)c->cell_start[c->ncell] + 1))
                return JAMFE_ERR_ALLOC;
        }
        for (f = 0; f < m->n_facets; f++)
            for (im = 0; im < nim; im++) {
                int img = nim == 1 ? 13 : im, b0[3], b1[3], i, j, l, a, skip = 0;
                double L[3], FL[3], bl[3] = {1e300, 1e300, 1e300}, bh[3] = {-1e300, -1e300, -1e300};
                jamfe__image_shift(m, img, L);
                for (k = 0; k < 3; k++) FL[k] = F[3 * k] * L[0] + F[3 * k + 1] * L[1] + F[3 * k + 2] * L[2];
                for (a = 0; a < 4; a++)
                    for (k = 0; k < 3; k++) {
                        double x = c->x[3 * (size_t)m->facet[4 * f + a] + k] + FL[k];
                        if (x < bl[k]) bl[k] = x;
                        if (x > bh[k]) bh[k] = x;
                    }
                for (k = 0; k < 3; k++) {
                    double l0 = (bl[k] - rad - c->lo[k]) / c->hs, l1 = (bh[k] + rad - c->lo[k]) / c->hs;
                    if (l1 < 0 || l0 >= c->nb[k]) skip = 1;
                    b0[k] = l0 < 0 ? 0 : (int)l0;
                    b1[k] = l1 >= c->nb[k] ? c->nb[k] - 1 : (int)l1;
                }
                if (skip) continue;
                for (l = b0[2]; l <= b1[2]; l++)
                    for (j = b0[1]; j <= b1[1]; j++)
                        for (i = b0[0]; i <= b1[0]; i++) {
                            int cell = i + c->nb[0] * (j + c->nb[1] * l);
                            if (pass == 0) c->cell_start[cell + 1]++;
                            else c->cell_list[c->cell_start[cell] + c->cell_fill[cell]++] = 27 * f + img;
                        }
            }
    }
    c->binned = 1;
    return JAMFE_OK;
}

/* Projection of p on facet f of image img for slave k: inside within
   tol, facing, nearer than *best. Updates *best, xio on success, and *holdo
   (the components of xi held on an edge, when hold_ok allows that). */
static int jamfe__try_facet(const jamfe_model *m, const jamfe__cwork *c, const double F[9], int k, const double p[3],
                            int f, int img, double tol, int hold_ok, double *best, double xio[2], unsigned char *holdo)
{
    jamfe__surf S;
    jamfe__cx pc[3], xi[2] = {0, 0}, xcc[3], t1c[3], t2c[3];
    double xc[3], dist = 0, t1[3], t2[3], nm[3], dot, size = 0;
    int a, kk, hold = 0;
    if (img == 13 && m->facet_body[f] == c->sbody[k]) return 0; /* no self-contact in the master cell */
    jamfe__patch(m, c, F, f, img, &S);
    { /* cheap rejection: the facet's bounding box, grown by the tolerance
         (points up to tol beyond its edges count) and, on a smooth patch, by
         its largest bulge off the bilinear facet (|c|/2), is no nearer than *best */
        double lo[3], hi[3], ext = 0, d, bulge = 0;
        for (kk = 0; kk < 3; kk++) {
            lo[kk] = hi[kk] = creal(S.x[0][kk]);
            for (a = 1; a < 4; a++) {
                if (creal(S.x[a][kk]) < lo[kk]) lo[kk] = creal(S.x[a][kk]);
                if (creal(S.x[a][kk]) > hi[kk]) hi[kk] = creal(S.x[a][kk]);
            }
            if (hi[kk] - lo[kk] > ext) ext = hi[kk] - lo[kk];
        }
        size = ext;
        ext *= 2 * tol + 1e-9;
        if (S.smooth)
            for (a = 0; a < 4; a++) {
                d = sqrt(creal(jamfe__cdot(S.c[a], S.c[a])));
                if (0.5 * d > bulge) bulge = 0.5 * d;
            }
        ext += bulge;
        for (kk = 0; kk < 3; kk++) {
            d = p[kk] < lo[kk] - ext ? lo[kk] - ext - p[kk] : p[kk] > hi[kk] + ext ? p[kk] - hi[kk] - ext : 0.0;
            dist += d * d;
        }
        if (!(dist < *best * *best)) return 0;
    }
    for (a = 0; a < 3; a++) pc[a] = p[a];
    if (!(S.smooth ? jamfe__surf_project(&S, pc, xi, 0) : jamfe__project((const jamfe__cx(*)[3])S.x, pc, xi))) return 0;
    if (c->tlen[k] > 0 && tol < 0.5) tol = 0.5; /* edge slaves: see below */
    {
        /* On a smooth patch the closest point beyond an edge is the
           neighbouring patch's. Beyond an edge where the limiter of
           jamfe__edge_sigma left a kink (an end of a limited curve: edges
           0, 2 run along xi_1, 1 and 3 along xi_2) the patch is not
           extrapolated, and a slave that neither side's projection takes (it
           lies behind the kink) is held on the edge, at the point of this
           patch nearest to it: no slave falls between two patches. It must
           be a constrained minimum (the distance falls outwards across each
           held edge) and shallow (docs/theory.md 6.7, "Kinks"). */
        const double lim = 1 + 1e-9;
        int out0 = fabs(creal(xi[0])) > lim, out1 = fabs(creal(xi[1])) > lim, fk;
        int kink = S.smooth && c->tlen[k] == 0 && ((out0 && (S.limited & 5)) || (out1 && (S.limited & 10)));
        if (kink || fabs(creal(xi[0])) > 1 + tol || fabs(creal(xi[1])) > 1 + tol) {
            if (!kink || !hold_ok || fabs(creal(xi[0])) > JAMFE__HOLD_XI || fabs(creal(xi[1])) > JAMFE__HOLD_XI)
                return 0;
            for (kk = 0; kk < 2; kk++)
                if (kk == 0 ? out0 : out1) {
                    xi[kk] = creal(xi[kk]) > 0 ? 1 : -1;
                    hold |= 1 << kk;
                }
            fk = hold == 1 ? 1 : 0; /* the free component */
            if (hold != 3) {
                if (!jamfe__surf_project(&S, pc, xi, hold)) return 0;
                if (fabs(creal(xi[fk])) > lim) {
                    xi[fk] = creal(xi[fk]) > 0 ? 1 : -1;
                    hold = 3;
                }
            }
        }
    }
    xi[0] = creal(xi[0]);
    xi[1] = creal(xi[1]);
    jamfe__surf_eval(&S, xi, xcc, t1c, t2c, NULL, NULL, NULL);
    for (kk = 0; kk < 3; kk++) {
        xc[kk] = creal(xcc[kk]);
        t1[kk] = creal(t1c[kk]);
        t2[kk] = creal(t2c[kk]);
    }
    if (hold) {
        double g1 = 0, g2 = 0, d2 = 0;
        for (kk = 0; kk < 3; kk++) {
            g1 += (xc[kk] - p[kk]) * t1[kk]; /* d(|x - p|^2/2)/d xi_1 */
            g2 += (xc[kk] - p[kk]) * t2[kk];
            d2 += (xc[kk] - p[kk]) * (xc[kk] - p[kk]);
        }
        if (((hold & 1) && creal(xi[0]) * g1 > 0) || ((hold & 2) && creal(xi[1]) * g2 > 0)) return 0;
        if (!(sqrt(d2) <= JAMFE__HOLD_DEPTH * size)) return 0;
    }
    /* facing surfaces only: a slave lies on its own surface's periodic
       continuation (same normal), which is not a contact partner */
    jamfe__cross3(t1, t2, nm);
    if (hold) { /* the normal of a held point: jamfe__held_normal */
        jamfe__cx nc[3];
        jamfe__held_normal(&S, xi, nc);
        for (kk = 0; kk < 3; kk++) nm[kk] = creal(nc[kk]);
    }
    dot = (nm[0] * c->ns[3 * k] + nm[1] * c->ns[3 * k + 1] + nm[2] * c->ns[3 * k + 2]) / jamfe__norm3(nm);
    if (!(dot < -0.3)) return 0;
    dist = 0;
    for (a = 0; a < 3; a++) dist += (p[a] - xc[a]) * (p[a] - xc[a]);
    dist = sqrt(dist);
    if (c->tlen[k] > 0) {
        /* a slave at a sharp edge (corners of square fibres) stands for the
           strip of its own face between the edge and tlen along te. It
           takes the master facet that lies opposite the larger part of that
           strip, extrapolated past the facet's edge where the slave itself
           has passed it (jamfe__closest allows half a facet), and only if
           that part is wider than the slave is deep behind the facet (a
           corner deeper behind a face than the face reaches past it is
           nearer another face of that body). Where the rows of square
           fibres slide, a corner so moves from the lower fibre it has left
           to the next one when it is a quarter of a facet over it, both
           faces level: the support is continuous, never a sliver carrying
           a half facet, and no corner is left open over a face */
        const double *te = c->te + 3 * (size_t)k;
        double lo = 1e300, hi = -1e300, over, gn = 0, nl = sqrt(nm[0] * nm[0] + nm[1] * nm[1] + nm[2] * nm[2]);
        for (a = 0; a < 4; a++) {
            double d = 0;
            for (kk = 0; kk < 3; kk++) d += (creal(S.x[a][kk]) - p[kk]) * te[kk];
            if (d < lo) lo = d;
            if (d > hi) hi = d;
        }
        over = (hi < c->tlen[k] ? hi : c->tlen[k]) - (lo > 0 ? lo : 0);
        for (kk = 0; kk < 3; kk++) gn += (p[kk] - xc[kk]) * nm[kk] / nl;
        if (!(over > (gn < 0 ? -gn : 0) + 1e-9 * c->tlen[k])) return 0;
        dist += c->tlen[k] - over; /* the larger overlap wins, then the nearer */
    }
    if (!(dist < *best)) return 0;
    *best = dist;
    xio[0] = creal(xi[0]);
    xio[1] = creal(xi[1]);
    *holdo = (unsigned char)hold;
    return 1;
}

/* Nearest master facet (facet, image, xi) of the point p for slave k:
   projection inside the facet, nearer than rad, facing. With a hint (the
   facet of the previous iteration, hint_f >= 0) that still holds the point
   within 2 % of its size beyond its edges, the hint is kept: switching
   facets back and forth at an edge between Newton iterations (a kink of
   the faceted surface) would make the iteration chatter. Two facets that
   do not meet (no common node, periodic ties included) and are equally
   near (to JAMFE__TIE h_contact) are a tie, which the lower facet x 27 +
   image wins: a slave above the junction of two bodies (staggered R = 0:
   the upper fibre's middle node over the closed gap between two lower
   fibres) gives its force to one body or the other, and that choice left
   to rounding gave each build its own Step C (s^C_xy = +251 or -456 Pa).
   Facets that meet give the same point (at their common edge, or across
   a periodic seam of one fibre: square R = t has its contact axes on the
   seams), so there the nearer wins, as rounding has it: an order of their
   indices would break the x <-> y symmetry by 1e-7 of the stress.
   Returns 0 if none. */
#define JAMFE__TIE 1e-9
static int jamfe__facets_meet(const jamfe_model *m, const jamfe__cwork *c, int f, int g)
{
    int a, b;
    for (a = 0; a < 4; a++)
        for (b = 0; b < 4; b++)
            if (c->root[m->facet[4 * f + a]] == c->root[m->facet[4 * g + b]]) return 1;
    return 0;
}

static int jamfe__closest(jamfe_model *m, jamfe__cwork *c, const double F[9], int k, const double p[3],
                          double rad, int hint_f, int hint_i, int *fo, int *io, double xio[2], unsigned char *holdo)
{
    int b[3], q, d, found = 0, won = 0;
    double best = rad + c->tlen[k], tie = JAMFE__TIE * m->h_contact; /* (edge slaves score distance plus the
                                                                        part of their strip uncovered) */
    unsigned char h = 0, hfound = 0;
    if (hint_f >= 0 && c->tlen[k] == 0 && !(holdo && *holdo) &&
        jamfe__try_facet(m, c, F, k, p, hint_f, hint_i, 0.02, 0, &best, xio, &h)) {
        *fo = hint_f;
        *io = hint_i;
        if (holdo) *holdo = 0;
        return 1;
    }
    if (holdo) *holdo = 0;
    if (!c->binned && jamfe__contact_bins(m, c) != JAMFE_OK) {
        c->oom = 1;
        return 0;
    }
    for (d = 0; d < 3; d++) {
        b[d] = (int)((p[d] - c->lo[d]) / c->hs);
        if (b[d] < 0 || b[d] >= c->nb[d]) return 0;
    }
    q = b[0] + c->nb[0] * (b[1] + c->nb[1] * b[2]);
    for (d = c->cell_start[q]; d < c->cell_start[q + 1]; d++) {
        int e = c->cell_list[d], f = e / 27, img = e % 27;
        double dist = found ? best + tie : best, xi[2];
        if (jamfe__try_facet(m, c, F, k, p, f, img, 1e-6, 1, &dist, xi, &h) &&
            (!found || dist < best - tie || (jamfe__facets_meet(m, c, f, won / 27) ? dist < best : e < won))) {
            *fo = f;
            *io = img;
            xio[0] = xi[0];
            xio[1] = xi[1];
            hfound = h;
            found = 1;
            best = dist;
            won = e;
        }
    }
    if (holdo) *holdo = hfound;
    return found;
}

/* Bookkeeping for the failure message of Newton (S9): slave k went from
   status prev to st in this assembly. */
static void jamfe__count_switch(jamfe__cwork *c, int k, int prev, int st)
{
    if (prev == st) return;
    c->n_switch[(prev == JAMFE_CONTACT_OPEN) == (st == JAMFE_CONTACT_OPEN)]++;
    if (c->first_switch < 0) c->first_switch = k;
}

/* Appends to why[] the contacts the last assembly switched, so that a run
   that cannot converge says which contacts were changing. */
static void jamfe__contact_switching(const jamfe_model *m, char *why, size_t wl)
{
    const jamfe__cwork *c = m->work ? (const jamfe__cwork *)((const jamfe__work *)m->work)->contact : NULL;
    size_t n = strlen(why);
    const double *X;
    if (!c || n + 1 >= wl) return;
    if (c->first_switch < 0) {
        snprintf(why + n, wl - n, "; no contact changed status in the last iteration");
        return;
    }
    X = m->mesh.X + 3 * (size_t)m->slave[c->first_switch];
    snprintf(why + n, wl - n, "; switching %d contacts (%d opening or closing, %d stick <-> slip), first at node %d (%.6g, %.6g, %.6g)", c->n_switch[0] + c->n_switch[1], c->n_switch[0], c->n_switch[1],
             m->slave[c->first_switch], X[0], X[1], X[2]);
}

static jamfe_result jamfe__contact_assemble(jamfe_model *m, const jamfe_state *s, int want_K, const double *dH,
                                            double *W, int *need)
{
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe__cwork *c = (jamfe__cwork *)w->contact;
    const double *F;
    double rad, re[3 * JAMFE__NLMAX], *Ke = c ? c->Ke : NULL;
    jamfe__cpar cp;
    int k, i, j, overflow = 0;
    if (!c) return JAMFE_OK;
    jamfe__contact_grid(m, s, c);
    F = c->F;
    rad = c->rad;
    c->oom = 0;
    cp.eps_n = m->eps_n;
    cp.mu = m->copt.mu;
    cp.s = m->s_slip;
    cp.kT = m->copt.friction == JAMFE_FRICTION_EXACT ? m->eps_n : 0.0;
    c->n_switch[0] = c->n_switch[1] = 0;
    c->first_switch = -1;
    for (k = 0; k < m->n_slaves; k++) {
        static const int none[3] = {0, 0, 0};
        int sn = m->slave[k], nl, npc, rn[3 * JAMFE__NLMAX], has_anchor, prev = c->stat[k];
        jamfe_contact_status st;
        double D[3 * JAMFE__NLMAX][3], p[3], tN;
        jamfe__cx x[JAMFE__NLMAX][3], rc[3 * JAMFE__NLMAX];
        c->stat[k] = JAMFE_CONTACT_OPEN;
        c->tN[k] = 0;
        for (i = 0; i < 3; i++) p[i] = c->x[3 * (size_t)sn + i];
        if (!jamfe__closest(m, c, F, k, p, rad, c->cur_f[k], c->cur_i[k], &c->cur_f[k], &c->cur_i[k], c->cur_xi + 2 * k,
                            c->cur_hold + k)) {
            c->cur_f[k] = -1;
            jamfe__count_switch(c, k, prev, JAMFE_CONTACT_OPEN);
            continue;
        }
        cp.A = m->slave_area[k];
        cp.hold = c->cur_hold[k];
        has_anchor = s->c_facet[k] >= 0 && m->copt.mu > 0; /* no friction: no anchor to couple */
        npc = jamfe__npatch(c, c->cur_f[k]);
        nl = 1 + npc + (has_anchor ? jamfe__npatch(c, s->c_facet[k]) : 0);
        jamfe__local(m, sn, none, rn, D);
        jamfe__patch_local(m, c, c->cur_f[k], c->cur_i[k], rn + 3, D + 3);
        if (has_anchor) jamfe__patch_local(m, c, s->c_facet[k], s->c_img[k], rn + 3 + 3 * npc, D + 3 + 3 * npc);
        /* positions relative to the slave's reference position (jamfe__patch_x: why) */
        for (i = 0; i < 3; i++) x[0][i] = c->u[3 * (size_t)sn + i];
        jamfe__patch_x(m, c, F, c->cur_f[k], c->cur_i[k], m->mesh.X + 3 * (size_t)sn, x + 1);
        if (has_anchor) jamfe__patch_x(m, c, F, s->c_facet[k], s->c_img[k], m->mesh.X + 3 * (size_t)sn, x + 1 + npc);
        st = jamfe__contact_kernel(&cp, c, c->cur_f[k], s->c_facet[k], (const jamfe__cx(*)[3])x, c->cur_xi + 2 * k,
                                   has_anchor, s->c_xi + 2 * k, s->c_lam + 4 * k, 0, rc, &tN, NULL, W, c->tT + 4 * k);
        c->stat[k] = st;
        c->tN[k] = tN;
        jamfe__count_switch(c, k, prev, st);
        if (st == JAMFE_CONTACT_OPEN) continue;
        for (i = 0; i < 3 * nl; i++) re[i] = creal(rc[i]);
        if (want_K || dH) { /* complex step, one local coordinate at a time */
            const double h = 1e-30;
            for (j = 0; j < 3 * nl; j++) {
                jamfe__cx save = x[j / 3][j % 3];
                x[j / 3][j % 3] += h * I;
                jamfe__contact_kernel(&cp, c, c->cur_f[k], s->c_facet[k], (const jamfe__cx(*)[3])x, c->cur_xi + 2 * k,
                                      has_anchor, s->c_xi + 2 * k, s->c_lam + 4 * k, st, rc, &tN, NULL, NULL, NULL);
                x[j / 3][j % 3] = save;
                for (i = 0; i < 3 * nl; i++) Ke[3 * nl * i + j] = cimag(rc[i]) / h;
            }
        }
        if (jamfe__scatter(m, nl, rn, (const double(*)[3])D, re, Ke, want_K, dH, need) != JAMFE_OK) overflow = 1;
    }
    return c->oom ? JAMFE_ERR_ALLOC : overflow ? JAMFE_ERR_ARG : JAMFE_OK;
}

/* Commit the converged increment: move the anchors (return map) and keep
   the status and pressure reached. */
static void jamfe__contact_commit(jamfe_model *m, jamfe_state *s)
{
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe__cwork *c = (jamfe__cwork *)w->contact;
    const double *F;
    double rad;
    int k, i;
    if (!c || m->n_slaves == 0) return;
    jamfe__contact_grid(m, s, c);
    F = c->F;
    rad = c->rad;
    for (k = 0; k < m->n_slaves; k++) {
        int sn = m->slave[k], f, im, st = c->stat[k];
        double p[3], xi[2];
        for (i = 0; i < 3; i++) p[i] = c->x[3 * (size_t)sn + i];
        s->c_stat[k] = st;
        s->c_tN[k] = c->tN[k];
        if (st == JAMFE_CONTACT_STICK && s->c_facet[k] >= 0) continue; /* stick: the anchor stays */
        if (st == JAMFE_CONTACT_SLIP && m->copt.friction == JAMFE_FRICTION_EXACT) {
            /* exact stick while sliding: the multiplier holds the Coulomb
               traction and the anchor moves to the slave (no elastic slip) */
            for (i = 0; i < 3; i++) s->c_lam[4 * k + i] = c->tT[4 * k + i];
            if (jamfe__closest(m, c, F, k, p, rad, -1, 0, &f, &im, xi, NULL)) {
                s->c_facet[k] = f;
                s->c_img[k] = im;
                s->c_xi[2 * k] = xi[0];
                s->c_xi[2 * k + 1] = xi[1];
            }
            continue;
        }
        if (st == JAMFE_CONTACT_SLIP) { /* slip: anchor at elastic slip s behind the slave */
            double xan[3], n[3], L[3];
            jamfe__surf S;
            jamfe__cx xi2[2], xc3[3];
            jamfe__patch(m, c, F, s->c_facet[k], s->c_img[k], &S);
            xi2[0] = s->c_xi[2 * k];
            xi2[1] = s->c_xi[2 * k + 1];
            jamfe__surf_eval(&S, xi2, xc3, NULL, NULL, NULL, NULL, NULL);
            for (i = 0; i < 3; i++) xan[i] = creal(xc3[i]);
            /* normal of the current contact facet */
            {
                jamfe__cx t1c[3], t2c[3];
                double t1[3], t2[3], nl;
                jamfe__patch(m, c, F, c->cur_f[k], c->cur_i[k], &S);
                xi2[0] = c->cur_xi[2 * k];
                xi2[1] = c->cur_xi[2 * k + 1];
                jamfe__surf_eval(&S, xi2, NULL, t1c, t2c, NULL, NULL, NULL);
                for (i = 0; i < 3; i++) {
                    t1[i] = creal(t1c[i]);
                    t2[i] = creal(t2c[i]);
                }
                jamfe__cross3(t1, t2, n);
                nl = jamfe__norm3(n);
                for (i = 0; i < 3; i++) n[i] /= nl;
            }
            jamfe__slip_anchor(p, xan, n, m->s_slip, L);
            if (jamfe__closest(m, c, F, k, L, rad, -1, 0, &f, &im, xi, NULL)) {
                s->c_facet[k] = f;
                s->c_img[k] = im;
                s->c_xi[2 * k] = xi[0];
                s->c_xi[2 * k + 1] = xi[1];
            }
            continue;
        }
        /* open (or new contact): anchor at the current closest point */
        for (i = 0; i < 4; i++) s->c_lam[4 * k + i] = 0.0;
        if (jamfe__closest(m, c, F, k, p, rad, -1, 0, &f, &im, xi, NULL)) {
            s->c_facet[k] = f;
            s->c_img[k] = im;
            s->c_xi[2 * k] = xi[0];
            s->c_xi[2 * k + 1] = xi[1];
        } else {
            s->c_facet[k] = -1;
        }
    }
}


/* The independent node nearest to X (all three components independent). */
static int jamfe__node_at(const jamfe_model *m, const double X[3], double *dist)
{
    int n, best = -1;
    double bd = 1e300;
    for (n = 0; n < m->mesh.n_nodes; n++) {
        const double *Y = m->mesh.X + 3 * (size_t)n;
        double d = (Y[0] - X[0]) * (Y[0] - X[0]) + (Y[1] - X[1]) * (Y[1] - X[1]) + (Y[2] - X[2]) * (Y[2] - X[2]);
        if (m->tie[3 * n] != n || m->tie[3 * n + 1] != n || m->tie[3 * n + 2] != n) continue;
        if (d < bd) {
            bd = d;
            best = n;
        }
    }
    *dist = sqrt(bd);
    return best;
}

/* Is cluster c (bodies with cl[b] == c, unwrapped by off) prismatic along z:
   every node's (x, y) is found again on the lowest and on the highest z
   level of the cluster? */
static int jamfe__prismatic(const jamfe_model *m, const int *nbody, const int *cl, const double *off, int c)
{
    int nn = m->mesh.n_nodes, i, j, lev;
    double tol = 1e-6 * m->lchar, z[2] = {1e300, -1e300};
#define JAMFE__UX(n, k) (m->mesh.X[3 * (size_t)(n) + (k)] + off[3 * nbody[n] + (k)])
    for (i = 0; i < nn; i++)
        if (nbody[i] >= 0 && cl[nbody[i]] == c) {
            if (JAMFE__UX(i, 2) < z[0]) z[0] = JAMFE__UX(i, 2);
            if (JAMFE__UX(i, 2) > z[1]) z[1] = JAMFE__UX(i, 2);
        }
    if (!(z[1] - z[0] > tol)) return 0;
    for (i = 0; i < nn; i++) {
        if (nbody[i] < 0 || cl[nbody[i]] != c) continue;
        for (lev = 0; lev < 2; lev++) {
            for (j = 0; j < nn; j++)
                if (nbody[j] >= 0 && cl[nbody[j]] == c && fabs(JAMFE__UX(j, 2) - z[lev]) <= tol &&
                    fabs(JAMFE__UX(j, 0) - JAMFE__UX(i, 0)) <= tol && fabs(JAMFE__UX(j, 1) - JAMFE__UX(i, 1)) <= tol)
                    break;
            if (j == nn) return 0;
        }
    }
#undef JAMFE__UX
    return 1;
}

/* ---- Free particles of a user's cell ----
   A body of a periodic cell is held against turning about z by its
   periodic ties only when it meets its own image across x or y (a layer
   spanning the cell is tied to itself one period along x). Bodies joined
   through the ties into a piece that is finite in x and y (the four
   quarter blocks of a fibre cut by the cell boundary; the fibre meets its
   own image along z only) form a particle that translates and, if
   prismatic along z, turns about z freely until contact holds it: in
   Step C, before the gaps close, the tangent is singular. The built-in arrays lock these modes
   (jamfe_rve_constrain, from jamfe_rve_info.centre); this finds the
   particles of any cell, so that a user's deck can be locked the same way.
   Bodies are unwrapped through the ties (a tie n -> rep(n) across the cell
   boundary places rep's body at the shift X_n - X_rep); a body reached
   twice with shifts that differ in x or y belongs to an infinite piece. */
JAMFE_API int jamfe_find_particles(const jamfe_model *m, int max, double centre[][3], int *prismatic)
{
    int nb = m->mesh.n_bodies, nn = m->mesh.n_nodes, b, n, e, k, np = 0, head, tail;
    int *nbody = (int *)jamfe__calloc((size_t)nn, sizeof(int));
    int *cl = (int *)jamfe__calloc((size_t)nb, sizeof(int)), *queue = (int *)jamfe__calloc((size_t)nb, sizeof(int));
    double *off = (double *)jamfe__calloc(3 * (size_t)nb, sizeof(double));
    unsigned char *inf = (unsigned char *)jamfe__calloc((size_t)nb, 1);
    double tol = 1e-6 * m->lchar;
    if (!nbody || !cl || !queue || !off || !inf) {
        np = -1;
        goto done;
    }
    for (n = 0; n < nn; n++) nbody[n] = -1;
    for (e = 0; e < m->mesh.n_hex; e++)
        for (k = 0; k < 8; k++) nbody[m->mesh.hex[8 * (size_t)e + k]] = m->mesh.body[e];
    for (b = 0; b < nb; b++) cl[b] = -1;
    for (b = 0; b < nb; b++) {
        int c = b, ok = 1;
        double sx = 0, sy = 0, cnt = 0, zmin = 1e300;
        if (cl[b] >= 0) continue;
        cl[b] = c; /* a cluster is named after its first body */
        head = tail = 0;
        queue[tail++] = b;
        while (head < tail) { /* breadth-first through the ties (a pass over the nodes per body: cells are small) */
            int a = queue[head++];
            for (n = 0; n < nn; n++) {
                int r = m->rep[n], ba = nbody[n], bb = nbody[r], from, to;
                double d[3], sgn;
                if (r == n || ba < 0 || bb < 0 || (ba != a && bb != a)) continue;
                from = ba == a ? ba : bb;
                to = ba == a ? bb : ba;
                sgn = ba == a ? 1.0 : -1.0; /* rep's body sits at X_n - X_rep from n's */
                for (k = 0; k < 3; k++)
                    d[k] = off[3 * from + k] + sgn * (m->mesh.X[3 * (size_t)n + k] - m->mesh.X[3 * (size_t)r + k]);
                if (cl[to] < 0) {
                    cl[to] = c;
                    for (k = 0; k < 3; k++) off[3 * to + k] = d[k];
                    queue[tail++] = to;
                } else if (fabs(d[0] - off[3 * to]) + fabs(d[1] - off[3 * to + 1]) > tol) {
                    ok = 0; /* met its own image across x or y: part of an infinite piece (a layer) */
                } /* (its image along z only: a fibre, infinite along z, still free to turn about z) */
            }
        }
        if (!ok) {
            for (k = 0; k < tail; k++) inf[queue[k]] = 1;
            continue;
        }
        /* a particle: its centre line through the mean of its nodes, unwrapped */
        for (n = 0; n < nn; n++) {
            int bn = nbody[n];
            if (bn < 0 || cl[bn] != c) continue;
            sx += m->mesh.X[3 * (size_t)n] + off[3 * bn];
            sy += m->mesh.X[3 * (size_t)n + 1] + off[3 * bn + 1];
            if (m->mesh.X[3 * (size_t)n + 2] + off[3 * bn + 2] < zmin) zmin = m->mesh.X[3 * (size_t)n + 2] + off[3 * bn + 2];
            cnt++;
        }
        if (np < max) {
            double X[3], Ai[9], xi[3];
            X[0] = sx / cnt;
            X[1] = sy / cnt;
            X[2] = zmin;
            /* back into the cell: fractional coordinates in [0, 1) (a centre on
               a cell corner stays there) */
            if (jamfe_inv3(m->A, Ai) != 0) {
                for (k = 0; k < 3; k++) xi[k] = Ai[3 * k] * X[0] + Ai[3 * k + 1] * X[1] + Ai[3 * k + 2] * X[2];
                for (k = 0; k < 3; k++) xi[k] -= floor(xi[k] + 1e-9);
                for (k = 0; k < 3; k++) X[k] = m->A[3 * k] * xi[0] + m->A[3 * k + 1] * xi[1] + m->A[3 * k + 2] * xi[2];
            }
            for (k = 0; k < 3; k++) centre[np][k] = fabs(X[k]) < 1e-9 * m->lchar ? 0.0 : X[k]; /* round-off of the mean */
            if (prismatic) prismatic[np] = jamfe__prismatic(m, nbody, cl, off, c);
        }
        np++;
    }
done:
    JAMFE_FREE(nbody);
    JAMFE_FREE(cl);
    JAMFE_FREE(queue);
    JAMFE_FREE(off);
    JAMFE_FREE(inf);
    return np;
}

/* Exact reference normals of the built-in fibre arrays at every node: the
   outward normal of the rounded square (half-side t, corner radius R)
   around the nearest fibre centre of the lattice, for the smooth patches
   (jamfe__contact_patches). */
static jamfe_result jamfe__fibre_normals(jamfe_model *m, const jamfe_rve_info *info)
{
    jamfe__work *w = (jamfe__work *)m->work;
    jamfe__cwork *c = (jamfe__cwork *)w->contact;
    double *N, t = info->t, R = info->R;
    int n, f, i, j;
    jamfe_result r;
    if (!c || m->copt.surface == JAMFE_SURFACE_FACETED || info->n_fibres < 1) return JAMFE_OK;
    N = (double *)jamfe__calloc(3 * (size_t)m->mesh.n_nodes, sizeof(double));
    if (!N) return jamfe__fail(m, JAMFE_ERR_ALLOC, "out of memory");
    for (n = 0; n < m->mesh.n_nodes; n++) {
        const double *X = m->mesh.X + 3 * (size_t)n;
        double best = 1e300, d[2] = {0, 0}, a[2], *v = N + 3 * (size_t)n, l;
        for (f = 0; f < info->n_fibres; f++) /* the fibre whose section passes nearest */
            for (i = -1; i <= 1; i++)
                for (j = -1; j <= 1; j++) {
                    double e[2], off;
                    e[0] = X[0] - info->centre[f][0] - i * info->A[0] - j * info->A[1];
                    e[1] = X[1] - info->centre[f][1] - i * info->A[3] - j * info->A[4];
                    a[0] = fabs(e[0]) - (t - R);
                    a[1] = fabs(e[1]) - (t - R);
                    off = a[0] > 0 && a[1] > 0 ? sqrt(a[0] * a[0] + a[1] * a[1]) - R
                                               : (fabs(e[0]) > fabs(e[1]) ? fabs(e[0]) : fabs(e[1])) - t;
                    if (fabs(off) < best) {
                        best = fabs(off);
                        d[0] = e[0];
                        d[1] = e[1];
                    }
                }
        a[0] = fabs(d[0]) - (t - R); /* beyond the flat sides' extent */
        a[1] = fabs(d[1]) - (t - R);
        if (a[0] > 0 && a[1] > 0) { /* on the corner arc */
            l = sqrt(a[0] * a[0] + a[1] * a[1]);
            v[0] = (d[0] < 0 ? -a[0] : a[0]) / l;
            v[1] = (d[1] < 0 ? -a[1] : a[1]) / l;
        } else if (fabs(d[0]) >= fabs(d[1])) {
            v[0] = d[0] < 0 ? -1 : 1;
        } else {
            v[1] = d[1] < 0 ? -1 : 1;
        }
    }
    r = jamfe__contact_patches(m, c, N);
    JAMFE_FREE(N);
    return r == JAMFE_OK ? JAMFE_OK : jamfe__fail(m, r, "out of memory");
}

/* The paper's staggered cell in the rectangular one: every node of the
   second fibre (around centre[1]) is tied to the node of the first fibre
   at X - L, L = centre[1] - centre[0] = a2 of the primitive lattice,
   through the node map (u = u_rep + H (X - X_rep)), so the two rows of the
   cell are images of each other. Without it, once both interfaces of a row
   slide, how the slip divides between them is free (the rows' relative
   translation has no stiffness) and Newton steps along that mode diverge. */
static jamfe_result jamfe__tie_rows(jamfe_model *m, const jamfe_rve_info *info)
{
    int nn = m->mesh.n_nodes, n, q, k, tied = 0;
    double Ai[9], L[3], tol = 1e-6 * info->t;
    jamfe_inv3(m->A, Ai);
    for (k = 0; k < 3; k++) L[k] = info->centre[1][k] - info->centre[0][k];
    for (n = 0; n < nn; n++) {
        const double *X = m->mesh.X + 3 * (size_t)n;
        double best = 1e300, y[3], dc1 = 0, dc0 = 1e300;
        int i, j, bq = -1;
        if (m->rep[n] != n) continue;
        for (i = -1; i <= 1; i++) /* nearer the second fibre's centre than any copy of the first's */
            for (j = -1; j <= 1; j++) {
                double d0 = 0;
                for (k = 0; k < 2; k++) {
                    double e = X[k] - info->centre[0][k] - i * m->A[3 * k] - j * m->A[3 * k + 1];
                    d0 += e * e;
                }
                if (d0 < dc0) dc0 = d0;
            }
        for (k = 0; k < 2; k++) dc1 += (X[k] - info->centre[1][k]) * (X[k] - info->centre[1][k]);
        if (!(dc1 < dc0)) continue;
        for (k = 0; k < 3; k++) y[k] = X[k] - L[k];
        for (q = 0; q < nn; q++) { /* the node at X - L, modulo the lattice */
            const double *Y = m->mesh.X + 3 * (size_t)q;
            double d[3], fr[3], dist = 0;
            for (k = 0; k < 3; k++) d[k] = y[k] - Y[k];
            for (k = 0; k < 3; k++) fr[k] = floor(Ai[3 * k] * d[0] + Ai[3 * k + 1] * d[1] + Ai[3 * k + 2] * d[2] + 0.5);
            for (k = 0; k < 3; k++) {
                double e = d[k] - m->A[3 * k] * fr[0] - m->A[3 * k + 1] * fr[1] - m->A[3 * k + 2] * fr[2];
                dist += e * e;
            }
            if (dist < best) {
                best = dist;
                bq = q;
            }
        }
        if (bq < 0 || sqrt(best) > tol)
            return jamfe__fail(m, JAMFE_ERR_MESH, "rve: node %d of the second fibre has no image in the first", n);
        for (i = 0; i < nn; i++) /* n and the nodes tied to it follow the first fibre's node */
            if (m->rep[i] == n && i != n) {
                m->rep[i] = m->rep[bq];
                for (k = 0; k < 3; k++) m->tie[3 * i + k] = m->rep[bq];
            }
        m->rep[n] = m->rep[bq];
        for (k = 0; k < 3; k++) {
            m->tie[3 * n + k] = m->rep[bq];
            m->fixed[3 * n + k] = 0;
        }
        tied++;
    }
    if (tied == 0) return jamfe__fail(m, JAMFE_ERR_MESH, "rve: no node of the second fibre found");
    ((jamfe__work *)m->work)->dirty = 1;
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_rve_constrain(jamfe_model *m, const jamfe_rve_info *info, double p, int *anchor)
{
    int k, f, nfib = info->n_fibres;
    double d, k_s = 1e-8 * m->mat.E * (m->h_contact > 0 ? m->h_contact : m->lchar);
    for (k = 0; k < 3; k++)
        m->closure[k] = info->gap[k] > 0 ? -(info->gap[k] + (m->eps_n > 0 ? 0.5 * p / m->eps_n : 0.0)) / info->A[4 * k] : 0.0;
    if (info->n_fibres < 0 || info->n_fibres > 8)
        return jamfe__fail(m, JAMFE_ERR_ARG, "rve: %d fibres (0 to 8)", info->n_fibres);
    if (info->n_fibres == 0) {
        *anchor = m->rep[0];
        return JAMFE_OK;
    }
    if (info->geometry == JAMFE_RVE_STAGGERED && !info->period2) {
        jamfe_result r = jamfe__tie_rows(m, info);
        if (r != JAMFE_OK) return r;
        nfib = 1; /* the second fibre follows the first: no locks of its own */
    }
    if (info->geometry == JAMFE_RVE_SQUARE || info->geometry == JAMFE_RVE_STAGGERED) {
        jamfe_result r = jamfe__fibre_normals(m, info);
        if (r != JAMFE_OK) return r;
    }
    for (f = 0; f < nfib; f++) {
        int c = jamfe__node_at(m, info->centre[f], &d), q;
        if (c < 0 || d > 1e-9 * info->t)
            return jamfe__fail(m, JAMFE_ERR_MESH, "rve: no independent node at the centre of fibre %d", f);
        if (f == 0) *anchor = c;
        else
            for (k = 0; k < 3; k++) { /* the second fibre floats until its contacts close */
                jamfe_result r = jamfe_lock(m, c, k, *anchor, k_s);
                if (r != JAMFE_OK) return r;
            }
        /* rotation about z: u_x of a node on the centre line x = x_c above
           the centre, the one nearest to half a fibre radius up */
        {
            int n;
            double bd = 1e300;
            q = -1;
            for (n = 0; n < m->mesh.n_nodes; n++) {
                const double *Y = m->mesh.X + 3 * (size_t)n;
                double dy = Y[1] - info->centre[f][1];
                if (m->tie[3 * n] != n || fabs(Y[0] - info->centre[f][0]) > 1e-9 * info->t ||
                    fabs(Y[2] - info->centre[f][2]) > 1e-9 * info->t || dy < 0.1 * info->t)
                    continue;
                if (fabs(dy - 0.5 * info->t) < bd) {
                    bd = fabs(dy - 0.5 * info->t);
                    q = n;
                }
            }
            if (q < 0) return jamfe__fail(m, JAMFE_ERR_MESH, "rve: no independent node on the centre line of fibre %d", f);
        }
        {
            /* fibre 0's centre is the anchor: hold its rotation in place; a
               second fibre moves with F, so its rotation lock follows it */
            jamfe_result r = jamfe_lock(m, q, 0, f > 0 ? *anchor : -1, k_s);
            if (r != JAMFE_OK) return r;
        }
    }
    return JAMFE_OK;
}

JAMFE_API jamfe_result jamfe_rve_model(jamfe_model *m, const jamfe_rve_opts *ro, const jamfe_material *mat,
                                       const jamfe_contact_opts *co, double p, jamfe_rve_info *info, int *anchor)
{
    jamfe_mesh me = {0};
    jamfe_rve_info own, *in;
    jamfe_result r;
    char msg[sizeof m->msg];
    memset(m, 0, sizeof *m);
    memset(&own, 0, sizeof own);
    in = info ? info : &own;
    r = jamfe_rve_mesh(&me, ro, in, msg, sizeof msg);
    if (r != JAMFE_OK) {
        jamfe_mesh_free(&me);
        snprintf(m->msg, sizeof m->msg, "%s", msg);
        return r;
    }
    r = jamfe_model_init(m, &me, mat, JAMFE_ELEMENT_HYBRID);
    jamfe_mesh_free(&me);
    if (r == JAMFE_OK) r = jamfe_periodic(m, in->A, 0);
    if (r != JAMFE_OK) return r;
    *anchor = m->rep[0];
    if (in->geometry == JAMFE_RVE_BLOCK) return JAMFE_OK; /* one body: no contact, no gaps */
    r = jamfe_contact_setup(m, co);
    if (r == JAMFE_OK) r = jamfe_rve_constrain(m, in, p, anchor);
    return r;
}

/* Uzawa update of the multipliers (augmented Lagrangian): with exact stick
   the tangential ones of the sticking slaves take t_T, with exact normal
   contact the normal ones take t_N (0 where open), both from the converged
   assembly. Returns 1 when none needs an update: every sticking slave's
   elastic slip is below JAMFE__UZAWA_T s (s the exact law's slip scale, 1e-6
   of the elastic-slip tolerance), or below JAMFE__UZAWA_T_FLOOR s and not
   half the last update's (*slip_prev, HUGE_VAL at an increment's first
   call: the slip Newton's own tolerance leaves can exceed the first bound,
   and the updates then alternated across it; docs/theory.md 6.5), and the
   contact forces changed by less than
   JAMFE__UZAWA of their sum, sum A |t_N - lambda_N| <= 1e-2 sum A t_N (the
   overclosure left is on average 1e-2 of the penalty's, so the contacts'
   compliance, 3 % of the layers' compressive modulus at mesh 4, is 3e-4).
   Not tighter: on a curved interface the two passes ask for slightly
   different closures of one gap, and their multipliers then drift against
   each other by a constant amount per update (square R = t/2: 8e-4 of the
   forces, 3e-8 of the stress per update); pointwise, or at 1e-4, it never
   settles. The runs are then reproducible only to about the last update's
   change (a mesh read back from a deck: 5e-6 of s_xy on the layers). */
static int jamfe__contact_augment(jamfe_model *m, jamfe_state *s, double *slip_prev)
{
    jamfe__cwork *c = (jamfe__cwork *)((jamfe__work *)m->work)->contact;
    double slip = 0, dN = 0, tmax = 0;
    int k, i, stalled, exactT = m->copt.friction == JAMFE_FRICTION_EXACT, exactN = m->copt.normal == JAMFE_NORMAL_EXACT;
    if (!c) return 1;
    for (k = 0; k < m->n_slaves; k++) {
        if (exactT && c->stat[k] == JAMFE_CONTACT_STICK && s->c_facet[k] >= 0 && c->tT[4 * k + 3] > slip) slip = c->tT[4 * k + 3];
        if (exactN) dN += m->slave_area[k] * fabs(c->tN[k] - s->c_lam[4 * k + 3]);
        tmax += m->slave_area[k] * c->tN[k];
    }
    stalled = slip <= JAMFE__UZAWA_T_FLOOR * m->s_slip && slip > 0.5 * *slip_prev;
    *slip_prev = slip;
    if ((slip <= JAMFE__UZAWA_T * m->s_slip || stalled) && dN <= JAMFE__UZAWA * tmax) return 1;
    for (k = 0; k < m->n_slaves; k++) {
        if (exactT && c->stat[k] == JAMFE_CONTACT_STICK && s->c_facet[k] >= 0)
            for (i = 0; i < 3; i++) s->c_lam[4 * k + i] = c->tT[4 * k + i];
        if (exactN) s->c_lam[4 * k + 3] = c->tN[k];
    }
    return 0;
}

static void jamfe__contact_reset_hints(jamfe_model *m)
{
    jamfe__cwork *c = (jamfe__cwork *)((jamfe__work *)m->work)->contact;
    int k;
    if (!c) return;
    for (k = 0; k < m->n_slaves; k++) c->cur_f[k] = -1;
}

/* ---- Interpenetration ----
   A slave p is inside body b (image img) if it lies in one of b's
   hexahedra: the trilinear map x(xi) = p solved by Newton, |xi_i| <= 1 (a
   slave on a face of b, as on a periodic seam, has depth 0).
   Its depth is the distance to the nearest of b's contact facets (bilinear,
   the projection clamped to the facet). Bounding boxes of the bodies and of
   the elements make it cheap; it runs once per converged increment.
   depth (may be NULL; [n_nodes], zeroed by the caller) receives the
   largest depth at each slave node (VTK "overlap"). */
static int jamfe__in_hex(const double xe[8][3], const double p[3])
{
    static const double sg[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                    {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
    double xi[3] = {0, 0, 0};
    int it, a, i, j;
    for (it = 0; it < 20; it++) {
        double r[3], J[9], Ji[9], d[3], det, dn = 0;
        for (i = 0; i < 3; i++) r[i] = -p[i];
        memset(J, 0, sizeof J);
        for (a = 0; a < 8; a++) {
            double f0 = 1 + sg[a][0] * xi[0], f1 = 1 + sg[a][1] * xi[1], f2 = 1 + sg[a][2] * xi[2];
            for (i = 0; i < 3; i++) {
                r[i] += 0.125 * f0 * f1 * f2 * xe[a][i];
                J[3 * i] += 0.125 * sg[a][0] * f1 * f2 * xe[a][i];
                J[3 * i + 1] += 0.125 * sg[a][1] * f0 * f2 * xe[a][i];
                J[3 * i + 2] += 0.125 * sg[a][2] * f0 * f1 * xe[a][i];
            }
        }
        det = jamfe_inv3(J, Ji);
        if (det == 0) return 0;
        for (i = 0; i < 3; i++) {
            d[i] = 0;
            for (j = 0; j < 3; j++) d[i] += Ji[3 * i + j] * r[j];
            xi[i] -= d[i];
            dn += fabs(d[i]);
            if (fabs(xi[i]) > 2) return 0;
        }
        if (dn < 1e-12) break;
    }
    if (it == 20) return 0;
    return fabs(xi[0]) <= 1 + 1e-9 && fabs(xi[1]) <= 1 + 1e-9 && fabs(xi[2]) <= 1 + 1e-9;
}

/* Axis-aligned boxes q[6] = (lo, hi): grow by the point x; the squared
   distance from p (0 inside, faces included). */
static void jamfe__box_grow(double q[6], const double x[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        if (x[i] < q[i]) q[i] = x[i];
        if (x[i] > q[3 + i]) q[3 + i] = x[i];
    }
}

static double jamfe__box_dist2(const double q[6], const double p[3])
{
    double d2 = 0;
    int i;
    for (i = 0; i < 3; i++) {
        double o = p[i] < q[i] ? q[i] - p[i] : p[i] > q[3 + i] ? p[i] - q[3 + i] : 0;
        d2 += o * o;
    }
    return d2;
}

/* Distance from p to the bilinear facet f at the current positions (the
   projection clamped to the facet). */
static double jamfe__facet_dist(const jamfe_model *m, const jamfe__cwork *c, int f, const double p[3])
{
    jamfe__surf S;
    jamfe__cx pc[3], xi[2] = {0, 0}, xc[3];
    double dd = 0;
    int a, i;
    S.smooth = 0;
    for (a = 0; a < 4; a++)
        for (i = 0; i < 3; i++) S.x[a][i] = c->x[3 * (size_t)m->facet[4 * f + a] + i];
    for (i = 0; i < 3; i++) pc[i] = p[i];
    jamfe__project((const jamfe__cx(*)[3])S.x, pc, xi);
    for (i = 0; i < 2; i++) {
        double v = creal(xi[i]);
        xi[i] = v != v ? 0 : v > 1 ? 1 : v < -1 ? -1 : v;
    }
    jamfe__surf_eval(&S, xi, xc, NULL, NULL, NULL, NULL, NULL);
    for (i = 0; i < 3; i++) dd += (p[i] - creal(xc[i])) * (p[i] - creal(xc[i]));
    return sqrt(dd);
}

static double jamfe__overlap(jamfe_model *m, const jamfe_state *s, int *node, int *body, double *depth)
{
    jamfe__cwork *c = m->work ? (jamfe__cwork *)((jamfe__work *)m->work)->contact : NULL;
    int nb = m->mesh.n_bodies, ne = m->mesh.n_hex, nf = m->n_facets, k, img, b, e, a, i, f;
    double *bb, *eb, *fb, worst = 0;
    *node = *body = -1;
    if (!c || m->n_slaves == 0 || nb <= 0) return 0;
    /* boxes: bodies, elements, facets */
    bb = (double *)jamfe__calloc(6 * ((size_t)nb + (size_t)ne + (size_t)nf), sizeof(double));
    if (!bb) return 0;
    eb = bb + 6 * (size_t)nb;
    fb = eb + 6 * (size_t)ne;
    jamfe__contact_grid(m, s, c);
    for (b = 0; b < nb + ne + nf; b++) {
        bb[6 * b] = bb[6 * b + 1] = bb[6 * b + 2] = HUGE_VAL;
        bb[6 * b + 3] = bb[6 * b + 4] = bb[6 * b + 5] = -HUGE_VAL;
    }
    for (e = 0; e < ne; e++)
        for (a = 0; a < 8; a++) {
            const double *x = c->x + 3 * (size_t)m->mesh.hex[8 * e + a];
            jamfe__box_grow(bb + 6 * m->mesh.body[e], x);
            jamfe__box_grow(eb + 6 * (size_t)e, x);
        }
    for (f = 0; f < nf; f++)
        for (a = 0; a < 4; a++) jamfe__box_grow(fb + 6 * (size_t)f, c->x + 3 * (size_t)m->facet[4 * f + a]);
    for (k = 0; k < m->n_slaves; k++) {
        const double *x0 = c->x + 3 * (size_t)m->slave[k];
        for (img = 0; img < (m->copt.cell == JAMFE_CELL_MASTER ? 1 : 27); img++) {
            int im = m->copt.cell == JAMFE_CELL_MASTER ? 13 : img;
            double L[3], Lc[3], p[3];
            jamfe__image_shift(m, im, L);
            for (i = 0; i < 3; i++) Lc[i] = c->F[3 * i] * L[0] + c->F[3 * i + 1] * L[1] + c->F[3 * i + 2] * L[2];
            for (i = 0; i < 3; i++) p[i] = x0[i] - Lc[i]; /* p in the frame of the master cell's bodies */
            for (b = 0; b < nb; b++) {
                if (b == c->sbody[k] && im == 13) continue;
                if (jamfe__box_dist2(bb + 6 * b, p) > 0) continue;
                for (e = 0; e < ne; e++) {
                    double xe[8][3], d = HUGE_VAL, q0, qf;
                    int f0;
                    if (m->mesh.body[e] != b || jamfe__box_dist2(eb + 6 * (size_t)e, p) > 0) continue;
                    for (a = 0; a < 8; a++)
                        for (i = 0; i < 3; i++) xe[a][i] = c->x[3 * (size_t)m->mesh.hex[8 * e + a] + i];
                    if (!jamfe__in_hex((const double(*)[3])xe, p)) continue;
                    /* depth: the nearest facet of body b. No facet is nearer
                       than its box: the one with the nearest box is measured
                       first, then only those whose box is nearer than the
                       distance found (one to four projections, not one per
                       facet: this check runs after every increment) */
                    for (f = 0, q0 = HUGE_VAL, f0 = -1; f < nf; f++)
                        if (m->facet_body[f] == b && (qf = jamfe__box_dist2(fb + 6 * (size_t)f, p)) < q0) {
                            q0 = qf;
                            f0 = f;
                        }
                    if (f0 >= 0) d = jamfe__facet_dist(m, c, f0, p);
                    for (f = 0; f < nf; f++)
                        if (f != f0 && m->facet_body[f] == b && jamfe__box_dist2(fb + 6 * (size_t)f, p) < d * d) {
                            double df = jamfe__facet_dist(m, c, f, p);
                            if (df < d) d = df;
                        }
                    if (d < HUGE_VAL && depth && d > depth[m->slave[k]]) depth[m->slave[k]] = d;
                    if (d < HUGE_VAL && d > worst) {
                        worst = d;
                        *node = m->slave[k];
                        *body = b;
                    }
                    break;
                }
            }
        }
    }
    JAMFE_FREE(bb);
    return worst;
}

JAMFE_API double jamfe_overlap(jamfe_model *m, const jamfe_state *s, int *node, int *body)
{
    int nd, bd;
    double d = jamfe__overlap(m, s, &nd, &bd, NULL);
    if (node) *node = nd;
    if (body) *body = bd;
    return d;
}

JAMFE_API void jamfe_contact_count(const jamfe_model *m, const jamfe_state *s, int *stick, int *slip)
{
    int k;
    *stick = *slip = 0;
    for (k = 0; k < m->n_slaves && k < s->n_slaves; k++) {
        *stick += s->c_stat[k] == JAMFE_CONTACT_STICK;
        *slip += s->c_stat[k] == JAMFE_CONTACT_SLIP;
    }
}

JAMFE_API int jamfe_contact_smooth_facets(const jamfe_model *m)
{
    const jamfe__cwork *c = m->work ? (const jamfe__cwork *)((const jamfe__work *)m->work)->contact : NULL;
    return c ? c->n_smooth : 0;
}

JAMFE_API jamfe_result jamfe_contact_surface(jamfe_model *m, const jamfe_state *s, int f, const double xi[2],
                                             double x[3], double n[3])
{
    jamfe__cwork *c = m->work ? (jamfe__cwork *)((jamfe__work *)m->work)->contact : NULL;
    jamfe__surf S;
    jamfe__cx xc[3], t1[3], t2[3], xi2[2], nv[3];
    double l;
    int k;
    if (!c || f < 0 || f >= m->n_facets) return jamfe__fail(m, JAMFE_ERR_ARG, "contact surface: no facet %d", f);
    jamfe__contact_grid(m, s, c);
    jamfe__patch(m, c, c->F, f, 13, &S);
    xi2[0] = xi[0];
    xi2[1] = xi[1];
    jamfe__surf_eval(&S, xi2, xc, t1, t2, NULL, NULL, NULL);
    jamfe__ccross(t1, t2, nv);
    l = sqrt(creal(jamfe__cdot(nv, nv)));
    for (k = 0; k < 3; k++) {
        x[k] = creal(xc[k]);
        n[k] = creal(nv[k]) / l;
    }
    return JAMFE_OK;
}

#endif /* JAMFE_IMPLEMENTATION_DONE */
#endif /* JAMFE_IMPLEMENTATION */

/*
   ------------------------------------------------------------------------
   MIT License

   Copyright (c) 2026 the jamfe developers

   Permission is hereby granted, free of charge, to any person obtaining a
   copy of this software and associated documentation files (the
   "Software"), to deal in the Software without restriction, including
   without limitation the rights to use, copy, modify, merge, publish,
   distribute, sublicense, and/or sell copies of the Software, and to permit
   persons to whom the Software is furnished to do so, subject to the
   following conditions:

   The above copyright notice and this permission notice shall be included
   in all copies or substantial portions of the Software.

   THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS
   OR IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF
   MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN
   NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM,
   DAMAGES OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR
   OTHERWISE, ARISING FROM, OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE
   USE OR OTHER DEALINGS IN THE SOFTWARE.
   ------------------------------------------------------------------------
*/
