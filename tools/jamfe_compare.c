/* jamfe-compare: another implementation's stress curve against a jamfe
 * reference curve (issue 18; reference/README.md defines the format,
 * docs/validating.md explains the use).
 *
 *   jamfe-compare REF.csv THEIRS.csv [options]      (--help lists them)
 *
 * REF is a reference CSV (reference/<case>.csv: Fd, ds_ij, u_ij) or a CSV
 * written by jamfe itself (Fd, s_ij: no uncertainties). THEIRS is any CSV
 * (comma, semicolon, tab or blank separated, one header line, '#' comments)
 * with an F^d column and one or more stress columns. Their curve is
 * interpolated linearly at the reference points inside the overlap of the
 * two F^d ranges (never extrapolated); each difference d = theirs - ref is
 * printed in units of the reference uncertainty u and of mu p (shear
 * columns, i != j) or E (normal columns). A point agrees when
 * |d| <= TOL u + FLOOR (FLOOR = floor_shear mu p or floor_normal E).
 *
 * Exit status: 0 every compared point agrees, 1 some do not, 2 bad input
 * (message "FILE:LINE: ...").
 *
 * C99, libc and libm only.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXCOL 256
#define LINEMAX 65536

static const char *COMP[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};

#if defined(__GNUC__) || defined(__clang__)
#define NORETURN __attribute__((noreturn))
#else
#define NORETURN
#endif

static NORETURN void die(const char *fmt, ...)
{
    va_list ap;
    fputs("jamfe-compare: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(2);
}

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (!p) die("out of memory");
    memcpy(p, s, n);
    return p;
}

static char *trim(char *s)
{
    char *e;
    while (isspace((unsigned char)*s)) s++;
    e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    if (*s == '"' && e > s + 1 && e[-1] == '"') {
        e[-1] = 0;
        s++;
    }
    return s;
}

/* ------------------------------------------------------------ tables */
typedef struct {
    const char *path;
    int ncol;
    char *name[MAXCOL];
    int nrow, cap;
    char ***field; /* [row][col] */
    int *line;     /* file line of each row */
    int header_line;
    char **meta; /* '#' lines, without the '#' */
    int nmeta;
} table;

static int split(char *s, char sep, char **out, int max)
{
    int n = 0;
    if (sep == ' ') {
        char *p = s;
        while (*p) {
            while (*p && isspace((unsigned char)*p)) p++;
            if (!*p) break;
            if (n == max) return -1;
            out[n++] = p;
            while (*p && !isspace((unsigned char)*p)) p++;
            if (*p) *p++ = 0;
        }
        return n;
    }
    for (;;) {
        char *q = strchr(s, sep);
        if (n == max) return -1;
        if (q) *q = 0;
        out[n++] = trim(s);
        if (!q) break;
        s = q + 1;
    }
    return n;
}

static void read_table(table *t, const char *path)
{
    FILE *f = fopen(path, "r");
    static char buf[LINEMAX];
    char sep = ',';
    int ln = 0;
    memset(t, 0, sizeof *t);
    t->path = path;
    if (!f) die("%s: cannot open: %s", path, strerror(errno));
    while (fgets(buf, sizeof buf, f)) {
        char *s, *fld[MAXCOL];
        int n, k;
        ln++;
        if (!strchr(buf, '\n') && !feof(f)) die("%s:%d: line longer than %d characters", path, ln, LINEMAX - 2);
        s = trim(buf);
        if (!*s) continue;
        if (*s == '#') {
            t->meta = realloc(t->meta, (size_t)(t->nmeta + 1) * sizeof *t->meta);
            if (!t->meta) die("out of memory");
            t->meta[t->nmeta++] = dupstr(trim(s + 1));
            continue;
        }
        if (!t->ncol) { /* the header */
            sep = strchr(s, ',') ? ',' : strchr(s, ';') ? ';' : strchr(s, '\t') ? '\t' : ' ';
            n = split(s, sep, fld, MAXCOL);
            if (n < 0) die("%s:%d: more than %d columns", path, ln, MAXCOL);
            if (n < 2) die("%s:%d: the header names fewer than 2 columns", path, ln);
            for (k = 0; k < n; k++) {
                char *p = fld[k];
                if (!*p) die("%s:%d: column %d has no name", path, ln, k + 1);
                t->name[k] = dupstr(p);
            }
            t->ncol = n;
            t->header_line = ln;
            continue;
        }
        n = split(s, sep, fld, MAXCOL);
        if (n != t->ncol)
            die("%s:%d: %d fields, the header (line %d) has %d", path, ln, n < 0 ? MAXCOL : n, t->header_line,
                t->ncol);
        if (t->nrow == t->cap) {
            t->cap = t->cap ? 2 * t->cap : 64;
            t->field = realloc(t->field, (size_t)t->cap * sizeof *t->field);
            t->line = realloc(t->line, (size_t)t->cap * sizeof *t->line);
            if (!t->field || !t->line) die("out of memory");
        }
        t->field[t->nrow] = malloc((size_t)n * sizeof(char *));
        if (!t->field[t->nrow]) die("out of memory");
        for (k = 0; k < n; k++) t->field[t->nrow][k] = dupstr(fld[k]);
        t->line[t->nrow++] = ln;
    }
    if (ferror(f)) die("%s: read error", path);
    fclose(f);
    if (!t->ncol) die("%s:%d: no header line (only comments or empty)", path, ln);
    if (!t->nrow) die("%s:%d: no data rows after the header", path, ln);
}

