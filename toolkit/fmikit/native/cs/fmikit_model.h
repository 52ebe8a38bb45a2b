/*
 * The C API between the model-agnostic FMI 2.0 layer (fmikit/native/cs/fmi2_cs.c) and one model.
 *
 * A native FMU is one shared library built from: the layer, the model's generated variable table
 * (<ModelIdentifier>_variables.h, written by fmikit/native/model_header.py from the modelDescription)
 * and the model's C sources, one of which defines the model object
 *
 *     const fmikit_model FMIKIT_MODEL_SYMBOL;     (FMIKIT_MODEL_SYMBOL is set with -D at build time)
 *
 * Values. The layer owns one table `double values[n_variables]` indexed by value reference (value
 * references are 0..n-1): Reals as they are, Float32s as the doubles of their float32 values, Integers
 * and Enumerations as integral doubles (exact: they are 32-bit), Booleans as 0.0/1.0. The values a
 * double does not hold are kept beside the table, in the same block, at the variable's `offset` (bytes
 * after the table): the text of a String (at most FMIKIT_TEXT_SIZE bytes with its NUL), the 64-bit
 * integer cell of an Int8 ... UInt64 (fmikit_integer: every integer of these types exactly), the bytes of
 * a Binary (fmikit_bytes: at most FMIKIT_BINARY_SIZE); their doubles are unused. Where each type lives is
 * FMIKIT_TYPES' storage column. The model reads a text with fmikit_text(values, vr), an integer cell
 * with fmikit_cell(values, vr), and passes a String or Binary on with fmikit_copy_text /
 * fmikit_copy_bytes. Parameters and
 * Model data. `data_size` bytes of plain old data (no pointers: the layer copies it with memcpy for
 * fmi2GetFMUstate and serializes it byte for byte), zeroed by the layer before `configure`.
 *
 * Call order, as the layer guarantees it:
 *   configure  at the first need after a parameter changed (fmi2ExitInitializationMode, or fmi2GetReal
 *              in initialization mode), after the layer has checked every parameter against the
 *              variable table's bounds; it derives the model's constants and sets its state to the
 *              start values;
 *   evaluate   whenever outputs are read and are stale (inputs, parameters or state changed), and
 *              before `advance` if stale (so a law's rates are those of the inputs held over the step);
 *   advance    in fmi2DoStep: moves the state from `time` to `time + h` with the inputs in `values`.
 * Every function returns 0 on success; on failure it writes a one-line reason with fmikit_fail()
 * and returns non-zero; the layer logs "<instance>: <fmi call>: <reason>" with fmi2Error and
 * refuses later calls until fmi2Reset. The layer checks every output for finiteness after evaluate.
 *
 * The continuous part (fmikit/continuous.py; 0 / NULL for a model without continuous states): the
 * states are the model's (get/set_continuous_states copy them out of and into its data), the
 * derivatives and event indicators are functions of the states given (x), never of the model's own; the
 * discrete update at an event writes the states after it into x_new (it may change the model's data);
 * the next time event is INFINITY when there is none. The layer serves Model Exchange over them
 * (fmi2_me.c, fmi3_me.c over fmikit_continuous.c) and, for rk4, Co-Simulation by RK4 with events.
 */
#ifndef FMIKIT_MODEL_H
#define FMIKIT_MODEL_H

#include <stddef.h>

#ifndef FMIKIT_MODEL_SYMBOL
#define FMIKIT_MODEL_SYMBOL fmikit_model_object   /* the name the native build defines */
#endif

enum fmikit_causality { FMIKIT_PARAMETER = 0, FMIKIT_INPUT = 1, FMIKIT_OUTPUT = 2, FMIKIT_LOCAL = 3,
                        FMIKIT_CALCULATED = 4 /* calculatedParameter */ };
/* The native layer's types, one row each (checked against fmikit/types.py, whose rows name them in
   their `native` column, by tests/test_type_table.py): X(enum name, its value, FMI 2.0 name, FMI 3.0 name,
   storage). The FMI 2.0 name of a type FMI 2.0 has not is its FMI 3.0 one (an FMI 2.0 build of such a
   variable is refused before anything is generated). */
