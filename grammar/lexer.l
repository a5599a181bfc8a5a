/* lexer.l -- the scanner of mrb's model language: reentrant, with locations.
 * A unit suffix ("600 mm", "(1, 2, 3) N*s/m", "7850 kg/m^3") is one token,
 * recognised only right after a number or ')' on the same line. */
%{
#include "config.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include "ast.h"
#include "lang/units.h"
#include "parser.h"
#define YYSTYPE MRB_YYSTYPE
#define YYLTYPE MRB_YYLTYPE

#define PS ((mrb_pstate *)yyextra)
#define YY_USER_ACTION advance(PS, yylloc, yytext, (int)yyleng);
#define RET(t) do { PS->last_tok = (t); PS->supplied = 0; return (t); } while (0)
/* Give back all but n characters of a match on one line. */
#define BACK(n) do { PS->line = yylloc->first_line; PS->col = yylloc->first_column + (n); yyless(n); } while (0)

static void advance(mrb_pstate *ps, YYLTYPE *l, const char *s, int n)
{
    l->first_line = ps->line;
    l->first_column = ps->col;
    for (int i = 0; i < n; i++) {
        if (s[i] == '\n') {
            ps->line++;
            ps->col = 1;
        } else
            ps->col++;
    }
    l->last_line = ps->line;
    l->last_column = ps->col - 1;
}

static mrb_loc here(mrb_pstate *ps, const YYLTYPE *l)
{
    mrb_loc r = { .src = ps->src, .line = l->first_line, .col = l->first_column,
                  .eline = l->last_line, .ecol = l->last_column };
    return r;
}

static const char *const block_words[] = { [K_BODY] = "body", [K_MOUNT] = "mount", [K_LOAD] = "load",
                                           [K_LINK] = "link", [K_JOINT] = "joint", [K_PART] = "part",
                                           [K_ANALYSIS] = "analysis", [K_BASE] = "base", [K_FOR] = "for",
                                           [K_IF] = "if" };

/* Is the innermost open '{' a list of statements (for, if, else)? */
static int in_container(const mrb_pstate *ps)
{
    return ps->nopen > 0 && (ps->open[ps->nopen - 1].kw == K_FOR || ps->open[ps->nopen - 1].kw == K_IF);
}

/* A '(' still open where it cannot be: report it once and supply the ')'
 * so that the rest of the statement still parses. */
static int unclosed_paren(mrb_pstate *ps, const YYLTYPE *l)
{
    if (!ps->paren_reported)
        mrb_error(ps->diag, here(ps, l), "')' expected to close '(' opened at line %d, column %d",
                  ps->paren_loc.line, ps->paren_loc.col);
    ps->paren_reported = 1;
    if (--ps->paren == 0)
        ps->paren_reported = 0;
    ps->nl_in_paren = 0;
    ps->last_tok = ')';
    return ')';
}

/* A block still open where a new statement starts: report it and supply
 * the '}', so the next statement is not read as part of the block. */
static int unclosed_block(mrb_pstate *ps, const YYLTYPE *l)
{
    int k = --ps->nopen;
    if (ps->open[k].kw >= 0)
        mrb_error(ps->diag, here(ps, l), "'}' expected to close '%s%s%s' opened at line %d",
                  block_words[ps->open[k].kw], ps->open[k].name[0] ? " " : "", ps->open[k].name,
                  ps->open[k].loc.line);
    else
        mrb_error(ps->diag, here(ps, l), "'}' expected to close the '{' opened at line %d", ps->open[k].loc.line);
    ps->last_tok = '}';
    ps->supplied = 1;
    return '}';
}

typedef struct { const char *word; int tok, kw; } keyword;
static const keyword keywords[] = {
    {"title", TITLE, -1}, {"let", LET, -1}, {"gravity", GRAVITY, -1},
    {"analysis", ANALYSIS, K_ANALYSIS}, {"body", BODY, K_BODY}, {"mount", MOUNT, K_MOUNT},
    {"load", LOAD, K_LOAD}, {"shape", SHAPE, -1}, {"density", DENSITY, -1},
    {"mass", MASS, -1}, {"inertia", INERTIA, -1}, {"at", AT, -1}, {"place", PLACE, -1},
    {"orient", ORIENT, -1}, {"point", POINT, -1}, {"connect", CONNECT, -1}, {"to", TO, -1},
    {"stiffness", STIFFNESS, -1}, {"damping", DAMPING, -1}, {"rotational", ROTATIONAL, -1},
    {"on", ON, -1}, {"force", FORCE, -1}, {"moment", MOMENT, -1}, {"loss", LOSS, -1}, {"base", BASE, K_BASE},
    {"for", FOR, K_FOR}, {"if", IF, K_IF}, {"else", ELSE, K_IF}, {"then", THEN, -1}, {"include", INCLUDE, -1},
    {"type", TYPE, -1}, {"link", LINK, K_LINK}, {"centre", CENTRE, -1}, {"center", CENTRE, -1},
    {"travel", TRAVEL, -1}, {"joint", JOINT, K_JOINT}, {"constraint", CONSTRAINT, -1}, {"part", PART, K_PART},
    {"rigid", JKIND, -1}, {"ball", JKIND, -1}, {"hinge", JKIND, -1}, {"slider", JKIND, -1},
    {"and", AND, -1}, {"or", OR, -1}, {"not", NOT, -1}, {"in", IN, -1},
    {"unbalance", UNBALANCE, -1}, {"speed", SPEED, -1}, {"phase", PHASE, -1}, {"about", ABOUT, -1},
};

/* End of input: close the last line with an EOL, then end. */
static mrb_loc here(mrb_pstate *ps, const YYLTYPE *l);
static int unclosed_paren(mrb_pstate *ps, const YYLTYPE *l);
static int unclosed_block(mrb_pstate *ps, const YYLTYPE *l);

static int at_eof(mrb_pstate *ps, YYLTYPE *l)
{
    l->first_line = l->last_line = ps->line;
    l->first_column = l->last_column = ps->col;
    if (ps->paren > 0)
        return unclosed_paren(ps, l);
    if (ps->nopen > 0) {
        if (ps->last_tok != EOL && ps->last_tok != '{') {
            ps->last_tok = EOL;     /* end the item line first */
            return EOL;
        }
        return unclosed_block(ps, l);
    }
    if (ps->last_tok != EOL && ps->last_tok != 0) {
        ps->last_tok = EOL;
        return EOL;
    }
    ps->last_tok = 0;
    return 0;
}

static const keyword *find_keyword(const char *s, size_t n)
{
    for (size_t i = 0; i < sizeof keywords / sizeof keywords[0]; i++)
        if (strlen(keywords[i].word) == n && !strncmp(keywords[i].word, s, n))
            return &keywords[i];
    return NULL;
}
%}

