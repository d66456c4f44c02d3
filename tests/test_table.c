/*
 * Reading the wingbeat table (FORMAT.md): the order of a variable is the
 * highest harmonic present, a missing or empty aK, bK or pJ is zero, columns
 * may come in any order, unknown columns are carried through, and the force
 * columns are all-or-nothing per row.
 */
#include <string.h>

#include "bemfit/io/table.h"
#include "check.h"

static const char *const base_vars[] = {"x",      "y",      "z",       "yaw",     "pitch",
                                        "roll",   "thetaR", "phiL",    "thetaL",  "omega0R",
                                        "omega0L", "omegarL"};

int main(void)
{
    char text[8192], *p = text;
    /* Header: phiR of order 7 with gaps, omegarR of order 0 (c0 only),
     * the other variables c0 only, a note column, and the force triple. */
    p += sprintf(p, "note,phiR_a7,phiR_c0,insect,sequence,wingbeat,period_ms,mass_mg,rho_kgm3,"
                    "wing_length_mm,phiR_a1,phiR_b1,phiR_a2,phiR_p3,omegarR_c0,Fx_mN,Fy_mN,Fz_mN");
    for (size_t i = 0; i < sizeof base_vars / sizeof *base_vars; i++) p += sprintf(p, ",%s_c0", base_vars[i]);
    p += sprintf(p, "\n\"a, quoted note\",1.5,10,I1,S1,1,5,140,1.2,11,-40,2,,0.5,12,,,");
    for (size_t i = 0; i < sizeof base_vars / sizeof *base_vars; i++) p += sprintf(p, ",%zu", i);
    p += sprintf(p, "\nplain,0,0,I1,S1,2,5,140,1.2,11,0,0,0,0,0,1,2,3");
    for (size_t i = 0; i < sizeof base_vars / sizeof *base_vars; i++) p += sprintf(p, ",0");
    p += sprintf(p, "\n");

    bem_error err = {0};
    bem_input *in = bem_input_open_mem("mem.csv", text, strlen(text), NULL, NULL, &err);
    CHECK(in != NULL, "open: %s", err.msg);
    if (!in) return check_summary("test_table");
    CHECK(bem_input_kind_of(in) == BEM_INPUT_WINGBEATS, "kind");
    CHECK(bem_input_order(in, BEM_VAR_PHI_R) == 7, "phiR order %d", bem_input_order(in, BEM_VAR_PHI_R));
    CHECK(bem_input_order(in, BEM_VAR_OMEGAR_R) == 0, "omegarR order %d", bem_input_order(in, BEM_VAR_OMEGAR_R));
    CHECK(bem_input_order(in, BEM_VAR_YAW) == 0, "yaw order %d", bem_input_order(in, BEM_VAR_YAW));
    CHECK(bem_input_extra_count(in) == 1 && strcmp(bem_input_extra_name(in, 0), "note") == 0,
          "extra columns");

    bem_row row;
    int got;
    CHECK(bem_input_next(in, &row, &got, &err) == BEM_OK && got, "row 1: %s", err.msg);
    const bem_series *q = &row.wb.q[BEM_VAR_PHI_R];
    double s = 0.3, v, d1, d2;
    bem_series_eval(q, s, &v, &d1, &d2);
    const double tp = 6.283185307179586476925286766559;
    double want = 10 - 40 * cos(tp * s) + 2 * sin(tp * s) + 1.5 * cos(7 * tp * s) + 0.5 * s * s * s;
    CHECK_CLOSE(v, want, 1e-14, 1e-14, "phiR with missing coefficients");
    int nonzero = 0;
    for (int k = 0; k < bem_series_ncoef(7); k++) nonzero += q->coef[k] != 0.0;
    CHECK(nonzero == 5, "phiR: %d non-zero coefficients, expected 5 (c0 a1 b1 a7 p3)", nonzero);
    CHECK(row.wb.q[BEM_VAR_OMEGAR_R].coef[0] == 12.0, "omegarR c0");
    CHECK(strcmp(bem_input_extra_value(in, 0), "a, quoted note") == 0, "quoted text: '%s'",
          bem_input_extra_value(in, 0));
    CHECK(!row.wb.has_force, "an all-empty force triple means derive it");
    CHECK_CLOSE(row.wb.period, 5e-3, 1e-15, 0, "period in s");
    CHECK_CLOSE(row.wb.mass, 140e-6, 1e-15, 0, "mass in kg");
    CHECK(row.wb.hinge[0] == 0 && row.wb.hinge[1] == 0 && row.wb.hinge[2] == 0, "hinge default");
    CHECK(bem_input_next(in, &row, &got, &err) == BEM_OK && got, "row 2: %s", err.msg);
    CHECK(row.wb.has_force && row.wb.force[2] == 3e-3, "force columns in N");
    CHECK(bem_input_next(in, &row, &got, &err) == BEM_OK && !got, "end of input");
    bem_input_close(in);
    return check_summary("test_table");
}
