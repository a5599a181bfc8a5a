/* util.c -- allocation, growing strings, arenas, string tables, suggestions. */
#include "config.h"
#include "base/util.h"

#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

/* Out of memory where no caller could recover: say so, remove the
 * temporary files of the results being written, and end with status 5. */
_Noreturn void mrb_oom(void)
{
    fputs("mrb: out of memory (the model or its results need more memory than this process may have)\n", stderr);
    mrb_tmp_cleanup();
    exit(MRB_EXIT_NOMEM);
}

void *mrb_xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p)
        mrb_oom();
    return p;
}

void *mrb_xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (!p)
        mrb_oom();
    return p;
}

void *mrb_xrealloc(void *p, size_t n)
{
    p = realloc(p, n ? n : 1);
    if (!p)
        mrb_oom();
    return p;
}

char *mrb_xstrdup(const char *s)
{
    size_t n = strlen(s);
    char *p = mrb_xmalloc(n + 1);
    memcpy(p, s, n + 1);
    return p;
}

char *mrb_xstrndup(const char *s, size_t n)
{
    size_t l = strnlen(s, n);
    char *p = mrb_xmalloc(l + 1);
    memcpy(p, s, l);
    p[l] = 0;
    return p;
}

void mrb_buf_addn(mrb_buf *b, const char *s, size_t n)
{
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->len + n + 1)
            cap *= 2;
        b->s = mrb_xrealloc(b->s, cap);
        b->cap = cap;
    }
    memcpy(b->s + b->len, s, n);
    b->len += n;
    b->s[b->len] = '\0';
}

void mrb_buf_add(mrb_buf *b, const char *s) { mrb_buf_addn(b, s, strlen(s)); }

void mrb_buf_vprintf(mrb_buf *b, const char *fmt, va_list ap)
{
    char small[512];
    va_list aq;
    va_copy(aq, ap);
    int n = vsnprintf(small, sizeof small, fmt, aq);
    va_end(aq);
    if (n < 0)
        return;
    if ((size_t)n < sizeof small) {
        mrb_buf_addn(b, small, (size_t)n);
        return;
    }
    char *big = mrb_xmalloc((size_t)n + 1);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    mrb_buf_addn(b, big, (size_t)n);
    free(big);
}

void mrb_buf_printf(mrb_buf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    mrb_buf_vprintf(b, fmt, ap);
    va_end(ap);
}

void mrb_buf_free(mrb_buf *b)
{
    free(b->s);
    b->s = NULL;
    b->len = b->cap = 0;
}

struct arena_block {
    struct arena_block *next;
    size_t used, cap;
    max_align_t data[];
};

#define ALIGN_UP(x) (((x) + sizeof(max_align_t) - 1) / sizeof(max_align_t) * sizeof(max_align_t))

/* n bytes from a's newest block (a new one when they do not fit), at an
 * offset rounded up to align. */
static char *arena_take(mrb_arena *a, size_t n, size_t align)
{
    struct arena_block *b = a->head;
    size_t at = b ? (b->used + align - 1) / align * align : 0;
    if (!b || at > b->cap || b->cap - at < n) {
        size_t cap = n > 65536 ? ALIGN_UP(n) : 65536;
        b = mrb_xmalloc(sizeof *b + cap);
        b->next = a->head;
        b->used = 0;
        b->cap = cap;
        a->head = b;
        at = 0;
    }
    b->used = at + n;
    return (char *)b->data + at;
}

void *mrb_arena_alloc(mrb_arena *a, size_t n)
{
    n = ALIGN_UP(n);
    void *p = arena_take(a, n, sizeof(max_align_t));
    memset(p, 0, n);
    return p;
}

char *mrb_arena_strdup(mrb_arena *a, const char *s, size_t n)
{
    char *p = mrb_arena_alloc(a, n + 1);
    memcpy(p, s, n);
    p[n] = '\0';
    return p;
}

char *mrb_arena_pack(mrb_arena *a, const char *s)
{
    size_t n = strlen(s) + 1;
    return memcpy(arena_take(a, n, 1), s, n);
}

void mrb_arena_reset(mrb_arena *a)
{
    struct arena_block *b = a->head;
    if (!b)
        return;
    struct arena_block *keep = b;          /* the newest is the largest */
    for (b = b->next; b;) {
        struct arena_block *next = b->next;
        free(b);
        b = next;
    }
    keep->next = NULL;
    keep->used = 0;
    a->head = keep;
}

