/* CSV fields and JSON as the outputs write them (output.c). */
#ifndef BEMFIT_CLI_OUTPUT_H
#define BEMFIT_CLI_OUTPUT_H

#include <stdio.h>

/* CSV output: numbers that read back exactly, text quoted when needed. */
void cli_csv_num(FILE *fp, double v);
void cli_csv_text(FILE *fp, const char *s);

/* Minimal JSON writer with correct escaping; NaN and infinities become null. */
typedef struct {
    FILE *fp;
    int depth;
    int first[32];
    char closer[32];
} cli_json;

void cli_json_begin(cli_json *j, FILE *fp);
void cli_json_end(cli_json *j);
void cli_json_object(cli_json *j, const char *key); /* key NULL inside arrays */
void cli_json_array(cli_json *j, const char *key);
void cli_json_close(cli_json *j);
void cli_json_num(cli_json *j, const char *key, double v);
void cli_json_int(cli_json *j, const char *key, long v);
void cli_json_bool(cli_json *j, const char *key, int v);
void cli_json_str(cli_json *j, const char *key, const char *v);

#endif
