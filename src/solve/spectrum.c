/* spectrum.c -- the modal combinations of the response spectrum method:
 * SRSS, CQC with Der Kiureghian's correlation coefficients, and the
 * absolute sum (the analysis itself is output/spectrum.c).
 * doc/theory.md "Response spectrum analysis". */
#include "config.h"
#include "mrb.h"

#include <math.h>

double mrb_cqc_rho(double wi, double wj, double zi, double zj)
{
    double r = wj / wi;
    double num = 8 * sqrt(zi * zj) * (zi + r * zj) * pow(r, 1.5);
    double den = (1 - r * r) * (1 - r * r) + 4 * zi * zj * r * (1 + r * r) + 4 * (zi * zi + zj * zj) * r * r;
    return den > 0 ? num / den : 1;
}

void mrb_modal_combine(const double *resp, int nm, int nc, const double *lambda, const double *zeta, int how,
                       double *out)
{
    for (int o = 0; o < nc; o++) {
        double v = 0;
        if (how == MRB_COMBINE_ABS)
            for (int j = 0; j < nm; j++)
                v += fabs(resp[(size_t)j * (size_t)nc + (size_t)o]);
        else if (how == MRB_COMBINE_SRSS) {
            for (int j = 0; j < nm; j++)
                v += resp[(size_t)j * (size_t)nc + (size_t)o] * resp[(size_t)j * (size_t)nc + (size_t)o];
            v = sqrt(v);
        } else {
            for (int i = 0; i < nm; i++) {
                double ri = resp[(size_t)i * (size_t)nc + (size_t)o];
                if (ri == 0 || !(lambda[i] > 0))
                    continue;
                for (int j = 0; j < nm; j++) {
                    double rj = resp[(size_t)j * (size_t)nc + (size_t)o];
                    if (rj == 0 || !(lambda[j] > 0))
                        continue;
                    v += ri * rj * (i == j ? 1 : mrb_cqc_rho(sqrt(lambda[i]), sqrt(lambda[j]), zeta[i], zeta[j]));
                }
            }
            v = sqrt(fmax(v, 0));
        }
        out[o] = v;
    }
}
