/* jamfe_inp_read.h - read a user's RVE mesh from an Abaqus/CalculiX input
   deck (`jamfe --mesh-file FILE`). jamfe_inp_read turns the deck's text
   into a jamfe_mesh (nodes, 8-node bricks, bodies) and a jamfe_inp_mesh
   (the deck's node and element numbers, the bodies' names, the faces its
   *SURFACEs name); jamfe_inp_surfaces then keeps only those faces among the
   model's contact facets. Its companion cli/jamfe_inp_write.h writes a
   model as a deck (`jamfe --export-inp`, whose decks this reads back); the
   two headers are independent: include either, or both in any order.

   Use. Include jamfe.h first (its implementation, JAMFE_IMPLEMENTATION,
   compiled into one translation unit of the program), then this header:
       #include "jamfe.h"
       #include "jamfe_inp_read.h"
       jamfe_mesh me = {0};
       jamfe_inp_mesh im;
       if (jamfe_inp_read(text, n, "cell.inp", &me, &im, msg, sizeof msg) != 0)
           -> msg "cell.inp:12: element 7: node 31 is not defined"
       jamfe_model_init(&m, &me, ...), jamfe_periodic(&m, A, 0), then
       jamfe_inp_surfaces(&m, &im, &n_unused) before jamfe_contact_setup;
       jamfe_inp_mesh_free(&im), jamfe_mesh_free(&me).
   There is no implementation macro: every function is static (C99, no
   state of its own), so each translation unit that includes the header
   compiles its own copy; one that does not call jamfe_inp_surfaces writes
   (void)jamfe_inp_surfaces against -Wunused-function.

   The subset read: *NODE, *ELEMENT (TYPE = C3D8, C3D8H, C3D8I, C3D8R,
   C3D8RH: the 8-node brick family; jamfe solves every one with its hybrid
   element), *ELSET (lists, GENERATE, names of earlier sets) and *SURFACE
   (TYPE=ELEMENT: element or set, face S1..S6, or no face for every free face).
   Comments (**), keyword and parameter names and set names are
   case-insensitive. Everything from the first *STEP on is history data and is
   not read; other keywords (*MATERIAL, *EQUATION, *NSET, ...) are skipped
   and listed in im->skipped, as are *ELEMENTs of springs and dashpots and
   the image copies (ELSET=EIMAGE) of a deck written by jamfe --export-inp.
   One *PART at most (a flat deck is simplest); *INCLUDE and an *INSTANCE
   with a translation or rotation are errors.

   Bodies. jamfe's contact excludes a body's own facets in the master cell,
   so a body must be one connected piece: the bodies are the connected
   components of the elements (sharing a node). Each is named after the
   element set that contains it when the deck's sets (leaving out any set
   of all elements) partition the elements, "component k" otherwise; a set
   of two fibres gives two bodies, which therefore touch.

   Contact surfaces: with no *SURFACE, every free face off the cell boundary
   (jamfe_periodic's rule); with *SURFACEs, only the faces they name
   (jamfe_inp_surfaces).
   Errors name the file and line: "cell.inp:12: element 7: node 31 is not
   defined".

   How it reads. Line by line (jamfe_inp__line): a keyword line goes to its
   entry in the table jamfe_inp__keywords, whose keyword function checks the
   parameters and whose data function then reads each data line up to the
   next keyword (jamfe_inp__node, jamfe_inp__element, jamfe_inp__elset,
   jamfe_inp__surface, ...); the deck's numbers are then turned into
   indices, bodies, names and faces (jamfe_inp__number .. jamfe_inp__faces). */
#ifndef JAMFE_INP_READ_H
#define JAMFE_INP_READ_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <errno.h>
#include <stdarg.h>

typedef struct jamfe_inp_mesh {
    int n_nodes, n_hex, n_bodies;
    int *node_id;          /* [n_nodes] the deck's number of each mesh node */
    int *elem_id;          /* [n_hex] the deck's number of each element */
    char (*body_name)[48]; /* [n_bodies] */
    int named_by_sets;     /* 1: body names from the deck's element sets */
    int n_surf;            /* element faces named by *SURFACE (0: none given) */
    int *surf;             /* [2 n_surf] element index, face 0..5 (S1..S6) or -1 (every face) */
    char skipped[200];     /* keywords skipped, e.g. "*MATERIAL *EQUATION" */
} jamfe_inp_mesh;

static void jamfe_inp_mesh_free(jamfe_inp_mesh *im)
{
    free(im->node_id);
    free(im->elem_id);
    free(im->body_name);
    free(im->surf);
    memset(im, 0, sizeof *im);
}

typedef struct jamfe_inp__set {
    char name[48];
    int n, cap, line, *id; /* element numbers */
} jamfe_inp__set;

typedef struct jamfe_inp__rd jamfe_inp__rd;

/* Reads the data line in r->buf (not empty; cont: it ends in a comma, an
   element continued on the next line); 0, or -1 with the message. */
typedef int (*jamfe_inp__data_fn)(jamfe_inp__rd *r, int cont);

