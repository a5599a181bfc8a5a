/* util.h -- allocation, growing strings, arenas, string tables and
 * "did you mean" for libmrb (internal). */
#ifndef MRB_UTIL_H
#define MRB_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

void *mrb_xmalloc(size_t n);
void *mrb_xcalloc(size_t n, size_t size);
void *mrb_xrealloc(void *p, size_t n);
char *mrb_xstrdup(const char *s);
char *mrb_xstrndup(const char *s, size_t n);   /* at most n bytes of s */
/* malloc for an array of many MB written once from fresh memory (a
 * Lanczos basis, mode shapes): on transparent huge pages where the kernel
 * gives them for the asking (THP "madvise"), 2 MiB a page fault instead of
 * 4 KiB, which on a virtual machine saves seconds at 10^5 bodies.  NULL
 * when out of memory; free with free(). */
void *mrb_big_alloc(size_t bytes);
/* The same, cleared: calloc's, so that fresh pages are not written twice
 * (the kernel gives them cleared), with the same huge-page advice on the
 * whole 2 MiB pages inside the block. */
void *mrb_big_zalloc(size_t bytes);
/* The same advice on a block another allocator gave (CHOLMOD's arrays of
 * a matrix), before anything is written in it; nothing below 8 MiB. */
void mrb_huge_advice(void *p, size_t bytes);

/* Fault in the pages of the n regions [p[k], p[k] + bytes[k]) (n at most
 * MRB_PREFAULT_MAX, bytes 0 for none) on one thread of its own, ahead of
 * the one that fills them: a loop's room for its elements.  Fresh memory
 * costs its first touch, 1.5 s a GB on a virtual machine whose host backs
 * the guest's pages only then, and two cores pay it twice as fast as one.
 * The contents are not changed (madvise MADV_POPULATE_WRITE), and the
 * helper keeps no more than 64 MiB in all (its share for each) beyond what
 * mrb_prefault_filled last said is filled of each (from its p[k]), so
 * that room reserved on a wrong guess costs no more than that.
 * mrb_prefault_release(block, bytes) stops (and joins) every helper the
 * calling thread has started that works in [block, block + bytes): call it
 * before such a block is moved or freed.  mrb_prefault_stop stops it and
 * frees it.  NULL (nothing done) when no region reaches 8 MiB, on one CPU
 * (MRB_THREADS=1), on a kernel without MADV_POPULATE_WRITE (before Linux
 * 5.14), or when no thread can be had; the others take NULL. */
#define MRB_PREFAULT_MAX 4
typedef struct mrb_prefault mrb_prefault;
mrb_prefault *mrb_prefault_start(int n, void *const p[], const size_t bytes[]);
void mrb_prefault_filled(mrb_prefault *pf, int k, size_t bytes);
void mrb_prefault_release(const void *block, size_t bytes);
void mrb_prefault_stop(mrb_prefault *pf);

/* Out of memory where no caller could recover: say so, remove the
 * temporary result files and exit with MRB_EXIT_NOMEM. */
_Noreturn void mrb_oom(void);

/* How many threads the assembly may use: MRB_THREADS when it is set (1 to
 * MRB_THREADS_MAX), else the CPUs this process may run on, at most
 * MRB_THREADS_MAX. */
#define MRB_THREADS_MAX 8
int mrb_threads(void);

