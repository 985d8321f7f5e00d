/* jamfe test runner. `--quick` skips the slow cases (used under valgrind); `--only NAME` (repeatable) runs tests/test_NAME.c only. */
#include <string.h>
#include "harness.h"

int th_pass = 0, th_fail = 0, th_quick = 0;

void test_linalg(void);
void test_material(void);
void test_element(void);
void test_patch(void);
void test_solver(void);
void test_periodic(void);
void test_cli(void);
void test_geometry(void);
void test_contact(void);
void test_smooth(void);
void test_kinks(void);
void test_hertz(void);
void test_tutorials(void);
void test_inp(void);
void test_inp_images(void);
void test_repo(void);
void test_particles(void);
void test_messages(void);
void test_linesearch(void);
void test_stepc(void);
void test_branch(void);

/* In dependency order; `test_jamfe --only cli` (or any of the names,
   repeatable) runs a part only. */
static const struct {
    const char *name;
    void (*fn)(void);
} parts[] = {
    {"linalg", test_linalg},
    {"material", test_material},
    {"element", test_element},
    {"patch", test_patch},
    {"solver", test_solver},
    {"periodic", test_periodic},
    {"geometry", test_geometry},
    {"particles", test_particles},
    {"stepc", test_stepc},
    {"branch", test_branch},
    {"messages", test_messages},
    {"linesearch", test_linesearch},
    {"contact", test_contact},
    {"smooth", test_smooth},
    {"kinks", test_kinks},
    {"hertz", test_hertz},
    {"inp", test_inp},
    {"inp_images", test_inp_images},
    {"cli", test_cli},
    {"tutorials", test_tutorials},
    {"repo", test_repo},
};

int main(int argc, char **argv)
{
    const char *only[64];
    int i, k, n_only = 0;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) th_quick = 1;
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc && n_only < 64) only[n_only++] = argv[++i];
        else {
            fprintf(stderr, "usage: test_jamfe [--quick] [--only NAME]... (NAME: a tests/test_NAME.c)\n");
            return 2;
        }
    }
    printf("jamfe %s tests%s\n", JAMFE_VERSION_STRING, th_quick ? " (quick)" : "");
    for (k = 0; k < (int)(sizeof parts / sizeof parts[0]); k++) {
        int run = n_only == 0;
        for (i = 0; i < n_only; i++) run |= strcmp(only[i], parts[k].name) == 0;
        if (run) parts[k].fn();
    }
    printf("%d passed, %d failed\n", th_pass, th_fail);
    return th_fail != 0;
}
