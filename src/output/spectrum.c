/* spectrum.c -- the response spectrum analysis as a user sees it: each
 * mode's participation and effective mass along the excited axes (with the
 * share the kept modes carry), the combined peaks of the outputs in SI and
 * in gn or mm where that reads better, the mounts' deflections against
 * their travel; spectrum_modes.csv and spectrum.csv. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int mrb_run_spectrum(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const char *dir,
                     mrb_diag *d)
{
    static const char *const how[3] = {"SRSS", "CQC", "absolute sum"};
    static const char *const ax[3] = {"x", "y", "z"};
    mrb_spectrum_result r;
    if (mrb_spectrum(m, sys, a, &r, d))
        return -1;
    int excited[3] = {0, 0, 0};
    for (int k = 0; k < a->nrin; k++)
        excited[a->rin[k].axis] = 1;
    fprintf(f, "\nresponse spectrum analysis: %d mode%s, combined by %s%s, the directions by SRSS\n", r.nmodes,
            r.nmodes == 1 ? "" : "s", how[r.combine],
            r.combine == MRB_COMBINE_CQC ? (a->zeta > 0 ? " (every mode's damping as given)" : " (each mode's own "
                                                                                               "damping)")
                                         : "");
    if (r.nrigid)
        fprintf(f, "  %d rigid-body mode%s: no spectral response\n", r.nrigid, r.nrigid == 1 ? "" : "s");
    fprintf(f, "  %4s %12s %8s", "mode", "f [Hz]", "zeta");
    for (int j = 0; j < 3; j++)
        if (excited[j]) {
            char g[16], me[24], sm[24];
            snprintf(g, sizeof g, "Gamma %s", ax[j]);
            snprintf(me, sizeof me, "m_eff %s [kg]", ax[j]);
            snprintf(sm, sizeof sm, "sum %s [%%]", ax[j]);
            fprintf(f, " %12s %14s %10s", g, me, sm);
        }
    fputc('\n', f);
    double cum[3] = {0, 0, 0};
    for (int i = 0; i < r.nmodes; i++) {
        if (r.nmodes > 60 && i >= 30) {
            if (i == 30)
                fprintf(f, "  ... (%d modes: every one in spectrum_modes.csv)\n", r.nmodes);
            for (int j = 0; j < 3; j++)
                cum[j] += r.meff[3L * i + j];
            continue;
        }
        fprintf(f, "  %4d %12.6g %8.4g", i + 1, r.freq[i], r.zeta[i]);
        for (int j = 0; j < 3; j++) {
            cum[j] += r.meff[3L * i + j];
            if (excited[j])
                fprintf(f, " %12.6g %14.6g %10.2f", r.gamma[3L * i + j], r.meff[3L * i + j], 100 * cum[j] / r.mtotal[j]);
        }
        fputc('\n', f);
    }
    for (int j = 0; j < 3; j++)
        if (excited[j] && cum[j] < 0.9 * r.mtotal[j])
            mrb_warning(d, a->loc, "analysis spectrum: the %d modes kept carry %.1f %% of the mass along %s (less than "
                        "90 %%): the response to the input along %s is short of what the rest would add; keep more "
                        "modes", r.nmodes, 100 * cum[j] / r.mtotal[j], ax[j], ax[j]);
    int nb;
    free(mrb_select_bodies(m, a->bodies, &nb));
    mrb_say_selection(f, m, a, nb);
    fprintf(f, "  %-28s %14s\n", "output", "peak");
    int worst = -1;
    double over = 1;
    for (int i = 0; i < r.ncol; i++) {
        if (r.kind[i] == 1 && strstr(r.unit[i], "m/s"))
            fprintf(f, "  %-28s %14.6g  %s (%.4g gn)\n", r.label[i], r.peak[i], r.unit[i], r.peak[i] / 9.80665);
        else if (!strcmp(r.unit[i], "m"))
            fprintf(f, "  %-28s %14.6g  m (%.4g mm)\n", r.label[i], r.peak[i], 1e3 * r.peak[i]);
        else
            fprintf(f, "  %-28s %14.6g  %s\n", r.label[i], r.peak[i], r.unit[i]);
        if (r.kind[i] == 3 && r.mount[i] >= 0) {
            double tr = m->mount[r.mount[i]].travel[r.axis[i]];
            if (tr > 0 && r.peak[i] / tr > over) {
                over = r.peak[i] / tr;
                worst = i;
            }
        }
    }
    if (worst >= 0) {
        static const char pqr[3] = {'P', 'Q', 'R'};
        const mrb_mount *mt = &m->mount[r.mount[worst]];
        mrb_warning(d, a->loc, "analysis spectrum: mount '%s' deflects %.4g mm along %c at the combined peak, beyond its "
                    "travel of %.4g mm: it would bottom out on its stops, which this linear model does not represent",
                    mt->name, 1e3 * r.peak[worst], pqr[r.axis[worst]], 1e3 * mt->travel[r.axis[worst]]);
    }
    int rc = 0;
    if (dir) {
        mrb_out o;
        char *path = mrb_result_path(dir, "spectrum_modes", a, ".csv");
        if (mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else {
            fputs("mode,f [Hz],zeta", o.f);
            for (int j = 0; j < 3; j++)
                fprintf(o.f, ",Gamma %s [sqrt(kg)],m_eff %s [kg],m_eff %s [%%]", ax[j], ax[j], ax[j]);
            fputc('\n', o.f);
            for (int i = 0; i < r.nmodes; i++) {
                fprintf(o.f, "%d,%.10g,%.6g", i + 1, r.freq[i], r.zeta[i]);
                for (int j = 0; j < 3; j++)
                    fprintf(o.f, ",%.10g,%.10g,%.6g", r.gamma[3L * i + j], r.meff[3L * i + j],
                            100 * r.meff[3L * i + j] / r.mtotal[j]);
                fputc('\n', o.f);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(path);
        path = mrb_result_path(dir, "spectrum", a, ".csv");
        if (!rc && mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else if (!rc) {
            fputs("output,unit,peak\n", o.f);
            for (int i = 0; i < r.ncol; i++) {
                mrb_csv_field(o.f, r.label[i]);
                fprintf(o.f, ",%s,%.10g\n", r.unit[i], r.peak[i]);
            }
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        }
        free(path);
    }
    mrb_spectrum_free(&r);
    return rc;
}
