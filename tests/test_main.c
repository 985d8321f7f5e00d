/* jamfe test runner. `--quick` skips the slow cases (used under valgrind). */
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
void test_hertz(void);
void test_tutorials(void);
void test_inp(void);
void test_inp_images(void);
void test_repo(void);
void test_particles(void);
void test_messages(void);
void test_linesearch(void);

int main(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        if (strcmp(argv[i], "--quick") == 0) th_quick = 1;
    printf("jamfe %s tests%s\n", JAMFE_VERSION_STRING, th_quick ? " (quick)" : "");
    test_linalg();
    test_material();
    test_element();
    test_patch();
    test_solver();
    test_periodic();
    test_geometry();
    test_particles();
    test_messages();
    test_linesearch();
    test_contact();
    test_smooth();
    test_hertz();
    test_inp();
    test_inp_images();
    test_cli();
    test_tutorials();
    test_repo();
    printf("%d passed, %d failed\n", th_pass, th_fail);
    return th_fail != 0;
}
