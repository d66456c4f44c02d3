/*
 * The part file of a sharded run (`--shard K/N`, docs/FORMAT.md "Part
 * file"): what shard K of N of a command computed, one record of numbers
 * per item (replicate, draw, sequence), with what `bemfit merge` needs to
 * refuse parts of different runs: the command, its options, the identity of
 * its input files (size and CRC-32) and the record's columns. The writer
 * never opens files (bytes go to a bem_write_fn); the reader parses a
 * buffer, with a located message for every bad line.
 *
 * Ownership: bem_part_parse fills a caller's struct that bem_part_free
 * releases (also after an error, and a zeroed one).
 */
#ifndef BEMFIT_IO_PART_H
#define BEMFIT_IO_PART_H

#include <stddef.h>
#include <stdint.h>

#include "bemfit/core/error.h"
#include "bemfit/core/shard.h"
#include "bemfit/io/table_write.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_PART_VERSION 1
#define BEM_PART_MAGIC "bemfit-part"
#define BEM_PART_MAX_COLS 64
/* More items than this is no run bemfit makes (--draws is at most 10^7). */
#define BEM_PART_MAX_ITEMS 100000000L

/* An input file of the run, as the command named it. */
typedef struct {
    char *path;
    uint64_t size;
    uint32_t crc;   /* CRC-32 (zlib's) of its bytes */
} bem_part_input;

/* The lines a header field was read from, for merge's messages. */
typedef enum {
    BEM_PART_L_COMMAND,
    BEM_PART_L_SHARD,
    BEM_PART_L_ITEMS,
    BEM_PART_L_ARGS,
    BEM_PART_L_INPUTS,
    BEM_PART_L_COLUMNS,
    BEM_PART_L_COUNT
} bem_part_line;

typedef struct {
    char *command;
    bem_shard shard;          /* 1 <= k <= n */
    size_t total;             /* items of the whole run */
    char **args;              /* the command's arguments, --shard left out */
    int n_args;
    bem_part_input *inputs;
    int n_inputs;
    char *columns;            /* the record's column names, comma-separated */
    int n_cols;
    size_t lo, hi;            /* its items: bem_shard_range(total, shard) */
    double *rec;              /* (hi - lo) x n_cols, item lo first */
    long line[BEM_PART_L_COUNT];
} bem_part;

/* Write p (its lo, hi are taken from total and shard; rec holds those
 * items). BEM_ERR_RANGE when an argument or a path holds a newline (the
 * format is one per line), BEM_ERR_IO when write fails. */
bem_status bem_part_write(const bem_part *p, bem_write_fn write, void *ctx, bem_error *err);

/* Parse the part file named name from buf[0..len): the header, then exactly
 * items lo..hi-1 in order, each with n_cols numbers, then "end" (a
 * truncated part is an error). */
bem_status bem_part_parse(const char *name, const char *buf, size_t len, bem_part *p,
                          bem_error *err);

/* Read and parse the file at path. */
bem_status bem_part_load(const char *path, bem_part *p, bem_error *err);

void bem_part_free(bem_part *p);

#ifdef __cplusplus
}
#endif
#endif
