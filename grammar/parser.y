/* parser.y -- the grammar of mrb's model language: a pure bison parser that
 * builds the syntax tree of ast.h.  Statements end at a newline or ';'. */
%code requires {
#include "ast.h"
}

%code provides {
int mrb_yylex(MRB_YYSTYPE *lval, MRB_YYLTYPE *lloc, void *scanner);
mrb_loc mrb_yyloc(const mrb_pstate *ps, const MRB_YYLTYPE *l);
}

%code {
#include "config.h"
#include <string.h>
#include "lang/units.h"
#include "base/util.h"
#define yylex mrb_yylex
#define L(l) mrb_yyloc(ps, &(l))
static void yyerror(YYLTYPE *lloc, void *scanner, mrb_pstate *ps, const char *msg);
static mrb_node *bin(mrb_pstate *ps, int op, mrb_node *a, mrb_node *b, YYLTYPE l);
static mrb_node *item(mrb_pstate *ps, int kw, mrb_node *a, mrb_node *b, YYLTYPE l);
static void stmt(mrb_pstate *ps, mrb_node *n);
static mrb_node *named(mrb_pstate *ps, mrb_node *blk, int kw, mrb_node *name, mrb_node *type);
static mrb_node *typedef_node(mrb_pstate *ps, int kw, const char *name, YYLTYPE l, mrb_node *params, mrb_node *blk);
}

%define api.pure full
%define api.prefix {mrb_yy}
%define parse.error custom
%locations
%expect 0
%param {void *scanner}
%parse-param {mrb_pstate *ps}

%union {
    double num;
    const char *str;
    mrb_node *node;
    int kw;
}

%token <num> NUMBER "number"
%token <str> IDENT "name" STRING "string" UNIT "unit"
%token <str> LINKWORD "'from', 'share' or 'within' after a name"
%token EOL "end of line"
%token BADCHAR "invalid character"
%token TITLE "'title'" LET "'let'" GRAVITY "'gravity'" ANALYSIS "'analysis'"
%token <kw> BODY "'body'" MOUNT "'mount'" LOAD "'load'"
%token SHAPE "'shape'" DENSITY "'density'" MASS "'mass'" INERTIA "'inertia'"
%token AT "'at'" PLACE "'place'" ORIENT "'orient'" POINT "'point'"
%token CONNECT "'connect'" TO "'to'" STIFFNESS "'stiffness'" DAMPING "'damping'"
%token LINK "'link'" CENTRE "'centre'" JOINT "'joint'" CONSTRAINT "'constraint'" PART "'part'"
%token <kw> JKIND "joint kind"
%token TRAVEL "'travel'" UNBALANCE "'unbalance'" SPEED "'speed'" PHASE "'phase'" ABOUT "'about'"
%token ROTATIONAL "'rotational'" ON "'on'" FORCE "'force'" MOMENT "'moment'" LOSS "'loss'" BASE "'base'"
%token FOR "'for'" IN "'in'" IF "'if'" THEN "'then'" ELSE "'else'" INCLUDE "'include'" TYPE "'type'"
%token DOTDOT "'..'" EQ "'=='" NE "'!='" LE "'<='" GE "'>='" AND "'and'" OR "'or'" NOT "'not'"

%type <node> expr postfix primary args arglist arg exprlist item items block end
%type <node> typeparams settings setting statement stmts sblock elsepart name bodyref typeuse
%type <str> member

%precedence THENELSE
%left OR
%left AND
%precedence NOT
%nonassoc EQ NE '<' '>' LE GE
%left '+' '-'
%left '*' '/'
%precedence UMINUS
%right '^'

%%

program
    : %empty
    | program line
    ;

line
    : EOL
    | statement EOL                     { stmt(ps, $1); }
    | error EOL                         { yyerrok; }
    ;

