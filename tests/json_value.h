/* A strict JSON reader (RFC 8259) for the test tools: json_check validates
 * bemfit's outputs with it, and tests/fuzz/fuzz_json.c fuzzes it. */
#ifndef BEMFIT_TESTS_JSON_VALUE_H
#define BEMFIT_TESTS_JSON_VALUE_H

#include <stddef.h>

typedef enum { JSON_NULL, JSON_BOOL, JSON_NUMBER, JSON_STRING, JSON_ARRAY, JSON_OBJECT } json_kind;

typedef struct json_value {
    json_kind kind;
    int boolean;
    double number;
    char *string;            /* JSON_STRING, UTF-8, NUL-terminated (a \u0000 ends it) */
    size_t n;                /* JSON_ARRAY, JSON_OBJECT: members */
    struct json_value *item; /* their values */
    char **key;              /* JSON_OBJECT: their keys */
} json_value;

/* The one JSON value of text[0..len) (whitespace around it allowed), or
 * NULL with why set: what was expected and at which byte. */
json_value *json_parse(const char *text, size_t len, char *why, size_t why_size);
json_value *json_read_file(const char *path, char *why, size_t why_size); /* "-": stdin */
void json_free(json_value *v);
/* The member of object v named key, or NULL (also when v is no object). */
const json_value *json_get(const json_value *v, const char *key);

#endif
