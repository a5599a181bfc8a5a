/* blocks.c -- the one pattern of K, C, the loss stiffness and M (blocks.h):
 * built from the elements' ends and blocks, and the adding of an element's
 * block straight into the values of a matrix on it, with no triplets. */
#include "config.h"
#include "model/blocks.h"
#include "element/element.h"
#include "base/util.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static int by_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static void sort_ints(int *v, SuiteSparse_long n)
{
    if (n > 16) {
        qsort(v, (size_t)n, sizeof *v, by_int);
        return;
    }
    for (SuiteSparse_long k = 1; k < n; k++) {
        int x = v[k];
        SuiteSparse_long j = k;
        for (; j > 0 && v[j - 1] > x; j--)
            v[j] = v[j - 1];
        v[j] = x;
    }
}

/* The block of column block cb in row block rb (rb <= cb); -1 when there
 * is none. */
static SuiteSparse_long find(const mrb_blocks *bl, int rb, int cb)
{
    SuiteSparse_long lo = bl->bp[cb], hi = bl->bp[cb + 1] - 1;     /* hi: the diagonal block */
    if (rb == cb)
        return hi;
    while (lo < hi) {
        SuiteSparse_long mid = lo + (hi - lo) / 2;
        if (bl->row[mid] < rb)
            lo = mid + 1;
        else
            hi = mid;
    }
    return bl->row[lo] == rb ? lo : -1;
}

/* The 6 bits of column c of a block's mask, and how many are set. */
static unsigned column_bits(uint64_t mask, int c) { return (unsigned)(mask >> (6 * c)) & 63u; }

static int ones(unsigned bits6)
{
    static const unsigned char n[64] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 1, 2, 2, 3, 2, 3, 3, 4,
                                        2, 3, 3, 4, 3, 4, 4, 5, 1, 2, 2, 3, 2, 3, 3, 4, 2, 3, 3, 4, 3, 4, 4, 5,
                                        2, 3, 3, 4, 3, 4, 4, 5, 3, 4, 4, 5, 4, 5, 5, 6};
    return n[bits6 & 63u];
}

static int block_ones(uint64_t mask)
{
    int k = 0;
    for (int c = 0; c < 6; c++)
        k += ones(column_bits(mask, c));
    return k;
}

/* Where the sums keep the blocks of column block j: in the order of the
 * matrix's columns, column c of every block of j (rows increasing, the
 * diagonal block last) before column c + 1, so that removing the entries
 * the masks leave out gives the matrix's numbers in their order (pack
 * makes them so in place).  A column c holds 6 numbers
 * of each of the o = bp[j + 1] - bp[j] - 1 blocks off the diagonal and the
 * c + 1 of the diagonal block's upper triangle, so column block j holds
 * 36 o + 21 and starts at 36 bp[j] - 15 j. */
static SuiteSparse_long sum_base(const mrb_blocks *bl, long j) { return 36 * bl->bp[j] - 15 * j; }

static size_t sum_size(const mrb_blocks *bl) { return (size_t)sum_base(bl, bl->nb); }

/* Where row 0 of column c of block t of column block j is in the sums. */
static SuiteSparse_long sum_col(const mrb_blocks *bl, SuiteSparse_long t, long j, int c)
{
    SuiteSparse_long o = 6 * (bl->bp[j + 1] - bl->bp[j] - 1);
    return sum_base(bl, j) + c * o + c * (c + 1) / 2 + (t == bl->bp[j + 1] - 1 ? o : 6 * (t - bl->bp[j]));
}

/* Add the upper-triangle entries of the nw blocks B[w] of one element
 * (over the six coordinates of each of body[0 .. nb-1]) that are not zero,
 * as mrb_triplet_add would keep them, in the column blocks c0 .. c1 - 1,
 * into the sums sum[w] (sum_col; NULL: only mark them), and set their bits
 * in the blocks' masks.  Each entry's sum takes its numbers in the
 * elements' order, as adding into a matrix would; one search finds the
 * block of all nw. */
