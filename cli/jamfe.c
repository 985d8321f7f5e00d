/* jamfe - the command-line program: one RVE, Step C, then
   the requested modes, CSV rows streamed as each output point converges.
   Built as build/jamfe (make); the deck reader and writer of --mesh-file
   and --export-inp are its companion headers jamfe_inp_read.h and
   jamfe_inp_write.h, beside it in cli/.

   The options are one table (option_table below): name, value, default,
   kind and range, and the --help text; the parser, --help and the
   metadata lines of the CSV header are all read from it.

   Exit status: 0 done; 2 bad input (message names the option and value);
   3 did not converge (rows reached are kept, message says where); 1 other
   failures (output files, memory). */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"
#include "jamfe_inp_read.h"
#include "jamfe_inp_write.h"

#define EXIT_BAD_INPUT 2
#define EXIT_NO_CONVERGENCE 3

/* The unit of length of the built-in RVEs, t (m). */
#define UNIT_T 1e-3
#define STRINGIFY_(x) #x
#define STRINGIFY(x) STRINGIFY_(x)

typedef struct options {
    const char *geometry, *cell, *friction, *normal, *surface, *newton, *line_search, *out, *restart, *export_inp, *mesh_file, *log;
    double R, E, nu, p, mu, delta, slip_tol, strain, t;
    int mesh, points, quiet, n_modes, modes[9], threads, threads_set; /* threads_set: OpenBLAS took it */
    int period; /* staggered: rows repeat every 1 (the paper's cell) or 2 rows */
    double lattice[9], gap[3]; /* --mesh-file: lattice vectors (columns), gaps to close */
    double fibre[8][3];        /* --mesh-file: centre lines of prismatic fibres along z */
    int n_lattice, n_fibre;    /* numbers given to --lattice (3 or 9), fibres given */
} options;

#define PARSE_DONE (-1) /* --help or --version printed: exit 0 */

/* OpenBLAS's thread count, set from --threads whatever OPENBLAS_NUM_THREADS
   says, so that output does not depend on the environment (a threaded
   dgemm sums in another order). A weak reference: with another BLAS the
   symbol is absent and its own setting applies. Returns 1 if set. */
#if defined(__GNUC__) && defined(__ELF__)
extern void openblas_set_num_threads(int n) __attribute__((weak));
#endif
static int blas_threads(int n)
{
#if defined(__GNUC__) && defined(__ELF__)
    if (openblas_set_num_threads) {
        openblas_set_num_threads(n);
        return 1;
    }
#endif
    (void)n;
    return 0;
}

static int bad(const char *opt, const char *val, const char *why)
{
    fprintf(stderr, "jamfe: bad value for %s: '%s' (%s)\n", opt, val ? val : "", why);
    return EXIT_BAD_INPUT;
}

/* A finite number that consumes the whole argument. */
static int number(const char *opt, const char *val, double *out)
{
    char *end;
    double v;
    if (!val) return bad(opt, val, "a number is required");
    errno = 0;
    v = strtod(val, &end);
    if (end == val || *end != '\0' || errno == ERANGE || !isfinite(v)) return bad(opt, val, "not a finite number");
    *out = v;
    return 0;
}

/* n_max comma-separated finite numbers; *n receives the count. */
static int numbers(const char *opt, const char *val, double *out, int n_max, int *n)
{
    char buf[512], *q, *c;
    int rc;
    if (strlen(val) >= sizeof buf) return bad(opt, val, "too long");
    snprintf(buf, sizeof buf, "%s", val);
    *n = 0;
    for (q = buf;; q = c + 1) {
        c = strchr(q, ',');
        if (c) *c = '\0';
        if (*n == n_max) return bad(opt, val, "too many numbers");
        if ((rc = number(opt, q, out + (*n)++))) return rc;
        if (!c) break;
    }
    return 0;
}

static int integer(const char *opt, const char *val, int lo, int hi, int *out)
{
    char *end;
    long v;
    if (!val) return bad(opt, val, "an integer is required");
    errno = 0;
    v = strtol(val, &end, 10);
    if (end == val || *end != '\0' || errno == ERANGE) return bad(opt, val, "not an integer");
    if (v < lo || v > hi) {
        char why[64];
        snprintf(why, sizeof why, "must be between %d and %d", lo, hi);
        return bad(opt, val, why);
    }
    *out = (int)v;
    return 0;
}

/* The options whose value is a list (OPT_LIST) or a mode name (OPT_MODES)
   have their own parsers. */
static int set_lattice(options *o, const char *a, const char *v)
{
    double L[9];
    int n, c, k, rc;
    if ((rc = numbers(a, v, L, 9, &n))) return rc;
    if (n != 3 && n != 9) return bad(a, v, "3 numbers (a box Lx,Ly,Lz) or 9 (a1x,a1y,a1z,a2x,...,a3z)");
    memset(o->lattice, 0, sizeof o->lattice);
    for (c = 0; c < 3; c++) /* vector a_c is column c of A: A[3 i + c] = (a_c)_i */
        for (k = 0; k < 3; k++) o->lattice[3 * k + c] = n == 3 ? (k == c ? L[c] : 0.0) : L[3 * c + k];
    if (n == 3 && !(L[0] > 0 && L[1] > 0 && L[2] > 0)) return bad(a, v, "box lengths must be > 0");
    o->n_lattice = n;
    return 0;
}

static int set_gap(options *o, const char *a, const char *v)
{
    int n, rc;
    if ((rc = numbers(a, v, o->gap, 3, &n))) return rc;
    if (n != 3) return bad(a, v, "3 numbers gx,gy,gz");
    if (o->gap[0] < 0 || o->gap[1] < 0 || o->gap[2] < 0) return bad(a, v, "gaps must be >= 0");
    return 0;
}

static int set_fibre(options *o, const char *a, const char *v)
{
    int n, rc;
    if (o->n_fibre == 8) return bad(a, v, "at most 8 fibres");
    if ((rc = numbers(a, v, o->fibre[o->n_fibre], 3, &n))) return rc;
    if (n != 3) return bad(a, v, "3 numbers x,y,z: a node on the fibre's centre line");
    o->n_fibre++;
    return 0;
}

