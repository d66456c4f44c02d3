/* User expressions for model terms (expr.h): parsed once into a program
 * for a small stack machine, evaluated per element and time step. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/expr.h"
#include "bemfit/core/quote.h"

#define MAX_STACK 64
/* Recursive descent spends a few stack frames per level of nesting
 * (parentheses, |...|, calls, ^ and ?: chains): a bound keeps a hostile
 * argument from overflowing the C stack, far above any real term. */
#define MAX_NEST 100
/* Every operation runs per element and time step of every wingbeat: a
 * program longer than this would take hours on a real data set. */
#define MAX_CODE 4096

typedef enum {
    OP_CONST, OP_VAR_S, OP_VAR_V,
    OP_NEG_S, OP_NEG_V,
    OP_ADD_S, OP_ADD_V, OP_SUB_S, OP_SUB_V,
    OP_MUL_S, OP_MUL_SV, OP_MUL_VS, OP_DIV_S, OP_DIV_VS, OP_POW,
    OP_LT, OP_LE, OP_GT, OP_GE, OP_EQ, OP_NE,
    OP_SEL_S, OP_SEL_V, /* c ? a : b (both branches evaluated; no side effects) */
    OP_F1, OP_F2, OP_NORM, OP_DOT, OP_CROSS
} opcode;

typedef enum { F_SQRT, F_EXP, F_LOG, F_SIN, F_COS, F_TAN, F_ATAN, F_ABS, F_SIGN, F_MIN, F_MAX,
               F_ATAN2, F_POW } func_id;

typedef struct {
    opcode op;
    int arg;      /* variable offset or function id */
    double value; /* OP_CONST */
} instr;

struct bem_expr {
    instr *code;
    size_t n, cap;
    bem_expr_type type;
};

/* ---- tokens ---- */

typedef enum { T_END, T_NUM, T_NAME, T_OP } tok_kind;

typedef struct {
    const char *text;
    size_t pos;      /* start of the current token */
    size_t end;      /* end of the current token */
    tok_kind kind;
    char op[3];
    double num;
    const bem_expr_var *vars;
    size_t nvars;
    bem_expr *out;
    int depth, max_depth;
    int nest; /* levels of recursion now open */
    bem_error *err;
    int failed;
} parser;

static int is_name_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
static int is_digit(char c) { return c >= '0' && c <= '9'; }

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void fail(parser *p, size_t at, const char *fmt, ...)
{
    if (p->failed) return;
    p->failed = 1;
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    bem_error_set(p->err, BEM_ERR_FORMAT, "column %zu: %s", at + 1, what);
}

static void next(parser *p)
{
    if (p->failed) { /* the message is set: stop reading, unwind at once */
        p->kind = T_END;
        return;
    }
    const char *s = p->text;
    size_t i = p->end;
    while (s[i] == ' ' || s[i] == '\t') i++;
    p->pos = i;
    if (s[i] == '\0') {
        p->kind = T_END;
        p->end = i;
        return;
    }
    if (is_digit(s[i]) || (s[i] == '.' && is_digit(s[i + 1]))) {
        char *e;
        p->num = strtod(s + i, &e);
        p->kind = T_NUM;
        p->end = (size_t)(e - s);
        if (is_name_start(*e) || *e == '.')
            fail(p, p->end, "malformed number: unexpected '%c'", *e);
        return;
    }
    if (is_name_start(s[i])) {
        size_t j = i;
        while (is_name_start(s[j]) || is_digit(s[j])) j++;
        p->kind = T_NAME;
        p->end = j;
        return;
    }
    static const char *const two[] = {"<=", ">=", "==", "!="};
    for (int k = 0; k < 4; k++)
        if (s[i] == two[k][0] && s[i + 1] == two[k][1]) {
            memcpy(p->op, two[k], 3);
            p->kind = T_OP;
            p->end = i + 2;
            return;
        }
    if (strchr("+-*/^(),?:|<>", s[i])) {
        p->op[0] = s[i];
        p->op[1] = '\0';
        p->kind = T_OP;
        p->end = i + 1;
        return;
    }
    p->kind = T_END;
    p->end = i + 1;
    char shown[BEM_QUOTE_MAX];
    fail(p, i, "unexpected character '%s'", bem_quote(s + i, 1, shown));
}

static int is_op(const parser *p, const char *op) { return p->kind == T_OP && strcmp(p->op, op) == 0; }