static inline __attribute__((always_inline)) void add_block_n(mrb_blocks *bl, double *const *sum, const int *body,
                                                              int nb, const double *const *B, int nw, int c0, int c1)
{
    int ld = 6 * nb;
    for (int ga = 0; ga < nb; ga++)
        for (int gb = 0; gb < nb; gb++) {
            int rb = body[ga], cb = body[gb];
            if (rb > cb || cb < c0 || cb >= c1)
                continue;
            SuiteSparse_long t = find(bl, rb, cb);
            if (t < 0)
                continue;
            uint64_t bits = 0;
            for (int c = 0; c < 6; c++) {
                SuiteSparse_long at = sum_col(bl, t, cb, c);
                for (int w = 0; w < nw; w++) {
                    const double *Bb = B[w] + 6 * ga * ld + 6 * gb;
                    double *S = sum[w] ? sum[w] + at : NULL;
                    for (int r = 0; r <= (rb == cb ? c : 5); r++) {
                        double v = Bb[r * ld + c];
                        if (v == 0)
                            continue;
                        bits |= (uint64_t)1 << (6 * c + r);
                        if (S)
                            S[r] += v;
                    }
                }
            }
            bl->mask[t] |= bits;
        }
}

/* add_block_n made for the common shapes (one body or two, K alone or K
 * and C), so that its loops have constant bounds. */
static void add_block(mrb_blocks *bl, double *const *sum, const int *body, int nb, const double *const *B, int nw,
                      int c0, int c1)
{
    if (nb == 2 && nw == 2)
        add_block_n(bl, sum, body, 2, B, 2, c0, c1);
    else if (nb == 1 && nw == 2)
        add_block_n(bl, sum, body, 1, B, 2, c0, c1);
    else if (nb == 2 && nw == 1)
        add_block_n(bl, sum, body, 2, B, 1, c0, c1);
    else if (nb == 1 && nw == 1)
        add_block_n(bl, sum, body, 1, B, 1, c0, c1);
    else
        add_block_n(bl, sum, body, nb, B, nw, c0, c1);
}

void mrb_blocks_mass(const mrb_body *bd, double B[36])
{
    memset(B, 0, 36 * sizeof *B);
    for (int i = 0; i < 3; i++)
        B[7 * i] = bd->mass;
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++)
            B[6 * (3 + i) + 3 + j] = bd->pr->J[3 * i + j];
}

/* The mask of the non-zeros of a body's block of M (upper triangle). */
static uint64_t mass_mask(const double B[36])
{
    uint64_t bits = 0;
    for (int c = 0; c < 6; c++)
        for (int r = 0; r <= c; r++)
            if (B[6 * r + c] != 0)
                bits |= (uint64_t)1 << (6 * c + r);
    return bits;
}

/* The body-pair blocks: each body's diagonal block and one for every pair
 * an element joins, sorted and without repeats. */