statement
    : TITLE STRING                      { mrb_node *n = mrb_node_new(ps, N_TITLE, L(@2)); n->s = $2; $$ = n; }
    | LET IDENT '=' expr                { mrb_node *n = mrb_node_new(ps, N_LET, L(@2)); n->s = $2; n->a = $4; $$ = n; }
    | LET IDENT error                   { mrb_node *n = mrb_node_new(ps, N_LET, L(@2)); n->s = $2; n->broken = 1; $$ = n; }
    | GRAVITY expr                      { mrb_node *n = mrb_node_new(ps, N_GRAVITY, L(@1)); n->a = $2; $$ = n; }
    | DAMPING expr                      { mrb_node *n = mrb_node_new(ps, N_DAMPSTMT, L(@1)); n->a = $2; $$ = n; }
    | BODY name block                   { $$ = named(ps, $3, K_BODY, $2, NULL); }
    | MOUNT name block                  { $$ = named(ps, $3, K_MOUNT, $2, NULL); }
    | LOAD name block                   { $$ = named(ps, $3, K_LOAD, $2, NULL); }
    | LINK name block                   { $$ = named(ps, $3, K_LINK, $2, NULL); }
    | LINK name ':' typeuse block       { $$ = named(ps, $5, K_LINK, $2, $4); }
    | LINK TYPE IDENT typeparams block  { $$ = typedef_node(ps, K_LINK, $3, @3, $4, $5); }
    | JOINT name block                  { $$ = named(ps, $3, K_JOINT, $2, NULL); }
    | JOINT name ':' typeuse block      { $$ = named(ps, $5, K_JOINT, $2, $4); }
    | JOINT TYPE IDENT typeparams block { $$ = typedef_node(ps, K_JOINT, $3, @3, $4, $5); }
    | CONSTRAINT name expr              { $$ = mrb_node_new(ps, N_MPC, $2->loc); $$->b = $2; $$->a = $3; }
    | PART name block                   { $$ = named(ps, $3, K_PART, $2, NULL); }
    | PART name ':' typeuse block       { $$ = named(ps, $5, K_PART, $2, $4); }
    | BODY name ':' typeuse block       { $$ = named(ps, $5, K_BODY, $2, $4); }
    | MOUNT name ':' typeuse block      { $$ = named(ps, $5, K_MOUNT, $2, $4); }
    | LOAD name ':' typeuse block       { $$ = named(ps, $5, K_LOAD, $2, $4); }
    | BODY TYPE IDENT typeparams block  { $$ = typedef_node(ps, K_BODY, $3, @3, $4, $5); }
    | MOUNT TYPE IDENT typeparams block { $$ = typedef_node(ps, K_MOUNT, $3, @3, $4, $5); }
    | LOAD TYPE IDENT typeparams block  { $$ = typedef_node(ps, K_LOAD, $3, @3, $4, $5); }
    | FOR IDENT IN expr DOTDOT expr sblock
                                        { $$ = mrb_node_new(ps, N_FOR, L(@2)); $$->s = $2; $$->a = $4; $$->b = $6;
                                          $$->c = $7; }
    | IF expr sblock elsepart           { $$ = mrb_node_new(ps, N_IF, L(@1)); $$->a = $2; $$->b = $3; $$->c = $4; }
    | INCLUDE STRING                    { $$ = mrb_node_new(ps, N_INCLUDE, L(@2)); $$->s = $2; }
    | ANALYSIS IDENT                    { mrb_node *n = mrb_node_new(ps, N_BLOCK, L(@2)); n->op = K_ANALYSIS; n->s = $2; $$ = n; }
    | ANALYSIS IDENT '{' settings '}'   { $4->op = K_ANALYSIS; $4->s = $2; $4->loc = L(@2); $4->loc2 = L(@3); $$ = $4; }
    | BASE '{' settings '}'             { $3->op = K_BASE; $3->s = "base"; $3->loc = L(@1); $$ = $3; }
    | BASE '{' settings setting '}'     { mrb_node_append($3, $4); $3->op = K_BASE; $3->s = "base"; $3->loc = L(@1); $$ = $3; }
    | BASE '{' settings error '}'       { $3->broken = 1; yyerrok; $3->op = K_BASE; $3->s = "base"; $3->loc = L(@1); $$ = $3; }
    | BASE name '{' settings '}'        { $$ = named(ps, $4, K_BASE, $2, NULL); $$->x = 1; }
    | BASE name '{' settings setting '}'
                                        { mrb_node_append($4, $5); $$ = named(ps, $4, K_BASE, $2, NULL); $$->x = 1; }
    | BASE name '{' settings error '}'  { $4->broken = 1; yyerrok; $$ = named(ps, $4, K_BASE, $2, NULL); $$->x = 1; }
    | ANALYSIS IDENT '{' settings error '}'
                                        { $4->broken = 1; yyerrok; $4->op = K_ANALYSIS; $4->s = $2; $4->loc = L(@2); $4->loc2 = L(@3); $$ = $4; }
    | ANALYSIS IDENT '{' settings setting '}'
                                        { mrb_node_append($4, $5); $4->op = K_ANALYSIS; $4->s = $2; $4->loc = L(@2); $4->loc2 = L(@3); $$ = $4; }
    ;

