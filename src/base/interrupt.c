/* interrupt.c -- SIGINT and SIGTERM.  While a long stage polls
 * (mrb_interrupt_begin ... mrb_interrupted ... mrb_interrupt_end: the
 * transient, the frequency sweep, gnuplot), the first signal asks it to stop
 * at its next safe point, so it can keep what it has and say so.  Any other
 * signal removes the temporary files of the result files being written
 * (mrb_tmp_register) and ends the process by that signal. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define NTMP 64

static volatile sig_atomic_t flag, polling;
static char *volatile tmp[NTMP];
static int installed;

void mrb_tmp_cleanup(void)
{
    for (int i = 0; i < NTMP; i++)
        if (tmp[i])
            unlink(tmp[i]);           /* async-signal-safe */
}

static void on_signal(int sig)
{
    if (polling && !flag) {
        flag = sig;
        return;
    }
    mrb_tmp_cleanup();
    signal(sig, SIG_DFL);
    raise(sig);
}

void mrb_interrupt_install(void)
{
    if (installed)
        return;
    installed = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;          /* a slow write or wait goes on */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void mrb_interrupt_begin(void)
{
    mrb_interrupt_install();
    if (!polling)
        flag = 0;
    polling++;
}

void mrb_interrupt_end(void)
{
    if (polling > 0)
        polling--;
}

int mrb_interrupted(void)
{
    return flag;
}

void mrb_tmp_register(const char *path)
{
    for (int i = 0; i < NTMP; i++)
        if (!tmp[i]) {
            char *p = strdup(path);
            tmp[i] = p;
            return;
        }
}

void mrb_tmp_unregister(const char *path)
{
    for (int i = 0; i < NTMP; i++)
        if (tmp[i] && !strcmp(tmp[i], path)) {
            char *p = tmp[i];
            tmp[i] = NULL;
            free(p);
            return;
        }
}