static int pair_blocks(mrb_blocks *bl, const mrb_model *m)
{
    long nb = bl->nb;
    bl->bp = calloc((size_t)nb + 1, sizeof *bl->bp);
    SuiteSparse_long *fill = malloc(((size_t)nb + 1) * sizeof *fill);
    if (!bl->bp || !fill) {
        free(fill);
        return -1;
    }
    for (long j = 0; j < nb; j++)
        bl->bp[j + 1] = 1;
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++)
        for (int i = 0, ne = (*t)->count(m); i < ne; i++) {
            int e[2];
            (*t)->ends(m, i, e);
            if (e[0] != MRB_GROUND && e[1] != MRB_GROUND && e[0] != e[1])
                bl->bp[(e[0] > e[1] ? e[0] : e[1]) + 1]++;
        }
    for (long j = 0; j < nb; j++)
        bl->bp[j + 1] += bl->bp[j];
    bl->row = malloc(((size_t)bl->bp[nb] + 1) * sizeof *bl->row);
    if (!bl->row) {
        free(fill);
        return -1;
    }
    memcpy(fill, bl->bp, ((size_t)nb + 1) * sizeof *fill);
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++)
        for (int i = 0, ne = (*t)->count(m); i < ne; i++) {
            int e[2];
            (*t)->ends(m, i, e);
            if (e[0] != MRB_GROUND && e[1] != MRB_GROUND && e[0] != e[1]) {
                int lo = e[0] < e[1] ? e[0] : e[1], hi = e[0] ^ e[1] ^ lo;
                bl->row[fill[hi]++] = lo;
            }
        }
    free(fill);
    /* sort each column block's rows, drop repeats, the diagonal last */
    SuiteSparse_long w = 0, s = 0;
    for (long j = 0; j < nb; j++) {
        SuiteSparse_long e = bl->bp[j + 1] - 1, first = w;
        sort_ints(bl->row + s, e - s);
        bl->bp[j] = w;
        for (SuiteSparse_long k = s; k < e; k++)
            if (w == first || bl->row[w - 1] != bl->row[k])
                bl->row[w++] = bl->row[k];
        bl->row[w++] = (int)j;
        s = e + 1;
    }
    bl->bp[nb] = w;
    return 0;
}

/* n doubles of zeros from SuiteSparse's allocator, since they become a
 * CHOLMOD matrix's numbers (mrb_blocks_matrix), on huge pages when large. */
static double *zeros(size_t n)
{
    double *p = SuiteSparse_calloc(n + 1, sizeof *p);
    if (p)
        mrb_huge_advice(p, (n + 1) * sizeof *p);
    return p;
}

/* Work on the column blocks c0 .. c1 - 1 of one matrix: each thread takes
 * a range, so that no two write one sum, mask or entry, and every entry
 * takes its numbers in the elements' order whatever the number of
 * threads. */
typedef struct span {
    mrb_blocks *bl;
    const mrb_model *m;
    int c0, c1;
    /* pack and blocks_matrix: the matrix, its range's first entry, which one */
    cholmod_sparse *A;
    SuiteSparse_long k0;
    int which;
    int pattern;             /* write A's p and i too (not when they are K's) */
    int values;              /* write the numbers (not when the sums are packed already) */
} span;

/* Below this many blocks one thread does it all. */
#define MRB_BLOCKS_PARALLEL 20000

/* Split the column blocks into *nt ranges of about equal numbers of
 * blocks (one when the pattern is small), each sp[k] a copy of proto. */
static void split(const mrb_blocks *bl, const span *proto, span sp[MRB_THREADS_MAX], int *nt)
{
    SuiteSparse_long nblk = bl->bp[bl->nb];
    *nt = nblk < MRB_BLOCKS_PARALLEL ? 1 : mrb_threads();
    for (int k = 0, j = 0; k < *nt; k++) {
        sp[k] = *proto;
        sp[k].c0 = j;
        if (k < *nt - 1) {
            SuiteSparse_long end = nblk * (k + 1) / *nt;
            while (j < bl->nb && bl->bp[j] < end)
                j++;
        } else
            j = (int)bl->nb;
        sp[k].c1 = j;
    }
}

/* fn on every range, the first here and the others on threads of their
 * own (here too when a thread cannot be had). */
static void run(void *(*fn)(void *), span *sp, int nt)
{
    pthread_t th[MRB_THREADS_MAX];
    int started = 1;
    while (started < nt && !pthread_create(&th[started], NULL, fn, &sp[started]))
        started++;
    fn(&sp[0]);
    for (int k = 1; k < started; k++)
        pthread_join(th[k], NULL);
    for (int k = started; k < nt; k++)
        fn(&sp[k]);
}