elsepart
    : %empty                            { $$ = NULL; }
    | ELSE sblock                       { $$ = $2; }
    | ELSE IF expr sblock elsepart      { $$ = mrb_node_new(ps, N_IF, L(@2)); $$->a = $3; $$->b = $4; $$->c = $5; }
    ;

sblock
    : '{' stmts '}'                     { $$ = $2; $$->loc2 = L(@1); }
    | '{' stmts statement '}'           { $$ = mrb_node_append($2, $3); $$->loc2 = L(@1); }
    | '{' stmts error '}'               { $$ = $2; $$->loc2 = L(@1); $$->broken = 1; yyerrok; }
    ;

stmts
    : %empty                            { $$ = mrb_node_new(ps, N_BLOCK, L(@$)); }
    | stmts EOL                         { $$ = $1; }
    | stmts statement EOL               { $$ = mrb_node_append($1, $2); }
    | stmts error EOL                   { $$ = $1; $$->broken = 1; yyerrok; }
    ;

name
    : IDENT                             { $$ = mrb_node_new(ps, N_ID, L(@1)); $$->s = $1; }
    | IDENT '[' exprlist ']'            { $$ = mrb_node_new(ps, N_ID, L(@$)); $$->s = $1; $$->ix = $3; }
    ;

typeuse
    : IDENT                             { $$ = mrb_node_new(ps, N_CALL, L(@1)); $$->s = $1; }
    | IDENT '(' args ')'                { $$ = $3; $$->kind = N_CALL; $$->s = $1; $$->loc = L(@1); }
    ;

typeparams
    : %empty                            { $$ = NULL; }
    | '(' args ')'                      { $$ = $2; }
    ;

block
    : '{' items '}'                     { $$ = $2; $$->loc2 = L(@1); }
    | '{' items item '}'                { $$ = mrb_node_append($2, $3); $$->loc2 = L(@1); }
    | '{' items error '}'               { $$ = $2; $$->loc2 = L(@1); $$->broken = 1; yyerrok; }
    ;

items
    : %empty                            { $$ = mrb_node_new(ps, N_BLOCK, L(@$)); }
    | items EOL                         { $$ = $1; }
    | items item EOL                    { $$ = mrb_node_append($1, $2); }
    | items error EOL                   { $$ = $1; $$->broken = 1; yyerrok; }
    ;

