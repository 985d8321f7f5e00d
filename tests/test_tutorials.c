/* The tutorial ladder (examples/tut*.c): each program is run as built by
   `make` (directory $JAMFE_EXAMPLES, default build/gcc) and must exit 0 and
   print its checked lines ("CHECK <name>: ... PASS"). Scratch files go to
   $JAMFE_TMPDIR (as th_path). Skipped with --quick. */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>
#include "harness.h"

/* Run a tutorial with args; returns its exit status (-1 if it could not be
   run or was killed) and its stdout + stderr in out. */
static int run_tut(const char *prog, const char *args, char *out, size_t len)
{
    char cmd[2048];
    const char *dir = getenv("JAMFE_EXAMPLES");
    FILE *p;
    size_t n = 0;
    int st;
    snprintf(cmd, sizeof cmd, "%s/%s %s 2>&1", dir && *dir ? dir : "build/gcc", prog, args);
    out[0] = '\0';
    p = popen(cmd, "r");
    if (!p) return -1;
    while (n + 1 < len && fgets(out + n, (int)(len - n), p)) n += strlen(out + n);
    out[n] = '\0';
    st = pclose(p);
    return st >= 0 && (st & 0x7f) == 0 ? (st >> 8) & 0xff : -1;
}

/* The line of out that starts with "CHECK <name>" (copied to line), or NULL. */
static const char *check_line(const char *out, const char *name, char *line, size_t len)
{
    char key[200];
    const char *s = out;
    snprintf(key, sizeof key, "CHECK %s", name);
    while ((s = strstr(s, key)) != NULL) {
        if (s == out || s[-1] == '\n') {
            size_t k = strcspn(s, "\n");
            if (k >= len) k = len - 1;
            memcpy(line, s, k);
            line[k] = '\0';
            return line;
        }
        s++;
    }
    return NULL;
}

static void tutorial(const char *prog, const char *args, int n_checks, const char *const *checks)
{
    static char out[1 << 15];
    char name[300], line[400];
    int rc = run_tut(prog, args, out, sizeof out), i;
    snprintf(name, sizeof name, "tutorial %s: exit status 0", prog);
    if (!th_check(rc == 0, name, "exit %d", rc)) printf("  output of %s:\n%s\n", prog, out);
    for (i = 0; i < n_checks; i++) {
        const char *l = check_line(out, checks[i], line, sizeof line);
        size_t k = l ? strlen(l) : 0;
        snprintf(name, sizeof name, "tutorial %s: prints 'CHECK %s ... PASS'", prog, checks[i]);
        th_check(l && k >= 5 && strcmp(l + k - 5, " PASS") == 0, name, "%s", l ? l : "(line missing)");
    }
}

void test_tutorials(void)
{
    static const char *const c1[] = {"shear modulus G/E"};
    static const char *const c2[] = {"shear modulus G/E", "constrained modulus M/E"};
    static const char *const c3[] = {"yield plateau ds_xy/(mu p)"};
    static const char *const c4[] = {"Step C F^h_yy - 1", "Step D xz slope / (rho G)"};
    static const char *const c5[] = {"mesh area fraction", "Step C (1 - F^h_xx) c / delta"};
    const char *tmp = getenv("JAMFE_TMPDIR"); /* the directory th_path uses */
    char dir[512], f[700];
    FILE *g;
    snprintf(dir, sizeof dir, "%s", tmp && *tmp ? tmp : "build");
    if (th_quick) { /* `make valgrind` runs --quick without building the examples */
        printf("  tutorials skipped (--quick)\n");
        return;
    }
    tutorial("tut1_element", "", 1, c1);
    tutorial("tut2_periodic", "", 2, c2);
    tutorial("tut3_sliding", "", 1, c3);
    tutorial("tut4_layers", dir, 2, c4);
    snprintf(f, sizeof f, "%s/tut4_stepC.state", dir);
    g = fopen(f, "rb");
    th_check(g != NULL, "tutorial tut4_layers: wrote the Step C restart file", "%s", f);
    if (g) fclose(g);
    remove(f);
    tutorial("tut5_fibres_vtk", dir, 2, c5);
    snprintf(f, sizeof f, "%s/tut5_square.vtu", dir);
    g = fopen(f, "r");
    {
        char head[200] = "";
        size_t n = g ? fread(head, 1, sizeof head - 1, g) : 0;
        head[n] = '\0';
        th_check(g && strstr(head, "UnstructuredGrid") != NULL, "tutorial tut5_fibres_vtk: wrote a VTK unstructured grid",
                 "%s", f);
    }
    if (g) fclose(g);
    remove(f);
    snprintf(f, sizeof f, "%s/tut5_square_super.vtu", dir);
    remove(f);
}