/* One mode name, or all (each mode once, in the order given). */
static int add_mode(options *o, const char *a, const char *name)
{
    int k, mode = jamfe_mode_parse(name);
    if (!strcmp(name, "all")) {
        for (k = 0; k < 9; k++) o->modes[k] = k;
        o->n_modes = 9;
        return 0;
    }
    if (mode < 0) return bad(a, name, "modes are xx xy xz yx yy yz zx zy zz or all");
    for (k = 0; k < o->n_modes && o->modes[k] != mode; k++) {
    }
    if (k == o->n_modes) {
        if (o->n_modes == 9) return bad(a, name, "more than 9 modes");
        o->modes[o->n_modes++] = mode;
    }
    return 0;
}

/* ------------------------------------------------------------------ options */

enum {
    OPT_REAL,    /* a finite number in [lo, hi] (ends open as range says); double */
    OPT_INT,     /* an integer in [lo, hi]; int */
    OPT_CHOICE,  /* one of the names in check ("a|b|c"); const char * */
    OPT_TEXT,    /* any text (a file or directory); const char * */
    OPT_LIST,    /* parsed by set (numbers separated by commas) */
    OPT_MODES,   /* one or more mode names (add_mode); the values end at the next --option */
    OPT_FLAG,    /* no value; int set to 1 */
    OPT_HELP,    /* no value; print --help and exit 0 */
    OPT_VERSION  /* no value; print the version and exit 0 */
};
enum { OPEN_LO = 1, OPEN_HI = 2, NONZERO = 4 }; /* OPT_REAL: range */
enum { META_NONE, META_MATERIAL, META_CONTACT, META_RUN }; /* the CSV header line of the option */
enum { FOR_ANY, FOR_RVE, FOR_DECK }; /* the built-in RVE (not with --mesh-file) or --mesh-file only */

typedef struct option_spec {
    const char *name; /* as typed */
    const char *arg;  /* its value in --help (NULL: none) */
    const char *def;  /* default, applied as if given when it is not (NULL: none) */
    int kind;         /* OPT_... */
    int range;        /* OPT_REAL: OPEN_LO, OPEN_HI, NONZERO */
    size_t at;        /* offsetof(options, value) (not OPT_LIST, OPT_MODES, OPT_HELP, OPT_VERSION) */
    double lo, hi;    /* OPT_REAL, OPT_INT */
    const char *check; /* OPT_REAL: why a value out of range is refused; OPT_CHOICE: the names "a|b" */
    int (*set)(options *o, const char *opt, const char *val); /* OPT_LIST */
    int meta;         /* META_...: printed as " name value" on that line of the CSV header */
    int only;         /* FOR_...: the options that --mesh-file replaces, or that go with it only */
    const char *help; /* --help text: %D stands for the default; lines after the first are indented
                         under the first (NULL: listed on the line of the option before) */
} option_spec;

#define AT(field) .at = offsetof(options, field)
#define NOLIMIT HUGE_VAL