item
    : SHAPE expr                        { $$ = item(ps, K_SHAPE, $2, NULL, @1); }
    | DENSITY expr                      { $$ = item(ps, K_DENSITY, $2, NULL, @1); }
    | MASS expr                         { $$ = item(ps, K_MASS, $2, NULL, @1); }
    | INERTIA expr                      { $$ = item(ps, K_INERTIA, $2, NULL, @1); }
    | AT expr                           { $$ = item(ps, K_AT, $2, NULL, @1); }
    | PLACE expr AT expr                { $$ = item(ps, K_PLACE, $2, $4, @1); }
    | PLACE POINT '(' args ')' AT expr  { $4->kind = N_CALL; $4->s = "point"; $4->loc = L(@2);
                                          $$ = item(ps, K_PLACE, $4, $7, @1); }
    | ORIENT expr                       { $$ = item(ps, K_ORIENT, $2, NULL, @1); }
    | POINT IDENT AT expr               { $$ = item(ps, K_POINT, $4, NULL, @1); $$->s = $2; $$->loc = L(@2); }
    | STIFFNESS expr                    { $$ = item(ps, K_STIFFNESS, $2, NULL, @1); }
    | DAMPING expr                      { $$ = item(ps, K_DAMPING, $2, NULL, @1); }
    | ROTATIONAL STIFFNESS expr         { $$ = item(ps, K_RSTIFFNESS, $3, NULL, @1); }
    | ROTATIONAL DAMPING expr           { $$ = item(ps, K_RDAMPING, $3, NULL, @1); }
    | ROTATIONAL LOSS expr              { $$ = item(ps, K_RLOSS, $3, NULL, @1); }
    | LOSS expr                         { $$ = item(ps, K_LOSS, $2, NULL, @1); }
    | CENTRE expr                       { $$ = item(ps, K_CENTRE, $2, NULL, @1); }
    | TRAVEL expr                       { $$ = item(ps, K_TRAVEL, $2, NULL, @1); }
    | UNBALANCE expr ABOUT expr         { $$ = item(ps, K_UNBALANCE, $2, $4, @1); }
    | UNBALANCE expr                    { $$ = item(ps, K_UNBALANCE, $2, NULL, @1); }
    | SPEED expr                        { $$ = item(ps, K_SPEED, $2, NULL, @1); }
    | PHASE expr                        { $$ = item(ps, K_PHASE, $2, NULL, @1); }
    | PART name                         { $$ = item(ps, K_PART, NULL, $2, @1); }
    | JKIND                             { $$ = item(ps, K_JKIND, NULL, NULL, @1); $$->x = $1; }
    | JKIND expr                        { $$ = item(ps, K_JKIND, $2, NULL, @1); $$->x = $1; }
    | ON name                           { $$ = item(ps, K_ON, NULL, $2, @2); }
    | ON name AT expr                   { $$ = item(ps, K_ON, $4, $2, @2); }
    | FORCE expr                        { $$ = item(ps, K_FORCE, $2, NULL, @1); }
    | MOMENT expr                       { $$ = item(ps, K_MOMENT, $2, NULL, @1); }
    | CONNECT end TO end                { $$ = mrb_node_new(ps, N_CONNECT, L(@1)); $$->a = $2; $$->b = $4; }
    ;

end
    : bodyref                           { $$ = mrb_node_new(ps, N_END, $1->loc); $$->b = $1; }
    | bodyref AT expr                   { $$ = mrb_node_new(ps, N_END, $1->loc); $$->b = $1; $$->a = $3; }
    ;

bodyref
    : name
    | IF expr THEN bodyref ELSE bodyref { $$ = mrb_node_new(ps, N_COND, L(@1)); $$->a = $2; $$->b = $4; $$->c = $6; }
    ;

settings
    : %empty                            { $$ = mrb_node_new(ps, N_BLOCK, L(@$)); }
    | settings EOL                      { $$ = $1; }
    | settings ','                      { $$ = $1; }
    | settings setting EOL              { $$ = mrb_node_append($1, $2); }
    | settings setting ','              { $$ = mrb_node_append($1, $2); }
    | settings error EOL                { $$ = $1; $$->broken = 1; yyerrok; }
    ;