mrb_arena_mark mrb_arena_here(const mrb_arena *a)
{
    mrb_arena_mark m = { a->head, a->head ? a->head->used : 0 };
    return m;
}

void mrb_arena_release(mrb_arena *a, mrb_arena_mark m)
{
    while (a->head && a->head != m.block) {       /* blocks newer than the mark */
        struct arena_block *next = a->head->next;
        free(a->head);
        a->head = next;
    }
    if (a->head)
        a->head->used = m.used;
}

void mrb_arena_free(mrb_arena *a)
{
    struct arena_block *b = a->head;
    while (b) {
        struct arena_block *next = b->next;
        free(b);
        b = next;
    }
    a->head = NULL;
}

static uint64_t fnv(const char *s, size_t n)
{
    uint64_t h = 1469598103934665603ULL;     /* FNV-1a */
    for (size_t k = 0; k < n; k++)
        h = (h ^ (unsigned char)s[k]) * 1099511628211ULL;
    return h;
}

#define MRB_TAB_NONE INT_MIN

mrb_tab_key mrb_tab_key_of(const char *key)
{
    mrb_tab_key k = {key, strlen(key), 0, 0, 0, 0, 0};
    size_t n = k.n;
    k.hash = (unsigned)fnv(key, n);
    if (n < 4 || key[n - 1] != ']')
        return k;
    size_t d = n - 1;                          /* one past the last digit */
    while (d > 0 && key[d - 1] >= '0' && key[d - 1] <= '9')
        d--;
    size_t nd = n - 1 - d;
    if (d < 2 || key[d - 1] != '[' || nd == 0 || nd > 9 || (nd > 1 && key[d] == '0'))
        return k;
    int v = 0;
    for (size_t q = d; q < n - 1; q++)
        v = 10 * v + (key[q] - '0');
    k.indexed = 1;
    k.len = d - 1;
    k.idx = v;
    k.bhash = (unsigned)fnv(key, k.len);
    return k;
}

/* The family of k's base, NULL when none (or k is not indexed). */
static mrb_tab_family *family(const mrb_tab *t, const mrb_tab_key *k)
{
    if (!k->indexed)
        return NULL;
    unsigned h = k->bhash;
    for (int f = 0; f < t->nfam; f++)
        if (t->fam[f].hash == h && t->fam[f].len == k->len && !memcmp(t->fam[f].base, k->s, k->len))
            return &t->fam[f];
    return NULL;
}

/* k's value in family f, NULL when f has none for it. */
static int *family_val(mrb_tab_family *f, const mrb_tab_key *k)
{
    return f && (size_t)k->idx < f->cap && f->val[k->idx] != MRB_TAB_NONE ? &f->val[k->idx] : NULL;
}

static int hash_get(const mrb_tab *t, const char *key, unsigned h)
{
    if (!t->cap)
        return -1;
    for (size_t i = h & (t->cap - 1);; i = (i + 1) & (t->cap - 1)) {
        const mrb_tab_slot *s = &t->slot[i];
        if (!s->key)
            return -1;
        if (s->hash == h && !strcmp(s->key, key))
            return s->val;
    }
}

int mrb_tab_find(const mrb_tab *t, const mrb_tab_key *k)
{
    const int *v = family_val(family(t, k), k);
    if (v)
        return *v;
    if (k->indexed && !t->nfar)
        return -1;
    return hash_get(t, k->s, k->hash);        /* not indexed, or placed there (mrb_tab_add) */
}

int mrb_tab_get(const mrb_tab *t, const char *key)
{
    mrb_tab_key k = mrb_tab_key_of(key);
    return mrb_tab_find(t, &k);
}

int mrb_tab_get_index(const mrb_tab *t, const char *base, long long i)
{
    if (i < 0 || i >= 1000000000)               /* not a key mrb_tab_key_of reads as indexed */
        return MRB_TAB_ASK;
    size_t len = strlen(base);
    mrb_tab_key k = {base, 0, 1, len, (int)i, (unsigned)fnv(base, len), 0};
    const int *v = family_val(family(t, &k), &k);
    return v ? *v : MRB_TAB_ASK;
}

static void tab_insert(mrb_tab *t, const char *key, int val, unsigned h)
{
    size_t i = h & (t->cap - 1);
    while (t->slot[i].key && (t->slot[i].hash != h || strcmp(t->slot[i].key, key)))
        i = (i + 1) & (t->cap - 1);
    mrb_tab_slot *s = &t->slot[i];
    if (!s->key)
        t->n++;
    s->key = key;
    s->val = val;
    s->hash = h;
}

