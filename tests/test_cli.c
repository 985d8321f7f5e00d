/* The command-line program (docs/conventions.md 8): options, exit codes, CSV. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "harness.h"

/* Remove a scratch directory of the CLI's --out and everything in it. */
static void rm_dir(const char *dir)
{
    char cmd[1100];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) printf("  (could not remove %s)\n", dir);
}

/* Complete CSV rows (13 fields, newline-terminated) in a file; -1 if a row
   is malformed or the file does not end with a newline. */
static int csv_rows(const char *path)
{
    char line[4096];
    int rows = 0, bad = 0, last_nl = 1;
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    while (fgets(line, sizeof line, f)) {
        int commas = 0;
        char *c;
        last_nl = strchr(line, '\n') != NULL;
        if (line[0] == '#' || !strncmp(line, "mode,", 5)) continue;
        for (c = line; *c; c++) commas += *c == ',';
        if (commas != 12 || !last_nl) bad = 1;
        else rows++;
    }
    fclose(f);
    return bad || !last_nl ? -1 : rows;
}

/* Lines of a file that contain needle (0 if the file cannot be read). */
static int lines_with(const char *path, const char *needle)
{
    char line[512];
    int n = 0;
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    while (fgets(line, sizeof line, f)) n += strstr(line, needle) != NULL;
    fclose(f);
    return n;
}

/* Kill a long run with SIGKILL once it has written some rows: what is on
   disk must be whole rows, and the Step C restart file complete (it reads
   back) or absent, never half-written under its name. */
static void killed_run(void)
{
    char dir[512], csv[600], st[600], cmd[1400];
    const char *cli = getenv("JAMFE_CLI");
    pid_t pid;
    int rows = 0, i, status = 0;
    struct timespec nap = {0, 50000000};
    th_path(dir, sizeof dir, "cli_killed");
    snprintf(csv, sizeof csv, "%s/xy.csv", dir);
    snprintf(st, sizeof st, "%s/stepC.state", dir);
    rm_dir(dir);
    pid = fork();
    if (pid == 0) {
        execl(cli ? cli : "build/jamfe", "jamfe", "--geometry", "layers", "--mesh", "2", "--mode", "xy", "--points",
              "400", "--quiet", "--out", dir, (char *)NULL);
        _exit(127);
    }
    for (i = 0; i < 1200 && pid > 0 && rows < 3; i++) { /* up to 60 s for three rows */
        nanosleep(&nap, NULL);
        rows = csv_rows(csv);
        if (waitpid(pid, &status, WNOHANG) == pid) {
            pid = -1;
            break;
        }
    }
    if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
    }
    th_check(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL && rows >= 3, "cli killed mid-run (SIGKILL) after rows",
             "signalled %d, %d rows seen", WIFSIGNALED(status), rows);
    rows = csv_rows(csv);
    th_check(rows >= 3, "cli killed: the rows on disk are whole (13 fields, newline-terminated)", "%d rows", rows);
    snprintf(cmd, sizeof cmd, "%s --geometry layers --mesh 2 --mode xy --points 1 --quiet --restart %s > /dev/null 2>&1",
             cli ? cli : "build/jamfe", st);
    {
        FILE *f = fopen(st, "rb");
        int ok = !f || system(cmd) == 0;
        th_check(ok, "cli killed: the restart file is complete (reads back) or absent", "%s", f ? "present, reads" : "absent");
        if (f) fclose(f);
    }
    rm_dir(dir);
}

/* Run the CLI with args; returns its exit status and its stdout+stderr. */
static int run(const char *args, char *out, size_t len)
{
    char cmd[1024];
    const char *cli = getenv("JAMFE_CLI");
    FILE *p;
    size_t n = 0;
    int st;
    snprintf(cmd, sizeof cmd, "%s %s 2>&1", cli ? cli : "build/jamfe", args);
    p = popen(cmd, "r");
    if (!p) return -1;
    while (n + 1 < len && fgets(out + n, (int)(len - n), p)) n += strlen(out + n);
    out[n] = '\0';
    st = pclose(p);
    for (n = 0; out[n]; n++) /* one line per check in the test log */
        if (out[n] == '\n' && out[n + 1] && strncmp(out + n + 1, "xy,", 3) && strncmp(out + n + 1, "mode,", 5) &&
            out[n + 1] != '#')
            out[n] = ' ';
    while (n > 0 && out[n - 1] == '\n') out[--n] = '\0';
    return st >= 0 && (st & 0x7f) == 0 ? (st >> 8) & 0xff : -1;
}