static void free_table(table *t)
{
    int r, k;
    for (r = 0; r < t->nrow; r++) {
        for (k = 0; k < t->ncol; k++) free(t->field[r][k]);
        free(t->field[r]);
    }
    for (k = 0; k < t->ncol; k++) free(t->name[k]);
    for (k = 0; k < t->nmeta; k++) free(t->meta[k]);
    free(t->field);
    free(t->line);
    free(t->meta);
}

static int find_col(const table *t, const char *name)
{
    int k;
    for (k = 0; k < t->ncol; k++)
        if (strcmp(t->name[k], name) == 0) return k;
    return -1;
}

static void column_list(const table *t, char *buf, size_t n)
{
    int k;
    size_t len = 0;
    buf[0] = 0;
    for (k = 0; k < t->ncol; k++) {
        if (len + strlen(t->name[k]) + 8 >= n) {
            snprintf(buf + len, n - len, " ...");
            break;
        }
        len += (size_t)snprintf(buf + len, n - len, "%s%s", k ? ", " : "", t->name[k]);
    }
}

static double num(const table *t, int r, int c)
{
    const char *s = t->field[r][c];
    char *end;
    double v;
    errno = 0;
    v = strtod(s, &end);
    if (end == s || *end) die("%s:%d: column '%s': '%s' is not a number", t->path, t->line[r], t->name[c], s);
    if (!isfinite(v)) die("%s:%d: column '%s': %s", t->path, t->line[r], t->name[c], s);
    return v;
}

/* keep the rows whose mode column is `mode` (or check there is one mode) */
static void select_mode(table *t, const char **mode)
{
    int c = find_col(t, "mode"), r, n = 0;
    const char *first = NULL;
    if (c < 0) return;
    if (!*mode) {
        for (r = 0; r < t->nrow; r++) {
            if (!first) first = t->field[r][c];
            else if (strcmp(first, t->field[r][c]) != 0)
                die("%s:%d: rows of several modes (%s, %s, ...): choose one with --mode", t->path, t->line[r], first,
                    t->field[r][c]);
        }
        *mode = first;
        return;
    }
    for (r = 0; r < t->nrow; r++)
        if (strcmp(t->field[r][c], *mode) == 0) {
            t->field[n] = t->field[r];
            t->line[n++] = t->line[r];
        }
    if (!n) die("%s:%d: no rows of mode %s", t->path, t->header_line, *mode);
    t->nrow = n;
}

/* the number after `key` among the blank-separated words of a metadata line */
static int meta_value(const char *line, const char *key, double *v)
{
    char buf[4096], *w[512];
    int n, k;
    strncpy(buf, line, sizeof buf - 1);
    buf[sizeof buf - 1] = 0;
    n = split(buf, ' ', w, 512);
    for (k = 0; k + 1 < n; k++)
        if (strcmp(w[k], key) == 0) {
            char *end;
            double x = strtod(w[k + 1], &end);
            if (end != w[k + 1] && *end == 0 && isfinite(x)) {
                *v = x;
                return 1;
            }
        }
    return 0;
}

