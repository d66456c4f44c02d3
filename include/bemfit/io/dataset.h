/*
 * A data set in memory: the blade-element sums of every wingbeat with its
 * ids, ready for fitting (MODEL.md §7). Loaded from a wingbeat table (the
 * sums are computed with an engine) or from a sums table.
 *
 * Ownership: bem_dataset_load fills a caller-provided struct; release it with
 * bem_dataset_free, which accepts a zeroed struct.
 */
#ifndef BEMFIT_DATASET_H
#define BEMFIT_DATASET_H

#include <stddef.h>
#include "bemfit/engine/blade.h"
#include "bemfit/io/table.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bem_pool bem_pool; /* string storage, internal */

typedef struct {
    size_t n;                 /* wingbeats */
    bem_sums *sums;           /* n; NULL from bem_dataset_load_kinematics */
    bem_sums *iv;             /* n: the sums of each wingbeat with its body translation
                               * frozen at its start (bem_wingbeat_frozen), the
                               * instruments of the corrected fit (docs/statistics.md);
                               * NULL for a sums table, which has no kinematics */
    long *prev;               /* n: the row of wingbeat number w - 1 of the same sequence,
                               * -1 when there is none (a sequence's first, or a gap) */
    const char **insect;      /* n */
    const char **sequence;    /* n */
    long *wingbeat;           /* n */
    int *seq_id;              /* n: index of the sequence, 0..n_seq-1, in order of appearance */
    int *insect_id;           /* n: index of the insect, 0..n_insect-1 */
    size_t n_seq, n_insect;
    size_t n_extra;           /* carried-through columns */
    const char **extra_name;  /* n_extra */
    const char **extra;       /* n x n_extra, row-major */
    bem_input_kind kind;      /* what the file was */
    unsigned char *moment_row;/* n: 1 for a moment row of a time-resolved fit with moments
                               * (io/steps.h), 0 for a force row; NULL: forces only */
    bem_pool *pool;
} bem_dataset;

/* Progress: called now and then with the rows done so far. May be NULL. */
typedef void (*bem_progress_fn)(void *ctx, size_t done);

/* Load path. For a wingbeat table the sums are computed with engine (which
 * may be NULL only for sums tables), on its options.threads threads while
 * the next rows are read; the result does not depend on the thread count.
 * Duplicate (sequence, wingbeat) keys are an error. */
bem_status bem_dataset_load(const char *path, bem_engine *engine, bem_log_fn warn, void *warn_ctx,
                            bem_progress_fn progress, void *progress_ctx, bem_dataset *ds,
                            bem_error *err);
/* bem_dataset_load without the instruments (ds->iv stays NULL), for an
 * estimator that does not use them (least squares): a wingbeat table then
 * costs one engine sweep per wingbeat instead of the instruments' pair, a
 * quarter less. The sums are bitwise bem_dataset_load's. */
bem_status bem_dataset_load_no_iv(const char *path, bem_engine *engine, bem_log_fn warn,
                                  void *warn_ctx, bem_progress_fn progress, void *progress_ctx,
                                  bem_dataset *ds, bem_error *err);
void bem_dataset_free(bem_dataset *ds);

/* The index (seq_id) of the flight sequence named name, or -1 when there is
 * none. */
long bem_dataset_sequence(const bem_dataset *ds, const char *name);

/* The row arrays of a data set built in memory rather than loaded: sums,
 * wingbeat, seq_id and insect_id for n rows, with the insect and sequence
 * names (BEM_ROWS_NAMES) and the instruments and predecessors, iv and prev
 * (BEM_ROWS_IV), and the marks of moment rows, zeroed (BEM_ROWS_MOMENTS).
 * Sets ds->n; the other arrays are uninitialised. Returns 0 out of memory
 * (what was allocated is released by bem_dataset_free). */
enum { BEM_ROWS_NAMES = 1, BEM_ROWS_IV = 2, BEM_ROWS_MOMENTS = 4 };
int bem_dataset_alloc_rows(bem_dataset *ds, size_t n, unsigned with);


#ifdef __cplusplus
}
#endif
#endif
