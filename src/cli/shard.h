/*
 * Sharded runs (`--shard K/N`, groups.h) and their merge (cmd_merge.c): a
 * command of many independent items (replicates, draws) computes every
 * item into a record of numbers, then prints what the records give. With
 * --shard it computes only its part's items (core/shard.h) and writes them
 * as a part file (io/part.h) to standard output; `bemfit merge` re-runs the
 * command line the parts carry with every part's records instead, so that
 * the whole run and the merge print from the same records through the same
 * code, bitwise alike.
 */
#ifndef BEMFIT_CLI_SHARD_H
#define BEMFIT_CLI_SHARD_H

#include <stddef.h>

#include "bemfit/core/shard.h"
#include "bemfit/io/part.h"

/* What merge hands the command it re-runs: every item's record, in order. */
typedef struct {
    const char *first;    /* the first part's file, for messages */
    const bem_part *ref;  /* its header: the inputs' identity and the columns */
    size_t total;
    double *rec;          /* total x ref->n_cols */
} cli_merged;

/* A shardable command's items. */
typedef struct {
    const char *cmd;
    int partial;          /* --shard was given: write a part, print nothing else */
    bem_shard shard;
    size_t total;
    size_t lo, hi;        /* the items this run computes; none when merged */
    size_t first;         /* the first item rec holds */
    int n_cols;
    double *rec;          /* the records of items first.. (n_cols each) */
    int owned;            /* rec is this struct's */
    bem_part part;        /* the part's header (partial) */
} cli_items;

/* Begin a run of total items with records of n_cols numbers named by
 * columns (comma-separated): the shard's items, or (m not NULL) the merged
 * records after checking that they were made with these columns and from
 * the same input files (sizes and CRC-32 now against the parts'). A sharded
 * run needs every input as a file. argv is the command's (argv[0] its
 * name). CLI_OK, or the exit status after printing the error. */
int cli_items_begin(const char *cmd, const bem_shard *s, const cli_merged *m, int argc,
                    char **argv, size_t total, int n_cols, const char *columns, cli_items *it);

/* The record of item i (first <= i < first + items held). */
static inline double *cli_item(const cli_items *it, size_t i)
{
    return it->rec + (i - it->first) * (size_t)it->n_cols;
}

/* The part, to standard output. CLI_OK or CLI_DATA after the message. */
int cli_items_write_part(cli_items *it);
void cli_items_free(cli_items *it);

#endif