static void *sum_span(void *arg)
{
    const span *sp = arg;
    mrb_blocks *bl = sp->bl;
    const mrb_model *m = sp->m;
    double B[3][144];
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++)
        for (int i = 0, ne = (*t)->count(m); i < ne; i++) {
            int e[2];
            (*t)->ends(m, i, e);
            if (!((e[0] >= sp->c0 && e[0] < sp->c1) || (e[1] >= sp->c0 && e[1] < sp->c1)))
                continue;
            /* its blocks of K, C and the loss stiffness, added in one pass
               over their entries (they share the element's ends) */
            const double *blk[3];
            double *sums[3];
            int nw = 0, nb0 = 0, body0[2] = {0, 0};
            for (int w = MRB_STAMP_K; w <= MRB_STAMP_KLOSS; w++) {
                int body[2], nb = (*t)->block(m, i, w, B[w - MRB_STAMP_K], body);
                if (!nb)
                    continue;
                if (nw && (nb != nb0 || body[0] != body0[0] || (nb > 1 && body[1] != body0[1]))) {
                    add_block(bl, sums, body0, nb0, blk, nw, sp->c0, sp->c1);
                    nw = 0;
                }
                if (!nw) {
                    nb0 = nb;
                    body0[0] = body[0];
                    body0[1] = body[1];
                }
                blk[nw] = B[w - MRB_STAMP_K];
                sums[nw++] = bl->sum[MRB_BLOCKS_K + w];
            }
            if (nw)
                add_block(bl, sums, body0, nb0, blk, nw, sp->c0, sp->c1);
        }
    return NULL;
}

static void pack(mrb_blocks *bl, int which);

int mrb_blocks_build(mrb_blocks *bl, const mrb_model *m, int *lossy)
{
    *lossy = 0;
    memset(bl, 0, sizeof *bl);
    bl->nb = m->nbody;
    if (pair_blocks(bl, m))
        goto oom;
    SuiteSparse_long nblk = bl->bp[bl->nb];
    bl->mask = calloc((size_t)nblk + 1, sizeof *bl->mask);
    bl->mmask = malloc(((size_t)bl->nb + 1) * sizeof *bl->mmask);
    bl->sum[MRB_BLOCKS_K] = zeros(sum_size(bl));
    if (!bl->mask || !bl->mmask || !bl->sum[MRB_BLOCKS_K])
        goto oom;
    /* M's entries marked; its numbers, one body's each, are written from
       the bodies themselves (mrb_blocks_matrix) */
    bl->m = m;
    double B[36];
    for (int b = 0; b < m->nbody; b++) {                /* in its diagonal block, the last of its column */
        mrb_blocks_mass(&m->body[b], B);
        bl->mask[bl->bp[b + 1] - 1] |= bl->mmask[b] = mass_mask(B);
    }
    /* the sums of C and the loss stiffness only when some element has one
       (an undamped model's C is its pattern's zeros) */
    for (int w = MRB_STAMP_C; w <= MRB_STAMP_KLOSS; w++) {
        int any = 0;
        for (const mrb_element_ops *const *t = mrb_element_types; *t && !any; t++)
            for (int i = 0, ne = (*t)->count(m); i < ne && !any; i++)
                any = (*t)->stamps(m, i, w);
        if (any && !(bl->sum[MRB_BLOCKS_K + w] = zeros(sum_size(bl))))
            goto oom;
    }
    *lossy = bl->sum[MRB_BLOCKS_KL] != NULL;
    /* each element's block of each matrix made once, summed on its blocks */
    span sp[MRB_THREADS_MAX];
    int nt;
    split(bl, &(span){.bl = bl, .m = m}, sp, &nt);
    run(sum_span, sp, nt);
    for (int w = MRB_BLOCKS_K; w < MRB_BLOCKS_NMAT; w++)
        pack(bl, w);
    return 0;
oom:
    mrb_blocks_free(bl);
    return -1;
}

void mrb_blocks_free(mrb_blocks *bl)
{
    free(bl->bp);
    free(bl->row);
    free(bl->mask);
    free(bl->mmask);
    for (int w = 0; w < MRB_BLOCKS_NMAT; w++)
        SuiteSparse_free(bl->sum[w]);
    memset(bl, 0, sizeof *bl);
}