/* In --help's order. */
static const option_spec option_table[] = {
    {"--geometry", "G", NULL, OPT_CHOICE, AT(geometry), .check = "layers|square|staggered|block", .only = FOR_RVE,
     .help = "RVE: layers, square, staggered (fibre arrays) or block (one\n"
             "homogeneous 2t x 2t x 2t body: the periodic machinery alone)"},
    {"--R", "r", "0", OPT_REAL, AT(R), .lo = 0, .hi = 1, .check = "R is in units of t and must satisfy 0 <= R <= 1",
     .only = FOR_RVE, .help = "fibre corner radius in units of t, 0 <= r <= 1 (default %D)"},
    {"--E", "v", "2e9", OPT_REAL, AT(E), .lo = 0, .hi = NOLIMIT, .range = OPEN_LO, .check = "Young's modulus must be > 0",
     .meta = META_MATERIAL, .help = "Young's modulus, > 0 (default %D Pa)"},
    {"--nu", "v", "0.42", OPT_REAL, AT(nu), .lo = -1, .hi = 0.5, .range = OPEN_LO | OPEN_HI,
     .check = "Poisson's ratio must satisfy -1 < nu < 0.5 (0.5 is not supported)", .meta = META_MATERIAL,
     .help = "Poisson's ratio, -1 < nu < 0.5 (default %D)"},
    {"--p", "v", "101e3", OPT_REAL, AT(p), .lo = 0, .hi = NOLIMIT, .check = "the pressure must be >= 0",
     .meta = META_MATERIAL, .help = "vacuum pressure of Step C, >= 0 (default %D Pa)"},
    {"--mu", "v", "0.6", OPT_REAL, AT(mu), .lo = 0, .hi = NOLIMIT, .check = "the friction coefficient must be >= 0",
     .meta = META_MATERIAL, .help = "friction coefficient, >= 0 (default %D)"},
    {"--delta", "d", "0.02", OPT_REAL, AT(delta), .lo = 0, .hi = 1, .range = OPEN_LO | OPEN_HI,
     .check = "the gap is in units of t and must satisfy 0 < delta < 1", .only = FOR_RVE,
     .help = "gap between bodies in units of t, > 0 (default %D = 1/50)"},
    {"--mesh", "n", "4", OPT_INT, AT(mesh), .lo = 1, .hi = 1000, .only = FOR_RVE,
     .help = "elements per length t, integer >= 1 (default %D)"},
    {"--period", "k", "1", OPT_INT, AT(period), .lo = 1, .hi = 2, .only = FOR_RVE,
     .help = "staggered: the rows repeat every k = 1 (the paper's cell: the\n"
             "rectangular cell's second row is the image of the first) or\n"
             "k = 2 rows (the two rows move independently) (default %D)"},
    {"--mesh-file", "F", NULL, OPT_TEXT, AT(mesh_file),
     .help = "read the RVE from an Abaqus/CalculiX deck instead (*NODE,\n"
             "*ELEMENT C3D8/C3D8H/C3D8I/C3D8R, *ELSET, *SURFACE; lengths in\n"
             "the deck's unit, bodies = connected pieces; docs/user-guide.md)"},
    {"--lattice", "v", NULL, OPT_LIST, .set = set_lattice, .only = FOR_DECK,
     .help = "with --mesh-file: the cell's lattice vectors in the deck's\n"
             "unit, 3 numbers (a box Lx,Ly,Lz) or 9 (a1x,a1y,a1z,a2x,...)"},
    {"--gap", "g", "0,0,0", OPT_LIST, .set = set_gap, .only = FOR_DECK,
     .help = "with --mesh-file: total gap between the bodies along each\n"
             "lattice vector, closed first in Step C: gx,gy,gz >= 0\n"
             "(default %D)"},
    {"--fibre", "x,y,z", NULL, OPT_LIST, .set = set_fibre, .only = FOR_DECK,
     .help = "with --mesh-file: a node on the centre line of a prismatic\n"
             "fibre along z (repeat for each fibre, at most 8): its rotation\n"
             "about z is locked and, from the second on, its translation\n"
             "follows the first while the gaps close (as the built-in arrays)"},
    {"--cell", "C", "super", OPT_CHOICE, AT(cell), .check = "super|master", .meta = META_CONTACT,
     .help = "super (26 periodic images in the contact search) or master\n"
             "(default %D)"},
    {"--friction", "F", "penalty", OPT_CHOICE, AT(friction), .check = "penalty|exact", .meta = META_CONTACT,
     .help = "penalty (elastic slip) or exact (stick) (default %D)"},
    {"--normal", "N", "penalty", OPT_CHOICE, AT(normal), .check = "penalty|exact", .meta = META_CONTACT,
     .help = "penalty (t_N = eps_N x overclosure, eps_N = 10 E / h: the\n"
             "contacts' compliance lowers the layers' compressive modulus\n"
             "by 3 % at mesh 4) or exact (augmented Lagrangian: no\n"
             "overclosure left on the layers; a few more Newton solves\n"
             "per increment while the pressures change, 1.5 x the time\n"
             "on curved fibres, where it settles to 1e-2 only)\n"
             "(default %D)"},
    {"--surface", "S", "smooth", OPT_CHOICE, AT(surface), .check = "smooth|faceted", .meta = META_CONTACT,
     .help = "smooth (Nagata patches through the nodes and their normals\n"
             "where a body is curved: the contact sees round fibres, not\n"
             "polygons; about twice the contact cost there) or faceted\n"
             "(the bilinear element faces) (default %D; flat faces are\n"
             "the same either way)"},
    {"--newton", "N", "keep", OPT_CHOICE, AT(newton), .check = "keep|full", .meta = META_CONTACT,
     .help = "keep (reuse the last LU factorisation while it contracts the\n"
             "residual) or full (factorise at every iteration) in Step D;\n"
             "Step C always factorises (default %D)"},
    {"--line-search", "L", "on", OPT_CHOICE, AT(line_search), .check = "off|on", .meta = META_CONTACT,
     .help = "on (a step that raises the residual or inverts an element is\n"
             "halved, up to 6 times: fewer cutbacks where contacts switch,\n"
             "so the increments, and with elastic slip the curve, depend\n"
             "less on the solver) or off (every Newton step taken whole)\n"
             "(default %D)"},
    {"--slip-tol", "f", "0.0005", OPT_REAL, AT(slip_tol), .lo = 0, .hi = 1, .range = OPEN_LO | OPEN_HI,
     .check = "a fraction of the element length, 0 < f < 1", .meta = META_CONTACT,
     .help = "elastic slip tolerance, fraction of the element length, > 0\n"
             "(default %D = 0.05 %)"},
    {"--mode", "M ...", "all", OPT_MODES, .help = "one or more of xx xy xz yx yy yz zx zy zz, or all (default %D)"},
    {"--strain", "a", "0.01", OPT_REAL, AT(strain), .lo = -1, .hi = NOLIMIT, .range = OPEN_LO | NONZERO,
     .check = "F^d_ij - delta_ij must be > -1 and not 0", .meta = META_RUN,
     .help = "final F^d_ij - delta_ij of each mode, > -1, != 0 (default %D)"},
    {"--points", "k", "20", OPT_INT, AT(points), .lo = 1, .hi = 1000000, .meta = META_RUN,
     .help = "output points per mode, integer >= 1 (default %D)"},
    {"--out", "DIR", NULL, OPT_TEXT, AT(out),
     .help = "write DIR/<mode>.csv, the Step C state DIR/stepC.state and\n"
             "VTK snapshots DIR/stepC.vtu, DIR/<mode>.vtu (the super-cell\n"
             "at the last point reached) instead of CSV on standard output"},
    {"--restart", "FILE", NULL, OPT_TEXT, AT(restart),
     .help = "start Step D from a Step C state written by --out (the same\n"
             "geometry, mesh, material and contact options: checked)"},
    {"--export-inp", "FILE", NULL, OPT_TEXT, AT(export_inp),
     .help = "write the model as an Abaqus/CalculiX deck (after Step C,\n"
             "for F^h: gap closure, dead load -p I, the first --mode to\n"
             "--strain in --points increments; C3D8, or $JAMFE_INP_ELEMENT)\n"
             "and exit without Step D (crosscheck/README.md)"},
    {"--log", "FILE", NULL, OPT_TEXT, AT(log),
     .help = "write every Newton iteration (residual, correction, line-search\n"
             "halvings, cutbacks and why) to FILE: to see why a run stops"},
    {"--threads", "n", "1", OPT_INT, AT(threads), .lo = 1, .hi = 256,
     .help = "BLAS threads (OpenBLAS), integer >= 1 (default %D: the CSV is\n"
             "then bit-identical whatever OPENBLAS_NUM_THREADS says; more\n"
             "threads change the last digits and rarely pay on these sizes)"},
    {"--quiet", NULL, NULL, OPT_FLAG, AT(quiet), .help = "no progress on standard error"},
    {"--help", NULL, NULL, OPT_HELP, .help = ""},
    {"--version", NULL, NULL, OPT_VERSION, .help = NULL}, /* (listed on the line of --help) */
};
#define N_OPTIONS ((int)(sizeof option_table / sizeof option_table[0]))

static const char *usage =
    "usage: jamfe --geometry layers|square|staggered|block [options]\n"
    "       jamfe --mesh-file FILE.inp --lattice Lx,Ly,Lz [--gap gx,gy,gz] [options]\n"
    "\n";
static const char *usage_end =
    "\n"
    "Lengths are in units of t = " STRINGIFY(UNIT_T) " m; stresses in the units of E. CSV columns:\n"
    "mode,Fd,s_xx,...,s_zz,increments,iterations with s = s - s^C (the change from\n"
    "the end of Step C); increments and Newton iterations are those spent since the\n"
    "previous row. Exit status: 0 done, 2 bad input, 3 no convergence (rows kept),\n"
    "1 other errors.\n";