setting
    : IDENT                             { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; }
    | IDENT expr                        { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $2; }
    | IDENT ON                          { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1;   /* window on */
                                          $$->a = mrb_node_new(ps, N_ID, L(@2)); $$->a->s = "on"; }
    | IDENT expr TO expr                { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $2; $$->b = $4; $$->op = 1; }
    | IDENT expr LINKWORD expr TO expr     { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $2; $$->op = 3;
                                          $$->b = mrb_node_new(ps, N_ID, L(@3)); $$->b->s = $3; $$->b->a = $4; $$->b->b = $6; }
    | IDENT expr LINKWORD expr          { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $2; $$->op = 3;
                                          $$->b = mrb_node_new(ps, N_ID, L(@3)); $$->b->s = $3; $$->b->a = $4; }
    | IDENT IDENT '=' expr              { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $4;
                                          $$->b = mrb_node_new(ps, N_ID, L(@2)); $$->b->s = $2; }
    | IDENT IDENT '[' exprlist ']' '=' expr
                                        { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $7;
                                          $$->b = mrb_node_new(ps, N_ID, L(@2)); $$->b->s = $2; $$->b->ix = $4; }
    | IDENT '(' expr ',' exprlist ')' '=' expr
                                        { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = $1; $$->a = $8;
                                          $$->b = $5; $3->next = $5->list; $5->list = $3; $5->n++;
                                          if (!$5->tail) $5->tail = $3; $5->loc = L(@2); $$->op = 2; }
    | POINT IDENT AT expr               { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = "point"; $$->a = $4;
                                          $$->b = mrb_node_new(ps, N_ID, L(@2)); $$->b->s = $2; }
    | TO expr                           { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = "to"; $$->a = $2; }
    | AT expr                           { $$ = mrb_node_new(ps, N_SETTING, L(@1)); $$->s = "at"; $$->a = $2; }
    ;

expr
    : postfix
    | expr '+' expr                     { $$ = bin(ps, '+', $1, $3, @2); }
    | expr '-' expr                     { $$ = bin(ps, '-', $1, $3, @2); }
    | expr '*' expr                     { $$ = bin(ps, '*', $1, $3, @2); }
    | expr '/' expr                     { $$ = bin(ps, '/', $1, $3, @2); }
    | expr '^' expr                     { $$ = bin(ps, '^', $1, $3, @2); }
    | expr EQ expr                      { $$ = bin(ps, 'E', $1, $3, @2); }
    | expr NE expr                      { $$ = bin(ps, 'N', $1, $3, @2); }
    | expr '<' expr                     { $$ = bin(ps, '<', $1, $3, @2); }
    | expr '>' expr                     { $$ = bin(ps, '>', $1, $3, @2); }
    | expr LE expr                      { $$ = bin(ps, 'L', $1, $3, @2); }
    | expr GE expr                      { $$ = bin(ps, 'G', $1, $3, @2); }
    | expr AND expr                     { $$ = bin(ps, '&', $1, $3, @2); }
    | expr OR expr                      { $$ = bin(ps, '|', $1, $3, @2); }
    | NOT expr                          { $$ = mrb_node_new(ps, N_NOT, L(@1)); $$->a = $2; }
    | IF expr THEN expr ELSE expr %prec THENELSE
                                        { $$ = mrb_node_new(ps, N_COND, L(@1)); $$->a = $2; $$->b = $4; $$->c = $6; }
    | '-' expr %prec UMINUS             { $$ = mrb_node_new(ps, N_NEG, L(@1)); $$->a = $2; }
    | '+' expr %prec UMINUS             { $$ = $2; }
    ;

postfix
    : primary
    | primary UNIT                      { $$ = mrb_node_new(ps, N_UNIT, $1->loc); $$->a = $1; $$->s = $2; $$->loc2 = L(@2); }
    ;

primary
    : NUMBER                            { $$ = mrb_node_new(ps, N_NUM, L(@1)); $$->x = $1; }
    | STRING                            { $$ = mrb_node_new(ps, N_STRING, L(@1)); $$->s = $1; }
    | IDENT                             { $$ = mrb_node_new(ps, N_ID, L(@1)); $$->s = $1; }
    | IDENT '(' args ')'                { $$ = $3; $$->kind = N_CALL; $$->s = $1; $$->loc = L(@1); }
    | IDENT '[' exprlist ']'            { $$ = mrb_node_new(ps, N_ID, L(@$)); $$->s = $1; $$->ix = $3; }
    | '(' expr ')'                      { $$ = $2; }
    | '(' expr ',' exprlist ')'         { $$ = $4; $$->kind = N_TUPLE; $$->loc = L(@1);
                                          $2->next = $4->list; $4->list = $2; $4->n++; if (!$4->tail) $4->tail = $2; }
    | primary '.' member                { $$ = mrb_node_new(ps, N_MEMBER, L(@3)); $$->a = $1; $$->s = $3; }
    | primary '.' member '(' args ')'   { $$ = $5; $$->kind = N_MEMBER; $$->a = $1; $$->s = $3; $$->loc = L(@3); $$->op = 1; }
    ;