struct jamfe_inp__rd {
    const char *p, *end, *file;
    int line;
    char *msg;
    size_t len;
    char buf[1024];
    jamfe_inp_mesh *im;
    /* the keyword being read: its data lines' function (NULL: not read) and state */
    jamfe_inp__data_fn data;
    int cur_set, gen;          /* the element set receiving elements (-1: none); *ELSET, GENERATE */
    int n_part;                /* *PARTs seen */
    int pend, pend_line;       /* numbers of the element being read so far, its first line */
    int pend_f[9];             /* its number and nodes */
    int skip_cont;             /* a skipped element continues on this line */
    /* nodes: number, line, coordinates; elements: number, line, 8 nodes */
    int nn, cn, *nid, *nline, ne, ce, *eid, *eline, *enode;
    double *X;
    int ns, cs;
    jamfe_inp__set *set;
    int nsf, csf, *sfline, *sfface; /* surface entries: element number or set index (< 0: -1 - set) */
    int *sfref;
    int nsk, csk, *skip; /* numbers of the elements skipped (springs, jamfe's image copies) */
    /* after reading: (number, index) maps of nodes and elements, the used
       nodes' new indices, the elements' nodes, the used nodes' coordinates,
       union-find, component of each root, body and owning set of each element */
    int *np, *ep, *used, *hex, *uf, *comp, *body, *owner;
    double *Xu;
};

static int jamfe_inp__err(jamfe_inp__rd *r, int line, const char *fmt, ...)
{
    va_list ap;
    int k = snprintf(r->msg, r->len, "%s:%d: ", r->file, line);
    va_start(ap, fmt);
    if (k >= 0 && (size_t)k < r->len) vsnprintf(r->msg + k, r->len - (size_t)k, fmt, ap);
    va_end(ap);
    return -1;
}

static int jamfe_inp__oom(jamfe_inp__rd *r)
{
    return jamfe_inp__err(r, r->line, "out of memory");
}

/* The element being read ended with too few nodes. */
static int jamfe_inp__short(jamfe_inp__rd *r)
{
    return jamfe_inp__err(r, r->pend_line, "element %d has %d nodes, not 8 (C3D8 family)", r->pend_f[0], r->pend - 1);
}

/* The next line into r->buf, trailing blanks and CR removed; 0 at the end. */
static int jamfe_inp__next(jamfe_inp__rd *r)
{
    size_t k = 0;
    if (r->p >= r->end) return 0;
    r->line++;
    while (r->p < r->end && *r->p != '\n') {
        if (k + 1 >= sizeof r->buf) return jamfe_inp__err(r, r->line, "line longer than %d characters", (int)sizeof r->buf - 2);
        if (*r->p == '\0') return jamfe_inp__err(r, r->line, "a NUL byte: not a text file");
        r->buf[k++] = *r->p++;
    }
    if (r->p < r->end) r->p++;
    while (k > 0 && (r->buf[k - 1] == '\r' || r->buf[k - 1] == ' ' || r->buf[k - 1] == '\t')) k--;
    r->buf[k] = '\0';
    return 1;
}

#define JAMFE_INP__MAXF 64 /* fields on one line (Abaqus writes at most 16) */

/* Split r->buf at commas into trimmed fields (in place); returns the count
   (which may exceed max: only max are stored).
   A trailing comma gives no empty last field (it continues the line). */
static int jamfe_inp__fields(char *b, char **f, int max)
{
    int n = 0;
    char *q = b;
    if (!*b) return 0;
    for (;;) {
        char *c = strchr(q, ','), *e;
        if (c) *c = '\0';
        while (*q == ' ' || *q == '\t') q++;
        e = q + strlen(q);
        while (e > q && (e[-1] == ' ' || e[-1] == '\t')) *--e = '\0';
        if (n < max) f[n] = q;
        n++;
        if (!c) break;
        q = c + 1;
        if (!*q) break; /* trailing comma */
    }
    return n;
}

/* The fields of the line in r->buf into f[JAMFE_INP__MAXF]: the count, or
   -1 with the message if there are more. */
static int jamfe_inp__split(jamfe_inp__rd *r, char **f)
{
    int nf = jamfe_inp__fields(r->buf, f, JAMFE_INP__MAXF);
    if (nf > JAMFE_INP__MAXF) return jamfe_inp__err(r, r->line, "more than %d fields on a line", JAMFE_INP__MAXF);
    return nf;
}

static void jamfe_inp__upper(char *s)
{
    for (; *s; s++)
        if (*s >= 'a' && *s <= 'z') *s = (char)(*s - 'a' + 'A');
}

static int jamfe_inp__int(const char *s, int *v)
{
    char *e;
    long x;
    errno = 0;
    x = strtol(s, &e, 10);
    if (e == s || *e || errno || x < -2147483647L || x > 2147483647L) return 0;
    *v = (int)x;
    return 1;
}

static int jamfe_inp__real(const char *s, double *v)
{
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    return e != s && !*e && errno != ERANGE && isfinite(*v);
}

static int jamfe_inp__intcmp(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return x < y ? -1 : x > y;
}

/* Grow an array of `size`-byte items to hold n + 1. */
static int jamfe_inp__grow(void **a, int *cap, int n, size_t size)
{
    void *b;
    int c;
    if (n < *cap) return 1;
    if (*cap > 0x3fffffff / 2) return 0;
    c = *cap ? 2 * *cap : 64;
    b = realloc(*a, (size_t)c * size);
    if (!b) return 0;
    *a = b;
    *cap = c;
    return 1;
}

