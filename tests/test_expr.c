/*
 * The term-expression language: precedence and associativity, functions,
 * vectors, conditionals, and errors that point at the offending column.
 */
#include <string.h>

#include "bemfit/engine/expr.h"
#include "check.h"

static const bem_expr_var vars[] = {
    {"a", BEM_EXPR_SCALAR, 0, "a"},   {"b", BEM_EXPR_SCALAR, 1, "b"},
    {"alpha", BEM_EXPR_SCALAR, 2, "angle"}, {"V", BEM_EXPR_VECTOR, 3, "vector"},
    {"W", BEM_EXPR_VECTOR, 6, "vector"},
};
static const double vals[9] = {2.0, -3.0, 0.5, 1.0, 2.0, 2.0, 0.0, 1.0, 0.0};

static double eval1(const char *text)
{
    bem_error err = {0};
    bem_expr *e = bem_expr_compile(text, vars, 5, &err);
    CHECK(e != NULL, "'%s' does not compile: %s", text, err.msg);
    if (!e) return (double)NAN;
    double out[3];
    bem_expr_eval(e, vals, out);
    bem_expr_free(e);
    return out[0];
}

static void vec(const char *text, double x, double y, double z)
{
    bem_error err = {0};
    bem_expr *e = bem_expr_compile(text, vars, 5, &err);
    CHECK(e && bem_expr_result_type(e) == BEM_EXPR_VECTOR, "'%s': %s", text, err.msg);
    if (!e) return;
    double out[3];
    bem_expr_eval(e, vals, out);
    CHECK(out[0] == x && out[1] == y && out[2] == z, "'%s' = (%g %g %g)", text, out[0], out[1], out[2]);
    bem_expr_free(e);
}

/* The expression fails to compile with a message that contains `want`. */
static void bad(const char *text, const char *want)
{
    bem_error err = {0};
    bem_expr *e = bem_expr_compile(text, vars, 5, &err);
    CHECK(e == NULL && strstr(err.msg, want), "'%s': expected error containing \"%s\", got \"%s\"", text,
          want, e ? "(compiled)" : err.msg);
    bem_expr_free(e);
}

int main(void)
{
    CHECK(eval1("1 + 2 * 3") == 7, "precedence");
    CHECK(eval1("(1 + 2) * 3") == 9, "parentheses");
    CHECK(eval1("2 ^ 3 ^ 2") == 512, "'^' is right associative");
    CHECK(eval1("-2 ^ 2") == -4, "unary minus binds looser than '^'");
    CHECK(eval1("8 / 4 / 2") == 1, "'/' is left associative");
    CHECK(eval1("a - b - 1") == 4, "'-' is left associative");
    CHECK(eval1("a * b") == -6, "variables");
    CHECK_CLOSE(eval1("sin(alpha)^2 * cos(alpha)"), sin(0.5) * sin(0.5) * cos(0.5), 1e-15, 0, "Polhamus form");
    CHECK(eval1("abs(b) + |b| + sign(b)") == 5, "abs, |x|, sign");
    CHECK(eval1("min(a, b) + max(a, b)") == -1, "min, max");
    CHECK_CLOSE(eval1("sqrt(2) * exp(1) / log(10) + atan2(1, 1) + tan(0) + atan(1) + pow(2, 0.5)"),
                sqrt(2) * exp(1) / log(10) + 2 * atan(1) + sqrt(2), 1e-15, 0, "functions");
    CHECK(eval1("a > b ? 10 : 20") == 10, "conditional");
    CHECK(eval1("a < b ? 10 : a == 2 ? 30 : 40") == 30, "nested conditional");
    CHECK(eval1("if(a != 2, 1, 2) + (a >= 2) + (b <= -3)") == 4, "if() and comparisons");
    CHECK(eval1("|V|") == 3, "norm of a vector");
    CHECK(eval1("dot(V, W)") == 2, "dot");
    vec("|V| * V", 3, 6, 6);
    vec("V * 2 - W", 2, 3, 4);
    vec("cross(V, W)", -2, 0, 1);
    vec("-V / 2", -0.5, -1, -1);
    vec("a > 0 ? V : W", 1, 2, 2);
    CHECK(eval1("1.5e-3 * 2e3") == 3, "exponent notation");

    bad("1 +", "column 4: expected a number");
    bad("sin(alpha", "column 10: expected ',' or ')'");
    bad("alpah * 2", "unknown variable 'alpah' (did you mean 'alpha'?)");
    bad("1 + foo(2)", "column 5: unknown function 'foo()'");
    bad("V + 1", "column 3: '+' of a scalar and a vector");
    bad("V * W", "use dot() or cross()");
    bad("sqrt(V)", "column 6: this argument needs a scalar");
    bad("2 $ 3", "column 3: unexpected character '$'");
    bad("2 3", "column 3: expected an operator or the end");
    bad("", "empty expression");
    bad("|a", "expected a closing '|'");
    bad("a ? 1", "expected ':'");
    bad("sin(1, 2)", "sin() takes 1 argument");
    bad("1.2.3", "malformed number");
    return check_summary("test_expr");
}