/* Growing, always NUL-terminated string. */
typedef struct mrb_buf {
    char *s;
    size_t len, cap;
} mrb_buf;
void mrb_buf_addn(mrb_buf *b, const char *s, size_t n);
void mrb_buf_add(mrb_buf *b, const char *s);
void mrb_buf_printf(mrb_buf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void mrb_buf_vprintf(mrb_buf *b, const char *fmt, va_list ap);
void mrb_buf_free(mrb_buf *b);

/* Bump allocator; everything is released at once. */
typedef struct mrb_arena {
    struct arena_block *head;
} mrb_arena;
void *mrb_arena_alloc(mrb_arena *a, size_t n);
char *mrb_arena_strdup(mrb_arena *a, const char *s, size_t n);
/* A copy of string s packed byte to byte after the last allocation, not
 * aligned and not cleared: many short names at their own length. */
char *mrb_arena_pack(mrb_arena *a, const char *s);
void mrb_arena_free(mrb_arena *a);
/* Release everything but keep one block for reuse. */
void mrb_arena_reset(mrb_arena *a);
/* Does name match one of the patterns in list (separated by blanks or
 * by commas outside [ ])?  A pattern is a glob with '*' (any run) and '?' (one character);
 * '[' and ']' are literal, as in the name "car[12]". */
int mrb_name_match(const char *list, const char *name);
/* The next word of a list of words separated by blanks or commas, from
 * *p: copied into w (cut to wlen - 1 characters), its length returned (0
 * at the end), *p moved past it. */
size_t mrb_next_word(const char **p, char *w, size_t wlen);

/* A point to release back to: everything allocated after the mark goes. */
typedef struct { struct arena_block *block; size_t used; } mrb_arena_mark;
mrb_arena_mark mrb_arena_here(const mrb_arena *a);
void mrb_arena_release(mrb_arena *a, mrb_arena_mark m);

/* Table from string to int (the index of a named thing, >= 0).  Names a
 * loop makes, BASE[I] with I a plain decimal number, go to a dense array
 * of their base (a family) indexed by I, found without a hash: ten million
 * of them cost 4 bytes each, and a loop's lookups walk memory in order.
 * Every other name, and an I far beyond its family's size, goes to an
 * open-addressing hash table. */
typedef struct mrb_tab_slot {
    const char *key;         /* not owned; NULL: an empty slot */
    unsigned hash;           /* of the key: most probes that miss skip strcmp */
    int val;
} mrb_tab_slot;
typedef struct mrb_tab_family {
    char *base;              /* owned */
    size_t len;
    unsigned hash;
    int *val;                /* cap; MRB_TAB_NONE where no BASE[I] */
    size_t cap, n;
} mrb_tab_family;
#define MRB_TAB_FAMILIES 64
typedef struct mrb_tab {
    mrb_tab_slot *slot;      /* cap, a power of two; open addressing */
    size_t cap, n;
    int nfam;
    mrb_tab_family *fam;     /* at most MRB_TAB_FAMILIES */
    size_t nfar;             /* names BASE[I] in the hash table: while 0, one not
                                in its family is nowhere */
} mrb_tab;
int mrb_tab_get(const mrb_tab *t, const char *key);   /* -1 when absent */
/* The value of BASE[I] when I's family holds it, without the name being
 * written out; MRB_TAB_ASK otherwise (then mrb_tab_get on "BASE[I]"
 * answers: it may be in the hash table, or absent). */
#define MRB_TAB_ASK (-3)
int mrb_tab_get_index(const mrb_tab *t, const char *base, long long i);
void mrb_tab_put(mrb_tab *t, const char *key, int val);
/* A key read once for any number of lookups, in any tables: its length,
 * whether it is BASE[I] (I a plain decimal below 10^9, no sign, no leading
 * zero), BASE's length and I, and the hashes of BASE and of the whole.  Its
 * s may be replaced by another copy of the same text, as mrb_tab_add keeps
 * s: the key's own for the table to point to. */
typedef struct mrb_tab_key {
    const char *s;
    size_t n;
    int indexed;
    size_t len;
    int idx;
    unsigned bhash, hash;
} mrb_tab_key;
mrb_tab_key mrb_tab_key_of(const char *key);
int mrb_tab_find(const mrb_tab *t, const mrb_tab_key *k);      /* mrb_tab_get */
void mrb_tab_add(mrb_tab *t, const mrb_tab_key *k, int val);   /* mrb_tab_put */
void mrb_tab_free(mrb_tab *t);

/* Write s to a terminal or log: control characters (ESC, BEL, line
 * breaks) as '?', so model text cannot drive the terminal. */
void mrb_fputs_printable(FILE *f, const char *s);
/* The same in place, keeping line breaks and tabs (a formatted message). */
void mrb_printable(char *s);

/* Never quote the lines of source src in a message (diag.c): a file that
 * is not named like a model may be anything, a password file included. */
struct mrb_diag;
void mrb_diag_hide_source(struct mrb_diag *d, int src);
/* A new mrb_diag that writes where d does, with d's limits (diag.c): one
 * for each model of a run of several, so each counts its own errors. */
struct mrb_diag *mrb_diag_new_like(const struct mrb_diag *d);

/* SIGINT and SIGTERM (interrupt.c).  mrb_interrupt_install (mrb.h): a signal removes the
 * registered temporary files and ends the process by it.  Between begin and
 * end (they nest) the first signal only sets mrb_interrupted(), which the
 * stage polls to stop at a safe point. */
void mrb_interrupt_begin(void);
void mrb_interrupt_end(void);
int mrb_interrupted(void);
void mrb_tmp_register(const char *path);
void mrb_tmp_unregister(const char *path);
/* Remove every registered temporary file now. */
void mrb_tmp_cleanup(void);
/* The status of a process that ran out of memory (mrb_xmalloc). */
#define MRB_EXIT_NOMEM 5

/* x as snprintf(buf, MRB_FMT_G_SIZE, "%.*g", prec, x) writes it, the same
 * characters, several times faster (fmt.c); returns the length. */
#define MRB_FMT_G_SIZE 32
int mrb_fmt_g(char *buf, double x, int prec);

/* Best near match of name among cand[0..n-1], or NULL. */
const char *mrb_suggest(const char *name, const char *const *cand, size_t n);

#endif