/* The entries of column block j of matrix `which`: M's are its body's
 * block's non-zeros, the others' every entry of the pattern. */
static SuiteSparse_long column_ones(const mrb_blocks *bl, int which, long j)
{
    if (which == MRB_BLOCKS_M)
        return block_ones(bl->mmask[j]);
    SuiteSparse_long nz = 0;
    for (SuiteSparse_long t = bl->bp[j]; t < bl->bp[j + 1]; t++)
        nz += block_ones(bl->mask[t]);
    return nz;
}

/* write_span for M or not (diag), with or without the pattern, with or
 * without the numbers, from the sums or not (has_sum): constants where it
 * is called, so that its loops test none of them. */
static inline __attribute__((always_inline)) void write_span_n(const span *sp, int diag, int pattern, int values,
                                                               int has_sum)
{
    const mrb_blocks *bl = sp->bl;
    SuiteSparse_long *Ap = pattern ? sp->A->p : NULL, *Ai = pattern ? sp->A->i : NULL, k = sp->k0;
    double *sum = has_sum ? bl->sum[sp->which] : NULL;
    /* the numbers: into the sums themselves, from the start of this
       range's (each is written at or before where it is read; the ranges
       are moved down to their first entries after), or into A's */
    double *w = !values ? NULL : sum ? sum + sum_base(bl, sp->c0) : (double *)sp->A->x + sp->k0;
    double mass[36];                           /* M: body j's block */
    for (long j = sp->c0; j < sp->c1; j++) {
        if (diag && values)
            mrb_blocks_mass(&bl->m->body[j], mass);
        for (int c = 0; c < 6; c++) {
            if (Ap)
                Ap[6 * j + c] = k;
            for (SuiteSparse_long t = diag ? bl->bp[j + 1] - 1 : bl->bp[j]; t < bl->bp[j + 1]; t++) {
                unsigned bits = column_bits(diag ? bl->mmask[j] : bl->mask[t], c);
                const double *S = sum && values ? sum + sum_col(bl, t, j, c) : NULL;
                for (int r = 0; r < 6; r++)
                    if (bits >> r & 1) {
                        if (Ai)
                            Ai[k] = 6L * bl->row[t] + r;
                        k++;
                        if (values)
                            *w++ = diag ? mass[6 * r + c] : S ? S[r] : 0;
                    }
            }
        }
    }
}

static void *write_span(void *arg)
{
    const span *sp = arg;
    int diag = sp->which == MRB_BLOCKS_M, has_sum = sp->bl->sum[sp->which] != NULL;
    if (!diag && !sp->pattern && sp->values && has_sum)          /* pack */
        write_span_n(sp, 0, 0, 1, 1);
    else if (!diag && sp->pattern && !sp->values)                /* K's pattern */
        write_span_n(sp, 0, 1, 0, has_sum);
    else if (diag && sp->pattern && sp->values && !has_sum)      /* M */
        write_span_n(sp, 1, 1, 1, 0);
    else
        write_span_n(sp, diag, sp->pattern, sp->values, has_sum);
    return NULL;
}

/* A matrix on K's p and i, with numbers of its own for nz entries: a
 * header and x from CHOLMOD, as cholmod_l_allocate_sparse makes them. */
static cholmod_sparse *on_pattern(const cholmod_sparse *K, size_t nz, cholmod_common *cc)
{
    cholmod_sparse *A = cholmod_l_malloc(1, sizeof *A, cc);
    if (!A)
        return NULL;
    *A = *K;
    A->nz = A->z = NULL;
    A->x = cholmod_l_malloc(nz > 0 ? nz : 1, sizeof(double), cc);
    if (!A->x) {
        cholmod_l_free(1, sizeof *A, A, cc);
        return NULL;
    }
    return A;
}

/* The column-block ranges of matrix `which` for the threads, each with
 * its first entry, in sp[0 .. *nt - 1]; the entries in all. */