%option reentrant bison-bridge bison-locations
%option noyywrap nounput noinput never-interactive
%option prefix="mrb_yy" outfile="lex.yy.c"
%option extra-type="void *"
%option warn nodefault

%x AFTER STR NL

DIGIT   [0-9]
EXP     [eE][+-]?{DIGIT}+
NUM     {DIGIT}+(\.{DIGIT}*)?{EXP}?|\.{DIGIT}+{EXP}?
IDENT   [A-Za-z_][A-Za-z0-9_]*
FACTOR  [A-Za-z]+(\^-?{DIGIT}+)?
UNITRUN {FACTOR}([*/]{FACTOR})*
UTF8    [\xc2-\xf4][\x80-\xbf]+

%%

<AFTER>{
[ \t]*{UNITRUN}\(?  {
        /* A unit, unless the first word is a keyword or is not a unit at all;
           a trailing word that opens '(' is a function, not a unit. */
        int ws = 0;
        while (yytext[ws] == ' ' || yytext[ws] == '\t')
            ws++;
        int len = (int)yyleng;
        int w = ws;
        while (w < len && ((yytext[w] >= 'a' && yytext[w] <= 'z') || (yytext[w] >= 'A' && yytext[w] <= 'Z')))
            w++;
        BEGIN(INITIAL);
        const keyword *kw = find_keyword(yytext + ws, (size_t)(w - ws));
        if (kw && kw->tok == IN)
            kw = NULL;                   /* after a value, 'in' is the inch */
        if (kw || !mrb_unit_known(yytext + ws, w - ws)) {
            BACK(0);
        } else {
            int end = len;
            if (yytext[len - 1] == '(') {
                end = len - 1;
                while (end > ws && yytext[end - 1] != '*' && yytext[end - 1] != '/')
                    end--;
                end = end > ws ? end - 1 : ws;
            }
            if (end <= ws)
                BACK(0);
            else {
                if (end < len)
                    BACK(end);
                yylloc->first_column += ws;
                yylval->str = mrb_arena_strdup(PS->arena, yytext + ws, (size_t)(end - ws));
                RET(UNIT);
            }
        }
    }
.|\n    { BACK(0); BEGIN(INITIAL); }
<<EOF>> { BEGIN(INITIAL); return at_eof(PS, yylloc); }
}

[ \t\r]+        ;
"#"[^\n]*       ;
\n      {
        PS->nl_line[0] = yylloc->first_line;
        PS->nl_col[0] = yylloc->first_column;
        PS->nl_line[1] = yylloc->last_line;
        PS->nl_col[1] = yylloc->last_column;
        BEGIN(NL);
    }

    /* After a newline: blank and comment lines, then either 'else', which
       still belongs to the 'if' before it, or anything else, before which
       the newline ends the line.  Each character is read once (a trailing
       context over the blank lines would rescan them at every newline). */
<NL>{
[ \t\r]+        ;
"#"[^\n]*       ;
\n              ;
else/[^A-Za-z0-9_]  { BACK(0); BEGIN(INITIAL); }
.       {
        BACK(0);
        BEGIN(INITIAL);
        if (PS->paren > 0)
            PS->nl_in_paren = 1;
        else if (PS->last_tok != EOL) {
            yylloc->first_line = PS->nl_line[0];
            yylloc->first_column = PS->nl_col[0];
            yylloc->last_line = PS->nl_line[1];
            yylloc->last_column = PS->nl_col[1];
            RET(EOL);
        }
    }
<<EOF>> {
        BEGIN(INITIAL);
        if (PS->paren > 0)
            PS->nl_in_paren = 1;
        else if (PS->last_tok != EOL) {
            /* the newline ends the last line, where the old rule put it */
            yylloc->first_line = PS->nl_line[0];
            yylloc->first_column = PS->nl_col[0];
            yylloc->last_line = PS->nl_line[1];
            yylloc->last_column = PS->nl_col[1];
            RET(EOL);
        }
        return at_eof(PS, yylloc);
    }
}
";"             { if (PS->last_tok != EOL) RET(EOL); }

{DIGIT}+/".."   {
        /* 1..N: the integer before a range, not the number "1." */
        yylval->num = strtod(yytext, NULL);
        PS->ident_after_value = 0;
        RET(NUMBER);
    }
".."    { RET(DOTDOT); }
"=="    { RET(EQ); }
"!="    { RET(NE); }
"<="    { RET(LE); }
">="    { RET(GE); }

{NUM}   {
        errno = 0;
        double v = strtod(yytext, NULL);
        if (errno == ERANGE && (v > 1 || v < -1)) {
            mrb_error(PS->diag, here(PS, yylloc), "number '%.40s' is too large (largest is about 1.8e308)", yytext);
            v = 0;
        } else if (errno == ERANGE) {
            v = 0;               /* underflow to zero is harmless */
        }
        yylval->num = v;
        BEGIN(AFTER);
        PS->ident_after_value = 0;
        RET(NUMBER);
    }

{IDENT} {
        if (PS->pending_eol) {          /* after a '}' supplied by unclosed_block */
            PS->pending_eol = 0;
            BACK(0);
            RET(EOL);
        }
        const keyword *k = find_keyword(yytext, yyleng);
        int after = PS->last_tok == NUMBER || PS->last_tok == ')';
        int line_start = PS->last_tok == EOL || (PS->last_tok == '{' && in_container(PS));
        if (k && k->tok == BASE && !line_start)
            k = NULL;                    /* 'base' is a keyword only where a statement starts */
        if (k && k->tok == IN && PS->last_tok != IDENT)
            k = NULL;                    /* 'in' only in 'for NAME in' */
        int item_pos = PS->paren == 0 && (PS->last_tok == EOL || PS->last_tok == 0 || PS->last_tok == '{');
        int in_body = PS->nopen > 0 && PS->open[PS->nopen - 1].kw == K_BODY;
        static const keyword part_item = {"part", PART, -1};
        if (k && k->tok == PART && item_pos && in_body)
            k = &part_item;              /* 'part NAME' inside a body: an item, not a statement */
        if (k && (k->tok == LINK || k->tok == JOINT || k->tok == CONSTRAINT || k->tok == PART) && !item_pos)
            k = NULL;                    /* 'link', 'joint', 'constraint' start a statement, and are names elsewhere */
        if (k && k->tok == JKIND && !(item_pos && PS->nopen > 0 && PS->open[PS->nopen - 1].kw == K_JOINT))
            k = NULL;                    /* a joint's kind is an item of a joint, a name elsewhere */
        if (k && k->tok == JKIND) {
            static const char *const kinds[] = {"rigid", "ball", "hinge", "slider"};
            for (int j = 0; j < 4; j++)
                if (!strcmp(yytext, kinds[j]))
                    yylval->kw = j;
        }
        if (k && k->tok == TRAVEL && !(item_pos && PS->nopen > 0 && PS->open[PS->nopen - 1].kw == K_MOUNT))
            k = NULL;                    /* 'travel' is an item of a mount, a name elsewhere */
        int in_load = PS->nopen > 0 && PS->open[PS->nopen - 1].kw == K_LOAD;
        if (k && (k->tok == UNBALANCE || k->tok == SPEED || k->tok == PHASE) && !(item_pos && in_load))
            k = NULL;                    /* items of a load, names elsewhere */
        if (k && k->tok == ABOUT && !(in_load && !item_pos && PS->paren == 0))
            k = NULL;                    /* 'unbalance ME about AXIS' */
        if (k && k->tok == CENTRE &&
            !(item_pos && PS->nopen > 0 &&
              (PS->open[PS->nopen - 1].kw == K_MOUNT || PS->open[PS->nopen - 1].kw == K_LINK)))
            k = NULL;                    /* 'centre' is an item of a mount or link, a name elsewhere */
        if (k) {
            int starts = k->tok == LET || k->tok == BODY || k->tok == MOUNT || k->tok == LOAD || k->tok == LINK ||
                         k->tok == JOINT || k->tok == CONSTRAINT || (k->tok == PART && k->kw >= 0) ||
                         k->tok == ANALYSIS || k->tok == TITLE || k->tok == GRAVITY || k->tok == BASE ||
                         k->tok == FOR || (k->tok == IF && line_start) || k->tok == INCLUDE;
            if (starts && PS->paren == 0 && PS->nopen > 0 && PS->last_tok == EOL && !in_container(PS)) {
                BACK(0);
                PS->pending_eol = 1;
                return unclosed_block(PS, yylloc);
            }
            if (starts && PS->paren > 0 && PS->nl_in_paren) {
                /* a statement keyword on a new line inside '(': the '(' was
                   never closed; end the line here so the error is about it */
                PS->paren = 0;
                PS->nl_in_paren = 0;
                PS->paren_broken = 1;
                BACK(0);
                RET(EOL);
            }
            PS->nl_in_paren = 0;
            if (k->kw >= 0 && (k->tok != IF || line_start || PS->last_tok == ELSE)) {
                PS->block_kw = k->kw;
                PS->block_name = NULL;
            }
            RET(k->tok);
        }
        PS->nl_in_paren = 0;
        if (yyleng > 255) {
            mrb_error(PS->diag, here(PS, yylloc), "name is %d characters long; at most 255 are allowed", (int)yyleng);
            PS->badchar = 1;
            RET(BADCHAR);
        }
        yylval->str = mrb_arena_strdup(PS->arena, yytext, yyleng);
        if (PS->block_kw >= 0 && !PS->block_name) {     /* the block's name */
            size_t bn = (size_t)yyleng < sizeof PS->block_id - 1 ? (size_t)yyleng : sizeof PS->block_id - 1;
            memcpy(PS->block_id, yytext, bn);
            PS->block_id[bn] = '\0';
            PS->block_name = PS->block_id;
        }
        if (PS->last_tok == IDENT && (!strcmp(yytext, "from") || !strcmp(yytext, "share") ||
                                    !strcmp(yytext, "within")))
            RET(LINKWORD);               /* 'vary k from ...', 'decouple engine.z share ...', 'roll engine within ...' */
        PS->ident_after_value = after;
        size_t nl = (size_t)yyleng < sizeof PS->last_ident - 1 ? (size_t)yyleng : sizeof PS->last_ident - 1;
        memcpy(PS->last_ident, yytext, nl);
        PS->last_ident[nl] = '\0';
        RET(IDENT);
    }

\"      { BEGIN(STR); PS->str.len = 0; mrb_buf_add(&PS->str, ""); PS->str_loc = here(PS, yylloc); }
<STR>{
[^"\\\n]+       { mrb_buf_addn(&PS->str, yytext, yyleng); }
\\[^\n]         { char c = yytext[1] == 'n' ? '\n' : yytext[1] == 't' ? '\t' : yytext[1]; mrb_buf_addn(&PS->str, &c, 1); }
\"      {
        BEGIN(INITIAL);
        yylval->str = mrb_arena_strdup(PS->arena, PS->str.s, PS->str.len);
        yylloc->first_line = PS->str_loc.line;
        yylloc->first_column = PS->str_loc.col;
        RET(STRING);
    }
\\      { mrb_buf_add(&PS->str, "\\"); }
\\?\n   {
        BEGIN(INITIAL);
        BACK(yyleng - 1);                /* the newline still ends the line */
        mrb_error(PS->diag, PS->str_loc, "unterminated string: '\"' expected before the end of the line");
        PS->badchar = 1;
        RET(BADCHAR);
    }
<<EOF>> {
        BEGIN(INITIAL);
        mrb_error(PS->diag, PS->str_loc, "unterminated string: '\"' expected before the end of the file");
        PS->badchar = 1;
        RET(BADCHAR);
    }
}

"{"     {
        PS->paren = 0;
        if (PS->nopen < MRB_MAX_OPEN) {       /* deeper '{' are errors anyway */
            PS->open[PS->nopen].kw = PS->block_kw;
            snprintf(PS->open[PS->nopen].name, sizeof PS->open[0].name, "%s",
                     PS->block_kw >= 0 && PS->block_kw != K_IF && PS->block_name ? PS->block_name : "");
            PS->open[PS->nopen].loc = here(PS, yylloc);
            PS->nopen++;
        }
        PS->block_kw = -1;
        RET('{');
    }
"}"     {
        if (PS->paren > 0) {
            BACK(0);
            return unclosed_paren(PS, yylloc);
        }
        if (PS->nopen > 0)
            PS->nopen--;
        RET('}');
    }
"("     { if (PS->paren++ == 0) PS->paren_loc = here(PS, yylloc); RET('('); }
")"     { if (PS->paren > 0) PS->paren--; BEGIN(AFTER); PS->ident_after_value = 0; RET(')'); }
[-+*/^,=.:<>\[\]]      { RET(yytext[0]); }

{IDENT}?{UTF8}({UTF8}|[A-Za-z0-9_])* {
        /* reported, then read as a name so that the rest still parses */
        mrb_error(PS->diag, here(PS, yylloc), "a non-ASCII character in '%.*s': names, numbers and units are "
                  "ASCII (other characters belong in strings and comments)", (int)(yyleng > 60 ? 60 : yyleng), yytext);
        yylval->str = mrb_arena_strdup(PS->arena, yytext, yyleng);
        PS->ident_after_value = 0;
        RET(IDENT);
    }
.       {
        unsigned char c = (unsigned char)yytext[0];
        if (c >= 32 && c < 127)
            mrb_error(PS->diag, here(PS, yylloc), "unexpected character '%c'", c);
        else
            mrb_error(PS->diag, here(PS, yylloc), "unexpected byte 0x%02x (is this a text file?)", c);
        PS->badchar = 1;
        RET(BADCHAR);
    }

<<EOF>> { return at_eof(PS, yylloc); }

%%

int mrb_syntax(mrb_pstate *ps, const char *text, size_t len)
{
    yyscan_t sc;
    if (mrb_yylex_init_extra(ps, &sc))
        return 1;
    ps->scanner = sc;
    ps->line = ps->col = 1;
    ps->last_tok = EOL;
    ps->block_kw = -1;
    YY_BUFFER_STATE b = mrb_yy_scan_bytes(text, (int)len, sc);
    int before = mrb_diag_errors(ps->diag);
    int rc = mrb_yyparse(sc, ps);
    mrb_yy_delete_buffer(b, sc);
    mrb_yylex_destroy(sc);
    mrb_buf_free(&ps->str);
    ps->scanner = NULL;
    int errs = mrb_diag_errors(ps->diag) - before;
    return rc && !errs ? 1 : errs;
}