/* The value of parameter `key` (upper case) on the keyword line f[1..n-1]. */
static const char *jamfe_inp__param(char **f, int n, const char *key)
{
    int i;
    size_t k = strlen(key);
    for (i = 1; i < n; i++)
        if (!strncmp(f[i], key, k)) {
            const char *v = f[i] + k;
            while (*v == ' ') v++;
            if (*v == '=') {
                v++;
                while (*v == ' ') v++;
                return v;
            }
            if (!*v) return "";
        }
    return NULL;
}

/* Add `what` to the list of keywords skipped (once; while it fits). */
static void jamfe_inp__skipped(jamfe_inp_mesh *im, const char *what)
{
    size_t l = strlen(im->skipped);
    if (!strstr(im->skipped, what) && l + strlen(what) + 2 < sizeof im->skipped)
        snprintf(im->skipped + l, sizeof im->skipped - l, "%s%s", l ? " " : "", what);
}

static int jamfe_inp__setidx(jamfe_inp__rd *r, const char *name, int create, int line)
{
    int i;
    for (i = 0; i < r->ns; i++)
        if (!strcmp(r->set[i].name, name)) return i;
    if (!create) return -1;
    if (strlen(name) >= sizeof r->set[0].name) return jamfe_inp__err(r, line, "set name '%.60s' too long", name), -2;
    if (!*name) return jamfe_inp__err(r, line, "empty set name"), -2;
    if (!jamfe_inp__grow((void **)&r->set, &r->cs, r->ns, sizeof *r->set)) return jamfe_inp__err(r, line, "out of memory"), -2;
    memset(r->set + r->ns, 0, sizeof *r->set);
    snprintf(r->set[r->ns].name, sizeof r->set[0].name, "%s", name);
    r->set[r->ns].line = line;
    return r->ns++;
}

static int jamfe_inp__setadd(jamfe_inp__rd *r, int s, int id)
{
    jamfe_inp__set *t = r->set + s;
    if (!jamfe_inp__grow((void **)&t->id, &t->cap, t->n, sizeof(int))) return jamfe_inp__oom(r);
    t->id[t->n++] = id;
    return 0;
}

/* ------------------------------------------------------------------------
   One function per keyword: its keyword line (f[0] the keyword, f[1..nf-1]
   the parameters, upper case) and its data lines (jamfe_inp__data_fn). */

/* *NODE data: number, x[, y[, z]]. */
static int jamfe_inp__node(jamfe_inp__rd *r, int cont)
{
    char *f[JAMFE_INP__MAXF];
    double x[3] = {0, 0, 0};
    int id, k, nf = jamfe_inp__split(r, f);
    (void)cont;
    if (nf < 0) return -1;
    if (nf < 2 || nf > 4) return jamfe_inp__err(r, r->line, "a node line is 'number, x, y, z' (%d fields)", nf);
    if (!jamfe_inp__int(f[0], &id) || id < 1)
        return jamfe_inp__err(r, r->line, "node number '%.30s' is not a positive integer", f[0]);
    for (k = 1; k < nf; k++)
        if (!jamfe_inp__real(f[k], x + k - 1))
            return jamfe_inp__err(r, r->line, "node %d: coordinate '%.30s' is not a finite number", id, f[k]);
    if (!jamfe_inp__grow((void **)&r->nid, &r->cn, r->nn, sizeof(int)) ||
        !(r->nline = (int *)realloc(r->nline, sizeof(int) * (size_t)r->cn)) ||
        !(r->X = (double *)realloc(r->X, sizeof(double) * 3 * (size_t)r->cn)))
        return jamfe_inp__oom(r);
    r->nid[r->nn] = id;
    r->nline[r->nn] = r->line;
    memcpy(r->X + 3 * (size_t)r->nn, x, sizeof x);
    r->nn++;
    return 0;
}

/* *ELEMENT data: number and 8 nodes, possibly continued on the next lines. */
static int jamfe_inp__element(jamfe_inp__rd *r, int cont)
{
    char *f[JAMFE_INP__MAXF];
    int k, nf = jamfe_inp__split(r, f);
    if (nf < 0) return -1;
    if (r->pend == 0) r->pend_line = r->line;
    for (k = 0; k < nf; k++) {
        int v;
        if (r->pend >= 9)
            return jamfe_inp__err(r, r->pend_line, "element %d has more than 8 nodes (C3D8 family)", r->pend_f[0]);
        if (!jamfe_inp__int(f[k], &v) || v < 1)
            return jamfe_inp__err(r, r->line, "'%.30s' is not a positive integer (element number and 8 nodes)", f[k]);
        r->pend_f[r->pend++] = v;
    }
    if (r->pend < 9 && cont) return 0;
    if (r->pend != 9) return jamfe_inp__short(r);
    r->pend = 0;
    if (!jamfe_inp__grow((void **)&r->eid, &r->ce, r->ne, sizeof(int)) ||
        !(r->eline = (int *)realloc(r->eline, sizeof(int) * (size_t)r->ce)) ||
        !(r->enode = (int *)realloc(r->enode, sizeof(int) * 8 * (size_t)r->ce)))
        return jamfe_inp__oom(r);
    r->eid[r->ne] = r->pend_f[0];
    r->eline[r->ne] = r->pend_line;
    memcpy(r->enode + 8 * (size_t)r->ne, r->pend_f + 1, 8 * sizeof(int));
    r->ne++;
    return r->cur_set >= 0 ? jamfe_inp__setadd(r, r->cur_set, r->pend_f[0]) : 0;
}