static SuiteSparse_long ranges(mrb_blocks *bl, int which, span sp[MRB_THREADS_MAX], int *nt)
{
    split(bl, &(span){.bl = bl, .which = which}, sp, nt);
    SuiteSparse_long nz = 0;
    for (int k = 0; k < *nt; k++) {             /* each range's first entry */
        sp[k].k0 = nz;
        for (long j = sp[k].c0; j < sp[k].c1; j++)
            nz += column_ones(bl, which, j);
    }
    return nz;
}

/* The sums of matrix `which` made its numbers in place: the entries the
 * masks leave out removed, each range moved down to its first entry, and
 * the block shrunk to them.  Done for every matrix before
 * any of them is made, so that the numbers of K and C take their final
 * size before K's row indices take theirs. */
static void pack(mrb_blocks *bl, int which)
{
    double *sum = bl->sum[which];
    if (!sum)
        return;
    span sp[MRB_THREADS_MAX];
    int nt;
    SuiteSparse_long nz = ranges(bl, which, sp, &nt);
    for (int k = 0; k < nt; k++)
        sp[k].values = 1;
    run(write_span, sp, nt);
    for (int k = 1; k < nt; k++)                /* each range down to its first entry, in order */
        memmove(sum + sp[k].k0, sum + sum_base(bl, sp[k].c0),
                (size_t)((k + 1 < nt ? sp[k + 1].k0 : nz) - sp[k].k0) * sizeof *sum);
    int ok;
    bl->sum[which] = SuiteSparse_realloc((size_t)nz, sum_size(bl) + 1, sizeof *sum, sum, &ok);
    (void)ok;                                   /* it is the block itself when it could not shrink */
}

static cholmod_sparse *blocks_matrix(mrb_blocks *bl, int which, const cholmod_sparse *K, cholmod_common *cc)
{
    size_t n = 6 * (size_t)bl->nb;
    span sp[MRB_THREADS_MAX];
    int nt;
    SuiteSparse_long nz = ranges(bl, which, sp, &nt);
    if (K && (K->ncol != n || ((const SuiteSparse_long *)K->p)[n] != nz))
        return NULL;                    /* not K's pattern: never so (M is not on it) */
    double *packed = bl->sum[which];   /* K's, C's, KL's: compacted by mrb_blocks_build */
    cholmod_sparse *A = K ? on_pattern(K, (size_t)nz, cc)
                          : cholmod_l_allocate_sparse(n, n, (size_t)nz, 1, 1, 1, CHOLMOD_REAL, cc);
    if (!A)
        return NULL;
    if (!K) {
        mrb_huge_advice(A->p, (n + 1) * sizeof(SuiteSparse_long));
        mrb_huge_advice(A->i, (size_t)nz * sizeof(SuiteSparse_long));
    }
    if (!packed)                        /* else its numbers are the packed sums */
        mrb_huge_advice(A->x, (size_t)nz * sizeof(double));
    for (int k = 0; k < nt; k++) {
        sp[k].A = A;
        sp[k].pattern = !K;
        sp[k].values = !packed;
    }
    if (!K || !packed)
        run(write_span, sp, nt);
    if (!K)
        ((SuiteSparse_long *)A->p)[n] = nz;
    if (packed) {                       /* the sums are A's numbers now, in the place of */
        SuiteSparse_free(A->x);         /* CHOLMOD's, never written, so that CHOLMOD's */
        A->x = packed;                  /* counts of its memory stay as they were */
        bl->sum[which] = NULL;
    }
    return A;
}

cholmod_sparse *mrb_blocks_matrix(mrb_blocks *bl, int which, cholmod_common *cc)
{
    return blocks_matrix(bl, which, NULL, cc);
}

cholmod_sparse *mrb_blocks_matrix_on(mrb_blocks *bl, int which, const cholmod_sparse *K, cholmod_common *cc)
{
    return blocks_matrix(bl, which, K, cc);
}