static void hash_put(mrb_tab *t, const char *key, int val, unsigned h)
{
    if (2 * (t->n + 1) > t->cap) {
        mrb_tab old = *t;
        t->cap = old.cap ? 2 * old.cap : 64;
        size_t bytes = t->cap * sizeof *t->slot;
        t->slot = mrb_big_zalloc(bytes);      /* one slot a probe: key, hash and value together */
        if (!t->slot)
            mrb_oom();
        t->n = 0;
        for (size_t i = 0; i < old.cap; i++)
            if (old.slot[i].key)
                tab_insert(t, old.slot[i].key, old.slot[i].val, old.slot[i].hash);
        free(old.slot);
    }
    tab_insert(t, key, val, h);
}

/* Put a new indexed k in its family f (made when NULL) when I is within
 * twice the family's size and 4096 (a new family: I below 4096, at most
 * MRB_TAB_FAMILIES of them); 0 when it belongs in the hash table. */
static int family_put(mrb_tab *t, mrb_tab_family *f, const mrb_tab_key *k, int val)
{
    if (!f) {
        if (t->nfam == MRB_TAB_FAMILIES || k->idx >= 4096)
            return 0;
        if (!t->fam)
            t->fam = mrb_xcalloc(MRB_TAB_FAMILIES, sizeof *t->fam);
        f = &t->fam[t->nfam++];
        f->base = mrb_xmalloc(k->len + 1);
        memcpy(f->base, k->s, k->len);
        f->base[k->len] = 0;
        f->len = k->len;
        f->hash = k->bhash;
    }
    if ((size_t)k->idx >= f->cap) {
        if ((size_t)k->idx >= 2 * f->n + 4096)
            return 0;
        size_t cap = f->cap ? 2 * f->cap : 1024;
        while (cap <= (size_t)k->idx)
            cap *= 2;
        f->val = mrb_xrealloc(f->val, cap * sizeof *f->val);
        for (size_t q = f->cap; q < cap; q++)
            f->val[q] = MRB_TAB_NONE;
        f->cap = cap;
    }
    f->val[k->idx] = val;
    f->n++;
    return 1;
}

void mrb_tab_add(mrb_tab *t, const mrb_tab_key *k, int val)
{
    mrb_tab_family *f = family(t, k);
    int *v = family_val(f, k);
    if (v) {                                  /* there already: a new value */
        *v = val;
        return;
    }
    int far = k->indexed && t->nfar && hash_get(t, k->s, k->hash) >= 0;   /* there already, beyond its family */
    if (k->indexed && !far && family_put(t, f, k, val))
        return;
    hash_put(t, k->s, val, k->hash);
    if (k->indexed && !far)
        t->nfar++;
}

void mrb_tab_put(mrb_tab *t, const char *key, int val)
{
    mrb_tab_key k = mrb_tab_key_of(key);
    mrb_tab_add(t, &k, val);
}

void mrb_tab_free(mrb_tab *t)
{
    free(t->slot);
    t->slot = NULL;
    t->cap = t->n = 0;
    for (int f = 0; f < t->nfam; f++) {
        free(t->fam[f].base);
        free(t->fam[f].val);
    }
    free(t->fam);
    t->fam = NULL;
    t->nfam = 0;
    t->nfar = 0;
}

/* Optimal string alignment distance, capped for long names. */
static size_t distance(const char *a, const char *b)
{
    size_t n = strlen(a), m = strlen(b);
    if (n > 64 || m > 64)
        return (size_t)-1;
    size_t d[65][65];
    for (size_t i = 0; i <= n; i++)
        d[i][0] = i;
    for (size_t j = 0; j <= m; j++)
        d[0][j] = j;
    for (size_t i = 1; i <= n; i++)
        for (size_t j = 1; j <= m; j++) {
            size_t cost = a[i - 1] != b[j - 1];
            size_t v = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < v)
                v = d[i][j - 1] + 1;
            if (d[i - 1][j - 1] + cost < v)
                v = d[i - 1][j - 1] + cost;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < v)
                v = d[i - 2][j - 2] + 1;
            d[i][j] = v;
        }
    return d[n][m];
}

const char *mrb_suggest(const char *name, const char *const *cand, size_t n)
{
    size_t len = strlen(name), best = (size_t)-1;
    const char *pick = NULL;
    size_t limit = len <= 3 ? 1 : len <= 6 ? 2 : 3;
    if (n > 5000)            /* a large model: do not scan every name */
        n = 5000;
    for (size_t i = 0; i < n; i++) {
        size_t dd = distance(name, cand[i]);
        if (dd <= limit && dd < best) {
            best = dd;
            pick = cand[i];
        }
    }
    return pick;
}