static const char *tok_text(const parser *p, char *buf, size_t n)
{
    if (p->kind == T_END) return "the end of the expression";
    size_t len = p->end - p->pos;
    if (len > n - 3) len = n - 3;
    snprintf(buf, n, "'%.*s'", (int)len, p->text + p->pos);
    return buf;
}

static void expect(parser *p, const char *op, const char *what)
{
    if (is_op(p, op)) {
        next(p);
        return;
    }
    char buf[64];
    fail(p, p->pos, "expected %s, got %s", what, tok_text(p, buf, sizeof buf));
}

/* ---- code ---- */

static void emit(parser *p, opcode op, int arg, double value, int stack_delta)
{
    bem_expr *e = p->out;
    if (p->failed) return;
    if (e->n == MAX_CODE) {
        fail(p, p->pos, "expression too long: more than %d operations", MAX_CODE);
        return;
    }
    if (!bem_grow(&e->code, &e->cap, e->n + 1, sizeof *e->code, 32)) {
        p->failed = 1;
        bem_error_set(p->err, BEM_ERR_NOMEM, "out of memory compiling an expression");
        return;
    }

    e->code[e->n++] = (instr){op, arg, value};
    p->depth += stack_delta;
    if (p->depth > p->max_depth) p->max_depth = p->depth;
}

typedef bem_expr_type type;

/* One more level of recursion, or 0 (and a failure) past MAX_NEST. */
static int enter(parser *p)
{
    if (++p->nest <= MAX_NEST && !p->failed) return 1;
    if (p->failed) return 0;
    fail(p, p->pos, "expression nested more than %d levels deep", MAX_NEST);
    return 0;
}


static type parse_expr(parser *p);

static const struct {
    const char *name;
    int nargs;
    func_id id;
} funcs[] = {
    {"sqrt", 1, F_SQRT}, {"exp", 1, F_EXP}, {"log", 1, F_LOG},     {"sin", 1, F_SIN},
    {"cos", 1, F_COS},   {"tan", 1, F_TAN}, {"atan", 1, F_ATAN},   {"abs", 1, F_ABS},
    {"sign", 1, F_SIGN}, {"min", 2, F_MIN}, {"max", 2, F_MAX},     {"atan2", 2, F_ATAN2},
    {"pow", 2, F_POW},
};

static void need(parser *p, type got, type want, size_t at, const char *where)
{
    if (got != want)
        fail(p, at, want == BEM_EXPR_SCALAR ? "%s needs a scalar, got a vector"
                                            : "%s needs a vector, got a scalar", where);
}

static type parse_call(parser *p, const char *name, size_t len, size_t at)
{
    char fname[32];
    snprintf(fname, sizeof fname, "%.*s", (int)(len < 31 ? len : 31), name);
    next(p); /* '(' */
    type args[3];
    size_t arg_at[3];
    int n = 0;
    if (!is_op(p, ")"))
        for (;;) {
            if (n == 3) {
                fail(p, p->pos, "too many arguments to %s()", fname);
                return BEM_EXPR_SCALAR;
            }
            arg_at[n] = p->pos;
            args[n++] = parse_expr(p);
            if (!is_op(p, ",")) break;
            next(p);
        }
    expect(p, ")", "',' or ')'");
    if (p->failed) return BEM_EXPR_SCALAR;
    const int vector_fn = !strcmp(fname, "norm") + 2 * !strcmp(fname, "dot") + 3 * !strcmp(fname, "cross");
    if (!strcmp(fname, "if")) {
        if (n != 3) fail(p, at, "if() takes 3 arguments (condition, then, else)");
        need(p, args[0], BEM_EXPR_SCALAR, arg_at[0], "the condition of if()");
        if (args[1] != args[2]) fail(p, arg_at[2], "the two branches of if() differ in type");
        emit(p, args[1] == BEM_EXPR_SCALAR ? OP_SEL_S : OP_SEL_V, 0, 0, -2);
        return args[1];
    }
    if (vector_fn) {
        const int want = vector_fn == 1 ? 1 : 2;
        if (n != want) fail(p, at, "%s() takes %s", fname, want == 1 ? "1 argument" : "2 arguments");
        for (int k = 0; k < n; k++) need(p, args[k], BEM_EXPR_VECTOR, arg_at[k], "this argument");
        emit(p, vector_fn == 1 ? OP_NORM : vector_fn == 2 ? OP_DOT : OP_CROSS, 0, 0, 1 - want);
        return vector_fn == 3 ? BEM_EXPR_VECTOR : BEM_EXPR_SCALAR;
    }
    for (size_t k = 0; k < sizeof funcs / sizeof funcs[0]; k++)
        if (!strcmp(funcs[k].name, fname)) {
            if (n != funcs[k].nargs)
                fail(p, at, "%s() takes %s", fname, funcs[k].nargs == 1 ? "1 argument" : "2 arguments");
            for (int j = 0; j < n; j++) need(p, args[j], BEM_EXPR_SCALAR, arg_at[j], "this argument");
            emit(p, n == 1 ? OP_F1 : OP_F2, (int)funcs[k].id, 0, 1 - n);
            return BEM_EXPR_SCALAR;
        }
    fail(p, at, "unknown function '%s()'", fname);
    return BEM_EXPR_SCALAR;
}

