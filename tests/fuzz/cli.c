/* libFuzzer target: the option parser of the CLI (cli/jamfe.c,
   parse) on arbitrary argument vectors (make fuzz). The input is split at
   NUL bytes and newlines into argv[1..]. parse must return 0, the
   help/version code or exit status 2, and leave options inside their
   documented ranges when it accepts them; it runs nothing. */
#define _POSIX_C_SOURCE 200809L /* before any header, as cli/jamfe.c itself */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#define main jamfe_cli_main /* the CLI's main is not the fuzzer's */
#include "cli/jamfe.c"
#undef main

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = (char *)malloc(size + 1), *argv[66];
    int argc = 1, rc, i;
    size_t k, start = 0;
    options o;
    if (!buf) return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    argv[0] = (char *)"jamfe";
    for (k = 0; k <= size && argc < 65; k++)
        if (buf[k] == '\0' || buf[k] == '\n') {
            buf[k] = '\0';
            argv[argc++] = buf + start;
            start = k + 1;
        }
    argv[argc] = NULL;
    rc = parse(argc, argv, &o);
    if (rc != 0 && rc != PARSE_DONE && rc != EXIT_BAD_INPUT) abort();
    if (rc == 0) { /* accepted: every value in its range */
        if (!(o.E > 0) || !(o.nu > -1 && o.nu < 0.5) || o.p < 0 || o.mu < 0 || o.R < 0 || o.R > 1 ||
            !(o.delta > 0 && o.delta < 1) || o.mesh < 1 || o.points < 1 || o.threads < 1 || o.n_modes < 1 || o.n_modes > 9 ||
            !(o.strain > -1) || o.strain == 0 || !o.geometry || (o.mesh_file && !o.n_lattice) || o.n_fibre > 8)
            abort();
        for (i = 0; i < o.n_modes; i++)
            if (o.modes[i] < 0 || o.modes[i] > 8) abort();
    }
    free(buf);
    return 0;
}
