/* The repository stands on its own and its code is findable:
   - no tracked file names a path of a build machine or a document that a
     clone does not contain (committed data included: the figure CSVs'
     command lines, the claims table);
   - in jamfe.h each section tag "[Sn]" occurs once, on its implementation
     banner, and the key functions the table of contents names exist.
   Run from the repository root (as `make test` does). */
#define _POSIX_C_SOURCE 200809L /* popen */
#include <stdio.h>
#include <string.h>
#include "harness.h"

/* Lines of tracked files matching any of the patterns (git grep -F); -1
   when git or the work tree is unavailable. */
static int grep_tracked(const char *const *pat, int n, char *first, size_t len)
{
    char cmd[1024];
    size_t k = 0;
    int i, lines = 0, c;
    FILE *p;
    k += (size_t)snprintf(cmd + k, sizeof cmd - k, "git grep -n -I -F");
    for (i = 0; i < n; i++) k += (size_t)snprintf(cmd + k, sizeof cmd - k, " -e '%s'", pat[i]);
    snprintf(cmd + k, sizeof cmd - k, " -- . 2>/dev/null; echo \"rc=$?\"");
    p = popen(cmd, "r");
    if (!p) return -1;
    first[0] = 0;
    {
        char line[512];
        while (fgets(line, sizeof line, p)) {
            if (!strncmp(line, "rc=", 3)) {
                c = atoi(line + 3); /* git grep: 0 found, 1 none, other: no repository */
                pclose(p);
                return c <= 1 ? lines : -1;
            }
            if (!first[0]) {
                line[strcspn(line, "\n")] = 0;
                snprintf(first, len, "%s", line);
            }
            lines++;
        }
    }
    pclose(p);
    return -1;
}

static int count_in(const char *text, const char *needle)
{
    int n = 0;
    const char *q = text;
    while ((q = strstr(q, needle))) {
        n++;
        q += strlen(needle);
    }
    return n;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    char *b;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = (char *)malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b) b[n] = 0;
    fclose(f);
    return b;
}

void test_repo(void)
{
    /* the patterns are split in two literals so that this file does not match itself */
    static const char *const machine[] = {"/wo" "rk/", "/ho" "me/", "/ro" "ot/", "/Us" "ers/"};
    static const char *const outside[] = {"../sh" "ared", "shared/sp" "ec", "shared/pa" "per", "spec sec" "tion",
                                          "spec " "§"};
    static const char *const keyfn[] = {"jamfe__friction_return_map", "jamfe__slip_anchor", "jamfe__contact_kernel",
                                        "jamfe__increment", "jamfe_periodic", "jamfe_hex8", "jamfe__surf_make"};
    char first[512], tag[16], def[96];
    char *h = slurp("jamfe.h");
    int n, i, bad = 0;

    n = grep_tracked(machine, 4, first, sizeof first);
    if (n < 0)
        printf("NOTE repository: git or the work tree is unavailable, the path checks are not run\n");
    else
        th_check(n == 0, "repository: no tracked file names an absolute path of a machine (/work, /home, ...)",
                 "%d lines%s%s", n, n ? ", first: " : "", n ? first : "");
    n = grep_tracked(outside, 5, first, sizeof first);
    if (n >= 0)
        th_check(n == 0, "repository: no tracked file refers to a document outside it", "%d lines%s%s", n,
                 n ? ", first: " : "", n ? first : "");

    if (!th_check(h != NULL, "jamfe.h: readable from the repository root", "%s", h ? "yes" : "no")) return;
    for (i = 1; i <= 13; i++) {
        snprintf(tag, sizeof tag, "[S%d]", i);
        if (count_in(h, tag) != 1) {
            printf("  %s occurs %d times\n", tag, count_in(h, tag));
            bad++;
        }
    }
    th_check(bad == 0, "jamfe.h: each section tag [S1]..[S13] occurs once (its banner)", "%d tags off", bad);
    bad = 0;
    for (i = 0; i < (int)(sizeof keyfn / sizeof *keyfn); i++) {
        const char *toc_end = strstr(h, "*/");
        const char *in_toc = strstr(h, keyfn[i]);
        snprintf(def, sizeof def, "%s(", keyfn[i]);
        if (!in_toc || !toc_end || in_toc > toc_end || count_in(h, def) < 2) { /* named, declared/defined, used */
            printf("  %s: %s\n", keyfn[i], !in_toc || in_toc > toc_end ? "not in the table of contents" : "not defined");
            bad++;
        }
    }
    th_check(bad == 0, "jamfe.h: the key functions of the table of contents exist", "%d missing", bad);
    free(h);
}
