/* options.h: option tables.  One table per command (and the run parameters of
 * params.c) describes every option: its name, kind, range, default, field and
 * help; one parser and one help printer work from it, so that parsing, error
 * messages and --help cannot disagree.  Like the rest of the library it
 * reports errors as an fs_status with an fs_error and writes only the help
 * text, to the FILE it is given.
 */
#ifndef FS_OPTIONS_H
#define FS_OPTIONS_H

#include "fragsed.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* What an option holds: the type of its field and how its value is read. */
typedef enum fs_opt_kind {
    FS_OPT_INT = 1,  /* int: a decimal integer in [lo, hi] */
    FS_OPT_I64,      /* int64_t: a decimal integer in [lo, hi] */
    FS_OPT_U64,      /* uint64_t: a decimal integer in [0, 2^64-1] */
    FS_OPT_F64,      /* double: a finite number in [flo, fhi], (flo, fhi] with open_lo;
                      * any finite number when [flo, fhi] = [-DBL_MAX, DBL_MAX] */
    FS_OPT_STR,      /* const char *: the argument itself (not copied), not empty */
    FS_OPT_TEXT,     /* char[size]: a copy, not empty, no line break */
    FS_OPT_ENUM,     /* int: the index of the value in words */
    FS_OPT_BOOL,     /* int64_t, 0 or 1; on the command line the value may be left out (1) */
    FS_OPT_FLAG,     /* int: set to 1; takes no value */
    FS_OPT_FLAG_OFF, /* int: set to 0 (a --no-X option); takes no value */
    FS_OPT_FUNC      /* read by set(), for values with a syntax of their own (Z0:Z1) */
} fs_opt_kind;

/* One option.  Tables are written with designated initialisers; fields a kind
 * does not use stay zero. */
typedef struct fs_opt {
    const char *name; /* without the leading "--" */
    fs_opt_kind kind;
    size_t offset;            /* of the field in the options struct (offsetof) */
    size_t size;              /* FS_OPT_TEXT: bytes of the char array */
    int64_t lo, hi;           /* FS_OPT_INT, FS_OPT_I64 */
    double flo, fhi;          /* FS_OPT_F64 */
    int open_lo;              /* FS_OPT_F64: flo itself is not allowed */
    const char *const *words; /* FS_OPT_ENUM: the values, NULL-terminated */
    /* FS_OPT_FUNC: read value into the options struct base; what names the
     * option in the message. */
    fs_status (*set)(void *base, const char *value, const char *what, fs_error *e);
    const char *def;     /* default as text; NULL: help shows the field's value */
    const char *metavar; /* the value's name in help (DIR, K); NULL: none */
    const char *help;    /* may hold line breaks: help indents the lines */
    const char *allowed; /* allowed values in help, when the kind does not tell */
    void (*allowed_fn)(char *buf, size_t n); /* ... or when they are known only at run time */
    unsigned flags; /* the caller's own marks (params.c: goes into `params`) */
} fs_opt;

/* A table and the struct its offsets refer to. */
typedef struct fs_opt_table {
    const fs_opt *opt;
    size_t n;
    void *base;
    uint64_t seen; /* out: bit i set when opt[i] was given (n <= 64) */
} fs_opt_table;

/* The arguments of one command line. */
typedef struct fs_opt_args {
    fs_opt_table *tables; /* searched in order */
    size_t ntables;
    const char **pos; /* room for the positional arguments, in order */
    size_t maxpos;    /* more than this: "unexpected argument" */
    size_t npos;      /* out */
    int help;         /* out: --help or -h was given; parsing stopped there */
    /* The message for an unknown option KEY (NULL: "unknown option '--KEY'"
     * and the list of options). */
    fs_status (*unknown)(const char *key, fs_error *e);
} fs_opt_args;

/* Parse argv[1 .. argc): `--key value`, `--key=value`, flags, positional
 * arguments.  A later option overrides an earlier one.  Fails (FS_EINVAL)
 * at the first unknown option, missing or bad value, or surplus argument,
 * with a message that names the option and what it allows. */
fs_status fs_opt_parse(fs_opt_args *a, int argc, char **argv, fs_error *e);

/* The entry called name ('_' and '-' are the same), or NULL. */
const fs_opt *fs_opt_find(const fs_opt *opt, size_t n, const char *name);
/* Set the field of o in base from its text value; `what` names it in the message. */
fs_status fs_opt_set(const fs_opt *o, void *base, const char *value, const char *what, fs_error *e);
/* Set every field whose entry has a default (def) to it. */
fs_status fs_opt_defaults(const fs_opt *opt, size_t n, void *base, fs_error *e);
/* "--a, --b, ..." (prefix "--") or "a, b, ..." (prefix ""), cut to n bytes. */
void fs_opt_names(const fs_opt *opt, size_t n, const char *prefix, char *buf, size_t size);

/* The default (as help shows it; base may be NULL) and the allowed values of o. */
void fs_opt_describe(const fs_opt *o, const void *base, char *def, size_t nd, char *allowed,
                     size_t na);

/* Print the options of a table, two lines each: the flag with its metavar and
 * help, then its default (def, else the field's value in base when base is
 * not NULL) and its allowed values. */
void fs_opt_help(FILE *f, const fs_opt_table *t);
/* fs_opt_help of every table, then the --help line. */
void fs_opt_help_all(FILE *f, const fs_opt_table *t, size_t nt);

/* The candidate (of n) that word is most likely a typing slip of: at most 1
 * edit away for a word of up to 4 letters, 2 up to 8, 3 beyond (an edit: a
 * letter inserted, deleted, changed, or two neighbours swapped; case and '_'
 * for '-' are free; never as many edits as word has letters), else one that
 * starts with word (3 letters or more); NULL: none. */
const char *fs_opt_suggest(const char *word, const char *const *cand, size_t n);

/* The run parameters' table (params.c), which `fragsed run` parses with its own. */
const fs_opt *fs_params_options(size_t *n);
/* "unknown parameter 'KEY' (known: ...)", the run's message for an unknown option. */
fs_status fs_params_unknown(const char *key, fs_error *e);

#endif