/* Does pattern [p, pe) match s?  Names have no blanks: one in the
 * pattern (inside [ ], see mrb_name_match) matches nothing. */
static int glob(const char *p, const char *pe, const char *s)
{
    const char *star = NULL, *back = NULL;
    while (*s) {
        while (p < pe && (*p == ' ' || *p == '\t'))
            p++;
        if (p < pe && (*p == '?' || *p == *s)) {
            p++;
            s++;
        } else if (p < pe && *p == '*') {
            star = ++p;
            back = s;
        } else if (star) {
            p = star;
            s = ++back;
        } else
            return 0;
    }
    while (p < pe && (*p == '*' || *p == ' ' || *p == '\t'))
        p++;
    return p == pe;
}

size_t mrb_next_word(const char **p, char *w, size_t wlen)
{
    const char *s = *p;
    while (*s == ' ' || *s == '\t' || *s == ',')
        s++;
    size_t len = strcspn(s, " \t,");
    snprintf(w, wlen, "%.*s", (int)(len < wlen ? len : wlen - 1), s);
    *p = s + len;
    return len;
}

int mrb_name_match(const char *list, const char *name)
{
    const char *p = list;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == ',')
            p++;
        if (!*p)
            return 0;
        const char *e = p;
        int depth = 0;              /* a comma or blank inside [ ] is part of the name: c[3, 4] */
        while (*e && ((*e != ' ' && *e != '\t' && *e != ',') || depth > 0)) {
            depth += *e == '[' ? 1 : *e == ']' ? -1 : 0;
            e++;
        }
        if (glob(p, e, name))
            return 1;
        p = e;
    }
}

/* A byte that would drive a terminal: C0 controls and DEL. */
static int control(unsigned char c) { return c < 32 || c == 127; }

void mrb_printable(char *s)
{
    for (; *s; s++)
        if (control((unsigned char)*s) && *s != '\n' && *s != '\t')
            *s = '?';
}

void mrb_fputs_printable(FILE *f, const char *s)
{
    for (; *s; s++)
        fputc(control((unsigned char)*s) ? '?' : *s, f);
}

int mrb_threads(void)
{
    const char *v = getenv("MRB_THREADS");
    if (v && *v) {
        char *end;
        long n = strtol(v, &end, 10);
        if (*end == 0 && n >= 1)
            return n > MRB_THREADS_MAX ? MRB_THREADS_MAX : (int)n;
    }
    int n = 1;
#ifdef CPU_COUNT
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0)
        n = CPU_COUNT(&set);
#else
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    n = c > 0 ? (int)c : 1;
#endif
    return n < 1 ? 1 : n > MRB_THREADS_MAX ? MRB_THREADS_MAX : n;
}

#define HUGE_PAGE ((size_t)2 << 20)
#define BIG_BLOCK (4 * HUGE_PAGE)             /* from here on, a block is worth huge pages */

/* Ask for transparent huge pages on the whole 2 MiB pages of [p, p + bytes)
 * (advice only: a refusal is harmless). */
