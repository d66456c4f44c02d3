/* A data set in memory (dataset.h): every wingbeat's sums and ids, loaded
 * from a wingbeat table (through an engine) or a sums table. */
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/table.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/core/quote.h"

/* ---- string pool: strings live until the data set is freed ---- */

struct bem_pool {
    struct block *head;
};
struct block {
    struct block *next;
    size_t used, cap;
    char data[];
};

static const char *pool_strdup(bem_pool *p, const char *s)
{
    size_t n = strlen(s) + 1;
    if (!p->head || p->head->cap - p->head->used < n) {
        size_t cap = n > 65536 ? n : 65536;
        struct block *b = malloc(sizeof *b + cap);
        if (!b) return NULL;
        b->next = p->head;
        b->used = 0;
        b->cap = cap;
        p->head = b;
    }
    char *dst = p->head->data + p->head->used;
    memcpy(dst, s, n);
    p->head->used += n;
    return dst;
}

static void pool_free(bem_pool *p)
{
    if (!p) return;
    for (struct block *b = p->head; b;) {
        struct block *next = b->next;
        free(b);
        b = next;
    }
    free(p);
}

/* ---- open-addressing hash of (string, integer) keys ---- */

typedef struct {
    const char *key;
    long num;
    int value;
} slot;

typedef struct {
    slot *slots;
    size_t cap, count;
} hmap;

static uint64_t hash_key(const char *s, long num)
{
    uint64_t h = 1469598103934665603ull ^ (uint64_t)num;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h ^ (h >> 29);
}

/* Find (key, num); if absent insert it with value `value`. Returns the slot, NULL on OOM. */
static slot *hmap_get(hmap *m, const char *key, long num, int value, int *inserted)
{
    if (2 * (m->count + 1) > m->cap) {
        size_t cap = m->cap ? 2 * m->cap : 1024;
        slot *s = calloc(cap, sizeof *s);
        if (!s) return NULL;
        for (size_t i = 0; i < m->cap; i++)
            if (m->slots[i].key) {
                size_t j = hash_key(m->slots[i].key, m->slots[i].num) & (cap - 1);
                while (s[j].key) j = (j + 1) & (cap - 1);
                s[j] = m->slots[i];
            }
        free(m->slots);
        m->slots = s;
        m->cap = cap;
    }
    size_t j = hash_key(key, num) & (m->cap - 1);
    while (m->slots[j].key) {
        if (m->slots[j].num == num && strcmp(m->slots[j].key, key) == 0) {
            *inserted = 0;
            return &m->slots[j];
        }
        j = (j + 1) & (m->cap - 1);
    }
    m->slots[j] = (slot){key, num, value};
    m->count++;
    *inserted = 1;
    return &m->slots[j];
}

/* ---- loading ---- */

typedef struct {
    bem_dataset *ds;
    size_t cap;
    long *line;
    hmap seqs, insects, keys;
    int no_sums;  /* bem_dataset_load_kinematics: ds->sums stays NULL */
    int with_iv;  /* a wingbeat table through an engine, or a sums table with
                   * instrument columns, unless bem_dataset_load_no_iv: ds->iv
                   * is kept */
} loader;

static int grow(loader *ld)
{
    bem_dataset *ds = ld->ds;
    size_t cap = ld->cap ? 2 * ld->cap : 1024;
#define GROW(ptr)                                                        \
    do {                                                                 \
        void *p_ = realloc((void *)(ptr), cap * sizeof *(ptr));          \
        if (!p_) return 0;                                               \
        memcpy(&(ptr), &p_, sizeof p_);                                  \
    } while (0)
    if (!ld->no_sums) GROW(ds->sums);
    if (ld->with_iv) GROW(ds->iv);
    GROW(ds->insect);
    GROW(ds->sequence);
    GROW(ds->wingbeat);
    GROW(ds->seq_id);
    GROW(ds->insect_id);
    GROW(ld->line);
#undef GROW
    if (ds->n_extra) {
        void *p = realloc((void *)ds->extra, cap * ds->n_extra * sizeof *ds->extra);
        if (!p) return 0;
        ds->extra = p;
    }
    ld->cap = cap;
    return 1;
}

/* The id of name in map m, whose n ids so far are 0..n-1: a new name gets
 * id n, its text is kept in pool and *n counts it. The slot, NULL on OOM. */
static const slot *intern(hmap *m, bem_pool *pool, const char *name, size_t *n)
{
    int ins;
    slot *s = hmap_get(m, name, 0, (int)*n, &ins);
    if (!s) return NULL;
    if (ins) {
        if (!(s->key = pool_strdup(pool, name))) return NULL;
        (*n)++;
    }
    return s;
}

