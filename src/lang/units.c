/* units.c -- the unit table: every suffix converted to SI with its dimension. */
#include "config.h"
#include "lang/units.h"
#include "base/util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const mrb_dim mrb_dim_none = {{0, 0, 0}}, mrb_dim_length = {{0, 1, 0}},
              mrb_dim_mass = {{1, 0, 0}}, mrb_dim_time = {{0, 0, 1}},
              mrb_dim_force = {{1, 1, -2}}, mrb_dim_stiffness = {{1, 0, -2}},
              mrb_dim_damping = {{1, 0, -1}}, mrb_dim_moment = {{1, 2, -2}},
              mrb_dim_rstiff = {{1, 2, -2}}, mrb_dim_rdamp = {{1, 2, -1}},
              mrb_dim_density = {{1, -3, 0}}, mrb_dim_inertia = {{1, 2, 0}},
              mrb_dim_accel = {{0, 1, -2}}, mrb_dim_freq = {{0, 0, -1}},
              mrb_dim_hz = {{0, 0, -1, 0, 1}};

typedef struct unit {
    const char *name;
    double factor;
    signed char kg, m, s, ang, cyc;
} unit;

static const unit units[] = {
    {"m", 1, 0, 1, 0, 0, 0},          {"mm", 1e-3, 0, 1, 0, 0, 0},     {"cm", 1e-2, 0, 1, 0, 0, 0},
    {"km", 1e3, 0, 1, 0, 0, 0},       {"um", 1e-6, 0, 1, 0, 0, 0},     {"in", 0.0254, 0, 1, 0, 0, 0},
    {"ft", 0.3048, 0, 1, 0, 0, 0},    {"kg", 1, 1, 0, 0, 0, 0},        {"g", 1e-3, 1, 0, 0, 0, 0},
    {"t", 1e3, 1, 0, 0, 0, 0},        {"lb", 0.45359237, 1, 0, 0, 0, 0}, {"slug", 14.593902937206364, 1, 0, 0, 0, 0},
    {"N", 1, 1, 1, -2, 0, 0},         {"kN", 1e3, 1, 1, -2, 0, 0},     {"MN", 1e6, 1, 1, -2, 0, 0},
    {"lbf", 4.4482216152605, 1, 1, -2, 0, 0},
    {"s", 1, 0, 0, 1, 0, 0},          {"ms", 1e-3, 0, 0, 1, 0, 0},     {"us", 1e-6, 0, 0, 1, 0, 0},
    {"min", 60, 0, 0, 1, 0, 0},       {"h", 3600, 0, 0, 1, 0, 0},
    {"Hz", 1, 0, 0, -1, 0, 1},  {"kHz", 1e3, 0, 0, -1, 0, 1}, {"rpm", 1.0 / 60, 0, 0, -1, 0, 1},
    {"rad", 1, 0, 0, 0, 1, 0},  {"mrad", 1e-3, 0, 0, 0, 1, 0}, {"deg", M_PI / 180, 0, 0, 0, 1, 0},
    {"Pa", 1, 1, -1, -2, 0, 0},       {"kPa", 1e3, 1, -1, -2, 0, 0},   {"MPa", 1e6, 1, -1, -2, 0, 0},
    {"GPa", 1e9, 1, -1, -2, 0, 0},    {"psi", 6894.757293168, 1, -1, -2, 0, 0},
    {"J", 1, 1, 2, -2, 0, 0},         {"gn", 9.80665, 0, 1, -2, 0, 0},
};
#define NUNITS (sizeof units / sizeof units[0])

static const unit *lookup(const char *w, int len)
{
    for (size_t i = 0; i < NUNITS; i++)
        if ((int)strlen(units[i].name) == len && !strncmp(units[i].name, w, (size_t)len))
            return &units[i];
    return NULL;
}

const char *mrb_unit_hint(const char *name)
{
    static const char *names[NUNITS];
    for (size_t i = 0; i < NUNITS; i++)
        names[i] = units[i].name;
    return mrb_suggest(name, names, NUNITS);
}

int mrb_unit_known(const char *word, int len) { return lookup(word, len) != NULL; }

int mrb_dim_eq(mrb_dim a, mrb_dim b) { return !memcmp(a.e, b.e, 3); }

int mrb_dim_fits(mrb_dim a, mrb_dim b, int sign)
{
    for (int i = 0; i < 5; i++) {
        int e = a.e[i] + sign * b.e[i];
        if (e < -MRB_DIM_MAX || e > MRB_DIM_MAX)
            return 0;
    }
    return 1;
}

