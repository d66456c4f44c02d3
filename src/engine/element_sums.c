/* The blade-element force terms of a chunk of elements summed in the
 * flow's frame (MODEL.md §6-§7), for the sweeps of sums.c. */
#include <math.h>
#include <string.h>

#include "engine_internal.h"

/* sigma_Pa = q w_n n, sigma_D0 = q u = q (w_c e_c + w_n n), sigma_A = ka (a.n) n
 * with q = 1/2 rho c dr U (MODEL.md §6), summed over the m elements of a
 * planar flow into x (frame axes). Even and odd elements go to two partial
 * sums, added at the end: a fixed order, the same on every run and for any
 * thread count. With GCC and Clang the two partial sums are the lanes of
 * vector registers (the compiler will not form them itself, as that would
 * reorder the sums); the plain loop below computes the same, bitwise. */
#if defined(__GNUC__)
typedef double lane2 __attribute__((vector_size(16)));
typedef double lane4 __attribute__((vector_size(32)));

static lane2 load2(const double *p)
{
    lane2 v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* Macros, not functions: passing a lane4 by value outside an AVX function
 * would change the ABI. lo2 and hi2 are the halves: elements k, k + 1 and
 * k + 2, k + 3. */
#define LOAD4(v, p) memcpy(&(v), (p), sizeof(v))
#define LO2(v) __builtin_shufflevector((v), (v), 0, 1)
#define HI2(v) __builtin_shufflevector((v), (v), 2, 3)
#endif

BEM_CLONES_AVX2
static void sum_planar(size_t m, const double *restrict kq, const double *restrict ka,
                       const double *restrict wc, const double *restrict wn,
                       const double *restrict an, const double *restrict cs,
                       const double *restrict sn, double x[3][3])
{
    double px[2] = {0}, pz[2] = {0}, dx[2] = {0}, dz[2] = {0}, ax[2] = {0}, az[2] = {0};
    size_t k = 0;
#if defined(__GNUC__)
    lane2 vpx = {0, 0}, vpz = vpx, vdx = vpx, vdz = vpx, vax = vpx, vaz = vpx;
    /* Four elements' terms at once (one AVX2 register), added to the two
     * partial sums as elements k, k + 1 and then k + 2, k + 3: the order of
     * the loop two at a time below. */
    for (; k + 4 <= m; k += 4) {
        lane4 c, s, w_c, w_n, kq4, ka4, an4;
        LOAD4(c, cs + k), LOAD4(s, sn + k), LOAD4(w_c, wc + k), LOAD4(w_n, wn + k);
        LOAD4(kq4, kq + k), LOAD4(ka4, ka + k), LOAD4(an4, an + k);
        const lane4 u2 = w_c * w_c + w_n * w_n;
        const lane4 u = {sqrt(u2[0]), sqrt(u2[1]), sqrt(u2[2]), sqrt(u2[3])};
        const lane4 q = kq4 * u, qn = q * w_n, a = ka4 * an4;
        const lane4 tpx = qn * s, tpz = qn * c, tdx = q * (w_c * c + w_n * s);
        const lane4 tdz = q * (w_n * c - w_c * s), tax = a * s, taz = a * c;
        vpx += LO2(tpx), vpx += HI2(tpx);
        vpz += LO2(tpz), vpz += HI2(tpz);
        vdx += LO2(tdx), vdx += HI2(tdx);
        vdz += LO2(tdz), vdz += HI2(tdz);
        vax += LO2(tax), vax += HI2(tax);
        vaz += LO2(taz), vaz += HI2(taz);
    }
    for (; k + 2 <= m; k += 2) {
        const lane2 c = load2(cs + k), s = load2(sn + k), w_c = load2(wc + k), w_n = load2(wn + k);
        const lane2 u2 = w_c * w_c + w_n * w_n, u = {sqrt(u2[0]), sqrt(u2[1])};
        const lane2 q = load2(kq + k) * u, qn = q * w_n, a = load2(ka + k) * load2(an + k);
        vpx += qn * s;
        vpz += qn * c;
        vdx += q * (w_c * c + w_n * s);
        vdz += q * (w_n * c - w_c * s);
        vax += a * s;
        vaz += a * c;
    }
    for (int l = 0; l < 2; l++) {
        px[l] = vpx[l], pz[l] = vpz[l], dx[l] = vdx[l];
        dz[l] = vdz[l], ax[l] = vax[l], az[l] = vaz[l];
    }
#else
    for (; k + 2 <= m; k += 2)
        for (size_t l = 0; l < 2; l++) {
            const double c = cs[k + l], s = sn[k + l], w_c = wc[k + l], w_n = wn[k + l];
            const double q = kq[k + l] * sqrt(w_c * w_c + w_n * w_n);
            const double qn = q * w_n, a = ka[k + l] * an[k + l];
            px[l] += qn * s;
            pz[l] += qn * c;
            dx[l] += q * (w_c * c + w_n * s);
            dz[l] += q * (w_n * c - w_c * s);
            ax[l] += a * s;
            az[l] += a * c;
        }
#endif
    if (k < m) {
        const double c = cs[k], s = sn[k], w_c = wc[k], w_n = wn[k];
        const double q = kq[k] * sqrt(w_c * w_c + w_n * w_n);
        const double qn = q * w_n, a = ka[k] * an[k];
        px[0] += qn * s;
        pz[0] += qn * c;
        dx[0] += q * (w_c * c + w_n * s);
        dz[0] += q * (w_n * c - w_c * s);
        ax[0] += a * s;
        az[0] += a * c;
    }
    x[0][0] += px[0] + px[1];
    x[0][2] += pz[0] + pz[1];
    x[1][0] += dx[0] + dx[1];
    x[1][2] += dz[0] + dz[1];
    x[2][0] += ax[0] + ax[1];
    x[2][2] += az[0] + az[1];
}

/* The same for any flow, one element at a time (engine_internal.h). */
void bem_eng_sum_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                          double x[3][3])
{
    if (fl->planar) {
        sum_planar(m, e->kq + j0, e->ka + j0, fl->wc, fl->wn, fl->an, fl->cs, fl->sn, x);
        return;
    }
    for (size_t k = 0; k < m; k++) {
        const double w_c = fl->wc[k], w_n = fl->wn[k];
        const double q = e->kq[j0 + k] * sqrt(w_c * w_c + w_n * w_n);
        const double qn = q * w_n, a = e->ka[j0 + k] * fl->an[k];
        double ec[3], n[3];
        flow_axes(fl, k, ec, n);
        for (int i = 0; i < 3; i++) {
            x[0][i] += qn * n[i];
            x[1][i] += q * (w_c * ec[i] + w_n * n[i]);
            x[2][i] += a * n[i];
        }
    }
}

/* sigma_A alone into x[2] (frame axes): what a chord sweep needs of the
 * sums, as the quasi-steady terms depend on the chord point. */
void bem_eng_sum_added_mass(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                            double x[3][3])
{
    for (size_t k = 0; k < m; k++) {
        const double a = e->ka[j0 + k] * fl->an[k];
        double ec[3], n[3];
        flow_axes(fl, k, ec, n);
        for (int i = 0; i < 3; i++) x[2][i] += a * n[i];
    }
}