static bem_status add_row(loader *ld, bem_input *in, const bem_row *row, const bem_sums *sums,
                          bem_error *err)
{
    bem_dataset *ds = ld->ds;
    const char *name = bem_input_name(in);
    if (ds->n == ld->cap && !grow(ld)) goto nomem;
    size_t i = ds->n;
    const slot *sq = intern(&ld->seqs, ds->pool, row->sequence, &ds->n_seq);
    if (!sq) goto nomem;
    ds->sequence[i] = sq->key;
    ds->seq_id[i] = sq->value;
    const slot *it = intern(&ld->insects, ds->pool, row->insect, &ds->n_insect);
    if (!it) goto nomem;
    ds->insect[i] = it->key;
    ds->insect_id[i] = it->value;
    int ins;
    slot *k = hmap_get(&ld->keys, ds->sequence[i], row->wingbeat, (int)i, &ins);

    if (!k) goto nomem;
    if (!ins) {
        char seq[BEM_QUOTE_MAX];
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: duplicate wingbeat: sequence '%s' wingbeat %ld already "
                             "appears on line %ld",
                             name, row->line,
                             bem_quote(row->sequence, strlen(row->sequence), seq),
                             row->wingbeat, ld->line[k->value]);
    }
    ds->wingbeat[i] = row->wingbeat;
    ld->line[i] = row->line;
    if (!ld->no_sums) ds->sums[i] = *sums;
    for (size_t j = 0; j < ds->n_extra; j++) {
        const char *v = pool_strdup(ds->pool, bem_input_extra_value(in, j));
        if (!v) goto nomem;
        ds->extra[i * ds->n_extra + j] = v;
    }
    ds->n++;
    return BEM_OK;
nomem:
    return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory after %zu rows", name, ds->n);
}

static bem_status load_sums(loader *ld, bem_input *in, bem_progress_fn progress,
                           void *progress_ctx, bem_error *err)
{
    for (;;) {
        bem_row row;
        int got;
        bem_status st = bem_input_next(in, &row, &got, err);
        if (st != BEM_OK || !got) return st;
        st = add_row(ld, in, &row, &row.sums, err);
        if (st != BEM_OK) return st;
        if (ld->with_iv) ld->ds->iv[ld->ds->n - 1] = row.iv;
        if (progress && ld->ds->n % 4096 == 0) progress(progress_ctx, ld->ds->n);
    }
}

/* Rows are read LOAD_BATCH at a time and their sums computed together on
 * the engine's threads, while the calling thread reads the next batch
 * (bem_engine_sums_iv_start/_finish). A row's coefficients live only until
 * the next row is read, so a batch keeps copies. Each row's sums and those
 * of its frozen-translation copy (bem_wingbeat_frozen), the row's
 * instruments, are evaluated together by one engine, so the instruments too
 * do not depend on the thread count; without instruments, the rows alone
 * (bem_engine_sums_start). */
#define LOAD_BATCH 1024

typedef struct {
    bem_wingbeat_batch wb;
    long *line;
    bem_sums *out, *iv;
    size_t base, added; /* its rows in the data set: base .. base + added - 1 */
    bem_status st;      /* how reading it ended (the message is in the caller's err) */
    int eof;
} load_batch;

/* Read up to LOAD_BATCH rows into b, adding their keys to the data set. A
 * row with a duplicate key stays in the batch (its own sums, if they fail,
 * are the error to report) but is not added. */
static void read_batch(loader *ld, bem_input *in, load_batch *b, bem_error *err)
{
    bem_dataset *ds = ld->ds;
    b->wb.n = 0;
    b->base = ds->n;
    b->added = 0;
    b->st = BEM_OK;
    b->eof = 0;
    while (b->wb.n < LOAD_BATCH) {
        bem_row row;
        int got = 0;
        b->st = bem_input_next(in, &row, &got, err);
        if (b->st != BEM_OK) return;
        if (!got) {
            b->eof = 1;
            return;
        }
        b->line[b->wb.n] = row.line;
        if (!bem_wingbeat_batch_push(&b->wb, &row.wb)) {
            b->st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory after %zu rows",
                                  bem_input_name(in), ds->n);
            return;
        }
        b->st = add_row(ld, in, &row, &row.sums, err);
        if (b->st != BEM_OK) return;
        b->added++;
    }
}

/* The order of errors is that of reading one row at a time: a row whose sums
 * fail is reported before any later row's format error or duplicate key,
 * and a row's own failing sums before its duplicate key. */
