/* srs.c -- the shock response spectrum: the peak absolute acceleration of
 * a single-DOF oscillator (natural frequency f, damping ratio zeta =
 * 1 / (2 Q)) whose base accelerates by the given history, for each f.
 *
 * Smallwood's ramp-invariant recursive filter (D. O. Smallwood, "An
 * improved recursive formula for calculating shock response spectra",
 * Shock and Vibration Bulletin 51, 1981; ISO 18431-4):
 *   y_i = a1 y_(i-1) + a2 y_(i-2) + b0 x_i + b1 x_(i-1) + b2 x_(i-2),
 *   E = exp(-zeta w dt), K = w_d dt, C = E cos K, S' = E sin K / K,
 *   a1 = 2 C, a2 = -E^2, b0 = 1 - S', b1 = 2 (S' - C), b2 = E^2 - S',
 * the exact response at the samples to an input linear between them.
 * doc/theory.md "Shock response spectrum". */
#include "config.h"
#include "mrb.h"

#include <math.h>

void mrb_srs(const double *x, long n, long stride, double dt, long nsplit, double q, const double *f, int nf,
             double *out)
{
    double zeta = 1 / (2 * q);
    for (int k = 0; k < nf; k++) {
        double w = 2 * M_PI * f[k], wd = w * sqrt(1 - zeta * zeta);
        /* at critical damping (Q = 1/2) w_d = 0 and sin K / K is 1 */
        double E = exp(-zeta * w * dt), K = wd * dt, C = E * cos(K), Sp = K > 0 ? E * sin(K) / K : E;
        double a1 = 2 * C, a2 = -E * E, b0 = 1 - Sp, b1 = 2 * (Sp - C), b2 = E * E - Sp;
        /* after the record, zeros for 1.5 periods: the free motion's largest
           peaks come within its first period */
        double pad = ceil(1.5 / (f[k] * dt)) + 2;
        long npad = pad < 1e8 ? (long)pad : 100000000L;   /* the band's check keeps it well below */
        double y1 = 0, y2 = 0, x1 = 0, x2 = 0, pp = 0, pn = 0, rp = 0, rn = 0;
        for (long i = 0; i < n + npad; i++) {
            double xi = i < n ? x[i * stride] : 0;
            double y = a1 * y1 + a2 * y2 + b0 * xi + b1 * x1 + b2 * x2;
            if (i < nsplit) {
                pp = fmax(pp, y);
                pn = fmax(pn, -y);
            } else {
                rp = fmax(rp, y);
                rn = fmax(rn, -y);
            }
            y2 = y1;
            y1 = y;
            x2 = x1;
            x1 = xi;
        }
        double *o = out + 5L * k;
        o[0] = fmax(fmax(pp, pn), fmax(rp, rn)) + 0.0;   /* + 0.0: no -0 */
        o[1] = pp + 0.0;
        o[2] = pn + 0.0;
        o[3] = rp + 0.0;
        o[4] = rn + 0.0;
    }
}
