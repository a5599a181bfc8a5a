/* ast.h -- the syntax tree the parser builds and the evaluator walks
 * (internal).  Nodes live in an arena owned by the parse, so error recovery
 * never leaks and nothing needs a bison %destructor. */
#ifndef MRB_AST_H
#define MRB_AST_H

#include "mrb.h"
#include "base/util.h"

enum {
    /* expressions */
    N_NUM, N_ID, N_CALL, N_MEMBER, N_BIN, N_NEG, N_TUPLE, N_UNIT, N_ARG, N_STRING,
    /* statements and block items */
    N_TITLE, N_LET, N_GRAVITY, N_BLOCK, N_ITEM, N_CONNECT, N_END, N_SETTING, N_DAMPSTMT,
    N_FOR, N_IF, N_INCLUDE, N_TYPEDEF, N_NOT, N_COND, N_MPC
};

/* Block kinds and item keywords (n->op for N_BLOCK and N_ITEM). */
enum {
    K_BODY, K_MOUNT, K_LOAD, K_LINK, K_JOINT, K_PART, K_ANALYSIS,
    K_SHAPE, K_DENSITY, K_MASS, K_INERTIA, K_AT, K_PLACE, K_ORIENT, K_POINT,
    K_STIFFNESS, K_DAMPING, K_RSTIFFNESS, K_RDAMPING, K_ON, K_FORCE, K_MOMENT, K_LOSS, K_BASE,
    K_CENTRE, K_JKIND, K_RLOSS, K_TRAVEL, K_UNBALANCE, K_SPEED, K_PHASE,
    K_FOR, K_IF          /* containers of statements, for the scanner's open blocks */
};
extern const char *const mrb_keyword_name[];

typedef struct mrb_node {
    int kind, op;
    mrb_loc loc;             /* the whole construct (N_BLOCK: its name) */
    mrb_loc loc2;            /* N_UNIT: the unit; N_BLOCK: its '{' */
    const char *s;           /* name, unit text, string */
    double x;                /* N_NUM */
    struct mrb_node *a, *b;  /* operands, item values */
    struct mrb_node *c;      /* N_IF/N_COND: the else part; N_FOR: the body; N_BLOCK: its type */
    struct mrb_node *ix;     /* N_ID, N_BLOCK: the index list (N_TUPLE) of name[i, j] */
    struct mrb_node *list;   /* arguments, tuple elements, block items */
    struct mrb_node *next;   /* sibling in a list */
    struct mrb_node *tail;   /* last of list, for appending */
    int n;                   /* list length */
    int broken;              /* N_BLOCK: had a syntax error inside */
    void *memo;              /* the evaluator's: the value of a pure expression,
                                kept from its second evaluation (src/lang/expr.c) */
    void *plan;              /* the evaluator's, N_BLOCK: what a statement run again
                                and again keeps of its items (src/lang/plan.c) */
    void *merged;            /* the evaluator's, N_BLOCK of a type: its items and the
                                type's, listed once (src/lang/control.c) */
} mrb_node;

#define MRB_MAX_OPEN 64

/* Parser state shared by the scanner and the parser. */
typedef struct mrb_pstate {
    void *scanner;
    mrb_diag *diag;
    mrb_arena *arena;        /* where nodes and token strings go now */
    mrb_arena *spare;        /* with on_stmt: the arena of the statement before */
    int src;
    mrb_node *first, *last;  /* top-level statements, when on_stmt is NULL */
    /* Called with each complete statement; its nodes are released after
       the next statement, so memory stays bounded by one statement. */
    void (*on_stmt)(void *user, const mrb_node *n);
    void *user;
    /* scanner state */
    int line, col;
    int paren;               /* () depth: newlines inside are not EOL */
    int nl_in_paren, paren_broken, paren_reported, pending_eol;
    mrb_loc paren_loc;       /* the outermost open '(' */
    int nl_line[2], nl_col[2];   /* the newline not yet turned into EOL: first and last */
    int last_tok;            /* last token returned, to add a final EOL */
    int block_kw;            /* last block keyword seen (K_*), -1 none */
    const char *block_name;  /* the name after it (NULL: not yet seen) */
    char block_id[64];
    struct { int kw; char name[64]; mrb_loc loc; } open[MRB_MAX_OPEN];   /* kw -1: no keyword */
    int nopen;
    int badchar;             /* the scanner already reported this token */
    int supplied;            /* the last '}' was supplied by the scanner, its error reported */
    int ident_after_value;   /* the last name came right after a value */
    char last_ident[64];
    mrb_buf str;             /* the string being scanned */
    mrb_loc str_loc;
} mrb_pstate;

mrb_node *mrb_node_new(mrb_pstate *ps, int kind, mrb_loc loc);
/* Append x to the list of parent; returns parent. */
mrb_node *mrb_node_append(mrb_node *parent, mrb_node *x);

/* Parse text into ps->first.  Returns the number of syntax errors. */
int mrb_syntax(mrb_pstate *ps, const char *text, size_t len);

#endif
