/* The simulated data as tracked frames (simulate.h, bem_sim_write_frames):
 * each wingbeat's harmonic series sampled at the camera's frame times. */
#include <stdio.h>
#include <stdlib.h>

#include "bemfit/core/numbers.h"
#include "bemfit/io/frames.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/sim/simulate.h"
#include "sim_internal.h"

/* One frame's line: ids, time, the fourteen variables and the insect's
 * constants; BEM_NUMBER_MAX per number is room enough. */
#define LINE_MAX (2 * BEM_TABLE_ID_MAX + 24 * BEM_NUMBER_MAX)

static size_t put_num(char *p, double v)
{
    p[0] = ',';
    return 1 + bem_format_double(v, p + 1);
}

static size_t header(char *p)
{
    size_t n = (size_t)sprintf(p, "insect,sequence,t_ms");
    for (int v = 0; v < BEM_NVAR; v++) {
        char name[32];
        bem_frames_column((bem_var)v, name, sizeof name);
        n += (size_t)sprintf(p + n, ",%s", name);
    }
    n += (size_t)sprintf(p + n, ",mass_mg,rho_kgm3,wing_length_mm,hinge_x_mm,hinge_y_mm,hinge_z_mm\n");
    return n;
}

bem_status bem_sim_write_frames(const bem_sim_data *d, double fps, double noise_deg,
                                bem_write_fn write, void *write_ctx, bem_error *err)
{
    if (!(fps > 0.0) || !(noise_deg >= 0.0))
        return bem_error_set(err, BEM_ERR_RANGE, "frames: fps %g must be > 0, noise %g >= 0", fps,
                             noise_deg);
    const size_t chunk = 1 << 20;
    char *buf = malloc(chunk + LINE_MAX);
    if (!buf) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory writing the frames");
    size_t len = header(buf);
    const double dt = 1e3 / fps;
    bem_status st = BEM_OK;
    for (int k = 0; k < d->n_sequences && st == BEM_OK; k++) {
        const bem_sim_sequence *sq = &d->seq[k];
        const bem_sim_insect *in = &d->insect[sq->insect];
        char ins[BEM_TABLE_ID_MAX], seq[BEM_TABLE_ID_MAX];
        bem_sim_insect_id(d, sq->insect, ins, sizeof ins);
        bem_sim_sequence_id(d, k, seq, sizeof seq);
        rng r;
        bem_sim_rng_seed(&r, d->params.seed, RNG_FRAME_NOISE, (uint64_t)k);
        /* The wingbeats' starts as the running sum of their periods in ms,
         * as bem_bounds_load accumulates them from the written table. */
        double t0 = 0.0;
        size_t w = 0;
        for (long j = 0;; j++) {
            const double t = (double)j * dt;
            while (w < sq->n && t >= t0 + d->wb[sq->first + w].period_ms) {
                t0 += d->wb[sq->first + w].period_ms;
                w++;
            }
            if (w == sq->n) break;
            const bem_sim_wingbeat *wb = &d->wb[sq->first + w];
            const double s = (t - t0) / wb->period_ms;
            len += (size_t)sprintf(buf + len, "%s,%s", ins, seq);
            len += put_num(buf + len, t);
            for (int v = 0; v < BEM_NVAR; v++) {
                double val;
                bem_series_eval(&wb->wb.q[v], s, &val, NULL, NULL);
                if (v <= BEM_VAR_Z) val *= 1e3; /* m to the table's mm */
                else if (noise_deg > 0.0) val += noise_deg * bem_sim_rng_normal(&r);
                len += put_num(buf + len, val);
            }
            const double cst[6] = {in->mass_mg, wb->wb.rho, in->length_mm,
                                   in->hinge_mm[0], in->hinge_mm[1], in->hinge_mm[2]};
            for (int c = 0; c < 6; c++) len += put_num(buf + len, cst[c]);
            buf[len++] = '\n';
            if (len >= chunk) {
                if (!write(write_ctx, buf, len)) st = bem_error_set(err, BEM_ERR_IO, "write error");
                len = 0;
                if (st != BEM_OK) break;
            }
        }
    }
    if (st == BEM_OK && len > 0 && !write(write_ctx, buf, len))
        st = bem_error_set(err, BEM_ERR_IO, "write error");
    free(buf);
    return st;
}