#define HELP_COLUMN 19 /* where the options' help text starts */

/* --help: each option of the table with its value and help text, the
   defaults put in. */
static void print_help(FILE *f)
{
    int i;
    fputs(usage, f);
    for (i = 0; i < N_OPTIONS; i++) {
        const option_spec *s = option_table + i;
        const char *h;
        int n;
        if (!s->help) continue;
        n = fprintf(f, "  %s%s%s", s->name, s->arg ? " " : "", s->arg ? s->arg : "");
        for (; i + 1 < N_OPTIONS && !option_table[i + 1].help; i++) n += fprintf(f, ", %s", option_table[i + 1].name);
        if (*s->help) fprintf(f, "%*s", n + 2 < HELP_COLUMN ? HELP_COLUMN - n : 2, ""); /* two blanks at least */
        for (h = s->help; *h; h++) {
            if (h[0] == '%' && h[1] == 'D') {
                fputs(s->def, f);
                h++;
            } else if (*h == '\n') {
                fprintf(f, "\n%*s", HELP_COLUMN, "");
            } else {
                fputc(*h, f);
            }
        }
        fputc('\n', f);
    }
    fputs(usage_end, f);
}

/* Is val one of the names "a|b|c"? */
static int is_choice(const char *names, const char *val)
{
    size_t n = strlen(val), k;
    for (;; names += k + 1) {
        k = strcspn(names, "|");
        if (k == n && !strncmp(names, val, n)) return 1;
        if (!names[k]) return 0;
    }
}

/* The names "a|b|c" as "a or b" (two) or "one of a, b, c". */
static void choices(const char *names, char *out, size_t len)
{
    int two = !strchr(strchr(names, '|') + 1, '|');
    size_t w = (size_t)snprintf(out, len, "%s", two ? "" : "one of ");
    for (; *names && w + 5 < len; names++)
        if (*names == '|') w += (size_t)snprintf(out + w, len - w, "%s", two ? " or " : ", ");
        else out[w++] = *names;
    out[w] = '\0';
}

/* The value val of option s into o. */
static int set_option(const option_spec *s, options *o, const char *val)
{
    void *at = (char *)o + s->at;
    char why[128];
    int rc;
    switch (s->kind) {
    case OPT_REAL: {
        double v;
        if ((rc = number(s->name, val, (double *)at))) return rc;
        v = *(double *)at;
        if (((s->range & OPEN_LO) ? !(v > s->lo) : v < s->lo) || ((s->range & OPEN_HI) ? !(v < s->hi) : v > s->hi) ||
            ((s->range & NONZERO) && v == 0))
            return bad(s->name, val, s->check);
        return 0;
    }
    case OPT_INT:
        return integer(s->name, val, (int)s->lo, (int)s->hi, (int *)at);
    case OPT_CHOICE:
        if (!is_choice(s->check, val)) {
            choices(s->check, why, sizeof why);
            return bad(s->name, val, why);
        }
        *(const char **)at = val;
        return 0;
    case OPT_TEXT:
        *(const char **)at = val;
        return 0;
    case OPT_MODES:
        return add_mode(o, s->name, val);
    default:
        return s->set(o, s->name, val);
    }
}

