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

static volatile sig_atomic_t flag, polling, ever;
static char *volatile tmp[NTMP];
static int installed;            /* 1: by the CLI, for good; 2: by mrb_interrupt_begin, until its end */
static struct sigaction old_int, old_term;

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
        ever = sig;
        return;
    }
    mrb_tmp_cleanup();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Install the handler for SIGINT and SIGTERM.  A SIGTERM the process
 * ignores stays ignored (a host program's choice); SIGINT is caught even
 * where the shell started mrb in the background with it ignored, so that
 * kill -INT stops a run as Ctrl-C does. */
static void install(struct sigaction *oi, struct sigaction *ot)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;          /* a slow write or wait goes on */
    sigemptyset(&sa.sa_mask);
    static const int sigs[2] = {SIGINT, SIGTERM};
    struct sigaction *old[2] = {oi, ot};
    for (int i = 0; i < 2; i++) {
        sigaction(sigs[i], NULL, old[i]);
        if (sigs[i] == SIGINT || old[i]->sa_handler != SIG_IGN)
            sigaction(sigs[i], &sa, NULL);
    }
}

void mrb_interrupt_install(void)
{
    if (installed == 1)
        return;
    install(&old_int, &old_term);
    installed = 1;
}

void mrb_interrupt_begin(void)
{
    if (!installed) {                  /* a library caller's handlers come back at the end */
        install(&old_int, &old_term);
        installed = 2;
    }
    if (!polling)
        flag = 0;
    polling++;
}

void mrb_interrupt_end(void)
{
    if (polling > 0)
        polling--;
    if (!polling && installed == 2) {
        sigaction(SIGINT, &old_int, NULL);
        sigaction(SIGTERM, &old_term, NULL);
        installed = 0;
    }
}

int mrb_was_interrupted(void)
{
    return ever;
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