member
    : IDENT
    | POINT                             { $$ = "point"; }
    ;

exprlist
    : expr                              { $$ = mrb_node_append(mrb_node_new(ps, N_TUPLE, L(@1)), $1); }
    | exprlist ',' expr                 { $$ = mrb_node_append($1, $3); }
    ;

args
    : %empty                            { $$ = mrb_node_new(ps, N_CALL, L(@$)); }
    | arglist
    ;

arglist
    : arg                               { $$ = mrb_node_append(mrb_node_new(ps, N_CALL, L(@1)), $1); }
    | arglist ',' arg                   { $$ = mrb_node_append($1, $3); }
    ;

arg
    : expr
    | IDENT '=' expr                    { $$ = mrb_node_new(ps, N_ARG, L(@1)); $$->s = $1; $$->a = $3; }
    ;

%%

mrb_node *mrb_node_new(mrb_pstate *ps, int kind, mrb_loc loc)
{
    mrb_node *n = mrb_arena_alloc(ps->arena, sizeof *n);
    n->kind = kind;
    n->loc = n->loc2 = loc;
    return n;
}

mrb_node *mrb_node_append(mrb_node *p, mrb_node *x)
{
    if (p->tail)
        p->tail->next = x;
    else
        p->list = x;
    p->tail = x;
    x->next = NULL;
    p->n++;
    return p;
}

mrb_loc mrb_yyloc(const mrb_pstate *ps, const MRB_YYLTYPE *l)
{
    mrb_loc r = { .src = ps->src, .line = l->first_line, .col = l->first_column,
                  .eline = l->last_line, .ecol = l->last_column };
    return r;
}

static mrb_node *bin(mrb_pstate *ps, int op, mrb_node *a, mrb_node *b, YYLTYPE l)
{
    mrb_node *n = mrb_node_new(ps, N_BIN, L(l));
    n->op = op;
    n->a = a;
    n->b = b;
    return n;
}

static mrb_node *item(mrb_pstate *ps, int kw, mrb_node *a, mrb_node *b, YYLTYPE l)
{
    mrb_node *n = mrb_node_new(ps, N_ITEM, L(l));
    n->op = kw;
    n->a = a;
    n->b = b;
    return n;
}

/* A body, mount or load block: its name (perhaps indexed) and type. */
static mrb_node *named(mrb_pstate *ps, mrb_node *blk, int kw, mrb_node *name, mrb_node *type)
{
    (void)ps;
    blk->op = kw;
    blk->s = name->s;
    blk->ix = name->ix;
    blk->loc = name->loc;
    blk->c = type;
    return blk;
}

static mrb_node *typedef_node(mrb_pstate *ps, int kw, const char *name, YYLTYPE l, mrb_node *params, mrb_node *blk)
{
    mrb_node *n = mrb_node_new(ps, N_TYPEDEF, L(l));
    n->op = kw;
    n->s = name;
    n->a = params;
    n->b = blk;
    blk->op = kw;
    blk->s = name;
    return n;
}

static void stmt(mrb_pstate *ps, mrb_node *n)
{
    if (!n)
        return;
    if (ps->on_stmt) {
        ps->on_stmt(ps->user, n);
        if (ps->spare) {
            /* the spare arena holds only finished statements (statements
               start with a keyword, which carries no string) */
            mrb_arena *old = ps->spare;
            mrb_arena_reset(old);
            ps->spare = ps->arena;
            ps->arena = old;
        }
        return;
    }
    if (ps->last)
        ps->last->next = n;
    else
        ps->first = n;
    ps->last = n;
}

