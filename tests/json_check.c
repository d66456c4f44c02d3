/* json_check: validates bemfit's JSON outputs against docs/json-schema.json,
 * so that the test suite needs no JSON Schema package (the README's first
 * command installs none). It reads the subset of JSON Schema that file uses:
 * $ref to "#/$defs/NAME", type (a name or a list), properties, required,
 * additionalProperties (false or a schema), items, enum (of strings),
 * minItems and maxItems.
 *
 * Usage: json_check SCHEMA DEF FILE...   (DEF: a name under $defs; "-": stdin)
 * Exit 0 when every FILE is one JSON value valid against $defs/DEF; else
 * prints FILE: /json/pointer: what was expected, and exits 1. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_value.h"

static const json_value *defs;
static const char *file;
static int errors;

static void report(const char *path, const char *what)
{
    if (errors++ < 20) fprintf(stderr, "%s: %s: %s\n", file, *path ? path : "/", what);
}

static const char *type_of(const json_value *v)
{
    switch (v->kind) {
    case JSON_NULL: return "null";
    case JSON_BOOL: return "boolean";
    case JSON_NUMBER: return "number";
    case JSON_STRING: return "string";
    case JSON_ARRAY: return "array";
    default: return "object";
    }
}

static int type_is(const json_value *v, const char *t)
{
    if (!strcmp(t, "integer"))
        return v->kind == JSON_NUMBER && v->number == (double)(long long)v->number;
    return !strcmp(t, type_of(v));
}

static int validate(const json_value *v, const json_value *s, const char *path);

static int check_type(const json_value *v, const json_value *t, const char *path)
{
    if (t->kind == JSON_STRING) {
        if (type_is(v, t->string)) return 1;
    } else {
        for (size_t k = 0; k < t->n; k++)
            if (t->item[k].kind == JSON_STRING && type_is(v, t->item[k].string)) return 1;
    }
    char msg[160];
    snprintf(msg, sizeof msg, "a value of type %s where the schema allows %s", type_of(v),
             t->kind == JSON_STRING ? t->string : "other types");
    report(path, msg);
    return 0;
}

static int check_object(const json_value *v, const json_value *s, const char *path)
{
    const json_value *props = json_get(s, "properties"), *req = json_get(s, "required");
    const json_value *extra = json_get(s, "additionalProperties");
    int ok = 1;
    char sub[1024];
    for (size_t k = 0; req && k < req->n; k++)
        if (!json_get(v, req->item[k].string)) {
            snprintf(sub, sizeof sub, "required key \"%s\" missing", req->item[k].string);
            report(path, sub);
            ok = 0;
        }
    for (size_t k = 0; k < v->n; k++) {
        snprintf(sub, sizeof sub, "%s/%s", path, v->key[k]);
        const json_value *ps = props ? json_get(props, v->key[k]) : NULL;
        if (ps) {
            ok &= validate(&v->item[k], ps, sub);
        } else if (extra && extra->kind == JSON_BOOL && !extra->boolean) {
            report(sub, "a key the schema does not know (docs/json.md)");
            ok = 0;
        } else if (extra && extra->kind == JSON_OBJECT) {
            ok &= validate(&v->item[k], extra, sub);
        }
    }
    return ok;
}

static int check_array(const json_value *v, const json_value *s, const char *path)
{
    const json_value *items = json_get(s, "items"), *lo = json_get(s, "minItems"),
                     *hi = json_get(s, "maxItems");
    int ok = 1;
    if ((lo && (double)v->n < lo->number) || (hi && (double)v->n > hi->number)) {
        report(path, "an array of the wrong length");
        ok = 0;
    }
    char sub[1024];
    for (size_t k = 0; items && k < v->n; k++) {
        snprintf(sub, sizeof sub, "%s/%zu", path, k);
        ok &= validate(&v->item[k], items, sub);
    }
    return ok;
}

static int validate(const json_value *v, const json_value *s, const char *path)
{
    const json_value *ref = json_get(s, "$ref");
    if (ref) {
        const char *pre = "#/$defs/";
        const json_value *d = ref->kind == JSON_STRING && !strncmp(ref->string, pre, strlen(pre))
                                  ? json_get(defs, ref->string + strlen(pre))
                                  : NULL;
        if (!d) {
            report(path, "the schema refers to a definition it lacks (schema bug)");
            return 0;
        }
        return validate(v, d, path);
    }
    const json_value *t = json_get(s, "type"), *en = json_get(s, "enum");
    if (t && !check_type(v, t, path)) return 0;
    if (en) {
        int found = 0;
        for (size_t k = 0; k < en->n; k++)
            found |= v->kind == JSON_STRING && !strcmp(en->item[k].string, v->string);
        if (!found) {
            report(path, "a string not among the schema's values");
            return 0;
        }
    }
    if (v->kind == JSON_OBJECT) return check_object(v, s, path);
    if (v->kind == JSON_ARRAY) return check_array(v, s, path);
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: json_check SCHEMA DEF FILE...\n");
        return 2;
    }
    char why[256];
    json_value *schema = json_read_file(argv[1], why, sizeof why);
    if (!schema) {
        fprintf(stderr, "%s: %s\n", argv[1], why);
        return 2;
    }
    defs = json_get(schema, "$defs");
    const json_value *def = defs ? json_get(defs, argv[2]) : NULL;
    int rc = 0;
    if (!def) {
        fprintf(stderr, "%s: no $defs/%s\n", argv[1], argv[2]);
        rc = 2;
    }
    for (int k = 3; !rc && k < argc; k++) {
        file = argv[k];
        json_value *v = json_read_file(argv[k], why, sizeof why);
        if (!v) {
            fprintf(stderr, "%s: not JSON: %s\n", argv[k], why);
            rc = 1;
            continue;
        }
        errors = 0;
        if (!validate(v, def, "")) rc = 1;
        json_free(v);
    }
    json_free(schema);
    return rc;
}