/* F^d of a table: strictly monotone, finite */
static double *fd_column(const table *t, int c)
{
    double *x = malloc((size_t)t->nrow * sizeof *x);
    int r, dir = 0;
    if (!x) die("out of memory");
    for (r = 0; r < t->nrow; r++) {
        x[r] = num(t, r, c);
        if (r) {
            int d = x[r] > x[r - 1] ? 1 : x[r] < x[r - 1] ? -1 : 0;
            if (d == 0 || (dir && d != dir)) {
                double a = x[r], b = x[r - 1];
                free(x);
                die("%s:%d: F^d (column '%s') is not strictly monotone: %.17g after %.17g (line %d)", t->path,
                    t->line[r], t->name[c], a, b, t->line[r - 1]);
            }
            dir = d;
        }
    }
    return x;
}

static int comp_index(const char *s)
{
    int k;
    for (k = 0; k < 9; k++)
        if (strcmp(s, COMP[k]) == 0) return k;
    return -1;
}

static void usage(FILE *f)
{
    fputs(
        "usage: jamfe-compare REF.csv THEIRS.csv [options]\n"
        "\n"
        "REF: a reference CSV (reference/<case>.csv: Fd, ds_ij, u_ij, '# E .. nu .. p .. mu ..')\n"
        "     or a CSV written by jamfe (mode, Fd, s_ij: no uncertainty columns).\n"
        "THEIRS: the curve to check: one header line, an F^d column (F^d_ij - delta_ij of\n"
        "     the mode) and stress columns; separators , ; tab or blanks; '#' comments.\n"
        "\n"
        "  --mode M         the rows of mode M where a file has a 'mode' column\n"
        "  --fd NAME        THEIRS' F^d column (default: the first of Fd, F^d, fd, strain)\n"
        "  --fd-offset v    subtract v from THEIRS' F^d (1 if they write F^d_ij itself\n"
        "                   for a normal mode) (default 0)\n"
        "  --col ij=NAME    THEIRS' column holding component ij (repeatable; default:\n"
        "                   every column named ds_ij, s_ij or ij)\n"
        "  --only ij,...    compare these components only\n"
        "  --scale f        multiply THEIRS' stresses by f to reach REF's units (the units\n"
        "                   of E, Pa: 1e6 for MPa) (default 1)\n"
        "  --total          THEIRS' stress is the total s, not ds = s - s^C: subtract\n"
        "                   s^C = -p on the diagonal (p of REF), or the --offset values\n"
        "  --offset ij=v    with --total: subtract v (REF's units) from component ij\n"
        "                   instead (repeatable; the others get -p delta_ij)\n"
        "  --tol k          a point agrees when |d| <= k u + floor (default 1)\n"
        "  --floor-shear f  the floor of shear columns (i != j), in units of mu p\n"
        "                   (default 1e-3)\n"
        "  --floor-normal f the floor of normal columns, in units of E (default 1e-6)\n"
        "  --E v --nu v --p v --mu v   the parameters, where REF's metadata lacks them\n"
        "                   (or to override it)\n"
        "  --plot out.png   both curves and the band u (gnuplot; skipped with a message\n"
        "                   when gnuplot is missing)\n"
        "  --summary        the summary only, no per-point rows\n"
        "  --help\n"
        "\n"
        "d = theirs - ref at each reference point inside the overlap of the F^d ranges\n"
        "(THEIRS interpolated linearly, never extrapolated). Exit status: 0 all compared\n"
        "points agree, 1 some do not, 2 bad input.\n",
        f);
}

static double parse_num(const char *opt, const char *s)
{
    char *end;
    double v;
    if (!s) die("%s needs a value", opt);
    v = strtod(s, &end);
    if (end == s || *end || !isfinite(v)) die("%s: '%s' is not a number", opt, s);
    return v;
}

typedef struct {
    int comp;         /* 0..8 */
    int rc, ru, tc;   /* REF value / uncertainty columns, THEIRS column */
    double offset;    /* subtracted from THEIRS (after scaling) */
    /* summary */
    int n, nfail;
    double max_du, sum_du2, max_ds, sum_ds2, worst_fd, max_ad;
    int nu; /* points with u > 0 */
} compcol;