/* The data of a skipped *ELEMENT: the number of each element is kept (faces
   on it named by a *SURFACE are skipped too). */
static int jamfe_inp__skipped_element(jamfe_inp__rd *r, int cont)
{
    char *f[JAMFE_INP__MAXF];
    int v;
    if (!r->skip_cont && jamfe_inp__fields(r->buf, f, JAMFE_INP__MAXF) >= 1 && jamfe_inp__int(f[0], &v)) {
        if (!jamfe_inp__grow((void **)&r->skip, &r->csk, r->nsk, sizeof(int))) return jamfe_inp__oom(r);
        r->skip[r->nsk++] = v;
    }
    r->skip_cont = cont;
    return 0;
}

/* *ELEMENT, TYPE=...[, ELSET=...]: the brick family is read; springs,
   dashpots and the image copies of a deck written by jamfe --export-inp
   (ELSET=EIMAGE: the mesh is the master cell) are skipped. */
static int jamfe_inp__kw_element(jamfe_inp__rd *r, char **f, int nf)
{
    const char *t = jamfe_inp__param(f, nf, "TYPE"), *es = jamfe_inp__param(f, nf, "ELSET");
    if (!t || !*t) return jamfe_inp__err(r, r->line, "*ELEMENT without TYPE=");
    if (!strncmp(t, "SPRING", 6) || !strncmp(t, "DASHPOT", 7) || (es && !strcmp(es, "EIMAGE"))) {
        char what[32];
        snprintf(what, sizeof what, "*ELEMENT(%.16s)", es && !strcmp(es, "EIMAGE") ? "EIMAGE" : t);
        jamfe_inp__skipped(r->im, what);
        r->data = jamfe_inp__skipped_element;
        r->skip_cont = 0;
        return 0;
    }
    if (strcmp(t, "C3D8") && strcmp(t, "C3D8H") && strcmp(t, "C3D8I") && strcmp(t, "C3D8R") && strcmp(t, "C3D8RH"))
        return jamfe_inp__err(r, r->line, "element type %.20s is not read (the 8-node bricks C3D8, C3D8H, C3D8I, "
                              "C3D8R, C3D8RH are)", t);
    r->cur_set = -1;
    if (es && (r->cur_set = jamfe_inp__setidx(r, es, 1, r->line)) < 0) return -1;
    return 0;
}

/* *ELSET, ELSET=name[, GENERATE]. */
static int jamfe_inp__kw_elset(jamfe_inp__rd *r, char **f, int nf)
{
    const char *es = jamfe_inp__param(f, nf, "ELSET");
    if (!es || !*es) return jamfe_inp__err(r, r->line, "*ELSET without ELSET=");
    if ((r->cur_set = jamfe_inp__setidx(r, es, 1, r->line)) < 0) return -1;
    r->gen = jamfe_inp__param(f, nf, "GENERATE") != NULL;
    return 0;
}

/* *ELSET data: 'first, last[, step]' with GENERATE, else element numbers
   and names of earlier sets (their members). */
static int jamfe_inp__elset(jamfe_inp__rd *r, int cont)
{
    char *f[JAMFE_INP__MAXF];
    int k, nf = jamfe_inp__split(r, f);
    (void)cont;
    if (nf < 0) return -1;
    if (r->gen) {
        int a, b, c = 1;
        if ((nf != 2 && nf != 3) || !jamfe_inp__int(f[0], &a) || !jamfe_inp__int(f[1], &b) ||
            (nf == 3 && !jamfe_inp__int(f[2], &c)) || a < 1 || b < a || c < 1 || (double)(b - a) / c > 1e8)
            return jamfe_inp__err(r, r->line, "*ELSET, GENERATE takes 'first, last[, step]' with 1 <= first <= last");
        for (k = a; k <= b; k += c) {
            if (jamfe_inp__setadd(r, r->cur_set, k)) return -1;
            if (k > 2147483647 - c) break;
        }
        return 0;
    }
    for (k = 0; k < nf; k++) {
        int v, s, q;
        if (!*f[k]) continue;
        if (jamfe_inp__int(f[k], &v)) {
            if (v < 1) return jamfe_inp__err(r, r->line, "element number %d in *ELSET %s", v, r->set[r->cur_set].name);
            if (jamfe_inp__setadd(r, r->cur_set, v)) return -1;
            continue;
        }
        jamfe_inp__upper(f[k]); /* the members of an earlier set */
        s = jamfe_inp__setidx(r, f[k], 0, r->line);
        if (s < 0 || s == r->cur_set)
            return jamfe_inp__err(r, r->line, "'%.40s' is neither an element number nor an earlier element set", f[k]);
        for (q = 0; q < r->set[s].n; q++)
            if (jamfe_inp__setadd(r, r->cur_set, r->set[s].id[q])) return -1;
    }
    return 0;
}

