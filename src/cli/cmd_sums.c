/* bemfit sums: the per-wingbeat design matrix of MODEL.md §6-§7 as CSV. */
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/steps.h"
#include "bemfit/io/table.h"
#include "commands.h"
#include "groups.h"

static const char usage[] =
    "Usage: bemfit sums [OPTIONS] DATA\n"
    "\n"
    "Compute, for every wingbeat of a wingbeat table, the stroke-averaged blade-element\n"
    "sums Sigma_Pa, Sigma_D0, Sigma_A (both wings together and each wing) and the\n"
    "measured force F_meas, lab axes, mN, and write them as CSV (one row per wingbeat,\n"
    "columns of the input that bemfit does not use appended unchanged). The output can\n"
    "be fitted in R or Python, or by 'bemfit fit', and sums files of separate batches\n"
    "can be concatenated ('cat a.csv b.csv'; repeated headers are skipped).\n"
    "With --moments, every term's stroke-averaged moment is added (MODEL.md section 9):\n"
    "body axes, uN m, about the centre of mass (com_x_mm, com_y_mm, com_z_mm of the\n"
    "table) or about each wing's hinge: columns M<term>_<axis>b of both wings, then\n"
    "M<term>_R_<axis>b and M<term>_L_<axis>b of each wing.\n";

static const cli_use uses[] = {{&cli_moments_group, NULL},
                               {&cli_output_group, "--json --svg"},
                               {&cli_model_group, NULL}};
const cli_command cmd_sums_command = {
    "sums", cmd_sums, "per-wingbeat blade-element sums (the design matrix) as CSV", usage,
    CLI_USES(uses), 1, NULL, "a wingbeat table, or '-' for stdin"};

/* Rows are evaluated SUMS_BATCH at a time on the engine's threads
 * (bem_engine_sums_iv_start) and written in input order. The batch holds
 * copies of its rows, so memory is bounded whatever the length of the input;
 * row i's sums are sums[i], those of its frozen-translation copy
 * (bem_wingbeat_frozen), the instrument columns, iv[i]. */
#define SUMS_BATCH 1024

typedef struct {
    bem_wingbeat_batch wb;
    bem_sums *sums, *iv;
    bem_moments *mom; /* with --moments */
    long *line, *id;
    size_t *text; /* row i's insect, sequence and extra values, NUL separated, at buf + text[i] */
    char *buf;
    size_t len, cap;
    int read_failed, eof; /* how reading it ended; the message is in the caller's err */
} sums_batch;

static void batch_free(sums_batch *b)
{
    bem_wingbeat_batch_free(&b->wb);
    BEM_FREE(b->sums, b->iv, b->mom, b->line, b->id, b->text, b->buf);
}

static int batch_text(sums_batch *b, const char *s)
{
    const size_t n = strlen(s) + 1;
    if (!bem_grow(&b->buf, &b->cap, b->len + n, 1, 65536)) return 0;

    memcpy(b->buf + b->len, s, n);
    b->len += n;
    return 1;
}

static int batch_push(sums_batch *b, const bem_input *in, const bem_row *row, int moments)
{
    if (!b->sums) {
        b->sums = malloc(SUMS_BATCH * sizeof *b->sums);
        b->iv = malloc(SUMS_BATCH * sizeof *b->iv);
        if (moments && !(b->mom = malloc(SUMS_BATCH * sizeof *b->mom))) return 0;
        b->line = malloc(SUMS_BATCH * sizeof *b->line);
        b->id = malloc(SUMS_BATCH * sizeof *b->id);
        b->text = malloc(SUMS_BATCH * sizeof *b->text);
        if (!b->sums || !b->iv || !b->line || !b->id || !b->text) return 0;
    }
    const size_t i = b->wb.n;
    b->line[i] = row->line;
    b->id[i] = row->wingbeat;
    b->text[i] = b->len;
    if (!batch_text(b, row->insect) || !batch_text(b, row->sequence)) return 0;
    for (size_t k = 0; k < bem_input_extra_count(in); k++)
        if (!batch_text(b, bem_input_extra_value(in, k))) return 0;
    return bem_wingbeat_batch_push(&b->wb, &row->wb);
}