/* s_xy of the xy rows of CSV text, at most n; returns the count. */
static int sxy_rows(const char *csv, double *v, int n)
{
    int k = 0;
    const char *l = csv;
    while (k < n && (l = strstr(l, "xy,")) != NULL) {
        char *e;
        if (l == csv || l[-1] == '\n') {
            strtod(l + 3, &e); /* Fd */
            strtod(e + 1, &e); /* s_xx */
            v[k++] = strtod(e + 1, NULL);
        }
        l += 3;
    }
    return k;
}

/* --mesh-file: the layered RVE exported as a deck and read back is the
   built-in model (coordinates rounded to 13 digits by the deck); a bad
   deck and a lattice that does not fit the mesh are input errors. Both
   runs use full Newton: the first point takes the interfaces from stick
   to sliding in one increment of 0.002, and with kept factorisations
   where it lands depends on the iterates to about 2e-5 (the built-in
   model alone: 60599.27 to 60600.45 Pa over builds, threads and Newton
   modes); full Newton lands on the same state in every build. */
static void mesh_file(char *out, size_t len)
{
    static char ref[1 << 16];
    char deck[512], a1[1400];
    double a[5], b[5], worst = 0;
    int rc, na, nb, i;
    FILE *f;
    th_path(deck, sizeof deck, "cli_layers.inp");
    snprintf(a1, sizeof a1, "--geometry layers --mesh 2 --mode xx --quiet --export-inp %s", deck);
    rc = run(a1, out, len);
    rc |= run("--geometry layers --mesh 2 --mode xy --points 5 --newton full --quiet", ref, sizeof ref);
    snprintf(a1, sizeof a1,
             "--mesh-file %s --lattice 0.002,0.00102,0.002 --gap 0,2e-5,0 --mode xy --points 5 --newton full", deck);
    rc |= run(a1, out, len);
    na = sxy_rows(ref, a, 5);
    nb = sxy_rows(out, b, 5);
    for (i = 0; i < na && i < nb; i++) worst = fmax(worst, fabs(b[i] - a[i]) / fabs(a[i]));
    th_check(rc == 0 && na == 5 && nb == 5 && worst < 1e-8 && strstr(out, "2 bodies (BODY0, BODY1)"),
             "cli --mesh-file: the exported layered deck read back gives the built-in xy rows",
             "exit %d, %d/%d rows, largest relative difference %.2g", rc, na, nb, worst);
    snprintf(a1, sizeof a1, "--mesh-file %s --lattice 0.002,0.002,0.002 --mode xy --points 1 --quiet", deck);
    rc = run(a1, out, len);
    th_check(rc == 2 && strstr(out, "periods along lattice vector a2"), "cli --mesh-file with a wrong lattice: exit 2",
             "exit %d: %.160s", rc, out);
    /* a user's square fibre cell of four quarter blocks (the exported square
       array): without --fibre its fibre turns freely and Step C is singular;
       the CLI names the particle and the option, which then works */
    snprintf(a1, sizeof a1, "--geometry square --R 0.5 --mesh 2 --mode xy --quiet --export-inp %s", deck);
    rc = run(a1, out, len);
    snprintf(a1, sizeof a1, "--mesh-file %s --lattice 0.00202,0.00202,0.0005 --gap 2e-5,2e-5,0 --mode xy "
             "--strain 0.001 --points 1 --quiet", deck);
    rc |= run(a1, out, len) != 3;
    th_check(rc == 0 && strstr(out, "1 free particle") && strstr(out, "turn about z") &&
                 strstr(out, "lock it as the built-in arrays do with: --fibre 0,0,0"),
             "cli --mesh-file, a fibre of four quarter blocks without --fibre: exit 3, the particle and its --fibre named",
             "%.300s", out);
    snprintf(a1, sizeof a1, "--mesh-file %s --lattice 0.00202,0.00202,0.0005 --gap 2e-5,2e-5,0 --fibre 0,0,0 "
             "--mode xy --strain 0.001 --points 1 --quiet", deck);
    rc = run(a1, out, len);
    th_check(rc == 0 && sxy_rows(out, a, 1) == 1 && a[0] > 0, "cli --mesh-file: ... and with the --fibre it names, Step D runs",
             "exit %d, s_xy %.6g", rc, a[0]);
    f = fopen(deck, "w");
    if (f) {
        fputs("*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n", f);
        fclose(f);
    }
    snprintf(a1, sizeof a1, "--mesh-file %s --lattice 1,1,1 --quiet", deck);
    rc = run(a1, out, len);
    th_check(rc == 2 && strstr(out, "cli_layers.inp:4: element 1: node 2 is not defined"),
             "cli --mesh-file with a bad deck: exit 2, file and line named", "exit %d: %.160s", rc, out);
    f = fopen(deck, "w"); /* two unit cubes along x, one node of the +x face moved: not periodic */
    if (f) {
        fputs("*NODE\n101,0,0,0\n102,1,0,0\n103,2,0,0\n104,0,1,0\n105,1,1,0\n106,2,0.97,0\n107,0,0,1\n108,1,0,1\n"
              "109,2,0,1\n110,0,1,1\n111,1,1,1\n112,2,1,1\n*ELEMENT, TYPE=C3D8\n1, 101,102,105,104,107,108,111,110\n"
              "2, 102,103,106,105,108,109,112,111\n", f);
        fclose(f);
    }
    snprintf(a1, sizeof a1, "--mesh-file %s --lattice 2,1,1 --quiet", deck);
    rc = run(a1, out, len);
    th_check(rc == 2 && strstr(out, "not periodic") && strstr(out, "deck's node 106"),
             "cli --mesh-file, a node without a periodic partner: exit 2, its deck number named", "exit %d: %.200s", rc,
             out);
    remove(deck);
}