#define FMIKIT_TYPES(X)                                                           \
    X(FMIKIT_REAL, 0, "Real", "Float64", FMIKIT_IN_DOUBLE)                        \
    X(FMIKIT_BOOLEAN, 1, "Boolean", "Boolean", FMIKIT_IN_DOUBLE)                  \
    X(FMIKIT_INTEGER, 2, "Integer", "Int32", FMIKIT_IN_DOUBLE)                    \
    X(FMIKIT_ENUMERATION, 3, "Enumeration", "Enumeration", FMIKIT_IN_DOUBLE)      \
    X(FMIKIT_STRING, 4, "String", "String", FMIKIT_IN_TEXT)                       \
    X(FMIKIT_FLOAT32, 5, "Float32", "Float32", FMIKIT_IN_DOUBLE)                  \
    X(FMIKIT_INT8, 6, "Int8", "Int8", FMIKIT_IN_CELL)                             \
    X(FMIKIT_UINT8, 7, "UInt8", "UInt8", FMIKIT_IN_CELL)                          \
    X(FMIKIT_INT16, 8, "Int16", "Int16", FMIKIT_IN_CELL)                          \
    X(FMIKIT_UINT16, 9, "UInt16", "UInt16", FMIKIT_IN_CELL)                       \
    X(FMIKIT_UINT32, 10, "UInt32", "UInt32", FMIKIT_IN_CELL)                      \
    X(FMIKIT_INT64, 11, "Int64", "Int64", FMIKIT_IN_CELL)                         \
    X(FMIKIT_UINT64, 12, "UInt64", "UInt64", FMIKIT_IN_CELL)                      \
    X(FMIKIT_BINARY, 13, "Binary", "Binary", FMIKIT_IN_BYTES)

#define FMIKIT_TYPE_ENUM(name, value, fmi2, fmi3, storage) name = value,
enum fmikit_type { FMIKIT_TYPES(FMIKIT_TYPE_ENUM) FMIKIT_N_TYPES };
#undef FMIKIT_TYPE_ENUM
/* where a type's values live: the double table, a text, a 64-bit integer cell, bytes (see Values) */
enum fmikit_storage { FMIKIT_IN_DOUBLE = 0, FMIKIT_IN_TEXT = 1, FMIKIT_IN_CELL = 2, FMIKIT_IN_BYTES = 3 };

/* an integer of a 64-bit cell: `i` for Int8 ... Int64 and for the UInt8 ... UInt32 values (which it holds),
   `u` for a UInt64's; a UInt64 that the model computed is its `i` (the compiled int) until the layer
   has checked it against the variable's range (>= 0: the same bits as `u`) */
typedef union {
    long long i;
    unsigned long long u;
} fmikit_integer;

/* bytes of a Binary value (a longer one is refused by fmi3SetBinary: the block is fixed) */
#define FMIKIT_BINARY_SIZE 256
typedef struct {
    unsigned long long size;
    unsigned char bytes[FMIKIT_BINARY_SIZE];
} fmikit_bytes;

/* bytes of a String value, its terminating NUL included (a longer text is refused by fmi*SetString) */
#define FMIKIT_TEXT_SIZE 256

/* One row of the generated variable table. */
typedef struct {
    const char *name;
    unsigned int value_reference;  /* equals the row index */
    int causality;                 /* enum fmikit_causality */
    int type;                      /* enum fmikit_type */
    double start;                  /* 0.0 for outputs (calculated) */
    int has_min, has_max;
    double min, max;
    int min_open, max_open;        /* strict bounds (from the model's specification, not the XML) */
    const char *unit_suffix;       /* " <unit>" for the error message, "" for unit "1" or none */
    const char *range_text;        /* allowed range as the message shows it, e.g. "(1.0, 2.0)" */
    int tunable;                   /* a parameter that may change between steps (told to the model's tune) */
    int offset;                    /* a String's, an integer cell's or a Binary's place beside the table (bytes
                                      after it, see Values), else -1 */
    const char *start_text;        /* a String's start value, a Binary's start bytes ("" for outputs) */
    int n_items;                   /* an Enumeration's items: their values, and "Type (a=1, b=2)" */
    const int *items;
    const char *items_text;
    /* an Int8 ... UInt64 (a cell): its start value and its allowed range, exact (the declared bounds, else
       the type's own: a value the model computes is checked against it too) */
    fmikit_integer int_start, int_min, int_max;
    unsigned start_size;           /* a Binary's start: the bytes of start_text */
} fmikit_variable;

