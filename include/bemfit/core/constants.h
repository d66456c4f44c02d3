/*
 * Physical and mathematical constants, and the published coefficients that
 * serve as defaults, each written once (MODEL.md §1, §8).
 */
#ifndef BEMFIT_CORE_CONSTANTS_H
#define BEMFIT_CORE_CONSTANTS_H

#define BEM_PI 3.14159265358979323846264338327950288
#define BEM_DEG (BEM_PI / 180.0) /* radians per degree */
#define BEM_G0 9.81              /* m s^-2, MODEL.md §1 */

/* Walker & Taylor (2021): C_Pa = 2.70 +/- 0.04, C_D0 = 0.15 +/- 0.07 (mean
 * +/- s.d. over subsamples of 10 % of the flight sequences; MODEL.md §8). */
#define BEM_PAPER_C_PA 2.70
#define BEM_PAPER_C_D0 0.15
#define BEM_PAPER_SD_PA 0.04
#define BEM_PAPER_SD_D0 0.07

#endif
