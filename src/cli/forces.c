/* The per-wingbeat force table of fit --residuals and predict DATA. */
#include <stdio.h>

#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/engine/blade.h"
#include "forces.h"
#include "output.h"

void cli_write_wingbeat_forces(FILE *fp, const bem_dataset *ds, const bem_design *d,
                               const bem_model *m, const bem_fit *fit)
{
    static const char *const lab[3] = {"X", "Y", "Z"}, *const body[3] = {"xb", "yb", "zb"};
    static const char *const kinds[3] = {"measured", "model", "residual"};
    fputs("insect,sequence,wingbeat", fp);
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 3; k++)
            for (int ax = 0; ax < 3; ax++)
                fprintf(fp, ",%s_%s_mN", kinds[k], f == 0 ? lab[ax] : body[ax]);
    for (size_t j = 0; j < ds->n_extra; j++) {
        fputc(',', fp);
        cli_csv_text(fp, ds->extra_name[j]);
    }
    fputc('\n', fp);
    for (size_t i = 0; i < ds->n; i++) {
        const bem_sums *s = &ds->sums[i];
        double v[2][3][3];
        bem_fit_predict(d, m, fit, i, v[0][1]);
        for (int ax = 0; ax < 3; ax++) {
            v[0][0][ax] = s->fmeas[ax];
            v[0][2][ax] = s->fmeas[ax] - v[0][1][ax];
        }
        for (int k = 0; k < 3; k++) bem_lab_to_body(s->att_mean, v[0][k], v[1][k]);
        cli_csv_text(fp, ds->insect[i]);
        fputc(',', fp);
        cli_csv_text(fp, ds->sequence[i]);
        fprintf(fp, ",%ld", ds->wingbeat[i]);
        for (int f = 0; f < 2; f++)
            for (int k = 0; k < 3; k++)
                for (int ax = 0; ax < 3; ax++) {
                    fputc(',', fp);
                    cli_csv_num(fp, v[f][k][ax]);
                }
        for (size_t j = 0; j < ds->n_extra; j++) {
            fputc(',', fp);
            cli_csv_text(fp, ds->extra[i * ds->n_extra + j]);
        }
        fputc('\n', fp);
    }
}