static type parse_primary(parser *p)
{
    char buf[64];
    size_t at = p->pos;
    if (p->kind == T_NUM) {
        emit(p, OP_CONST, 0, p->num, 1);
        next(p);
        return BEM_EXPR_SCALAR;
    }
    if (p->kind == T_NAME) {
        const char *name = p->text + p->pos;
        size_t len = p->end - p->pos;
        next(p);
        if (is_op(p, "(")) return parse_call(p, name, len, at);
        for (size_t k = 0; k < p->nvars; k++)
            if (strlen(p->vars[k].name) == len && !strncmp(p->vars[k].name, name, len)) {
                int vec = p->vars[k].type == BEM_EXPR_VECTOR;
                emit(p, vec ? OP_VAR_V : OP_VAR_S, (int)p->vars[k].offset, 0, 1);
                return p->vars[k].type;
            }
        const char *best = NULL;
        size_t best_d = 3;
        for (size_t k = 0; k < p->nvars; k++) {
            size_t d = bem_edit_distance(name, len, p->vars[k].name, 0);
            if (d < best_d) best_d = d, best = p->vars[k].name;
        }
        char nm[64];
        snprintf(nm, sizeof nm, "%.*s", (int)(len < 60 ? len : 60), name);
        if (best) fail(p, at, "unknown variable '%s' (did you mean '%s'?)", nm, best);
        else fail(p, at, "unknown variable '%s'", nm);
        return BEM_EXPR_SCALAR;
    }
    if (is_op(p, "(")) {
        next(p);
        type t = parse_expr(p);
        expect(p, ")", "')'");
        return t;
    }
    if (is_op(p, "|")) {
        next(p);
        type t = parse_expr(p);
        expect(p, "|", "a closing '|'");
        if (t == BEM_EXPR_SCALAR) emit(p, OP_F1, F_ABS, 0, 0);
        else emit(p, OP_NORM, 0, 0, 0);
        return BEM_EXPR_SCALAR;
    }
    fail(p, at, "expected a number, a variable, a function or '(', got %s", tok_text(p, buf, sizeof buf));
    return BEM_EXPR_SCALAR;
}

static type parse_unary(parser *p);

static type parse_power(parser *p)
{
    size_t at = p->pos;
    type a = parse_primary(p);
    if (is_op(p, "^")) {
        next(p);
        size_t at2 = p->pos;
        type b = BEM_EXPR_SCALAR;
        if (enter(p)) b = parse_unary(p);
        p->nest--;
        need(p, a, BEM_EXPR_SCALAR, at, "'^'");
        need(p, b, BEM_EXPR_SCALAR, at2, "the exponent");
        emit(p, OP_POW, 0, 0, -1);
    }
    return a;
}

/* A run of signs folds to one negation or none, read in a loop: a long run
 * costs neither stack nor evaluation time. */
static type parse_unary(parser *p)
{
    int neg = 0;
    for (; is_op(p, "-") || is_op(p, "+"); next(p)) neg ^= is_op(p, "-");
    type t = parse_power(p);
    if (neg) emit(p, t == BEM_EXPR_SCALAR ? OP_NEG_S : OP_NEG_V, 0, 0, 0);
    return t;
}

/* a OP b for the arithmetic operators, type-checked: '*' scales (a vector
 * times a vector is refused as ambiguous), '/' divides by a scalar, '+' and
 * '-' take operands of one type. Returns the type of the result. */