void test_cli(void)
{
    killed_run();
    static char out[1 << 16];
    static const struct {
        const char *args, *fragment;
    } bad[] = {
        {"--geometry block --E -1", "--E"},
        {"--geometry block --E 2e9x", "not a finite number"},
        {"--geometry block --nu 0.5", "--nu"},
        {"--geometry block --nu nan", "--nu"},
        {"--geometry block --R 1.5", "--R"},
        {"--geometry block --p -3", "--p"},
        {"--geometry block --mu -0.1", "--mu"},
        {"--geometry block --delta 0", "--delta"},
        {"--geometry block --mesh 0", "--mesh"},
        {"--geometry block --mesh 2.5", "--mesh"},
        {"--geometry block --threads 0", "--threads"},
        {"--geometry block --points abc", "--points"},
        {"--geometry block --strain -1", "--strain"},
        {"--geometry block --slip-tol 2", "--slip-tol"},
        {"--geometry block --mode xw", "--mode"},
        {"--geometry block --cell both", "--cell"},
        {"--geometry block --friction none", "--friction"},
        {"--geometry block --newton chord", "--newton"},
        {"--geometry block --line-search yes", "--line-search"},
        {"--geometry block --log /nonexistent/dir/run.log", "--log"},
        {"--geometry block --surface round", "--surface"},
        {"--geometry block --normal hard", "--normal"},
        {"--geometry block --period 3", "--period"},
        {"--geometry block --period 1.5", "--period"},
        {"--geometry cube", "--geometry"},
        {"--geometry block --bogus 1", "unknown option"},
        {"--geometry block --E", "missing value"},
        {"--mode xy", "--geometry is required"},
        {"--mesh-file a.inp --geometry layers --lattice 1,1,1", "conflicting options"},
        {"--mesh-file a.inp --mesh 2 --lattice 1,1,1", "conflicting options"},
        {"--geometry layers --lattice 1,1,1", "conflicting options"},
        {"--geometry layers --fibre 0,0,0", "conflicting options"},
        {"--mesh-file a.inp", "needs --lattice"},
        {"--mesh-file a.inp --lattice 1,2", "--lattice"},
        {"--mesh-file a.inp --lattice 1,0,1", "--lattice"},
        {"--mesh-file a.inp --lattice 1,1,1 --gap 0,-1,0", "--gap"},
        {"--mesh-file a.inp --lattice 1,1,1 --fibre 0,0", "--fibre"},
        {"--mesh-file /nonexistent/a.inp --lattice 1,1,1", "cannot read"},
    };
    size_t i;
    int rc;
    char name[160];
    rc = run("--version", out, sizeof out);
    th_check(rc == 0 && strstr(out, JAMFE_VERSION_STRING), "cli --version", "exit %d: %s", rc, out);
    rc = run("--help", out, sizeof out);
    th_check(rc == 0 && strstr(out, "--slip-tol") && strstr(out, "--points") && strstr(out, "default"),
             "cli --help lists the options with defaults", "exit %d", rc);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        rc = run(bad[i].args, out, sizeof out);
        snprintf(name, sizeof name, "cli '%s': exit 2, message names '%s'", bad[i].args, bad[i].fragment);
        th_check(rc == 2 && strstr(out, bad[i].fragment) != NULL, name, "exit %d: %.120s", rc, out);
    }
    {   /* the contact options reach the model and its metadata */
        rc = run("--geometry staggered --R 0.5 --mesh 2 --mode xx --strain 1e-4 --points 1 --surface faceted "
                 "--normal exact --period 2 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, "normal exact surface faceted") && strstr(out, "period 2") &&
                     strstr(out, "exact normal (augmented Lagrangian)") && strstr(out, "(smooth 0)"),
                 "cli --surface faceted --normal exact --period 2: in the metadata", "exit %d", rc);
        rc = run("--geometry staggered --R 0.5 --mesh 2 --mode xx --strain 1e-4 --points 1 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, "normal penalty surface smooth") && strstr(out, "period 1") &&
                     strstr(out, "(smooth 16)"),
                 "cli defaults: penalty normal law, smooth surfaces (16 of 32 facets: the arcs), the paper's cell",
                 "exit %d", rc);
    }
    {   /* exact stick in compression on rounded fibres (mesh 2): the
           multipliers' updates alternated across the slip bound at Newton's
           own resolution until 40 updates stopped the run at -0.001 and
           -0.0025; the floor rule of jamfe__contact_augment accepts them */
        rc = run("--geometry square --R 0.5 --mesh 2 --friction exact --mode xx --strain -0.01 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, " xx,-0.01,"), "cli square R = t/2 exact stick, xx to -0.01 (mesh 2): reaches it",
                 "exit %d", rc);
        rc = run("--geometry staggered --R 0.5 --mesh 2 --friction exact --mode yy --strain -0.01 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, " yy,-0.01,"), "cli staggered R = t/2 exact stick, yy to -0.01 (mesh 2): reaches it",
                 "exit %d", rc);
    }
    {   /* circles in compression (mesh 4): the contact zones flatten
           between curved nodes, the Nagata edge there stopped at one end
           and the projection failed (the run stopped at -0.0067); with the
           limiter and the slaves held at its kinks both normal modes reach
           -0.01 (docs/theory.md 6.7) */
        const char *ov;
        double d = -1;
        rc = run("--geometry square --R 1 --mode xx yy --strain -0.01", out, sizeof out);
        ov = strstr(out, "mode yy, last point: largest overlap ");
        if (ov) sscanf(ov + strlen("mode yy, last point: largest overlap "), "%lf", &d);
        th_check(rc == 0 && strstr(out, "xx,-0.01,") && strstr(out, "yy,-0.01,"),
                 "cli square R = t, xx and yy to -0.01 (mesh 4): both reach it", "exit %d", rc);
        /* the peak Hertz pressure, 4e7 Pa, over eps_N = 9e13 Pa/m: 0.002 h */
        th_check(d > 0 && d < 0.005, "cli: the largest overlap at the last point is reported, the penalty's overclosure",
                 "%.3g h_contact", d);
    }
    {   /* --line-search on reaches the solver (its halvings are in the
           --log, and in the metadata), and the log has every iteration */
        char lg[512], a1[1024];
        int halvings, iters;
        th_path(lg, sizeof lg, "cli_ls.log");
        snprintf(a1, sizeof a1, "--geometry square --mesh 2 --friction exact --mode xy --strain 0.002 --points 2 "
                 "--line-search on --quiet --log %s", lg);
        rc = run(a1, out, sizeof out);
        halvings = lines_with(lg, "line search: step x");
        iters = lines_with(lg, "|R|/f_ref");
        th_check(rc == 0 && strstr(out, "newton keep line-search on") && iters > 10 && halvings > 0,
                 "cli --line-search on --log: in the metadata, halvings and iterations in the log",
                 "exit %d, %d iterations, %d halvings", rc, iters, halvings);
        remove(lg);
    }
    {   /* the staggered square array on the paper's cell slides in xy and yx
           (on the doubled cell, --period 2, the rows' relative slide has no
           stiffness once both interfaces slide: it stopped at 5.6e-4) */
        rc = run("--geometry staggered --mesh 2 --mode xy yx --strain 0.002 --points 4 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, "xy,0.002,") && strstr(out, "yx,0.002,"),
                 "cli staggered R = 0 xy, yx to 0.002: both modes reach it", "exit %d", rc);
    }
    {   /* a block in xy shear at small strain: s_xy / strain = G, with p = 0 */
        double G = 2e9 / (2 * 1.42), Fd = 0, sxy = 0;
        char *line;
        int rows = 0;
        rc = run("--geometry block --mesh 1 --p 0 --mode xy --strain 1e-6 --points 2 --quiet", out, sizeof out);
        th_check(rc == 0 && strstr(out, "mode,Fd,s_xx,s_xy,s_xz,s_yx,s_yy,s_yz,s_zx,s_zy,s_zz,increments,iterations") &&
                     strstr(out, "# Fh "),
                 "cli block run: metadata and CSV header", "exit %d", rc);
        for (line = strtok(out, "\n"); line; line = strtok(NULL, "\n"))
            if (!strncmp(line, "xy,", 3)) {
                rows++;
                Fd = strtod(line + 3, &line);
                strtod(line + 1, &line);
                sxy = strtod(line + 1, NULL);
            }
        th_eq_int("cli block run: one row per output point", rows, 2);
        th_rel("cli block run: last row s_xy / Fd = G", sxy / Fd, G, 1e-5);
    }
    {
        char dir[512], a1[1024], p1[600], p2[600];
        FILE *f, *g;
        th_path(dir, sizeof dir, "cli_out");
        snprintf(a1, sizeof a1, "--geometry block --mesh 1 --mode zz --strain 0.001 --points 1 --quiet --out %s", dir);
        rc = run(a1, out, sizeof out);
        snprintf(p1, sizeof p1, "%s/zz.csv", dir);
        snprintf(p2, sizeof p2, "%s/stepC.state", dir);
        f = fopen(p1, "r");
        g = fopen(p2, "rb");
        th_check(rc == 0 && f && g, "cli --out writes DIR/zz.csv and DIR/stepC.state", "exit %d", rc);
        if (f) fclose(f);
        if (g) fclose(g);
        rm_dir(dir);
    }
    {   /* reproducibility: the same command twice gives the same bytes */
        static char again[1 << 16];
        const char *args = "--geometry square --R 0.5 --mesh 2 --mode xy zz --strain 0.002 --points 4 --quiet";
        int rc2;
        rc = run(args, out, sizeof out);
        rc2 = run(args, again, sizeof again);
        th_check(rc == 0 && rc2 == 0 && strlen(out) > 200 && !strcmp(out, again),
                 "cli: a repeated run gives bit-identical CSV and metadata", "exit %d/%d, %zu bytes", rc, rc2, strlen(out));
        { /* and whatever OPENBLAS_NUM_THREADS says (the CLI sets its own count, --threads) */
            const char *was = getenv("OPENBLAS_NUM_THREADS");
            char keep[32];
            snprintf(keep, sizeof keep, "%s", was ? was : "");
            setenv("OPENBLAS_NUM_THREADS", "2", 1);
            rc2 = run(args, again, sizeof again);
            if (was) setenv("OPENBLAS_NUM_THREADS", keep, 1);
            else unsetenv("OPENBLAS_NUM_THREADS");
            th_check(rc2 == 0 && !strcmp(out, again) && strstr(out, "# BLAS threads 1"),
                     "cli: the same bytes with OPENBLAS_NUM_THREADS=2 in the environment", "exit %d", rc2);
        }
        { /* a mode's rows do not depend on the modes run before it (the solver keeps
             factorisations within a step, never across: jamfe_step_begin) */
            const char *x = strstr(out, "zz,0.0005,"); /* to the end: the zz rows (run() joins them) */
            rc2 = run("--geometry square --R 0.5 --mesh 2 --mode zz --strain 0.002 --points 4 --quiet", again,
                      sizeof again);
            th_check(rc2 == 0 && x && strstr(again, x) != NULL,
                     "cli: zz after xy gives the rows of zz alone, bit for bit", "exit %d", rc2);
        }
    }
    mesh_file(out, sizeof out);
    {   /* --restart: Step D from the saved Step C state gives the same rows */
        static char out2[1 << 16];
        char dir[512], a1[1024], st[600], csv[600];
        const char *args = "--geometry layers --mesh 1 --mode xy --strain 0.002 --points 2 --quiet";
        FILE *f;
        size_t n;
        th_path(dir, sizeof dir, "cli_restart");
        snprintf(a1, sizeof a1, "%s --out %s", args, dir);
        rc = run(a1, out, sizeof out);
        snprintf(st, sizeof st, "%s/stepC.state", dir);
        snprintf(csv, sizeof csv, "%s/xy.csv", dir);
        f = fopen(csv, "r");
        n = f ? fread(out2, 1, sizeof out2 - 1, f) : 0;
        out2[n] = '\0';
        if (f) fclose(f);
        snprintf(a1, sizeof a1, "%s --restart %s", args, st);
        rc = run(a1, out, sizeof out) | rc;
        th_check(rc == 0 && n > 0 && strstr(out2, strstr(out, "\nxy,") ? strstr(out, "\nxy,") + 1 : "none"),
                 "cli --restart: the rows equal those of the run that wrote the state", "exit %d", rc);
        snprintf(a1, sizeof a1, "%s --p 5e4 --restart %s", args, st);
        rc = run(a1, out, sizeof out);
        th_check(rc == 2 && strstr(out, "pressurised at p = 101000"), "cli --restart at another --p: exit 2, names p",
                 "exit %d: %.120s", rc, out);
        snprintf(a1, sizeof a1, "%s --mu 0.3 --restart %s", args, st);
        rc = run(a1, out, sizeof out);
        th_check(rc == 2 && strstr(out, "another model"), "cli --restart with another mu: exit 2, another model",
                 "exit %d: %.120s", rc, out);
        f = fopen(st, "r+b"); /* flip a byte in the middle: the checksum must catch it */
        if (f) {
            int ch;
            fseek(f, 200, SEEK_SET);
            ch = fgetc(f);
            fseek(f, 200, SEEK_SET);
            fputc(ch ^ 0x5a, f);
            fclose(f);
        }
        snprintf(a1, sizeof a1, "%s --restart %s", args, st);
        rc = run(a1, out, sizeof out);
        th_check(rc == 2 && strstr(out, "--restart"), "cli --restart of a corrupt file: exit 2", "exit %d: %.160s", rc, out);
        rm_dir(dir);
    }
}