static int parse(int argc, char **argv, options *o)
{
    int given[N_OPTIONS] = {0}, i, k, rc;
    memset(o, 0, sizeof *o);
    o->t = UNIT_T;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        const option_spec *s = NULL;
        for (k = 0; k < N_OPTIONS && !s; k++)
            if (!strcmp(a, option_table[k].name)) s = option_table + k;
        if (s && s->kind == OPT_HELP) {
            print_help(stdout);
            return PARSE_DONE;
        } else if (s && s->kind == OPT_VERSION) {
            printf("jamfe %s\n", JAMFE_VERSION_STRING);
            return PARSE_DONE;
        } else if (s && s->kind == OPT_FLAG) {
            *(int *)((char *)o + s->at) = 1;
        } else if (s && s->kind == OPT_MODES) { /* the values up to the next --option */
            if (!v || !strncmp(v, "--", 2)) return bad(a, v, "a mode name is required");
            while (i + 1 < argc && strncmp(argv[i + 1], "--", 2))
                if ((rc = set_option(s, o, argv[++i]))) return rc;
        } else {
            if (!v) return bad(a, v, strncmp(a, "--", 2) ? "not an option" : "missing value");
            i++;
            if (!s) {
                fprintf(stderr, "jamfe: unknown option '%s' (see jamfe --help)\n", a);
                return EXIT_BAD_INPUT;
            }
            if ((rc = set_option(s, o, v))) return rc;
        }
        given[s - option_table] = 1;
    }
    for (k = 0; k < N_OPTIONS; k++)
        if (option_table[k].def && !given[k] && (rc = set_option(option_table + k, o, option_table[k].def))) return rc;
    for (k = 0; k < N_OPTIONS; k++) { /* the deck replaces the built-in geometry and its parameters */
        if (!given[k]) continue;
        if (o->mesh_file && option_table[k].only == FOR_RVE) {
            fprintf(stderr, "jamfe: conflicting options: --mesh-file replaces --geometry, --R, --delta and --mesh\n");
            return EXIT_BAD_INPUT;
        }
        if (!o->mesh_file && option_table[k].only == FOR_DECK) {
            fprintf(stderr, "jamfe: conflicting options: --lattice, --gap and --fibre go with --mesh-file\n");
            return EXIT_BAD_INPUT;
        }
    }
    if (o->mesh_file) {
        if (!o->n_lattice) {
            fprintf(stderr, "jamfe: --mesh-file needs --lattice (the cell's lattice vectors in the deck's unit)\n");
            return EXIT_BAD_INPUT;
        }
        o->geometry = "mesh-file";
    }
    if (!o->geometry) {
        fprintf(stderr, "jamfe: --geometry is required (layers, square, staggered or block), or --mesh-file\n");
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* Output of one run: where rows go and the progress clock. */
typedef struct sink {
    FILE *csv;
    const options *o;
    double t0;
} sink;

/* Shortest of %.15g / %.17g that reads back as the same double. */
static void num(FILE *f, const char *pre, double v)
{
    char b[40];
    snprintf(b, sizeof b, "%.15g", v);
    if (strtod(b, NULL) != v) snprintf(b, sizeof b, "%.17g", v);
    fprintf(f, "%s%s", pre, b);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The options of the table on CSV header line `meta`, each as " name value". */
static void meta_options(FILE *f, const options *o, int meta)
{
    int i;
    for (i = 0; i < N_OPTIONS; i++) {
        const option_spec *s = option_table + i;
        const void *at = (const char *)o + s->at;
        char pre[48];
        if (s->meta != meta) continue;
        snprintf(pre, sizeof pre, " %s ", s->name + 2);
        if (s->kind == OPT_REAL) num(f, pre, *(const double *)at);
        else if (s->kind == OPT_INT) fprintf(f, "%s%d", pre, *(const int *)at);
        else fprintf(f, "%s%s", pre, *(const char *const *)at);
    }
}

static void metadata(FILE *f, const options *o, jamfe_model *m, const jamfe_state *C, int argc, char **argv,
                     const jamfe_solver_stats *stc)
{
    int i;
    fprintf(f, "# jamfe %s\n# command:", JAMFE_VERSION_STRING);
    if (argc > 0) { /* the program's name without its directory (no path of this machine) */
        const char *slash = strrchr(argv[0], '/');
        fprintf(f, " %s", slash ? slash + 1 : argv[0]);
    }
    for (i = 1; i < argc; i++) fprintf(f, " %s", argv[i]);
    /* threaded BLAS sums in another order: bit-identical reruns need the same count */
    fprintf(f, "\n# BLAS threads %d (%s)", o->threads,
            o->threads_set ? "set with openblas_set_num_threads" : "not OpenBLAS: the BLAS's own setting");
    if (o->mesh_file) { /* lengths in the deck's unit */
        fprintf(f, "\n# mesh-file %s bodies %d\n# lattice (columns)", o->mesh_file, m->mesh.n_bodies);
        for (i = 0; i < 9; i++) num(f, " ", o->lattice[i]);
        fprintf(f, " gap");
        for (i = 0; i < 3; i++) num(f, " ", o->gap[i]);
        fprintf(f, "\n#");
    } else {
        fprintf(f, "\n# geometry %s", o->geometry);
        num(f, " R ", o->R);
        num(f, " delta ", o->delta);
        num(f, " (units of t; t = ", o->t);
        fprintf(f, " m) mesh %d per t", o->mesh);
        if (!strcmp(o->geometry, "staggered")) fprintf(f, " period %d", o->period);
        fprintf(f, "\n#");
    }
    meta_options(f, o, META_MATERIAL);
    fprintf(f, "\n#");
    meta_options(f, o, META_CONTACT);
    fprintf(f, "%s\n", strcmp(o->geometry, "block") ? "" : " (block: no contact, these three are not used)");
    if (m->n_slaves > 0) {
        fprintf(f, "# contact: %s", m->copt.normal == JAMFE_NORMAL_EXACT ? "exact normal (augmented Lagrangian)" : "penalty");
        num(f, " eps_N ", m->eps_n);
        num(f, " (10 E / h) h ", m->h_contact);
        if (m->copt.friction == JAMFE_FRICTION_EXACT) fprintf(f, " exact stick (augmented Lagrangian)");
        else num(f, " elastic slip s ", m->s_slip);
        fprintf(f, " slaves %d facets %d (smooth %d)\n", m->n_slaves, m->n_facets, jamfe_contact_smooth_facets(m));
    }
    fprintf(f, "#");
    meta_options(f, o, META_RUN);
    fprintf(f, "\n");
    fprintf(f, "# nodes %d elements %d", m->mesh.n_nodes, m->mesh.n_hex);
    if (stc->n_eq > 0) fprintf(f, " dofs %d (+9 F components)", stc->n_eq);
    num(f, " V0 ", m->V0);
    fprintf(f, "\n# Fh");
    for (i = 0; i < 9; i++) num(f, " ", C->Fh[i]);
    fprintf(f, "\n# sC");
    for (i = 0; i < 9; i++) num(f, " ", C->sC[i]);
    if (o->restart) fprintf(f, "\n# stepC read from %s\n", o->restart);
    else fprintf(f, "\n# stepC increments %d iterations %d\n", stc->increments, stc->iterations);
    if (C->mirror) {
        static const char *const ax[3] = {"x", "y", "z"};
        fprintf(f, "# stepC branch: ");
        if (C->mirror < 0) fprintf(f, "the state broke a mirror symmetry and could not be reflected to the rule's branch\n");
        else {
            fprintf(f, "the state broke a mirror symmetry: Fh and sC above are the computed state's image under");
            for (i = 0; i < 3; i++)
                if (C->mirror >> i & 1) fprintf(f, " %s -> -%s", ax[i], ax[i]);
            fprintf(f, " (the branch rule)\n");
        }
    }
    if (jamfe_mirror_axes(m)) {
        static const char *const ax[3] = {"x", "y", "z"};
        int geo = jamfe_mirror_axes(m), ok = jamfe_mirror_verified(m, C);
        fprintf(f, "# branch rule: the cell's geometry is its own mirror image under");
        for (i = 0; i < 3; i++)
            if (geo >> i & 1) fprintf(f, " %s -> -%s", ax[i], ax[i]);
        if (!ok)
            fprintf(f, "; the discrete problem at the Step C state is not (its mirror image does not carry the"
                       " mirrored s^C): no rule (docs/theory.md 7.7)\n");
        else {
            if (ok != geo) {
                fprintf(f, "; the discrete problem at the Step C state under");
                for (i = 0; i < 3; i++)
                    if (ok >> i & 1) fprintf(f, " %s -> -%s", ax[i], ax[i]);
                fprintf(f, " only");
            }
            fprintf(f, "; where a path breaks such a symmetry, the rows report the mirror-image branch whose first"
                       " odd component above 1e-7 max(|ds|, mu p) is positive (Step C's: of F^h, then s^C)"
                       " (docs/theory.md 7.7)\n");
        }
    }
    fprintf(f, "mode,Fd,s_xx,s_xy,s_xz,s_yx,s_yy,s_yz,s_zx,s_zy,s_zz,increments,iterations\n");
    fflush(f);
}

static int row(void *user, const jamfe_point *pt)
{
    sink *k = (sink *)user;
    int i;
    fprintf(k->csv, "%s", jamfe_mode_name(pt->mode));
    num(k->csv, ",", pt->Fd);
    for (i = 0; i < 9; i++) num(k->csv, ",", pt->ds[i]);
    fprintf(k->csv, ",%d,%d\n", pt->increments, pt->iterations);
    if (pt->branch) { /* the rule's choice, and the other branch */
        static const char *const ax[3] = {"x", "y", "z"}, *const name[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
        static const char *const what[3] = {"s_", "Step C's F^h_", "Step C's s^C_"};
        int c = pt->branch_comp, a, first = 1;
        fprintf(k->csv, "# branch at Fd %.9g: %s breaks the symmetry", pt->Fd,
                pt->branch_stepc ? "the Step C state" : "the state");
        for (a = 0; a < 3; a++)
            if (pt->branch >> a & 1) fprintf(k->csv, " %s -> -%s", ax[a], ax[a]);
        fprintf(k->csv, "; the rows report the branch with %s%s > 0 (%s); the other branch negates", what[pt->branch_stepc],
                name[c], pt->branch_flip ? "the mirror image of the computed state, from this row on" : "the computed state");
        for (i = 0; i < 9; i++) {
            int odd = 0;
            for (a = 0; a < 3; a++)
                if ((pt->branch >> a & 1) && ((i / 3 == a) != (i % 3 == a))) odd = !odd;
            if (odd) fprintf(k->csv, "%s s_%s", first ? "" : ",", name[i]), first = 0;
        }
        fprintf(k->csv, ": %s%s = %.6g\n", what[pt->branch_stepc], name[c], pt->branch_other);
        if (!k->o->quiet)
            fprintf(stderr, "  %s  F^d - 1 = %-12.6g the path breaks a mirror symmetry: the branch with %s%s > 0 is reported\n",
                    jamfe_mode_name(pt->mode), pt->Fd, what[pt->branch_stepc], name[c]);
    }
    if (fflush(k->csv) != 0) return 1;
    if (!k->o->quiet)
        fprintf(stderr, "  %s  F^d - 1 = %-12.6g %3d increments %4d iterations %3d cutbacks  %7.2f s\n",
                jamfe_mode_name(pt->mode), pt->Fd, pt->increments, pt->iterations, pt->cutbacks, now() - k->t0);
    return 0;
}

/* A user's RVE from --mesh-file: the deck's mesh, the lattice of --lattice,
   contact between its bodies (connected pieces) on the free faces or the
   deck's *SURFACEs, Step C closing the --gap first; the anchor is the
   first independent node. Errors go to m->msg ("file:line: ..." for the
   deck); JAMFE_ERR_ARG marks the input's fault. */
static jamfe_result build_from_deck(const options *o, const jamfe_material *mat, const jamfe_contact_opts *co,
                                    jamfe_model *m, int *anchor)
{
    jamfe_mesh me = {0};
    jamfe_inp_mesh im;
    jamfe_rve_info info;
    jamfe_result r;
    FILE *f = fopen(o->mesh_file, "rb");
    char *text = NULL;
    long n = -1;
    int k, unused = 0, worst = 0;
    double q;
    memset(m, 0, sizeof *m);
    memset(&im, 0, sizeof im);
    if (f && fseek(f, 0, SEEK_END) == 0) n = ftell(f);
    if (!f || n < 0 || fseek(f, 0, SEEK_SET) != 0 || !(text = (char *)malloc((size_t)n + 1)) ||
        fread(text, 1, (size_t)n, f) != (size_t)n) {
        snprintf(m->msg, sizeof m->msg, "--mesh-file %s: cannot read: %s", o->mesh_file, strerror(errno));
        if (f) fclose(f);
        free(text);
        return JAMFE_ERR_ARG;
    }
    fclose(f);
    if (jamfe_inp_read(text, (size_t)n, o->mesh_file, &me, &im, m->msg, sizeof m->msg) != 0) {
        free(text);
        jamfe_mesh_free(&me);
        return JAMFE_ERR_ARG;
    }
    free(text);
    if (jamfe_mesh_quality(&me, &q, &worst) != JAMFE_OK) {
        snprintf(m->msg, sizeof m->msg, "%s: element %d is inverted or degenerate (scaled Jacobian %.3g): its nodes "
                 "are not in C3D8 order", o->mesh_file, im.elem_id[worst], q);
        r = JAMFE_ERR_ARG;
        goto done;
    }
    r = jamfe_model_init(m, &me, mat, JAMFE_ELEMENT_HYBRID);
    if (r == JAMFE_OK) r = jamfe_periodic(m, o->lattice, 0);
    if (r == JAMFE_ERR_MESH) { /* not periodic with this lattice: the input's fault */
        int node;
        const char *at = strstr(m->msg, "node ");
        size_t l = strlen(m->msg);
        if (at && sscanf(at, "node %d", &node) == 1 && node >= 0 && node < im.n_nodes)
            snprintf(m->msg + l, sizeof m->msg - l, " [node %d is the deck's node %d]", node, im.node_id[node]);
        r = JAMFE_ERR_ARG;
    }
    if (r != JAMFE_OK) goto done;
    jamfe_inp_surfaces(m, &im, &unused);
    if (!o->quiet) {
        fprintf(stderr, "jamfe: %s: %d nodes, %d elements, %d bodies (", o->mesh_file, me.n_nodes, me.n_hex,
                me.n_bodies);
        for (k = 0; k < im.n_bodies && k < 6; k++) fprintf(stderr, "%s%s", k ? ", " : "", im.body_name[k]);
        fprintf(stderr, "%s), %d contact facets%s\n", im.n_bodies > 6 ? ", ..." : "", m->n_facets,
                im.n_surf ? " named by *SURFACE" : "");
        if (unused) fprintf(stderr, "jamfe: %d faces named by *SURFACE are interior or on the cell boundary: "
                            "not contact faces\n", unused);
        if (im.skipped[0]) fprintf(stderr, "jamfe: keywords not read (model data jamfe takes from the command line): "
                                   "%s\n", im.skipped);
    }
    *anchor = m->rep[0];
    if (me.n_bodies > 1 || m->n_facets > 0) {
        memset(&info, 0, sizeof info);
        memcpy(info.A, o->lattice, sizeof info.A);
        for (k = 0; k < 3; k++) info.gap[k] = o->gap[k];
        info.n_fibres = o->n_fibre;
        memcpy(info.centre, o->fibre, sizeof o->fibre);
        /* the length that places the rotation lock (half a fibre up its centre line) */
        info.t = 0.5 * fmin(hypot(hypot(o->lattice[0], o->lattice[3]), o->lattice[6]),
                            hypot(hypot(o->lattice[1], o->lattice[4]), o->lattice[7]));
        r = jamfe_contact_setup(m, co);
        if (r == JAMFE_OK) r = jamfe_rve_constrain(m, &info, o->p, anchor); /* the gap closure */
    }
done:
    jamfe_mesh_free(&me);
    jamfe_inp_mesh_free(&im);
    return r;
}

/* The built-in RVE (jamfe_rve_model) as a periodic model; with contact for the
   geometries that have gaps, whose Step C first closes them under
   displacement control to half the penalty overclosure at p. */
static jamfe_result build(const options *o, jamfe_model *m, int *anchor)
{
    jamfe_material mat;
    jamfe_rve_opts ro = {0};
    jamfe_contact_opts co = {0};
    mat.E = o->E;
    mat.nu = o->nu;
    ro.geometry = !strcmp(o->geometry, "layers")   ? JAMFE_RVE_LAYERS
                  : !strcmp(o->geometry, "square")  ? JAMFE_RVE_SQUARE
                  : !strcmp(o->geometry, "staggered") ? JAMFE_RVE_STAGGERED
                                                    : JAMFE_RVE_BLOCK;
    ro.t = o->t;
    ro.R = o->R * o->t;
    ro.delta = o->delta * o->t;
    ro.mesh = o->mesh;
    ro.period2 = o->period == 2;
    co.mu = o->mu;
    co.slip_tol = o->slip_tol;
    co.cell = strcmp(o->cell, "master") ? JAMFE_CELL_SUPER : JAMFE_CELL_MASTER;
    co.friction = strcmp(o->friction, "exact") ? JAMFE_FRICTION_PENALTY : JAMFE_FRICTION_EXACT;
    co.surface = strcmp(o->surface, "faceted") ? JAMFE_SURFACE_SMOOTH : JAMFE_SURFACE_FACETED;
    co.normal = strcmp(o->normal, "exact") ? JAMFE_NORMAL_PENALTY : JAMFE_NORMAL_EXACT;
    if (o->mesh_file) return build_from_deck(o, &mat, &co, m, anchor);
    return jamfe_rve_model(m, &ro, &mat, &co, o->p, NULL, anchor); /* gaps, anchor, fibre locks */
}

/* A deck whose Step C is singular at once: the free particles of the cell
   (bodies joined through the periodic ties into a piece that no tie holds:
   jamfe_find_particles) and the --fibre options that lock them as the
   built-in arrays are locked. */
static void explain_particles(const jamfe_model *m, const options *o)
{
    double c[8][3];
    int pr[8], n = jamfe_find_particles(m, 8, c, pr), k, prisms = 0;
    if (n <= 0 || o->n_fibre > 0) return;
    fprintf(stderr, "jamfe: %d free particle%s (bodies the periodic ties do not hold against rigid motion; "
            "before the gaps close nothing does):\n", n, n > 1 ? "s" : "");
    for (k = 0; k < n && k < 8; k++) {
        fprintf(stderr, "jamfe:   centre line through (%.9g, %.9g, %.9g), %s\n", c[k][0], c[k][1], c[k][2],
                pr[k] ? "a prism along z: free to translate and to turn about z"
                      : "not a prism along z: jamfe can lock only prismatic fibres");
        prisms += pr[k];
    }
    if (prisms == n && n <= 8) {
        fprintf(stderr, "jamfe: lock %s as the built-in arrays do with:", n > 1 ? "them" : "it");
        for (k = 0; k < n; k++) fprintf(stderr, " --fibre %.9g,%.9g,%.9g", c[k][0], c[k][1], c[k][2]);
        fprintf(stderr, "\n");
    }
}

int main(int argc, char **argv)
{
    options o;
    jamfe_model m;
    jamfe_state C, w;
    jamfe_solver_stats stc;
    jamfe_solver_opts so = {0};
    jamfe_result r;
    sink k;
    int rc = parse(argc, argv, &o), i, anchor = 0;
    if (rc) return rc == PARSE_DONE ? 0 : rc;
    so.newton = strcmp(o.newton, "full") ? JAMFE_NEWTON_KEEP : JAMFE_NEWTON_FULL;
    so.line_search = strcmp(o.line_search, "on") ? JAMFE_LINE_SEARCH_OFF : JAMFE_LINE_SEARCH_ON;
    k.o = &o;
    k.t0 = now();
    o.threads_set = blas_threads(o.threads);
    r = build(&o, &m, &anchor);
    if (r != JAMFE_OK) {
        fprintf(stderr, "jamfe: building the model: %s\n", m.msg);
        jamfe_model_free(&m);
        return r == JAMFE_ERR_MATERIAL || r == JAMFE_ERR_ARG ? EXIT_BAD_INPUT : 1;
    }
    if (o.log && !(so.log = fopen(o.log, "w"))) {
        fprintf(stderr, "jamfe: --log %s: cannot write: %s\n", o.log, strerror(errno));
        jamfe_model_free(&m);
        return EXIT_BAD_INPUT;
    }
    jamfe_state_init(&C, &m);
    jamfe_state_init(&w, &m);
    memset(&stc, 0, sizeof stc);
    if (o.restart) {
        r = jamfe_state_read(&m, &C, o.restart);
        if (r != JAMFE_OK) {
            fprintf(stderr, "jamfe: --restart %s: %s\n", o.restart, m.msg);
            rc = EXIT_BAD_INPUT; /* missing, corrupt, or from another model: the input is wrong */
            goto done;
        }
        /* s^C = -p I: the file's own p, to the residual Step C accepted (a
           contact floor leaves up to 2e-4 p in s^C_xx of staggered circles);
           another --p differs by far more */
        if (fabs(C.sC[0] + o.p) > 1e-3 * (o.p > 0 ? o.p : 1)) {
            fprintf(stderr, "jamfe: --restart %s: this state was pressurised at p = %g, not --p %g\n", o.restart,
                    -C.sC[0], o.p);
            rc = EXIT_BAD_INPUT;
            goto done;
        }
        if (!o.quiet) fprintf(stderr, "jamfe: Step C state read from %s\n", o.restart);
    } else {
        if (!o.quiet) fprintf(stderr, "jamfe: %s, %d elements; Step C: p = %g\n", o.geometry, m.mesh.n_hex, o.p);
        r = jamfe_pressurise(&m, &C, o.p, anchor, &so, &stc);
    }
    if (r == JAMFE_OK && !o.quiet && !o.restart)
        fprintf(stderr, "jamfe: Step C done: F^h = diag(%.9g, %.9g, %.9g), %d increments, %d iterations\n", C.Fh[0],
                C.Fh[4], C.Fh[8], stc.increments, stc.iterations);
    if (r != JAMFE_OK) {
        fprintf(stderr, "jamfe: Step C did not converge: %s\n", m.msg);
        if (r == JAMFE_ERR_SINGULAR && o.mesh_file) explain_particles(&m, &o);
        rc = EXIT_NO_CONVERGENCE;
        goto done;
    }
    if (o.export_inp) { /* the deck of the same model, F^h from this Step C; no Step D */
        jamfe_inp_opts io;
        char msg[256];
        memset(&io, 0, sizeof io);
        io.p = o.p;
        io.mu = o.mu;
        io.mode = o.modes[0];
        io.strain = o.strain;
        io.increments = o.points;
        io.element = getenv("JAMFE_INP_ELEMENT");
        io.Fh = C.Fh;
        io.anchor = anchor;
        /* JAMFE_INP_IMAGES=0 (or the older JAMFE_INP_GHOST=0): no image copies;
           JAMFE_INP_IMAGE_SCALE, JAMFE_INP_REACH: their material scale and reach */
        io.no_images = (getenv("JAMFE_INP_IMAGES") && !strcmp(getenv("JAMFE_INP_IMAGES"), "0")) ||
                       (getenv("JAMFE_INP_GHOST") && !strcmp(getenv("JAMFE_INP_GHOST"), "0"));
        if (getenv("JAMFE_INP_IMAGE_SCALE")) io.image_scale = atof(getenv("JAMFE_INP_IMAGE_SCALE"));
        if (getenv("JAMFE_INP_REACH")) io.reach = atof(getenv("JAMFE_INP_REACH"));
        io.two_pass = getenv("JAMFE_INP_PASSES") && !strcmp(getenv("JAMFE_INP_PASSES"), "2");
        if (getenv("JAMFE_INP_SPRING_SCALE")) io.spring_scale = atof(getenv("JAMFE_INP_SPRING_SCALE"));
        io.force_control = getenv("JAMFE_INP_FORCE") && !strcmp(getenv("JAMFE_INP_FORCE"), "1");
        io.title = "written by jamfe --export-inp";
        if (jamfe_inp_write(&m, o.export_inp, &io, msg, sizeof msg) != 0) {
            fprintf(stderr, "jamfe: %s\n", msg);
            rc = 1;
        } else if (!o.quiet)
            fprintf(stderr, "jamfe: wrote %s (mode %s)\n", o.export_inp, jamfe_mode_name(o.modes[0]));
        goto done;
    }
    if (o.out) {
        char path[4096];
        if (mkdir(o.out, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "jamfe: cannot create directory %s: %s\n", o.out, strerror(errno));
            rc = 1;
            goto done;
        }
        snprintf(path, sizeof path, "%s/stepC.state", o.out);
        if (!o.restart && jamfe_state_write(&m, &C, path) != JAMFE_OK) {
            fprintf(stderr, "jamfe: %s\n", m.msg);
            rc = 1;
            goto done;
        }
        snprintf(path, sizeof path, "%s/stepC.vtu", o.out);
        if (jamfe_write_vtu(&m, &C, path, 1) != JAMFE_OK) {
            fprintf(stderr, "jamfe: %s\n", m.msg);
            rc = 1;
            goto done;
        }
    } else {
        metadata(stdout, &o, &m, &C, argc, argv, &stc);
    }
    for (i = 0; i < o.n_modes && rc == 0; i++) {
        char path[4096];
        k.csv = stdout;
        if (o.out) {
            snprintf(path, sizeof path, "%s/%s.csv", o.out, jamfe_mode_name(o.modes[i]));
            k.csv = fopen(path, "w");
            if (!k.csv) {
                fprintf(stderr, "jamfe: cannot write %s: %s\n", path, strerror(errno));
                rc = 1;
                break;
            }
            metadata(k.csv, &o, &m, &C, argc, argv, &stc);
        }
        if (!o.quiet) fprintf(stderr, "jamfe: mode %s to %g in %d points\n", jamfe_mode_name(o.modes[i]), o.strain, o.points);
        r = jamfe_run_mode(&m, &C, o.modes[i], o.strain, o.points, &so, row, &k, &w);
        if (r != JAMFE_OK) {
            fprintf(stderr, "jamfe: %s\n", m.msg);
            rc = r == JAMFE_ERR_IO ? 1 : EXIT_NO_CONVERGENCE;
        }
        if (!o.quiet && m.n_slaves > 0 && r != JAMFE_ERR_IO) { /* the last point reached: docs/theory.md 6.8 */
            int nd, bd;
            double d = jamfe_overlap(&m, &w, &nd, &bd);
            fprintf(stderr, "jamfe: mode %s, last point: largest overlap %.3g h_contact", jamfe_mode_name(o.modes[i]),
                    d / m.h_contact);
            if (nd >= 0) fprintf(stderr, " (node %d inside body %d)", nd, bd);
            fprintf(stderr, "; the penalty's overclosure at p: %.3g h_contact\n", o.p / (m.eps_n * m.h_contact));
        }
        if (o.out) { /* the last point reached (converged, also after a stop) */
            snprintf(path, sizeof path, "%s/%s.vtu", o.out, jamfe_mode_name(o.modes[i]));
            if (jamfe_write_vtu(&m, &w, path, 1) != JAMFE_OK) {
                fprintf(stderr, "jamfe: %s\n", m.msg);
                rc = 1;
            }
        }
        if (o.out && fclose(k.csv) != 0) rc = 1;
    }
done:
    jamfe_state_free(&C);
    jamfe_state_free(&w);
    jamfe_model_free(&m);
    if (so.log) fclose(so.log);
    return rc;
}
