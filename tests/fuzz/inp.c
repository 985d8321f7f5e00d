/* libFuzzer target: the Abaqus deck reader of `jamfe --mesh-file`
   (cli/jamfe_inp_read.h) on arbitrary bytes (make fuzz). Any input must
   give a mesh or an error message with a line number, never a crash, a
   leak or a message without "deck:<line>:". A mesh that reads goes on
   through jamfe_model_init and jamfe_periodic (unit box lattice), which must
   answer with a result code. Seeds: a deck exported by the CLI and the
   test suite's two-body deck. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#define JAMFE_IMPLEMENTATION
#include "jamfe.h"
#include "cli/jamfe_inp_read.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    jamfe_mesh me = {0};
    jamfe_inp_mesh im;
    char msg[256];
    msg[0] = '\0';
    if (jamfe_inp_read((const char *)data, size, "deck", &me, &im, msg, sizeof msg) != 0) {
        if (strncmp(msg, "deck:", 5) != 0) abort(); /* every error names the line */
        if (me.n_hex != 0 || im.node_id) abort();   /* nothing half-read is handed back */
    } else {
        jamfe_model m;
        jamfe_material mat = {1.0, 0.3};
        double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        int unused;
        if (me.n_hex != im.n_hex || me.n_nodes != im.n_nodes || me.n_bodies != im.n_bodies) abort();
        memset(&m, 0, sizeof m);
        if (jamfe_model_init(&m, &me, &mat, JAMFE_ELEMENT_HYBRID) == JAMFE_OK && jamfe_periodic(&m, A, 0) == JAMFE_OK)
            jamfe_inp_surfaces(&m, &im, &unused);
        jamfe_model_free(&m);
        jamfe_inp_mesh_free(&im);
    }
    jamfe_mesh_free(&me);
    return 0;
}