/* *SURFACE[, TYPE=ELEMENT][, NAME=...]. */
static int jamfe_inp__kw_surface(jamfe_inp__rd *r, char **f, int nf)
{
    const char *t = jamfe_inp__param(f, nf, "TYPE");
    if (t && strcmp(t, "ELEMENT")) return jamfe_inp__err(r, r->line, "*SURFACE, TYPE=%.20s is not read (TYPE=ELEMENT is)", t);
    return 0;
}

/* *SURFACE data: element number or earlier element set[, S1..S6]. */
static int jamfe_inp__surface(jamfe_inp__rd *r, int cont)
{
    char *f[JAMFE_INP__MAXF];
    int face = -1, ref, v, nf = jamfe_inp__split(r, f);
    (void)cont;
    if (nf < 0) return -1;
    if (nf < 1 || nf > 2 || !*f[0]) return jamfe_inp__err(r, r->line, "a *SURFACE line is 'element or element set, S1..S6'");
    if (nf == 2) {
        jamfe_inp__upper(f[1]);
        if (f[1][0] != 'S' || f[1][1] < '1' || f[1][1] > '6' || f[1][2])
            return jamfe_inp__err(r, r->line, "face '%.20s': hexahedra have faces S1..S6", f[1]);
        face = f[1][1] - '1';
    }
    if (jamfe_inp__int(f[0], &v)) {
        if (v < 1) return jamfe_inp__err(r, r->line, "element number %d in *SURFACE", v);
        ref = v;
    } else {
        jamfe_inp__upper(f[0]);
        ref = jamfe_inp__setidx(r, f[0], 0, r->line);
        if (ref < 0)
            return jamfe_inp__err(r, r->line, "'%.40s' is neither an element number nor an earlier element set", f[0]);
        ref = -1 - ref;
    }
    if (!jamfe_inp__grow((void **)&r->sfref, &r->csf, r->nsf, sizeof(int)) ||
        !(r->sfline = (int *)realloc(r->sfline, sizeof(int) * (size_t)r->csf)) ||
        !(r->sfface = (int *)realloc(r->sfface, sizeof(int) * (size_t)r->csf)))
        return jamfe_inp__oom(r);
    r->sfref[r->nsf] = ref;
    r->sfline[r->nsf] = r->line;
    r->sfface[r->nsf++] = face;
    return 0;
}

static int jamfe_inp__kw_include(jamfe_inp__rd *r, char **f, int nf)
{
    (void)f, (void)nf;
    return jamfe_inp__err(r, r->line, "*INCLUDE is not read: paste the included file into the deck");
}

static int jamfe_inp__kw_part(jamfe_inp__rd *r, char **f, int nf)
{
    (void)f, (void)nf;
    if (++r->n_part > 1) return jamfe_inp__err(r, r->line, "a second *PART: write the assembly as one flat deck (no parts)");
    return 0;
}

/* *INSTANCE data: a transformation, not read. */
static int jamfe_inp__instance(jamfe_inp__rd *r, int cont)
{
    (void)cont;
    return jamfe_inp__err(r, r->line, "*INSTANCE with a translation or rotation is not read");
}

/* *STEP: history data from here on, not the mesh (1: stop reading). */
static int jamfe_inp__kw_step(jamfe_inp__rd *r, char **f, int nf)
{
    (void)r, (void)f, (void)nf;
    return 1;
}

/* The keywords read. key: the keyword line (NULL: nothing to check); 0, 1
   to stop reading, or -1 with the message. data: its data lines (NULL:
   ignored). Any other keyword is skipped and listed in im->skipped. */
static const struct jamfe_inp__keyword {
    const char *name;
    int (*key)(jamfe_inp__rd *r, char **f, int nf);
    jamfe_inp__data_fn data;
} jamfe_inp__keywords[] = {
    {"*STEP", jamfe_inp__kw_step, NULL},
    {"*NODE", NULL, jamfe_inp__node},
    {"*ELEMENT", jamfe_inp__kw_element, jamfe_inp__element},
    {"*ELSET", jamfe_inp__kw_elset, jamfe_inp__elset},
    {"*SURFACE", jamfe_inp__kw_surface, jamfe_inp__surface},
    {"*INCLUDE", jamfe_inp__kw_include, NULL},
    {"*PART", jamfe_inp__kw_part, NULL},
    {"*INSTANCE", NULL, jamfe_inp__instance}, /* must have no data lines (no transformation) */
    {"*END PART", NULL, NULL},
    {"*ASSEMBLY", NULL, NULL},
    {"*END INSTANCE", NULL, NULL},
    {"*END ASSEMBLY", NULL, NULL},
    {"*HEADING", NULL, NULL}, /* free text */
};