static type apply_arith(parser *p, char op, type a, type b, size_t at_op, size_t at_b)
{
    const int scalar = a == BEM_EXPR_SCALAR;
    switch (op) {
    case '*':
        if (a == BEM_EXPR_VECTOR && b == BEM_EXPR_VECTOR)
            fail(p, at_op, "'*' of two vectors is ambiguous: use dot() or cross()");
        emit(p, a == b ? OP_MUL_S : scalar ? OP_MUL_SV : OP_MUL_VS, 0, 0, -1);
        return b == BEM_EXPR_VECTOR ? b : a;
    case '/':
        need(p, b, BEM_EXPR_SCALAR, at_b, "the divisor");
        emit(p, scalar ? OP_DIV_S : OP_DIV_VS, 0, 0, -1);
        return a;
    default: /* '+' or '-' */
        if (a != b) fail(p, at_op, "'%c' of a scalar and a vector", op);
        emit(p, op == '+' ? (scalar ? OP_ADD_S : OP_ADD_V) : (scalar ? OP_SUB_S : OP_SUB_V), 0,
             0, -1);
        return a;
    }
}

/* One left-associative level, "a op b op c" read in a loop: its two
 * operators ops and the next tighter level operand. */
static type parse_left(parser *p, const char *const ops[2], type (*operand)(parser *))
{
    type a = operand(p);
    for (int k; (k = is_op(p, ops[0]) ? 0 : is_op(p, ops[1]) ? 1 : -1) >= 0;) {
        size_t at_op = p->pos;
        next(p);
        size_t at_b = p->pos;
        type b = operand(p);
        a = apply_arith(p, ops[k][0], a, b, at_op, at_b);
    }
    return a;
}

static type parse_product(parser *p)
{
    static const char *const ops[2] = {"*", "/"};
    return parse_left(p, ops, parse_unary);
}

static type parse_sum(parser *p)
{
    static const char *const ops[2] = {"+", "-"};
    return parse_left(p, ops, parse_product);
}

static type parse_compare(parser *p)
{
    size_t at = p->pos;
    type a = parse_sum(p);
    static const char *const ops[6] = {"<", "<=", ">", ">=", "==", "!="};
    for (int k = 0; k < 6; k++)
        if (is_op(p, ops[k])) {
            next(p);
            size_t at_b = p->pos;
            type b = parse_sum(p);
            need(p, a, BEM_EXPR_SCALAR, at, "a comparison");
            need(p, b, BEM_EXPR_SCALAR, at_b, "a comparison");
            emit(p, (opcode)(OP_LT + k), 0, 0, -1);
            return BEM_EXPR_SCALAR;
        }
    return a;
}

static type parse_conditional(parser *p);

static type parse_expr(parser *p)
{
    type t = BEM_EXPR_SCALAR;
    if (enter(p)) t = parse_conditional(p);
    p->nest--;
    return t;
}

/* c ? a : b compiles to [c a b SEL], so the value of the condition is below
 * both branches on the stack. */
static type parse_conditional(parser *p)
{
    size_t at = p->pos;
    type c = parse_compare(p);
    if (!is_op(p, "?")) return c;
    need(p, c, BEM_EXPR_SCALAR, at, "the condition of '?'");
    next(p);
    type a = parse_expr(p);
    expect(p, ":", "':' of a conditional");
    size_t at_b = p->pos;
    type b = parse_expr(p);
    if (a != b) fail(p, at_b, "the two branches of '?:' differ in type");
    emit(p, a == BEM_EXPR_SCALAR ? OP_SEL_S : OP_SEL_V, 0, 0, -2);
    return a;
}

bem_expr *bem_expr_compile(const char *text, const bem_expr_var *vars, size_t nvars, bem_error *err)
{
    bem_expr *e = calloc(1, sizeof *e);
    if (!e) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory compiling an expression");
        return NULL;
    }
    parser p = {.text = text, .vars = vars, .nvars = nvars, .out = e, .err = err};
    next(&p);
    if (p.kind == T_END && !p.failed) fail(&p, p.pos, "empty expression");
    e->type = parse_expr(&p);
    if (p.kind != T_END) {
        char buf[64];
        fail(&p, p.pos, "expected an operator or the end, got %s", tok_text(&p, buf, sizeof buf));
    }
    if (!p.failed && p.max_depth > MAX_STACK)
        fail(&p, 0, "expression too deeply nested");
    if (p.failed) {
        bem_expr_free(e);
        return NULL;
    }
    return e;
}