static void read_rows(bem_input *in, sums_batch *b, int moments, bem_error *err)
{
    b->wb.n = 0;
    b->len = 0;
    b->read_failed = b->eof = 0;
    while (b->wb.n < SUMS_BATCH) {
        bem_row row;
        int got = 0;
        if (bem_input_next(in, &row, &got, err) != BEM_OK) {
            b->read_failed = 1;
            return;
        }
        if (!got) {
            b->eof = 1;
            return;
        }
        if (!batch_push(b, in, &row, moments)) {
            bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
            b->read_failed = 1;
            return;
        }
    }
}

/* The moment columns: Pa, D0, A; both wings, then right and left. */
static const char *const mom_term[3] = {"MPa", "MD0", "MA"};
static const char *const mom_side[3] = {"", "_R", "_L"};
static const char *const mom_axis[3] = {"xb", "yb", "zb"};

static void write_moments(FILE *fp, const bem_moments *m)
{
    for (int w = 0; w < 3; w++)
        for (int t = 0; t < 3; t++) {
            const double(*x)[3] = t == 0 ? m->pa : t == 1 ? m->d0 : m->am;
            for (int a = 0; a < 3; a++) {
                fputc(',', fp);
                cli_csv_num(fp, w == 0 ? x[0][a] + x[1][a] : x[w - 1][a]);
            }
        }
}

static void write_row(FILE *fp, const sums_batch *b, size_t i, const char *made, size_t n_extra)
{
    const bem_sums *s = &b->sums[i], *iv = &b->iv[i];
    const char *t = b->buf + b->text[i];
    cli_csv_text(fp, t); /* insect */
    t += strlen(t) + 1;
    fputc(',', fp);
    cli_csv_text(fp, t); /* sequence */
    t += strlen(t) + 1;
    fprintf(fp, ",%ld", b->id[i]);
    for (size_t k = 0; k < bem_sums_ncolumns(); k++) {
        fputc(',', fp);
        const char *src = strcmp(bem_sums_column(k), "Fmeas_source") == 0 ? bem_sums_source(s)
                                                                             : NULL;
        if (src) fputs(src, fp);
        else cli_csv_num(fp, bem_sums_value(s, iv, k));
    }
    if (b->mom) write_moments(fp, &b->mom[i]);
    fputc(',', fp);
    cli_csv_text(fp, made);
    for (size_t k = 0; k < n_extra; k++, t += strlen(t) + 1) {
        fputc(',', fp);
        cli_csv_text(fp, t);
    }
    fputc('\n', fp);
}

/* How the sums were computed, in every row's made_with column: a plain CSV
 * (no comment line that csv readers trip on), and rows of tables made with
 * other model options refuse to mix when concatenated (FORMAT.md). The wing
 * shape is not among them: it belongs to the insect, and the sums of insects
 * with shapes of their own are concatenated on purpose. */
static void made_with(char *buf, size_t size, const bem_options *eo, const cli_moments *so)
{
    char chord[BEM_NUMBER_MAX];
    bem_format_double(eo->f_q, chord);
    snprintf(buf, size,
             "bemfit %s sums: steps=%d elements=%d chord=%s flat_plate=%d no_body_motion=%d "
             "moments=%s",
             BEMFIT_VERSION, eo->n_t, eo->n_e, chord, eo->flat_plate, eo->no_body_motion,
             !so->moments ? "none" : so->about == BEM_MOMENT_HINGE ? "hinge" : "com");
}

static void write_header(FILE *fp, const bem_input *in, const cli_moments *so)
{
    fputs("insect,sequence,wingbeat", fp);
    for (size_t k = 0; k < bem_sums_ncolumns(); k++) fprintf(fp, ",%s", bem_sums_column(k));
    for (int w = 0; so->moments && w < 3; w++)
        for (int t = 0; t < 3; t++)
            for (int a = 0; a < 3; a++)
                fprintf(fp, ",%s%s_%s", mom_term[t], mom_side[w], mom_axis[a]);
    fputs("," BEM_SUMS_MADE_WITH, fp);
    for (size_t k = 0; k < bem_input_extra_count(in); k++) {
        fputc(',', fp);
        cli_csv_text(fp, bem_input_extra_name(in, k));
    }
    fputc('\n', fp);
}