/* A keyword line in r->buf: its table entry, or the list of those skipped. */
static int jamfe_inp__keyword(jamfe_inp__rd *r)
{
    char *f[JAMFE_INP__MAXF], kw[64];
    size_t i;
    int nf;
    if (r->pend) return jamfe_inp__short(r);
    jamfe_inp__upper(r->buf);
    if ((nf = jamfe_inp__split(r, f)) < 0) return -1;
    snprintf(kw, sizeof kw, "%s", f[0]);
    r->data = NULL;
    for (i = 0; i < sizeof jamfe_inp__keywords / sizeof jamfe_inp__keywords[0]; i++)
        if (!strcmp(kw, jamfe_inp__keywords[i].name)) {
            r->data = jamfe_inp__keywords[i].data;
            return jamfe_inp__keywords[i].key ? jamfe_inp__keywords[i].key(r, f, nf) : 0;
        }
    jamfe_inp__skipped(r->im, kw);
    return 0;
}

/* The line in r->buf: 0 go on, 1 the end of the model data, -1 an error. */
static int jamfe_inp__line(jamfe_inp__rd *r)
{
    if (r->buf[0] == '*' && r->buf[1] == '*') return 0; /* comment */
    if (r->buf[0] == '*') return jamfe_inp__keyword(r);
    if (!r->data || !r->buf[0]) return 0;
    return r->data(r, r->buf[strlen(r->buf) - 1] == ',');
}

/* ------------------------------------------------------------------------
   From the deck's numbers to the mesh. */

static int jamfe_inp__cmp2(const void *a, const void *b)
{
    const int *x = (const int *)a, *y = (const int *)b;
    return x[0] != y[0] ? (x[0] < y[0] ? -1 : 1) : (x[1] < y[1] ? -1 : x[1] > y[1]);
}

/* The (number, index) pairs of ids[0..n) sorted by number; -1 with "<what>
   N defined again (first at line M)" if a number repeats. */
static int jamfe_inp__map(jamfe_inp__rd *r, const int *ids, const int *lines, int n, int *pairs, const char *what)
{
    int i;
    for (i = 0; i < n; i++) {
        pairs[2 * i] = ids[i];
        pairs[2 * i + 1] = i;
    }
    qsort(pairs, (size_t)n, 2 * sizeof(int), jamfe_inp__cmp2);
    for (i = 1; i < n; i++) /* equal numbers sort by index: the earlier is the first definition */
        if (pairs[2 * i] == pairs[2 * i - 2])
            return jamfe_inp__err(r, lines[pairs[2 * i + 1]], "%s %d defined again (first at line %d)", what, pairs[2 * i],
                                  lines[pairs[2 * i - 1]]);
    return 0;
}