void bem_expr_free(bem_expr *e)
{
    if (!e) return;
    free(e->code);
    free(e);
}

bem_expr_type bem_expr_result_type(const bem_expr *e) { return e->type; }

static double f1(int id, double x)
{
    switch ((func_id)id) {
    case F_SQRT: return sqrt(x);
    case F_EXP: return exp(x);
    case F_LOG: return log(x);
    case F_SIN: return sin(x);
    case F_COS: return cos(x);
    case F_TAN: return tan(x);
    case F_ATAN: return atan(x);
    case F_ABS: return fabs(x);
    case F_SIGN: return (x > 0) - (x < 0);
    default: return x;
    }
}

static double f2(int id, double x, double y)
{
    switch ((func_id)id) {
    case F_MIN: return fmin(x, y);
    case F_MAX: return fmax(x, y);
    case F_ATAN2: return atan2(x, y);
    case F_POW: return pow(x, y);
    default: return x;
    }
}

void bem_expr_eval(const bem_expr *e, const double *vars, double out[3])
{
    double st[MAX_STACK][3];
    int sp = -1;
    for (size_t k = 0; k < e->n; k++) {
        const instr *in = &e->code[k];
        double *a = sp >= 1 ? st[sp - 1] : NULL, *b = sp >= 0 ? st[sp] : NULL;
        switch (in->op) {
        case OP_CONST: st[++sp][0] = in->value; break;
        case OP_VAR_S: st[++sp][0] = vars[in->arg]; break;
        case OP_VAR_V:
            ++sp;
            for (int i = 0; i < 3; i++) st[sp][i] = vars[in->arg + i];
            break;
        case OP_NEG_S: b[0] = -b[0]; break;
        case OP_NEG_V: for (int i = 0; i < 3; i++) b[i] = -b[i]; break;
        case OP_ADD_S: a[0] += b[0], sp--; break;
        case OP_ADD_V: for (int i = 0; i < 3; i++) a[i] += b[i]; sp--; break;
        case OP_SUB_S: a[0] -= b[0], sp--; break;
        case OP_SUB_V: for (int i = 0; i < 3; i++) a[i] -= b[i]; sp--; break;
        case OP_MUL_S: a[0] *= b[0], sp--; break;
        case OP_MUL_SV: {
            double s = a[0];
            for (int i = 0; i < 3; i++) a[i] = s * b[i];
            sp--;
            break;
        }
        case OP_MUL_VS: for (int i = 0; i < 3; i++) a[i] *= b[0]; sp--; break;
        case OP_DIV_S: a[0] /= b[0], sp--; break;
        case OP_DIV_VS: for (int i = 0; i < 3; i++) a[i] /= b[0]; sp--; break;
        case OP_POW: a[0] = pow(a[0], b[0]), sp--; break;
        case OP_LT: a[0] = a[0] < b[0], sp--; break;
        case OP_LE: a[0] = a[0] <= b[0], sp--; break;
        case OP_GT: a[0] = a[0] > b[0], sp--; break;
        case OP_GE: a[0] = a[0] >= b[0], sp--; break;
        case OP_EQ: a[0] = a[0] == b[0], sp--; break;
        case OP_NE: a[0] = a[0] != b[0], sp--; break;
        case OP_SEL_S:
        case OP_SEL_V: {
            double *c = st[sp - 2];
            const double *pick = c[0] != 0.0 ? a : b;
            for (int i = 0; i < (in->op == OP_SEL_S ? 1 : 3); i++) c[i] = pick[i];
            sp -= 2;
            break;
        }
        case OP_F1: b[0] = f1(in->arg, b[0]); break;
        case OP_F2: a[0] = f2(in->arg, a[0], b[0]), sp--; break;
        case OP_NORM: b[0] = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]); break;
        case OP_DOT: a[0] = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], sp--; break;
        case OP_CROSS: {
            double c0 = a[1] * b[2] - a[2] * b[1], c1 = a[2] * b[0] - a[0] * b[2],
                   c2 = a[0] * b[1] - a[1] * b[0];
            a[0] = c0, a[1] = c1, a[2] = c2, sp--;
            break;
        }
        }
    }
    for (int i = 0; i < (int)e->type; i++) out[i] = st[0][i];
}