static bem_status load_wingbeats(loader *ld, bem_input *in, bem_engine *engine,
                                 bem_progress_fn progress, void *progress_ctx, bem_error *err)
{
    bem_dataset *ds = ld->ds;
    load_batch bb[2] = {{.wb = {.cap = LOAD_BATCH}}, {.wb = {.cap = LOAD_BATCH}}};
    load_batch *cur = &bb[0], *next = &bb[1];
    bem_status st = BEM_OK;
    for (int k = 0; k < 2; k++) {
        bb[k].line = malloc(LOAD_BATCH * sizeof *bb[k].line);
        bb[k].out = malloc(LOAD_BATCH * sizeof *bb[k].out);
        bb[k].iv = ld->with_iv ? malloc(LOAD_BATCH * sizeof *bb[k].iv) : NULL;
        if (!bb[k].line || !bb[k].out || (ld->with_iv && !bb[k].iv))
            st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_input_name(in));
    }
    if (st == BEM_OK) read_batch(ld, in, cur, err);
    while (st == BEM_OK) {
        if (cur->wb.n == 0 || cur->st == BEM_ERR_NOMEM) {
            st = cur->st;
            break;
        }
        st = ld->with_iv
                 ? bem_engine_sums_iv_start(engine, cur->wb.n, cur->wb.wb, cur->out, cur->iv, err)
                 : bem_engine_sums_start(engine, cur->wb.n, cur->wb.wb, cur->out, err);
        if (st != BEM_OK) break;
        const int more = cur->st == BEM_OK && !cur->eof;
        if (more) read_batch(ld, in, next, err);
        size_t failed = 0;
        bem_error cerr = {0};
        bem_status cst = bem_engine_sums_finish(engine, &failed, &cerr);
        if (cst != BEM_OK) {
            st = bem_error_set(err, cst, "%s:%ld: %s%s", bem_input_name(in),
                               cur->line[ld->with_iv ? failed / 2 : failed],
                               ld->with_iv && failed % 2 ? "instruments: " : "", cerr.msg);
            break;
        }
        for (size_t k = 0; k < cur->added; k++) {
            ds->sums[cur->base + k] = cur->out[k];
            if (ld->with_iv) ds->iv[cur->base + k] = cur->iv[k];
        }
        if (progress && cur->added) progress(progress_ctx, cur->base + cur->added);
        if (!more) {
            st = cur->st;
            break;
        }
        load_batch *t = cur;
        cur = next;
        next = t;
    }
    for (int k = 0; k < 2; k++) {
        bem_wingbeat_batch_free(&bb[k].wb);
        free(bb[k].line);
        free(bb[k].out);
        free(bb[k].iv);
    }
    return st;
}

/* Every row with its kinematics kept in set, and no sums. */
static bem_status load_kinematics(loader *ld, bem_input *in, bem_wingbeat_set *set,
                                  bem_error *err)
{
    for (;;) {
        bem_row row;
        int got;
        bem_status st = bem_input_next(in, &row, &got, err);
        if (st != BEM_OK || !got) return st;
        if (!bem_wingbeat_set_push(set, &row.wb))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory after %zu rows",
                                 bem_input_name(in), ld->ds->n);
        st = add_row(ld, in, &row, NULL, err);
        if (st != BEM_OK) return st;
    }
}

/* ds->prev from the keys: wingbeat w - 1 of the same sequence. */
static bem_status link_previous(loader *ld, bem_error *err)
{
    bem_dataset *ds = ld->ds;
    ds->prev = malloc((ds->n ? ds->n : 1) * sizeof *ds->prev);
    if (!ds->prev) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu rows", ds->n);
    for (size_t i = 0; i < ds->n; i++) {
        ds->prev[i] = -1;
        if (ds->wingbeat[i] == LONG_MIN) continue;
        const long w = ds->wingbeat[i] - 1;
        size_t j = hash_key(ds->sequence[i], w) & (ld->keys.cap - 1);
        for (; ld->keys.slots[j].key; j = (j + 1) & (ld->keys.cap - 1))
            if (ld->keys.slots[j].num == w && strcmp(ld->keys.slots[j].key, ds->sequence[i]) == 0) {
                ds->prev[i] = ld->keys.slots[j].value;
                break;
            }
    }
    return BEM_OK;
}

/* bem_dataset_load (instruments 1) and bem_dataset_load_no_iv (0), or with
 * set bem_dataset_load_kinematics. */