static void yyerror(YYLTYPE *lloc, void *scanner, mrb_pstate *ps, const char *msg)
{
    (void)scanner;
    if (!strcmp(msg, "memory exhausted"))
        mrb_error(ps->diag, L(*lloc), "the model is nested too deeply for the parser");
    else
        mrb_error(ps->diag, L(*lloc), "%s", msg);
}

/* Token names as a user reads them: a name, a number, 'body'. */
static const char *tokname(yysymbol_kind_t k)
{
    const char *s = yysymbol_name(k);
    if (k == YYSYMBOL_YYEOF)
        return "end of file";
    return s;
}

static int is_statement_start(yysymbol_kind_t k)
{
    return k == YYSYMBOL_BODY || k == YYSYMBOL_MOUNT || k == YYSYMBOL_LOAD || k == YYSYMBOL_LINK ||
           k == YYSYMBOL_JOINT || k == YYSYMBOL_CONSTRAINT ||
           k == YYSYMBOL_ANALYSIS || k == YYSYMBOL_LET || k == YYSYMBOL_TITLE || k == YYSYMBOL_BASE ||
           k == YYSYMBOL_GRAVITY || k == YYSYMBOL_FOR || k == YYSYMBOL_INCLUDE || k == YYSYMBOL_YYEOF;
}

static const char *const block_word[] = { [K_BODY] = "body", [K_MOUNT] = "mount", [K_LOAD] = "load",
                                          [K_LINK] = "link", [K_JOINT] = "joint", [K_PART] = "part",
                                          [K_ANALYSIS] = "analysis", [K_BASE] = "base", [K_FOR] = "for",
                                          [K_IF] = "if" };