static void plot(const char *out, const char *ref_path, const char *their_path, const double *rx, int nr,
                 const table *ref, const double *tx, const table *th, const compcol *cc, int ncc, double scale_t,
                 int has_u)
{
    char dat[4096], gp[4096], cmd[8400];
    FILE *f;
    int r, k;
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        printf("--plot %s: skipped, gnuplot is not installed (Debian: apt-get install gnuplot-nox)\n", out);
        return;
    }
    if (strlen(out) > 4000) die("--plot: path too long");
    if (strchr(out, '\'')) die("--plot %s: the path must not contain a quote", out);
    sprintf(dat, "%s.ref.dat", out);
    f = fopen(dat, "w");
    if (!f) die("%s: cannot write: %s", dat, strerror(errno));
    for (r = 0; r < nr; r++) {
        fprintf(f, "%.10g", rx[r]);
        for (k = 0; k < ncc; k++) {
            double u = has_u ? num(ref, r, cc[k].ru) : 0.0;
            fprintf(f, " %.10g %.10g", num(ref, r, cc[k].rc), u);
        }
        fputc('\n', f);
    }
    fclose(f);
    sprintf(dat, "%s.theirs.dat", out);
    f = fopen(dat, "w");
    if (!f) die("%s: cannot write: %s", dat, strerror(errno));
    for (r = 0; r < th->nrow; r++) {
        fprintf(f, "%.10g", tx[r]);
        for (k = 0; k < ncc; k++) fprintf(f, " %.10g", scale_t * num(th, r, cc[k].tc) - cc[k].offset);
        fputc('\n', f);
    }
    fclose(f);
    sprintf(gp, "%s.gp", out);
    f = fopen(gp, "w");
    if (!f) die("%s: cannot write: %s", gp, strerror(errno));
    fprintf(f, "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 900,%d } "
               "else { set terminal png size 900,%d }\n",
            300 * ncc + 60, 300 * ncc + 60);
    fprintf(f, "set output '%s'\nset multiplot layout %d,1 title \"REF ", out, ncc);
    for (k = 0; ref_path[k]; k++) fputc(strchr("'\"\\", ref_path[k]) ? '_' : ref_path[k], f);
    fprintf(f, "  vs  THEIRS ");
    for (k = 0; their_path[k]; k++) fputc(strchr("'\"\\", their_path[k]) ? '_' : their_path[k], f);
    fprintf(f, "\" noenhanced\n");
    fprintf(f, "set xlabel 'F^d - 1'\nset grid\nset key left top noenhanced\n");
    for (k = 0; k < ncc; k++) {
        int c = 2 + 2 * k;
        fprintf(f, "set ylabel 'ds_{%s}'\n", COMP[cc[k].comp]);
        fprintf(f,
                "plot '%s.ref.dat' u 1:($%d-$%d):($%d+$%d) w filledcurves lc rgb '#c0d8f0' title 'REF +- u', "
                "'' u 1:%d w lp pt 7 ps 0.6 lc rgb '#1050a0' title 'REF ds_%s', "
                "'%s.theirs.dat' u 1:%d w lp pt 6 ps 0.8 lc rgb '#c03010' title 'THEIRS'\n",
                out, c, c + 1, c, c + 1, c, COMP[cc[k].comp], out, 2 + k);
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    sprintf(cmd, "gnuplot '%s'", gp);
    if (system(cmd) != 0) {
        printf("--plot %s: gnuplot failed (script kept: %s)\n", out, gp);
        return;
    }
    sprintf(dat, "%s.ref.dat", out);
    remove(dat);
    sprintf(dat, "%s.theirs.dat", out);
    remove(dat);
    remove(gp);
    printf("plot: %s\n", out);
}

