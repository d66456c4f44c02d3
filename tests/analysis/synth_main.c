/* bemfit_synth: write a synthetic wingbeat table with a known truth (synth.h)
 * for the shell tests of the analysis commands and the report.
 *
 *   bemfit_synth OUT.csv [--chord F] [--coef CPA,CD0] [--sequences G]
 *                [--insects I] [--noise SD] [--seed S]
 */
#include <stdlib.h>
#include <string.h>

#include "synth.h"

int main(int argc, char **argv)
{
    synth_opts o;
    synth_defaults(&o);
    if (argc < 2) {
        fprintf(stderr, "usage: bemfit_synth OUT.csv [--chord F] [--coef CPA,CD0] "
                        "[--sequences G] [--insects I] [--noise SD] [--seed S]\n");
        return 2;
    }
    for (int i = 2; i + 1 < argc; i += 2) {
        const char *k = argv[i], *v = argv[i + 1];
        if (strcmp(k, "--chord") == 0) o.chord = atof(v);
        else if (strcmp(k, "--coef") == 0) {
            o.c_pa = atof(v);
            const char *c = strchr(v, ',');
            o.c_d0 = c ? atof(c + 1) : 0.0;
        } else if (strcmp(k, "--sequences") == 0) o.sequences = atoi(v);
        else if (strcmp(k, "--insects") == 0) o.insects = atoi(v);
        else if (strcmp(k, "--noise") == 0) {
            /* Per wingbeat; the per-sequence part keeps the default ratio. */
            o.noise_wb = atof(v);
            o.noise_seq = 0.4 * o.noise_wb;
        }
        else if (strcmp(k, "--seed") == 0) o.seed = (uint64_t)atol(v);
        else {
            fprintf(stderr, "bemfit_synth: unknown option '%s'\n", k);
            return 2;
        }
    }
    const size_t n = synth_write(argv[1], &o);
    if (!n) {
        fprintf(stderr, "bemfit_synth: cannot write %s\n", argv[1]);
        return 1;
    }
    fprintf(stderr, "bemfit_synth: %zu wingbeats in %d sequences -> %s\n", n, o.sequences, argv[1]);
    return 0;
}