static int yyreport_syntax_error(const yypcontext_t *ctx, void *scanner, mrb_pstate *ps)
{
    (void)scanner;
    yysymbol_kind_t look = yypcontext_token(ctx);
    mrb_loc loc = L(*yypcontext_location(ctx));
    if (ps->supplied && !strcmp(yysymbol_name(look), "'}'")) {
        ps->supplied = 0;    /* a '}' the scanner supplied for an unclosed block: reported already */
        return 0;
    }
    if (look == YYSYMBOL_BADCHAR || ps->badchar) {
        ps->badchar = 0;     /* the scanner said what was wrong */
        return 0;
    }
    yysymbol_kind_t exp[YYNTOKENS];
    int n = yypcontext_expected_tokens(ctx, exp, YYNTOKENS);
    if (look != YYSYMBOL_YYEOF && is_statement_start(look) &&
        (ps->nopen == 0 || ps->open[ps->nopen - 1].kw == K_FOR || ps->open[ps->nopen - 1].kw == K_IF)) {
        mrb_error(ps->diag, loc, "%s starts a new statement: end the one before it with ';' or a new line",
                  tokname(look));
        return 0;
    }
    if (ps->nopen > 0 && is_statement_start(look)) {
        int k = ps->nopen - 1;
        if (ps->open[k].kw >= 0)
            mrb_error(ps->diag, loc, "'}' expected to close '%s%s%s' opened at line %d",
                      block_word[ps->open[k].kw], ps->open[k].name[0] ? " " : "", ps->open[k].name,
                  ps->open[k].loc.line);
        else
            mrb_error(ps->diag, loc, "'}' expected to close the '{' opened at line %d", ps->open[k].loc.line);
        return 0;
    }
    if (look == YYSYMBOL_YYEOF && ps->nopen == 0 && n == 1 && exp[0] == YYSYMBOL_EOL)
        return 0;            /* cannot happen: the scanner ends with EOL */
    if (look == YYSYMBOL_EOL && ps->paren_broken) {
        ps->paren_broken = 0;
        mrb_error(ps->diag, loc, "')' expected to close '(' opened at line %d, column %d", ps->paren_loc.line,
                  ps->paren_loc.col);
        return 0;
    }
    ps->paren_broken = 0;
    if (look == YYSYMBOL_ELSE) {
        mrb_error(ps->diag, loc, "'else' without an 'if': it follows the '}' of an 'if { ... }'");
        return 0;
    }
    if (look == YYSYMBOL_IDENT && ps->ident_after_value) {
        const char *hint = mrb_unit_hint(ps->last_ident);
        if (mrb_unit_known(ps->last_ident, (int)strlen(ps->last_ident)))
            mrb_error(ps->diag, loc, "'%s(' right after a value: write '*' to multiply by a function",
                      ps->last_ident);
        else if (hint)
            mrb_error(ps->diag, loc, "unknown unit '%s' (did you mean '%s'?)", ps->last_ident, hint);
        else
            mrb_error(ps->diag, loc, "unknown unit '%s' after a value (write '*' to multiply by a name)",
                      ps->last_ident);
        return 0;
    }
    int item_start = 0;
    for (int i = 0; i < n; i++)
        if (exp[i] == YYSYMBOL_MASS || exp[i] == YYSYMBOL_CONNECT)
            item_start = 1;
    if (look == YYSYMBOL_IDENT && ps->nopen > 0 && item_start && ps->open[ps->nopen - 1].kw >= 0 &&
        ps->open[ps->nopen - 1].kw <= K_PART) {
        static const char *const items[6][9] = {
            {"shape", "density", "mass", "inertia", "at", "place", "orient", "point", "part"},
            {"connect", "stiffness", "damping", "rotational", "orient", "loss", "centre", "travel"},
            {"on", "force", "moment"},
            {"connect", "stiffness", "damping", "loss"},
            {"connect", "rigid", "ball", "hinge", "slider"},
            {"shape", "density", "mass", "inertia", "at", "place", "orient"},
        };
        static const char *const lists[6] = {
            "shape, density, mass, inertia, at, place, orient, point or part",
            "connect, stiffness, damping, rotational stiffness, rotational damping, loss, rotational loss, orient, centre or travel",
            "on, force or moment",
            "connect, stiffness, damping or loss",
            "connect, and rigid, ball, hinge AXIS or slider AXIS",
            "shape, density, mass, inertia, at, place or orient",
        };
        int kw = ps->open[ps->nopen - 1].kw;
        size_t nc = 0;
        while (nc < 9 && items[kw][nc])
            nc++;
        const char *hint = mrb_suggest(ps->last_ident, items[kw], nc);
        if (hint)
            mrb_error(ps->diag, loc, "unknown item '%s' in a %s block (did you mean '%s'?)", ps->last_ident,
                      block_word[kw], hint);
        else
            mrb_error(ps->diag, loc, "unknown item '%s' in a %s block (expected %s)", ps->last_ident,
                      block_word[kw], lists[kw]);
        return 0;
    }
    mrb_buf b = { 0 };
    if (look == YYSYMBOL_IDENT)
        mrb_buf_printf(&b, "unexpected name '%s'", ps->last_ident);
    else
        mrb_buf_printf(&b, "unexpected %s", tokname(look));
    /* the tokens that start an expression read as one: "a value" */
    int value = 0;
    for (int i = 0; i < n; i++)
        value |= exp[i] == YYSYMBOL_NUMBER;
    const char *shown[YYNTOKENS];
    int ns = 0;
    if (value)
        shown[ns++] = "a value";
    for (int i = 0; i < n; i++) {
        yysymbol_kind_t k = exp[i];
        const char *nm = yysymbol_name(k);
        if (value && (k == YYSYMBOL_NUMBER || k == YYSYMBOL_IDENT || k == YYSYMBOL_STRING || k == YYSYMBOL_IF ||
                      k == YYSYMBOL_NOT || !strcmp(nm, "'+'") || !strcmp(nm, "'-'") || !strcmp(nm, "'('")))
            continue;
        shown[ns++] = tokname(k);
    }
    if (ns > 0 && ns <= 6) {
        mrb_buf_add(&b, ", expected ");
        for (int i = 0; i < ns; i++) {
            if (i)
                mrb_buf_add(&b, i == ns - 1 ? " or " : ", ");
            mrb_buf_add(&b, shown[i]);
        }
    }
    mrb_error(ps->diag, loc, "%s", b.s);
    mrb_buf_free(&b);
    return 0;
}