int main(int argc, char **argv)
{
    const char *refp = NULL, *thp = NULL, *mode = NULL, *fdname = NULL, *plotp = NULL;
    const char *colmap[9] = {0};
    int only[9], any_only = 0, total = 0, has_off[9] = {0}, summary_only = 0;
    double off[9] = {0}, scale_t = 1.0, fd_off = 0.0, tol = 1.0, fl_shear = 1e-3, fl_normal = 1e-6;
    double E = NAN, nu = NAN, p = NAN, mu = NAN, oE = NAN, onu = NAN, op = NAN, omu = NAN;
    table ref, th;
    int i, k, r, ncc = 0, has_u, rfd, tfd, npts = 0, nfail = 0, nout = 0;
    compcol cc[9];
    double *rx, *tx, lo, hi, eps;
    const char *rmode = NULL;

    for (i = 0; i < 9; i++) only[i] = 0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(a, "--mode") == 0) {
            if (!v || comp_index(v) < 0) die("--mode takes one of xx xy xz yx yy yz zx zy zz");
            mode = v;
            i++;
        } else if (strcmp(a, "--fd") == 0) {
            if (!v) die("--fd needs a column name");
            fdname = v;
            i++;
        } else if (strcmp(a, "--fd-offset") == 0) {
            fd_off = parse_num(a, v);
            i++;
        } else if (strcmp(a, "--col") == 0 || strcmp(a, "--offset") == 0) {
            char buf[3];
            int c;
            if (!v || strlen(v) < 4 || v[2] != '=') die("%s takes ij=%s", a, a[2] == 'c' ? "NAME" : "VALUE");
            buf[0] = v[0];
            buf[1] = v[1];
            buf[2] = 0;
            c = comp_index(buf);
            if (c < 0) die("%s %s: %s is not a component (xx xy xz yx yy yz zx zy zz)", a, v, buf);
            if (a[2] == 'c') colmap[c] = v + 3;
            else {
                off[c] = parse_num(a, v + 3);
                has_off[c] = 1;
            }
            i++;
        } else if (strcmp(a, "--only") == 0) {
            char buf[256], *w[16];
            int n;
            if (!v || strlen(v) >= sizeof buf) die("--only takes a list like xy,yx");
            memcpy(buf, v, strlen(v) + 1);
            n = split(buf, ',', w, 16);
            if (n < 1) die("--only takes a list like xy,yx");
            for (k = 0; k < n; k++) {
                int c = comp_index(w[k]);
                if (c < 0) die("--only: '%s' is not a component", w[k]);
                only[c] = 1;
            }
            any_only = 1;
            i++;
        } else if (strcmp(a, "--scale") == 0) {
            scale_t = parse_num(a, v);
            if (scale_t == 0) die("--scale must not be 0");
            i++;
        } else if (strcmp(a, "--total") == 0) {
            total = 1;
        } else if (strcmp(a, "--tol") == 0) {
            tol = parse_num(a, v);
            if (tol < 0) die("--tol must be >= 0");
            i++;
        } else if (strcmp(a, "--floor-shear") == 0) {
            fl_shear = parse_num(a, v);
            if (fl_shear < 0) die("--floor-shear must be >= 0");
            i++;
        } else if (strcmp(a, "--floor-normal") == 0) {
            fl_normal = parse_num(a, v);
            if (fl_normal < 0) die("--floor-normal must be >= 0");
            i++;
        } else if (strcmp(a, "--E") == 0) {
            oE = parse_num(a, v);
            i++;
        } else if (strcmp(a, "--nu") == 0) {
            onu = parse_num(a, v);
            i++;
        } else if (strcmp(a, "--p") == 0) {
            op = parse_num(a, v);
            i++;
        } else if (strcmp(a, "--mu") == 0) {
            omu = parse_num(a, v);
            i++;
        } else if (strcmp(a, "--plot") == 0) {
            if (!v) die("--plot needs a file name");
            plotp = v;
            i++;
        } else if (strcmp(a, "--summary") == 0) {
            summary_only = 1;
        } else if (a[0] == '-' && a[1]) {
            die("unknown option %s (--help lists them)", a);
        } else if (!refp) {
            refp = a;
        } else if (!thp) {
            thp = a;
        } else {
            die("more than two files (%s); --help", a);
        }
    }
    if (!refp || !thp) {
        usage(stderr);
        return 2;
    }
    for (k = 0; k < 9; k++)
        if (has_off[k] && !total) die("--offset needs --total (THEIRS' stress is then the total s)");

    read_table(&ref, refp);
    read_table(&th, thp);

    /* parameters from REF's metadata: the first line with E, p and mu */
    for (k = 0; k < ref.nmeta; k++) {
        double e, n2, p2, m2;
        if (meta_value(ref.meta[k], "E", &e) && meta_value(ref.meta[k], "p", &p2) &&
            meta_value(ref.meta[k], "mu", &m2)) {
            E = e;
            p = p2;
            mu = m2;
            if (meta_value(ref.meta[k], "nu", &n2)) nu = n2;
            break;
        }
    }
    for (k = 0; k < ref.nmeta && !rmode; k++) {
        char buf[4096], *w[512];
        int n, j;
        strncpy(buf, ref.meta[k], sizeof buf - 1);
        buf[sizeof buf - 1] = 0;
        n = split(buf, ' ', w, 512);
        for (j = 0; j + 1 < n && j < 2; j++)
            if (strcmp(w[j], "mode") == 0 && comp_index(w[j + 1]) >= 0) rmode = COMP[comp_index(w[j + 1])];
        for (j = 0; j + 1 < n; j++)
            if (strcmp(w[0], "geometry") == 0 && strcmp(w[j], "mode") == 0 && comp_index(w[j + 1]) >= 0)
                rmode = COMP[comp_index(w[j + 1])];
    }
    if (!isnan(oE)) E = oE;
    if (!isnan(onu)) nu = onu;
    if (!isnan(op)) p = op;
    if (!isnan(omu)) mu = omu;
    if (isnan(E) || isnan(p) || isnan(mu))
        die("%s:%d: no metadata line '# E .. nu .. p .. mu ..' before the header: give --E, --p and --mu", refp,
            ref.header_line);
    if (!(E > 0) || !(p > 0) || !(mu > 0)) die("%s: E, p and mu must be > 0 (E %g p %g mu %g)", refp, E, p, mu);

    if (!mode && rmode && find_col(&th, "mode") >= 0) mode = rmode;
    select_mode(&ref, &mode);
    select_mode(&th, &mode);
    if (!mode) mode = rmode;

    /* F^d columns */
    rfd = find_col(&ref, "Fd");
    if (rfd < 0) rfd = find_col(&ref, "F^d");
    if (rfd < 0) {
        char cl[1024];
        column_list(&ref, cl, sizeof cl);
        die("%s:%d: no column Fd (columns: %s)", refp, ref.header_line, cl);
    }
    if (fdname) {
        tfd = find_col(&th, fdname);
        if (tfd < 0) {
            char cl[1024];
            column_list(&th, cl, sizeof cl);
            die("%s:%d: no column '%s' (--fd; columns: %s)", thp, th.header_line, fdname, cl);
        }
    } else {
        static const char *cand[] = {"Fd", "F^d", "fd", "strain"};
        tfd = -1;
        for (k = 0; k < 4 && tfd < 0; k++) tfd = find_col(&th, cand[k]);
        if (tfd < 0) {
            char cl[1024];
            column_list(&th, cl, sizeof cl);
            die("%s:%d: no F^d column (Fd, F^d, fd or strain; name it with --fd; columns: %s)", thp,
                th.header_line, cl);
        }
    }
    rx = fd_column(&ref, rfd);
    tx = fd_column(&th, tfd);
    for (r = 0; r < th.nrow; r++) tx[r] -= fd_off;

    /* the components compared */
    has_u = 0;
    for (k = 0; k < 9; k++) {
        char n1[8], n2[8], n3[8];
        int rc, ru, tc;
        if (any_only && !only[k]) continue;
        sprintf(n1, "ds_%s", COMP[k]);
        sprintf(n2, "s_%s", COMP[k]);
        sprintf(n3, "u_%s", COMP[k]);
        rc = find_col(&ref, n1);
        if (rc < 0) rc = find_col(&ref, n2);
        ru = find_col(&ref, n3);
        if (colmap[k]) {
            tc = find_col(&th, colmap[k]);
            if (tc < 0) {
                char cl[1024];
                column_list(&th, cl, sizeof cl);
                die("%s:%d: no column '%s' (--col %s=%s; columns: %s)", thp, th.header_line, colmap[k], COMP[k],
                    colmap[k], cl);
            }
        } else {
            tc = find_col(&th, n1);
            if (tc < 0) tc = find_col(&th, n2);
            if (tc < 0) tc = find_col(&th, COMP[k]);
            if (tc < 0) {
                if (any_only) {
                    char cl[1024];
                    column_list(&th, cl, sizeof cl);
                    die("%s:%d: no column for %s (ds_%s, s_%s or %s; or --col %s=NAME; columns: %s)", thp,
                        th.header_line, COMP[k], COMP[k], COMP[k], COMP[k], COMP[k], cl);
                }
                continue;
            }
        }
        if (rc < 0) {
            char cl[1024];
            column_list(&ref, cl, sizeof cl);
            die("%s:%d: no column ds_%s or s_%s (columns: %s)", refp, ref.header_line, COMP[k], COMP[k], cl);
        }
        if (ru >= 0) has_u++;
        memset(&cc[ncc], 0, sizeof cc[ncc]);
        cc[ncc].comp = k;
        cc[ncc].rc = rc;
        cc[ncc].ru = ru;
        cc[ncc].tc = tc;
        cc[ncc].offset = total ? (has_off[k] ? off[k] : (k % 4 == 0 ? -p : 0.0)) : 0.0;
        ncc++;
    }
    if (!ncc) {
        char cl[1024];
        column_list(&th, cl, sizeof cl);
        die("%s:%d: no stress column (ds_ij, s_ij or ij, or name them with --col ij=NAME; columns: %s)", thp,
            th.header_line, cl);
    }
    if (has_u && has_u != ncc) die("%s:%d: uncertainty columns u_ij for some compared components only", refp,
                                   ref.header_line);
    has_u = has_u > 0;
    /* every value of the compared columns must be a finite number (num() checks) */
    for (r = 0; r < ref.nrow; r++)
        for (k = 0; k < ncc; k++) {
            (void)num(&ref, r, cc[k].rc);
            if (has_u && num(&ref, r, cc[k].ru) < 0)
                die("%s:%d: column '%s': negative uncertainty", refp, ref.line[r], ref.name[cc[k].ru]);
        }
    for (r = 0; r < th.nrow; r++)
        for (k = 0; k < ncc; k++) (void)num(&th, r, cc[k].tc);

    /* overlap */
    lo = tx[0] < tx[th.nrow - 1] ? tx[0] : tx[th.nrow - 1];
    hi = tx[0] < tx[th.nrow - 1] ? tx[th.nrow - 1] : tx[0];
    {
        double span = fabs(rx[ref.nrow - 1] - rx[0]);
        double rlo = rx[0] < rx[ref.nrow - 1] ? rx[0] : rx[ref.nrow - 1];
        double rhi = rx[0] < rx[ref.nrow - 1] ? rx[ref.nrow - 1] : rx[0];
        eps = 1e-6 * (span > 0 ? span : fabs(rx[0]) > 0 ? fabs(rx[0]) : 1.0);
        if (hi < rlo - eps || lo > rhi + eps)
            die("%s:%d-%d: F^d range [%g, %g] does not overlap the reference's [%g, %g] (%s:%d-%d)", thp, th.line[0],
                th.line[th.nrow - 1], lo, hi, rlo, rhi, refp, ref.line[0], ref.line[ref.nrow - 1]);
    }

    printf("REF    %s%s%s: %d points, E %g nu %g p %g mu %g (mu p %g)\n", refp, mode ? ", mode " : "",
           mode ? mode : "", ref.nrow, E, nu, p, mu, mu * p);
    printf("THEIRS %s: %d points, F^d column '%s'%s", thp, th.nrow, th.name[tfd], fd_off != 0 ? " - offset" : "");
    if (scale_t != 1.0) printf(", stresses x %g", scale_t);
    if (total) printf(", total s: s^C subtracted");
    printf("\ncolumns:");
    for (k = 0; k < ncc; k++) printf(" %s<-%s", COMP[cc[k].comp], th.name[cc[k].tc]);
    printf("\n");
    if (has_u)
        printf("agreement: |d| <= %g u + floor (floor %g mu p on shear columns, %g E on normal ones); "
               "d = theirs - ref\n", tol, fl_shear, fl_normal);
    else
        printf("uncertainty unknown (REF has no u_ij columns): agreement judged on the floor alone, |d| <= %g mu p "
               "(shear columns), %g E (normal ones); d = theirs - ref\n", fl_shear, fl_normal);
    if (!summary_only)
        printf("%12s %4s %14s %11s %14s %12s %9s %11s %-6s %s\n", "F^d", "ij", "ref", "u", "theirs", "d", "d/u",
               "d/scale", "scale", "");

    for (r = 0; r < ref.nrow; r++) {
        double x = rx[r], w;
        int a = -1;
        if (x < lo - eps || x > hi + eps) {
            nout++;
            continue;
        }
        for (i = 0; i + 1 < th.nrow; i++) {
            double x0 = tx[i], x1 = tx[i + 1];
            double mn = x0 < x1 ? x0 : x1, mx = x0 < x1 ? x1 : x0;
            if (x >= mn - eps && x <= mx + eps) {
                a = i;
                break;
            }
        }
        if (th.nrow == 1) a = 0;
        npts++;
        for (k = 0; k < ncc; k++) {
            compcol *c = &cc[k];
            int normal = c->comp % 4 == 0;
            double y0, y1, yt, yr, u, d, sc, fl, du, ds;
            int ok;
            if (th.nrow == 1) {
                yt = num(&th, 0, c->tc);
            } else {
                y0 = num(&th, a, c->tc);
                y1 = num(&th, a + 1, c->tc);
                w = (x - tx[a]) / (tx[a + 1] - tx[a]);
                if (w < 0) w = 0;
                if (w > 1) w = 1;
                yt = y0 + w * (y1 - y0);
            }
            yt = scale_t * yt - c->offset;
            yr = num(&ref, r, c->rc);
            u = has_u ? num(&ref, r, c->ru) : 0.0;
            d = yt - yr;
            sc = normal ? E : mu * p;
            fl = normal ? fl_normal * E : fl_shear * mu * p;
            ok = fabs(d) <= tol * u + fl;
            du = u > 0 ? d / u : NAN;
            ds = d / sc;
            c->n++;
            if (!ok) c->nfail++;
            if (u > 0) {
                c->nu++;
                c->sum_du2 += du * du;
                if (fabs(du) > c->max_du) c->max_du = fabs(du);
            }
            c->sum_ds2 += ds * ds;
            if (fabs(ds) >= c->max_ds) {
                c->max_ds = fabs(ds);
                c->worst_fd = x;
                c->max_ad = d;
            }
            if (!summary_only) {
                char dub[32], ub[32];
                if (u > 0) sprintf(dub, "%9.3g", du);
                else sprintf(dub, "%9s", "-");
                if (has_u) sprintf(ub, "%11.3g", u);
                else sprintf(ub, "%11s", "unknown");
                printf("%12.6g %4s %14.7g %s %14.7g %12.4g %s %11.3g %-6s %s\n", x, COMP[c->comp], yr, ub, yt, d,
                       dub, ds, normal ? "E" : "mu p", ok ? "ok" : "DIFFERS");
            }
        }
    }
    if (npts == 0)
        die("%s:%d-%d: no reference point inside THEIRS' F^d range [%g, %g]", refp, ref.line[0],
            ref.line[ref.nrow - 1], lo, hi);

    printf("\nsummary: %d of %d reference points inside THEIRS' F^d range [%g, %g]%s\n", npts, ref.nrow, lo, hi,
           nout ? " (the others not compared: no extrapolation)" : "");
    printf("%4s %6s %10s %10s %12s %12s %-5s %12s %8s\n", "ij", "points", "max|d|/u", "rms d/u", "max|d|/scale",
           "rms d/scale", "scale", "worst at F^d", "differs");
    for (k = 0; k < ncc; k++) {
        compcol *c = &cc[k];
        char m1[16], m2[16];
        if (c->nu) {
            sprintf(m1, "%10.4g", c->max_du);
            sprintf(m2, "%10.4g", sqrt(c->sum_du2 / c->nu));
        } else {
            sprintf(m1, "%10s", "unknown");
            sprintf(m2, "%10s", "unknown");
        }
        printf("%4s %6d %s %s %12.4g %12.4g %-5s %12.6g %8d\n", COMP[c->comp], c->n, m1, m2, c->max_ds,
               sqrt(c->sum_ds2 / c->n), c->comp % 4 == 0 ? "E" : "mu p", c->worst_fd, c->nfail);
        nfail += c->nfail;
    }
    if (plotp) plot(plotp, refp, thp, rx, ref.nrow, &ref, tx, &th, cc, ncc, scale_t, has_u);
    if (nfail)
        printf("DIFFERS: %d of %d compared values outside the tolerance\n", nfail, npts * ncc);
    else
        printf("AGREES: all %d compared values (%d points x %d columns) within the tolerance%s\n", npts * ncc, npts,
               ncc, has_u ? "" : " (uncertainty unknown: the floor alone)");
    free(rx);
    free(tx);
    free_table(&ref);
    free_table(&th);
    return nfail ? 1 : 0;
}