/* Index of number id in the sorted (number, index) pairs, or -1. */
static int jamfe_inp__find(const int *pairs, int n, int id)
{
    int lo = 0, hi = n - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        if (pairs[2 * mid] == id) return pairs[2 * mid + 1];
        if (pairs[2 * mid] < id) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

#ifndef JAMFE_INP_WRITE_H /* its writer companion has the same: the header included first defines it */
/* The root of a's set in the union-find forest u (paths halved). */
static int jamfe_inp__root(int *u, int a)
{
    while (u[a] != a) a = u[a] = u[u[a]];
    return a;
}
#endif

/* Number -> index maps (duplicates are errors); the elements' nodes as
   indices r->hex of the nodes read, each of those used marked 0 in r->used. */
static int jamfe_inp__number(jamfe_inp__rd *r)
{
    int i, k;
    r->np = (int *)malloc(sizeof(int) * 2 * (size_t)(r->nn + 1));
    r->ep = (int *)malloc(sizeof(int) * 2 * (size_t)(r->ne + 1));
    r->used = (int *)malloc(sizeof(int) * (size_t)(r->nn + 1));
    r->hex = (int *)malloc(sizeof(int) * 8 * (size_t)(r->ne + 1));
    if (!r->np || !r->ep || !r->used || !r->hex) return jamfe_inp__oom(r);
    if (jamfe_inp__map(r, r->nid, r->nline, r->nn, r->np, "node")) return -1;
    if (r->ne == 0) return jamfe_inp__err(r, r->line, "no *ELEMENT of the C3D8 family in the deck");
    if (jamfe_inp__map(r, r->eid, r->eline, r->ne, r->ep, "element")) return -1;
    for (i = 0; i < r->nn; i++) r->used[i] = -1;
    for (i = 0; i < r->ne; i++)
        for (k = 0; k < 8; k++) {
            int q = jamfe_inp__find(r->np, r->nn, r->enode[8 * i + k]), a;
            if (q < 0)
                return jamfe_inp__err(r, r->eline[i], "element %d: node %d is not defined", r->eid[i], r->enode[8 * i + k]);
            for (a = 0; a < k; a++)
                if (r->enode[8 * i + a] == r->enode[8 * i + k])
                    return jamfe_inp__err(r, r->eline[i], "element %d: node %d appears twice", r->eid[i],
                                          r->enode[8 * i + k]);
            r->used[q] = 0;
            r->hex[8 * i + k] = q;
        }
    return 0;
}

/* The nodes used by elements, in the deck's order (unused ones, such as
   virtual nodes of *EQUATIONs, are dropped): their coordinates r->Xu and
   numbers, the elements renumbered onto them. */
static int jamfe_inp__compact(jamfe_inp__rd *r)
{
    jamfe_inp_mesh *im = r->im;
    int i;
    im->n_nodes = 0;
    for (i = 0; i < r->nn; i++)
        if (r->used[i] == 0) r->used[i] = im->n_nodes++;
    r->Xu = (double *)malloc(sizeof(double) * 3 * (size_t)im->n_nodes);
    im->node_id = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    im->elem_id = (int *)malloc(sizeof(int) * (size_t)r->ne);
    r->uf = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    r->comp = (int *)malloc(sizeof(int) * (size_t)im->n_nodes);
    r->body = (int *)malloc(sizeof(int) * (size_t)r->ne);
    r->owner = (int *)malloc(sizeof(int) * (size_t)r->ne);
    if (!r->Xu || !im->node_id || !im->elem_id || !r->uf || !r->comp || !r->body || !r->owner) return jamfe_inp__oom(r);
    for (i = 0; i < r->nn; i++)
        if (r->used[i] >= 0) {
            memcpy(r->Xu + 3 * (size_t)r->used[i], r->X + 3 * (size_t)i, 3 * sizeof(double));
            im->node_id[r->used[i]] = r->nid[i];
        }
    for (i = 0; i < 8 * r->ne; i++) r->hex[i] = r->used[r->hex[i]];
    for (i = 0; i < r->ne; i++) im->elem_id[i] = r->eid[i];
    im->n_hex = r->ne;
    return 0;
}

/* Bodies: the connected components, numbered by their first element. */
static void jamfe_inp__bodies(jamfe_inp__rd *r)
{
    jamfe_inp_mesh *im = r->im;
    int i, k, *uf = r->uf, *hex = r->hex;
    for (i = 0; i < im->n_nodes; i++) uf[i] = i, r->comp[i] = -1;
    for (i = 0; i < r->ne; i++)
        for (k = 1; k < 8; k++) {
            int a = jamfe_inp__root(uf, hex[8 * i]), b = jamfe_inp__root(uf, hex[8 * i + k]);
            if (a != b) uf[a < b ? b : a] = a < b ? a : b;
        }
    im->n_bodies = 0;
    for (i = 0; i < r->ne; i++) {
        int a = jamfe_inp__root(uf, hex[8 * i]);
        if (r->comp[a] < 0) r->comp[a] = im->n_bodies++;
        r->body[i] = r->comp[a];
    }
}

/* Is set k all the elements (each of its members defined)? -1: out of memory.
   (r->ne > 0 here, which gcc's allocation size check cannot tell.) */
static int jamfe_inp__set_all(jamfe_inp__rd *r, int k)
{
    int all = 1, q, *seen = (int *)calloc((size_t)(r->ne > 0 ? r->ne : 1), sizeof(int));
    if (!seen) return jamfe_inp__oom(r);
    for (q = 0; q < r->set[k].n; q++) seen[jamfe_inp__find(r->ep, r->ne, r->set[k].id[q])] = 1;
    for (q = 0; q < r->ne; q++) all &= seen[q];
    free(seen);
    return all;
}

/* The bodies' names: from the element sets when they (without a set of all
   elements) partition the elements, else "component k". */
static int jamfe_inp__names(jamfe_inp__rd *r)
{
    jamfe_inp_mesh *im = r->im;
    int i, k, q, elset_all = -1, *owner = r->owner;
    for (i = 0; i < r->ne; i++) owner[i] = -1;
    im->named_by_sets = 1;
    for (k = 0; k < r->ns && im->named_by_sets; k++) {
        for (q = 0; q < r->set[k].n; q++)
            if (jamfe_inp__find(r->ep, r->ne, r->set[k].id[q]) < 0)
                return jamfe_inp__err(r, r->set[k].line, "element set %s: element %d is not defined", r->set[k].name,
                                      r->set[k].id[q]);
        if (r->set[k].n >= r->ne && elset_all < 0) { /* a set of every element (say EALL) names nothing */
            int all = jamfe_inp__set_all(r, k);
            if (all < 0) return -1;
            if (all) {
                elset_all = k;
                continue;
            }
        }
        for (q = 0; q < r->set[k].n; q++) {
            int e = jamfe_inp__find(r->ep, r->ne, r->set[k].id[q]);
            if (owner[e] >= 0 && owner[e] != k) im->named_by_sets = 0;
            owner[e] = k;
        }
    }
    for (i = 0; i < r->ne && im->named_by_sets; i++) /* every element in exactly one set */
        if (owner[i] < 0) im->named_by_sets = 0;
    im->body_name = (char(*)[48])calloc((size_t)im->n_bodies, sizeof *im->body_name);
    if (!im->body_name) return jamfe_inp__oom(r);
    for (i = 0; i < r->ne; i++) {
        char *nm = im->body_name[r->body[i]];
        if (nm[0]) continue;
        if (im->named_by_sets) snprintf(nm, sizeof im->body_name[0], "%s", r->set[owner[i]].name);
        else snprintf(nm, sizeof im->body_name[0], "component %d", r->body[i]);
    }
    return 0;
}

/* The faces the *SURFACEs name: element index and face (a face of a
   skipped element is left out). */
static int jamfe_inp__faces(jamfe_inp__rd *r)
{
    jamfe_inp_mesh *im = r->im;
    size_t total = 0;
    int i, q, w = 0;
    for (i = 0; i < r->nsf; i++) total += r->sfref[i] >= 0 ? 1 : (size_t)r->set[-1 - r->sfref[i]].n;
    if (total > 0x3fffffff) /* a set named again and again: more faces than an int counts */
        return jamfe_inp__err(r, r->line, "*SURFACE names %.3g faces", (double)total);
    im->surf = (int *)malloc(sizeof(int) * 2 * (total + 1));
    if (!im->surf) return jamfe_inp__oom(r);
    if (r->nsk > 0) qsort(r->skip, (size_t)r->nsk, sizeof(int), jamfe_inp__intcmp);
    for (i = 0; i < r->nsf; i++) {
        int cnt = r->sfref[i] >= 0 ? 1 : r->set[-1 - r->sfref[i]].n;
        for (q = 0; q < cnt; q++) {
            int id = r->sfref[i] >= 0 ? r->sfref[i] : r->set[-1 - r->sfref[i]].id[q];
            int e = jamfe_inp__find(r->ep, r->ne, id);
            if (e < 0) {
                if (r->nsk > 0 && bsearch(&id, r->skip, (size_t)r->nsk, sizeof(int), jamfe_inp__intcmp))
                    continue; /* a face of a skipped element */
                return jamfe_inp__err(r, r->sfline[i], "*SURFACE: element %d is not defined", id);
            }
            im->surf[2 * w] = e;
            im->surf[2 * w + 1] = r->sfface[i];
            w++;
        }
    }
    im->n_surf = w;
    return 0;
}

static void jamfe_inp__free_rd(jamfe_inp__rd *r)
{
    int i;
    for (i = 0; i < r->ns; i++) free(r->set[i].id);
    free(r->set);
    free(r->nid);
    free(r->nline);
    free(r->X);
    free(r->eid);
    free(r->eline);
    free(r->enode);
    free(r->sfline);
    free(r->sfface);
    free(r->skip);
    free(r->sfref);
    free(r->np);
    free(r->ep);
    free(r->used);
    free(r->hex);
    free(r->Xu);
    free(r->uf);
    free(r->comp);
    free(r->body);
    free(r->owner);
}

/* Read the deck text[0..n) (file: the name for messages) into mesh (empty on
   entry) and im. Returns 0, or -1 with msg "file:line: what". */
static int jamfe_inp_read(const char *text, size_t n, const char *file, jamfe_mesh *mesh, jamfe_inp_mesh *im,
                          char *msg, size_t len)
{
    jamfe_inp__rd r;
    int rc = -1, got;
    memset(&r, 0, sizeof r);
    memset(im, 0, sizeof *im);
    r.p = text;
    r.end = text + n;
    r.file = file ? file : "deck";
    r.msg = msg;
    r.len = len;
    r.im = im;
    r.cur_set = -1;
    while ((got = jamfe_inp__next(&r)) > 0 && (got = jamfe_inp__line(&r)) == 0) {
    }
    if (got >= 0 && !(r.pend && jamfe_inp__short(&r)) && !jamfe_inp__number(&r) && !jamfe_inp__compact(&r)) {
        jamfe_inp__bodies(&r);
        if (!jamfe_inp__names(&r) && !jamfe_inp__faces(&r)) {
            if (jamfe_mesh_add(mesh, im->n_nodes, r.Xu, r.ne, r.hex, r.body) != JAMFE_OK) jamfe_inp__oom(&r);
            else rc = 0;
        }
    }
    if (rc) jamfe_inp_mesh_free(im);
    jamfe_inp__free_rd(&r);
    return rc;
}

/* Keep only the contact facets that the deck's *SURFACEs name (no-op when
   it has none). *n_named receives the number of named faces that are no
   contact facet (interior, or in a cell-boundary plane). Call after
   jamfe_periodic and before jamfe_contact_setup. */
static void jamfe_inp_surfaces(jamfe_model *m, const jamfe_inp_mesh *im, int *n_unused)
{
    int i, k, w = 0, *mark;
    *n_unused = 0;
    if (im->n_surf == 0) return;
    mark = (int *)calloc(6 * (size_t)m->mesh.n_hex, sizeof(int)); /* 1 named, 2 named and a facet */
    if (!mark) return;
    for (i = 0; i < im->n_surf; i++)
        for (k = 0; k < 6; k++)
            if (im->surf[2 * i + 1] < 0 || im->surf[2 * i + 1] == k) mark[6 * im->surf[2 * i] + k] |= 1;
    for (i = 0; i < m->n_facets; i++) {
        int e = m->facet_hex[2 * i], f = m->facet_hex[2 * i + 1];
        if (!(mark[6 * e + f] & 1)) continue;
        mark[6 * e + f] |= 2;
        memmove(m->facet + 4 * w, m->facet + 4 * i, 4 * sizeof(int));
        m->facet_hex[2 * w] = e;
        m->facet_hex[2 * w + 1] = f;
        m->facet_body[w++] = m->facet_body[i];
    }
    m->n_facets = w;
    for (i = 0; i < im->n_surf; i++)
        if (im->surf[2 * i + 1] >= 0 && mark[6 * im->surf[2 * i] + im->surf[2 * i + 1]] == 1) (*n_unused)++;
    free(mark);
}

#endif /* JAMFE_INP_READ_H */