void mrb_huge_advice(void *p, size_t bytes)
{
    if (bytes < BIG_BLOCK)
        return;
#ifdef MADV_HUGEPAGE
    uintptr_t a = ((uintptr_t)p + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE,
              e = ((uintptr_t)p + bytes) / HUGE_PAGE * HUGE_PAGE;
    if (e > a)
        madvise((void *)a, e - a, MADV_HUGEPAGE);
#else
    (void)p, (void)bytes;
#endif
}

/* The helper of mrb_prefault_start: its regions faulted in, 2 MiB at a
 * time, each never more than its share of PREFAULT_AHEAD beyond what the
 * caller has filled of it, until done, stopped or refused.  The helpers a
 * thread has started are on its list `live`, so that mrb_prefault_release
 * can stop them before a block they work in is moved. */
#define PREFAULT_AHEAD ((size_t)64 << 20)
struct mrb_prefault {
    pthread_t th;
    int n;
    char *p[MRB_PREFAULT_MAX];
    size_t bytes[MRB_PREFAULT_MAX];
    atomic_size_t filled[MRB_PREFAULT_MAX];
    atomic_int stop;
    int joined;
    struct mrb_prefault *next;
};

static _Thread_local struct mrb_prefault *live;

static void *prefault_run(void *arg)
{
    struct mrb_prefault *pf = arg;
#ifdef MADV_POPULATE_WRITE
    size_t done[MRB_PREFAULT_MAX] = {0}, ahead = PREFAULT_AHEAD / (size_t)pf->n / 4096 * 4096;
    while (!atomic_load_explicit(&pf->stop, memory_order_relaxed)) {
        int work = 0, left = 0;
        for (int k = 0; k < pf->n; k++) {
            if (done[k] >= pf->bytes[k])
                continue;
            left = 1;
            size_t lim = atomic_load_explicit(&pf->filled[k], memory_order_relaxed) / 4096 * 4096;
            lim = lim >= pf->bytes[k] || pf->bytes[k] - lim <= ahead ? pf->bytes[k] : lim + ahead;
            if (done[k] >= lim)
                continue;       /* far enough ahead of this one */
            size_t n = lim - done[k] < HUGE_PAGE ? lim - done[k] : HUGE_PAGE;
            if (madvise(pf->p[k] + done[k], n, MADV_POPULATE_WRITE))
                done[k] = pf->bytes[k];  /* refused: the writer's own faults then */
            else
                done[k] += n;
            work = 1;
        }
        if (!left)
            break;
        if (!work)
            usleep(2000);       /* let the writer come closer */
    }
#endif
    return NULL;
}

mrb_prefault *mrb_prefault_start(int n, void *const p[], const size_t bytes[])
{
#ifdef MADV_POPULATE_WRITE
    if (n < 1 || n > MRB_PREFAULT_MAX || mrb_threads() < 2)
        return NULL;
    struct mrb_prefault *pf = calloc(1, sizeof *pf);
    if (!pf)
        return NULL;
    pf->n = n;
    int any = 0;
    for (int k = 0; k < n; k++) {
        uintptr_t a = ((uintptr_t)p[k] + 4095) / 4096 * 4096, e = ((uintptr_t)p[k] + bytes[k]) / 4096 * 4096;
        if (p[k] && bytes[k] >= BIG_BLOCK && e > a) {
            pf->p[k] = (char *)a;
            pf->bytes[k] = e - a;
            any = 1;
        }
        atomic_init(&pf->filled[k], 0);
    }
    /* a kernel before 5.14 refuses it: then nothing at all */
    for (int k = 0; k < n && any; k++)
        if (pf->bytes[k]) {
            any = madvise(pf->p[k], 4096, MADV_POPULATE_WRITE) == 0;
            break;
        }
    atomic_init(&pf->stop, 0);
    if (!any || pthread_create(&pf->th, NULL, prefault_run, pf)) {
        free(pf);
        return NULL;
    }
    pf->next = live;
    live = pf;
    return pf;
#else
    (void)n, (void)p, (void)bytes;
    return NULL;
#endif
}

void mrb_prefault_filled(mrb_prefault *pf, int k, size_t bytes)
{
    if (pf && k >= 0 && k < pf->n)
        atomic_store_explicit(&pf->filled[k], bytes, memory_order_relaxed);
}

static void prefault_join(struct mrb_prefault *pf)
{
    if (pf->joined)
        return;
    atomic_store(&pf->stop, 1);
    pthread_join(pf->th, NULL);
    pf->joined = 1;
}

void mrb_prefault_release(const void *block, size_t bytes)
{
    uintptr_t a = (uintptr_t)block, e = a + bytes;
    for (struct mrb_prefault *pf = live; pf; pf = pf->next)
        for (int k = 0; k < pf->n && !pf->joined; k++)
            if (pf->bytes[k] && (uintptr_t)pf->p[k] < e && (uintptr_t)pf->p[k] + pf->bytes[k] > a)
                prefault_join(pf);
}

void mrb_prefault_stop(mrb_prefault *pf)
{
    if (!pf)
        return;
    prefault_join(pf);
    for (struct mrb_prefault **q = &live; *q; q = &(*q)->next)
        if (*q == pf) {
            *q = pf->next;
            break;
        }
    free(pf);
}

void *mrb_big_alloc(size_t bytes)
{
    if (bytes < BIG_BLOCK)
        return malloc(bytes);
    void *p = NULL;
    if (posix_memalign(&p, HUGE_PAGE, bytes))
        return NULL;
    mrb_huge_advice(p, bytes);
    return p;
}

void *mrb_big_zalloc(size_t bytes)
{
    void *p = calloc(1, bytes);
    if (p)
        mrb_huge_advice(p, bytes);
    return p;
}