mrb_dim mrb_dim_mul(mrb_dim a, mrb_dim b)
{
    for (int i = 0; i < 5; i++)
        a.e[i] = (signed char)(a.e[i] + b.e[i]);
    return a;
}

mrb_dim mrb_dim_div(mrb_dim a, mrb_dim b)
{
    for (int i = 0; i < 5; i++)
        a.e[i] = (signed char)(a.e[i] - b.e[i]);
    return a;
}

/* Named forms users recognise, tried before the base-unit spelling. */
static const struct { mrb_dim d; const char *s; } named[] = {
    {{{0, 0, 0}}, "1 (dimensionless)"}, {{{1, 1, -2}}, "N"}, {{{1, 0, -2}}, "N/m"},
    {{{1, 0, -1}}, "N*s/m"}, {{{1, 2, -2}}, "N*m"}, {{{1, 2, -1}}, "N*m*s"},
    {{{0, 1, -2}}, "m/s^2"}, {{{0, 1, -1}}, "m/s"}, {{{0, 0, -1}}, "1/s (Hz)"},
    {{{1, -1, -2}}, "Pa"}, {{{1, -3, 0}}, "kg/m^3"}, {{{1, 2, 0}}, "kg*m^2"},
};

const char *mrb_dim_str(mrb_dim d, char *buf, int len)
{
    for (size_t i = 0; i < sizeof named / sizeof named[0]; i++)
        if (mrb_dim_eq(d, named[i].d)) {
            snprintf(buf, (size_t)len, "%s", named[i].s);
            return buf;
        }
    static const char *base[3] = {"kg", "m", "s"};
    int pos = 0, any = 0;
    buf[0] = '\0';
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < 3; i++) {
            int e = d.e[i];
            if ((pass == 0 && e <= 0) || (pass == 1 && e >= 0))
                continue;
            if (pass == 1 && !any)
                pos += snprintf(buf + pos, (size_t)(len - pos > 0 ? len - pos : 0), "1");
            const char *op = pass == 0 ? (any ? "*" : "") : "/";
            int a = e < 0 ? -e : e;
            if (a == 1)
                pos += snprintf(buf + pos, (size_t)(len - pos > 0 ? len - pos : 0), "%s%s", op, base[i]);
            else
                pos += snprintf(buf + pos, (size_t)(len - pos > 0 ? len - pos : 0), "%s%s^%d", op, base[i], a);
            any = 1;
            if (pos >= len)
                return buf;
        }
    return buf;
}

int mrb_unit_parse(const char *s, double *factor, mrb_dim *dim, char *bad, int badlen,
                   const char **hint)
{
    double f = 1;
    int e[5] = {0, 0, 0, 0, 0};
    int sign = 1;
    *hint = NULL;
    while (*s) {
        const char *w = s;
        while ((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z'))
            s++;
        int wl = (int)(s - w);
        const unit *u = lookup(w, wl);
        if (!u) {
            snprintf(bad, (size_t)badlen, "%.*s", wl > 60 ? 60 : wl, w);
            *hint = mrb_unit_hint(bad);
            return -1;
        }
        long p = 1;
        if (*s == '^') {
            char *end;
            p = strtol(s + 1, &end, 10);
            if (end == s + 1 || p < -9 || p > 9) {
                snprintf(bad, (size_t)badlen, "%.*s", (int)(end - w) > 60 ? 60 : (int)(end - w), w);
                return -1;
            }
            s = end;
        }
        f *= pow(u->factor, (double)(sign * p));
        e[0] += (int)(sign * p * u->kg);
        e[1] += (int)(sign * p * u->m);
        e[2] += (int)(sign * p * u->s);
        e[3] += (int)(sign * p * u->ang);
        e[4] += (int)(sign * p * u->cyc);
        if (*s == '*')
            sign = 1, s++;
        else if (*s == '/')
            sign = -1, s++;
        else if (*s) {
            snprintf(bad, (size_t)badlen, "%s", s);
            return -1;
        }
    }
    for (int i = 0; i < 5; i++) {
        if (e[i] < -MRB_DIM_MAX || e[i] > MRB_DIM_MAX) {
            snprintf(bad, (size_t)badlen, "%s", s);
            return -2;
        }
        dim->e[i] = (signed char)e[i];
    }
    *factor = f;
    return 0;
}