int cmd_sums(char *cmd, cli_opts *o, void *arg)
{
    (void)arg; /* no options of its own */
    const cli_moments so = o->mom;
    if (!cli_moments_check(cmd, &so)) return CLI_USAGE;
    const char *data = o->p.data, *output = o->out.output;

    bem_engine *eng = cli_engine_wings(cmd, &o->mo);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    cli_out out = {0};
    bem_input *in = bem_input_open(data, o->p.quiet ? NULL : cli_warn, (void *)cmd, &err);
    if (!in) {
        cli_fail(cmd, &err);
        goto done;
    }
    bem_input_select_wings(in, eng);
    if (bem_input_kind_of(in) != BEM_INPUT_WINGBEATS) {
        cli_msg(cmd, "%s: this is already a sums table; 'bemfit fit' reads it directly",
                bem_input_name(in));
        goto done;
    }
    if (!cli_out_open(cmd, output, &out)) goto done;
    FILE *fp = out.fp;
    char made[256];
    made_with(made, sizeof made, bem_engine_options(eng), &so);
    write_header(fp, in, &so);
    /* While the engine's threads compute one batch, this thread writes the
     * batch before it and reads the one after it into the same buffer. */
    int ok = 1, warned_com = 0;
    sums_batch bb[2] = {{.wb = {.cap = SUMS_BATCH}}, {.wb = {.cap = SUMS_BATCH}}};
    sums_batch *cur = &bb[0], *prev = &bb[1];
    const size_t n_extra = bem_input_extra_count(in);
    read_rows(in, cur, so.moments, &err);
    size_t rows = 0;
    for (;;) {
        const size_t n = cur->wb.n;
        rows += n;
        bem_error cerr = {0};
        if (n && bem_engine_sums_iv_start(eng, n, cur->wb.wb, cur->sums, cur->iv, &cerr) !=
                     BEM_OK) {
            cli_fail(cmd, &cerr);
            err.msg[0] = '\0';
            ok = 0;
            break;
        }
        for (size_t i = 0; i < prev->wb.n; i++) write_row(fp, prev, i, made, n_extra);
        const int more = !cur->read_failed && !cur->eof;
        if (more) read_rows(in, prev, so.moments, &err);
        /* Rows before a failing one are written, as when reading one at a time;
         * failed counts sums and instruments, interleaved. */
        size_t failed = 2 * n;
        if (n && bem_engine_sums_finish(eng, &failed, &cerr) != BEM_OK) {
            cli_msg(cmd, "%s:%ld: %s%s", bem_input_name(in), cur->line[failed / 2],
                    failed % 2 ? "instruments (body translation frozen): " : "", cerr.msg);
            err.msg[0] = '\0';
            ok = 0;
        }
        if (so.moments && so.about == BEM_MOMENT_COM && n && !cur->wb.wb[0].has_com &&
            !warned_com++ && !o->p.quiet)
            cli_msg(cmd, "warning: %s: no com_x_mm, com_y_mm, com_z_mm columns: moments about "
                         "the body origin (0, 0, 0) (MODEL.md section 9)",
                    bem_input_name(in));
        /* The moments on this thread, now that the engine is free again. */
        for (size_t i = 0; so.moments && i < failed / 2; i++)
            if (bem_engine_moments(eng, &cur->wb.wb[i], so.about, &cur->mom[i], &cerr) !=
                BEM_OK) {
                cli_msg(cmd, "%s:%ld: %s", bem_input_name(in), cur->line[i], cerr.msg);
                err.msg[0] = '\0';
                failed = 2 * i;
                ok = 0;
            }
        if (!ok || !more) {
            for (size_t i = 0; i < failed / 2; i++) write_row(fp, cur, i, made, n_extra);
            if (cur->read_failed) ok = 0;
            break;
        }
        if (ferror(fp)) break; /* full disk: cli_out_close or cli_finish_stdout says so */
        sums_batch *t = cur;
        cur = prev;
        prev = t;
    }
    batch_free(&bb[0]);
    batch_free(&bb[1]);
    if (ok && rows == 0) { /* as fit and predict say of the same file */
        cli_msg(cmd, "%s:%ld: no data rows after the header", bem_input_name(in),
                bem_input_line(in));
        ok = 0;
    }
    if (!ok && err.msg[0]) cli_fail(cmd, &err);
    rc = cli_out_close(cmd, &out, ok) && ok ? CLI_OK : CLI_DATA;
done:
    bem_input_close(in);
    bem_engine_free(eng);
    return rc;
}
