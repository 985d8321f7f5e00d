/* libFuzzer target: jamfe_state_read on arbitrary bytes (make fuzz).
   A restart file from another run, truncated, corrupted or hostile must
   give JAMFE_ERR_FORMAT or JAMFE_ERR_IO, never a crash, a leak or a state
   read half-way. The model is the CLI's layers RVE at mesh 1, so a seed
   written by `build/jamfe --geometry layers --mesh 1 --out DIR` reaches
   past the model check into the arrays. */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"

static jamfe_model model;
static int ready;

static void setup(void)
{
    jamfe_material mat = {2e9, 0.42};
    jamfe_rve_opts ro = {0};
    jamfe_contact_opts co = {0};
    int anchor;
    ro.geometry = JAMFE_RVE_LAYERS;
    ro.t = 1e-3;
    ro.delta = 0.02e-3;
    ro.mesh = 1;
    co.mu = 0.6;
    co.slip_tol = 5e-4;
    if (jamfe_rve_model(&model, &ro, &mat, &co, 101e3, NULL, &anchor) != JAMFE_OK)
        abort(); /* the harness itself is broken */
    ready = 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    FILE *f;
    jamfe_state s;
    jamfe_result r;
    if (!ready) setup();
    snprintf(path, sizeof path, "/tmp/jamfe-fuzz-%ld.state", (long)getpid());
    f = fopen(path, "wb");
    if (!f) return 0;
    if (size) fwrite(data, 1, size, f);
    fclose(f);
    if (jamfe_state_init(&s, &model) != JAMFE_OK) abort();
    r = jamfe_state_read(&model, &s, path);
    if (r != JAMFE_OK && r != JAMFE_ERR_FORMAT && r != JAMFE_ERR_IO) abort(); /* an unexpected code is a bug */
    jamfe_state_free(&s);
    remove(path);
    return 0;
}