/* Reason of a failed model call (one line). */
typedef struct {
    char message[512];
    int internal;   /* 1: not a model error (Python's "internal error ..."): fmi2DoStep appends " at t = ..." */
} fmikit_error;

/* printf-like; returns 1 so a model can write `return fmikit_fail(err, ...)`. */
int fmikit_fail(fmikit_error *err, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The text of String variable vr (values: the table the layer passed to the model). */
const char *fmikit_text(const double *values, unsigned vr);
/* String variable `to` gets the text of String variable `from`. */
void fmikit_copy_text(double *values, unsigned to, unsigned from);
/* The 64-bit cell of Int8 ... UInt64 variable vr (read: the layer checked it; written by evaluate: the layer
   checks it against the variable's range). */
fmikit_integer *fmikit_cell(const double *values, unsigned vr);
/* Binary variable `to` gets the bytes of Binary variable `from`. */
void fmikit_copy_bytes(double *values, unsigned to, unsigned from);

/* Python's repr() of a double (shortest round trip; 'nan', 'inf', '1e-05', '2.0'); buf >= 32 bytes. */
const char *fmikit_repr(double x, char *buf);

typedef struct {
    const char *model_identifier;
    const char *guid;
    size_t n_variables;
    const fmikit_variable *variables;
    size_t data_size;
    /* an input change makes the outputs stale (direct feedthrough) */
    int feedthrough;
    /* refresh the outputs at the end of fmi2DoStep (else at the next fmi2GetReal) */
    int eager_outputs;

    int (*configure)(void *data, const double *values, fmikit_error *err);
    int (*evaluate)(void *data, double *values, double time, fmikit_error *err);
    int (*advance)(void *data, const double *values, double time, double h, fmikit_error *err);

    /* the continuous part */
    size_t n_continuous_states;
    void (*get_continuous_states)(const void *data, double *x);
    void (*set_continuous_states)(void *data, const double *x);
    int (*derivatives)(const void *data, const double *values, double time, const double *x, double *dx,
                       fmikit_error *err);

    /* a tunable parameter `vr` changed between steps (its new value, checked, is in values): 0 to accept,
       else the reason (the layer then restores the previous value); NULL: no tunable parameter */
    int (*tune)(void *data, const double *values, unsigned vr, fmikit_error *err);

    size_t n_event_indicators;
    int (*event_indicators)(const void *data, const double *values, double time, const double *x, double *z,
                            fmikit_error *err);
    int (*on_event)(void *data, const double *values, double time, const double *x, double *x_new,
                    fmikit_error *err);                        /* NULL: an event changes nothing */
    int (*next_event_time)(const void *data, const double *values, double time, double *next,
                           fmikit_error *err);                 /* NULL: no time events */
    /* per state: its variable, its nominal, the variable holding its derivative and whether that one is
       computed when read (der(<state>)); per event indicator: its variable (computed when read) */
    const unsigned *state_vrs;
    const double *nominals;
    const unsigned *derivative_vrs;
    const int *derivative_computed;
    const unsigned *indicator_vrs;
    /* Co-Simulation by the toolkit's RK4 (advance=RK4(max_step)): rk4 1, the longest substep max_step (s)
       or, max_step_vr >= 0, the value of that parameter; advance is then not called */
    int rk4;
    double max_step;
    int max_step_vr;
} fmikit_model;

#endif
