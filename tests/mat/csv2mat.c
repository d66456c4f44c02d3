/*
 * Test helper: a CSV table written as a MATLAB MAT-file through libmatio,
 * one variable per column (numbers as n x 1 double vectors, text as n x 1
 * cell arrays of char rows), so that the .mat path of every reader can be
 * checked against the CSV it came from.
 *
 * Usage: csv2mat IN.csv OUT.mat [v5|v5z|v73] [char]
 *   v5: uncompressed (default); v5z: compressed (MATLAB v7); v73: HDF5.
 *   char: text as n x L char matrices (rows padded with blanks) instead of
 *   cell arrays; short: the last column one element short (a bad file);
 *   struct, sparse: one more variable, a 1 x 1 struct 'meta' or a sparse
 *   2^20 x 1 'big' of one nonzero (well-formed, but not a column).
 */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <matio.h>

#include "bemfit/core/numbers.h"
#include "bemfit/io/csv.h"

static void free_table(char **name, char ***text, size_t ncol, size_t n)
{
    for (size_t k = 0; k < ncol; k++) {
        for (size_t i = 0; i < n; i++) free(text[k][i]);
        free(text[k]);
        free(name[k]);
    }
    free(text);
    free(name);
}

/* The struct or sparse variable of the extra modes; 1 on success. */
static int write_extra(mat_t *mat, const char *mode, enum matio_compression z)
{
    matvar_t *v;
    if (strcmp(mode, "struct") == 0) {
        const char *fields[] = {"note"};
        size_t one[2] = {1, 1}, d[2] = {1, 5};
        v = Mat_VarCreateStruct("meta", 2, one, fields, 1);
        matvar_t *f = Mat_VarCreate(NULL, MAT_C_CHAR, MAT_T_UTF8, 2, d, "hover", MAT_F_DONT_COPY_DATA);
        if (v && f) Mat_VarSetStructFieldByName(v, "note", 0, f);
    } else {
        static mat_uint32_t ir[1] = {7}, jc[2] = {0, 1};
        static double data[1] = {1.5};
        mat_sparse_t sp = {.nzmax = 1, .ir = ir, .nir = 1, .jc = jc, .njc = 2, .ndata = 1, .data = data};
        size_t d[2] = {1 << 20, 1};
        v = Mat_VarCreate("big", MAT_C_SPARSE, MAT_T_DOUBLE, 2, d, &sp, MAT_F_DONT_COPY_DATA);
    }
    const int ok = v && Mat_VarWrite(mat, v, z) == 0;
    Mat_VarFree(v);
    return ok;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: csv2mat IN.csv OUT.mat [v5|v5z|v73]\n");
        return 2;
    }
    const char *ver = argc > 3 ? argv[3] : "v5";
    const int as_char = argc > 4 && strcmp(argv[4], "char") == 0;
    const int short_last = argc > 4 && strcmp(argv[4], "short") == 0;
    const char *extra = argc > 4 && (strcmp(argv[4], "struct") == 0 || strcmp(argv[4], "sparse") == 0)
                            ? argv[4]
                            : NULL;
    bem_error err = {0};
    bem_csv *c = bem_csv_open(argv[1], &err);
    int got = 0;
    if (!c || bem_csv_next(c, &got, &err) != BEM_OK || !got) {
        fprintf(stderr, "csv2mat: %s\n", err.msg);
        return 1;
    }
    const size_t ncol = bem_csv_nfields(c);
    char **name = calloc(ncol, sizeof *name);
    for (size_t k = 0; k < ncol; k++) name[k] = strdup(bem_csv_field(c, k, NULL));
    size_t n = 0, cap = 1024;
    char ***text = calloc(ncol, sizeof *text);
    for (size_t k = 0; k < ncol; k++) text[k] = malloc(cap * sizeof **text);
    while (bem_csv_next(c, &got, &err) == BEM_OK && got) {
        if (n == cap) {
            cap *= 2;
            for (size_t k = 0; k < ncol; k++) text[k] = realloc(text[k], cap * sizeof **text);
        }
        for (size_t k = 0; k < ncol; k++)
            text[k][n] = strdup(k < bem_csv_nfields(c) ? bem_csv_field(c, k, NULL) : "");
        n++;
    }
    bem_csv_close(c);
    mat_t *mat = Mat_CreateVer(argv[2], NULL, strcmp(ver, "v73") == 0 ? MAT_FT_MAT73 : MAT_FT_MAT5);
    if (!mat) {
        fprintf(stderr, "csv2mat: cannot create %s\n", argv[2]);
        free_table(name, text, ncol, n);
        return 1;
    }
    const enum matio_compression z = strcmp(ver, "v5z") == 0 ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
    size_t dims[2] = {n, 1};
    double *num = malloc((n ? n : 1) * sizeof *num);
    for (size_t k = 0; k < ncol; k++) {
        int numeric = 1;
        for (size_t i = 0; i < n && numeric; i++) {
            const size_t len = strlen(text[k][i]);
            if (len == 0 || strcasecmp(text[k][i], "nan") == 0) num[i] = NAN;
            else numeric = bem_parse_double(text[k][i], len, &num[i]) == BEM_OK;
        }
        matvar_t *v;
        if (numeric) {
            size_t d[2] = {n - (short_last && k + 1 == ncol && n > 1), 1};
            v = Mat_VarCreate(name[k], MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d, num, 0);
        } else if (as_char) {
            size_t w = 1;
            for (size_t i = 0; i < n; i++)
                if (strlen(text[k][i]) > w) w = strlen(text[k][i]);
            char *cm = malloc(n * w + 1);
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < w; j++)
                    cm[j * n + i] = j < strlen(text[k][i]) ? text[k][i][j] : ' ';
            size_t d[2] = {n, w};
            v = Mat_VarCreate(name[k], MAT_C_CHAR, MAT_T_UTF8, 2, d, cm, 0);
            if (v && Mat_VarWrite(mat, v, z) == 0) {
                Mat_VarFree(v);
                free(cm);
                continue;
            }
        } else {
            v = Mat_VarCreate(name[k], MAT_C_CELL, MAT_T_CELL, 2, dims, NULL, 0);
            for (size_t i = 0; i < n; i++) {
                size_t d[2] = {1, strlen(text[k][i])};
                matvar_t *e = Mat_VarCreate(NULL, MAT_C_CHAR, MAT_T_UTF8, 2, d, text[k][i], 0);
                Mat_VarSetCell(v, (int)i, e);
            }
        }
        if (!v || Mat_VarWrite(mat, v, z) != 0) {
            fprintf(stderr, "csv2mat: cannot write variable %s\n", name[k]);
            Mat_Close(mat);
            free(num);
            free_table(name, text, ncol, n);
            return 1;
        }
        Mat_VarFree(v); /* frees the cells, not the text they point to (created with 0) */
    }
    const int extra_ok = !extra || write_extra(mat, extra, z);
    Mat_Close(mat);
    if (!extra_ok) fprintf(stderr, "csv2mat: cannot write the %s variable\n", extra);
    free(num);
    free_table(name, text, ncol, n);
    return extra_ok ? 0 : 1;
}