static bem_status load(const char *path, bem_engine *engine, int instruments,
                       bem_wingbeat_set *set, bem_log_fn warn, void *warn_ctx,
                       bem_progress_fn progress, void *progress_ctx, bem_dataset *ds,
                       bem_error *err)
{
    memset(ds, 0, sizeof *ds);
    if (set) memset(set, 0, sizeof *set);
    loader ld = {.ds = ds, .no_sums = set != NULL};
    bem_status st = BEM_OK;
    bem_input *in = bem_input_open(path, warn, warn_ctx, err);
    if (!in) return err ? err->code : BEM_ERR_IO;
    ds->kind = bem_input_kind_of(in);
    if (engine) bem_input_select_wings(in, engine);
    ds->pool = calloc(1, sizeof *ds->pool);
    ds->n_extra = bem_input_extra_count(in);
    ds->extra_name = calloc(ds->n_extra ? ds->n_extra : 1, sizeof *ds->extra_name);
    if (!ds->pool || !ds->extra_name) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_input_name(in));
        goto done;
    }
    for (size_t j = 0; j < ds->n_extra; j++)
        if (!(ds->extra_name[j] = pool_strdup(ds->pool, bem_input_extra_name(in, j)))) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_input_name(in));
            goto done;
        }
    if (set && ds->kind != BEM_INPUT_WINGBEATS) {
        st = bem_error_set(err, BEM_ERR_FORMAT,
                           "%s: a sums table carries no kinematics; this analysis needs the "
                           "wingbeat table it was computed from",
                           bem_input_name(in));
        goto done;
    }
    if (!set && ds->kind == BEM_INPUT_WINGBEATS && !engine) {
        st = bem_error_set(err, BEM_ERR_RANGE, "%s: a wingbeat table needs a blade-element engine",
                           bem_input_name(in));
        goto done;
    }
    ld.with_iv = instruments && !set && (ds->kind == BEM_INPUT_WINGBEATS || bem_input_has_iv(in));
    if (set)
        st = load_kinematics(&ld, in, set, err);
    else if (ds->kind == BEM_INPUT_WINGBEATS)
        st = load_wingbeats(&ld, in, engine, progress, progress_ctx, err);
    else
        st = load_sums(&ld, in, progress, progress_ctx, err);
    if (st == BEM_OK && ds->n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: no data rows after the header",
                           bem_input_name(in), bem_input_line(in));
    if (st == BEM_OK) st = link_previous(&ld, err);
done:
    BEM_FREE(ld.line, ld.seqs.slots, ld.insects.slots, ld.keys.slots);
    bem_input_close(in);
    if (set && st != BEM_OK) bem_wingbeat_set_free(set);
    if (st != BEM_OK) bem_dataset_free(ds);
    return st;
}

bem_status bem_dataset_load(const char *path, bem_engine *engine, bem_log_fn warn, void *warn_ctx,
                            bem_progress_fn progress, void *progress_ctx, bem_dataset *ds,
                            bem_error *err)
{
    return load(path, engine, 1, NULL, warn, warn_ctx, progress, progress_ctx, ds, err);
}

bem_status bem_dataset_load_no_iv(const char *path, bem_engine *engine, bem_log_fn warn,
                                  void *warn_ctx, bem_progress_fn progress, void *progress_ctx,
                                  bem_dataset *ds, bem_error *err)
{
    return load(path, engine, 0, NULL, warn, warn_ctx, progress, progress_ctx, ds, err);
}

bem_status bem_dataset_load_kinematics(const char *path, bem_log_fn warn, void *warn_ctx,
                                       bem_dataset *ds, bem_wingbeat_set *set, bem_error *err)
{
    return load(path, NULL, 0, set, warn, warn_ctx, NULL, NULL, ds, err);
}

void bem_dataset_free(bem_dataset *ds)
{
    if (!ds) return;
    BEM_FREE(ds->sums, ds->iv, ds->prev, (void *)ds->insect, (void *)ds->sequence, ds->wingbeat,
             ds->seq_id, ds->insect_id, (void *)ds->extra_name, (void *)ds->extra, ds->moment_row);
    pool_free(ds->pool);
    memset(ds, 0, sizeof *ds);
}

long bem_dataset_sequence(const bem_dataset *ds, const char *name)
{
    for (size_t i = 0; i < ds->n; i++)
        if (strcmp(ds->sequence[i], name) == 0) return ds->seq_id[i];
    return -1;
}

int bem_dataset_alloc_rows(bem_dataset *ds, size_t n, unsigned with)
{
    ds->n = n;
    ds->sums = malloc(n * sizeof *ds->sums);
    ds->wingbeat = malloc(n * sizeof *ds->wingbeat);
    ds->seq_id = malloc(n * sizeof *ds->seq_id);
    ds->insect_id = malloc(n * sizeof *ds->insect_id);
    int ok = ds->sums && ds->wingbeat && ds->seq_id && ds->insect_id;
    if (with & BEM_ROWS_NAMES) {
        ds->insect = malloc(n * sizeof *ds->insect);
        ds->sequence = malloc(n * sizeof *ds->sequence);
        ok = ok && ds->insect && ds->sequence;
    }
    if (with & BEM_ROWS_IV) {
        ds->iv = malloc(n * sizeof *ds->iv);
        ds->prev = malloc(n * sizeof *ds->prev);
        ok = ok && ds->iv && ds->prev;
    }
    if (with & BEM_ROWS_MOMENTS) ok = ok && (ds->moment_row = calloc(n ? n : 1, 1));
    return ok;
}
