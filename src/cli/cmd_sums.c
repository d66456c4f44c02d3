/* bemfit sums: the per-wingbeat design matrix of MODEL.md §6-§7 as CSV. */
#include <stdlib.h>
#include <string.h>

#include "bemfit/table.h"
#include "cli.h"
#include "commands.h"

const char cmd_sums_usage[] =
    "Usage: bemfit sums [OPTIONS] DATA\n"
    "\n"
    "Compute, for every wingbeat of a wingbeat table, the stroke-averaged blade-element\n"
    "sums Sigma_Pa, Sigma_D0, Sigma_A (both wings together and each wing) and the\n"
    "measured force F_meas, lab axes, mN, and write them as CSV (one row per wingbeat,\n"
    "columns of the input that bemfit does not use appended unchanged). The output can\n"
    "be fitted in R or Python, or by 'bemfit fit', and sums files of separate batches\n"
    "can be concatenated ('cat a.csv b.csv'; repeated headers are skipped).\n"
    "\n"
    "Options:\n"
    "  -o, --output FILE  write to FILE (atomically) instead of standard output\n";

int cmd_sums(int argc, char **argv)
{
    static char cmd[] = "sums";
    const char *data = NULL, *output = "-";
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        const char *arg = argv[a.i];
        int r = cli_model_opts_parse(&a, &mo);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_value(&a, "--output", &output) || cli_value(&a, "-o", &output)) {
            if (a.bad) return CLI_USAGE;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            return cli_usage_error(cmd, "unknown option '%s'", arg);
        } else if (!data) {
            data = arg;
            a.i++;
        } else {
            return cli_usage_error(cmd, "more than one DATA file ('%s', '%s')", data, arg);
        }
    }
    if (!data) return cli_usage_error(cmd, "missing DATA (a wingbeat table, or '-' for stdin)");
    if (cli_same_file(output, data) || cli_same_file(output, mo.wing))
        return cli_usage_error(cmd, "--output '%s' is an input file; it would be replaced", output);

    bem_wing_shape shape;
    bem_engine *eng = cli_engine(cmd, &mo, &shape);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    cli_out out = {0};
    bem_input *in = bem_input_open(data, cli_warn, (void *)cmd, &err);
    if (!in) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (bem_input_kind_of(in) != BEM_INPUT_WINGBEATS) {
        cli_msg(cmd, "%s: this is already a sums table; 'bemfit fit' reads it directly",
                bem_input_name(in));
        goto done;
    }
    if (!cli_out_open(cmd, output, &out)) goto done;
    FILE *fp = out.fp;
    const bem_options *o = bem_engine_options(eng);
    fprintf(fp, "# bemfit %s sums: steps=%d elements=%d chord=%.17g flat_plate=%d "
                "no_body_motion=%d wing=%s\n",
            BEMFIT_VERSION, o->n_t, o->n_e, o->f_q, o->flat_plate, o->no_body_motion,
            mo.wing ? mo.wing : "built-in");
    fputs("insect,sequence,wingbeat", fp);
    for (size_t k = 0; k < bem_sums_ncolumns(); k++) fprintf(fp, ",%s", bem_sums_column(k));
    for (size_t k = 0; k < bem_input_extra_count(in); k++) {
        fputc(',', fp);
        cli_csv_text(fp, bem_input_extra_name(in, k));
    }
    fputc('\n', fp);
    int ok = 1;
    for (;;) {
        bem_row row;
        int got;
        bem_sums s;
        if (bem_input_next(in, &row, &got, &err) != BEM_OK) {
            ok = 0;
            break;
        }
        if (!got) break;
        if (bem_engine_sums(eng, &row.wb, &s, &err) != BEM_OK) {
            cli_msg(cmd, "%s:%ld: %s", bem_input_name(in), row.line, err.msg);
            err.msg[0] = '\0';
            ok = 0;
            break;
        }
        cli_csv_text(fp, row.insect);
        fputc(',', fp);
        cli_csv_text(fp, row.sequence);
        fprintf(fp, ",%ld", row.wingbeat);
        for (size_t k = 0; k < bem_sums_ncolumns(); k++) {
            fputc(',', fp);
            const char *src = strcmp(bem_sums_column(k), "Fmeas_source") == 0 ? bem_sums_source(&s)
                                                                                 : NULL;
            if (src) fputs(src, fp);
            else cli_csv_num(fp, bem_sums_value(&s, k));
        }
        for (size_t k = 0; k < bem_input_extra_count(in); k++) {
            fputc(',', fp);
            cli_csv_text(fp, bem_input_extra_value(in, k));
        }
        fputc('\n', fp);
        if (ferror(fp)) break; /* full disk: cli_out_close or cli_finish_stdout says so */
    }
    if (!ok && err.msg[0]) cli_fail(cmd, &err);
    rc = cli_out_close(cmd, &out, ok) && ok ? CLI_OK : CLI_DATA;
done:
    bem_input_close(in);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    return rc;
}
