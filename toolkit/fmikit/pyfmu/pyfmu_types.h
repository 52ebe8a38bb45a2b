/*
 * The variable types of the Python FMU's binary: one row per type, the C twin of fmikit.types.TYPES, in its
 * order. Every column is derived from that type's row of fmikit/types.py, and tests/test_runtime_binary.py
 * derives each row from it and compares it with this list:
 *
 *   X(id, kind, call2, call3, element3, getter, setter)
 *   kind       the spec's kind (FmiType.kind), as the slave's _META names it
 *   call2      the <T> of fmi2Get<T>/fmi2Set<T> (FmiType.call2; NULL: FMI 2.0 has no such type)
 *   call3      the <T> of fmi3Get<T>/fmi3Set<T> (FmiType.call3)
 *   element3   the model description's FMI 3.0 element (FmiType.fmi3): the variable's type in messages
 *   getter     the slave's methods (fmikit/slave.py): get_/set_ and call2 (else call3) in lower case
 *   setter
 *
 * The rows of FMI 3.0's own types (Float32, Int8-UInt64, Binary: no call2) are PF_FMI3_ROW(X, ...): they
 * are rows of the FMI 3.0 binary only, compiled with PF_FMI3_TYPES (fmikit/pyfmu/binary.py). The FMI 2.0
 * binary, which cannot be asked for them, is the one it was without them.
 *
 * An FMI function reads the rows whose call is its <T> (fmi2GetInteger: Integer and Enumeration; fmi3GetInt64:
 * Int64 and Enumeration). Adding a type is one row here; a C type no row used before also needs its
 * conversion (pyfmu_values.c).
 */
#ifndef PYFMU_TYPES_H
#define PYFMU_TYPES_H

#include <stddef.h>

#if PF_FMI3_TYPES
#define PF_FMI3_ROW(X, ...) X(__VA_ARGS__)
#else
#define PF_FMI3_ROW(X, ...)
#endif

#define PF_TYPES(X)                                                                                      \
    X(PF_REAL, "real", "Real", "Float64", "Float64", "get_real", "set_real")                             \
    PF_FMI3_ROW(X, PF_FLOAT32, "float32", NULL, "Float32", "Float32", "get_float32", "set_float32")       \
    PF_FMI3_ROW(X, PF_INT8, "int8", NULL, "Int8", "Int8", "get_int8", "set_int8")                         \
    PF_FMI3_ROW(X, PF_UINT8, "uint8", NULL, "UInt8", "UInt8", "get_uint8", "set_uint8")                   \
    PF_FMI3_ROW(X, PF_INT16, "int16", NULL, "Int16", "Int16", "get_int16", "set_int16")                   \
    PF_FMI3_ROW(X, PF_UINT16, "uint16", NULL, "UInt16", "UInt16", "get_uint16", "set_uint16")             \
    X(PF_INTEGER, "integer", "Integer", "Int32", "Int32", "get_integer", "set_integer")                  \
    PF_FMI3_ROW(X, PF_UINT32, "uint32", NULL, "UInt32", "UInt32", "get_uint32", "set_uint32")             \
    PF_FMI3_ROW(X, PF_INT64, "int64", NULL, "Int64", "Int64", "get_int64", "set_int64")                   \
    PF_FMI3_ROW(X, PF_UINT64, "uint64", NULL, "UInt64", "UInt64", "get_uint64", "set_uint64")             \
    X(PF_BOOLEAN, "bool", "Boolean", "Boolean", "Boolean", "get_boolean", "set_boolean")                 \
    X(PF_STRING, "string", "String", "String", "String", "get_string", "set_string")                     \
    PF_FMI3_ROW(X, PF_BINARY, "binary", NULL, "Binary", "Binary", "get_binary", "set_binary")             \
    X(PF_ENUMERATION, "enumeration", "Integer", "Int64", "Enumeration", "get_integer", "set_integer")

#define PF_TYPE_ID(id, kind, call2, call3, element3, getter, setter) id,
typedef enum { PF_TYPES(PF_TYPE_ID) PF_N_TYPES, PF_UNKNOWN_TYPE = PF_N_TYPES } pf_type_id;
#undef PF_TYPE_ID
#define PF_ROW(id) (1u << (id))   /* a set of rows: the bits of their ids */

typedef struct {
    const char *kind, *call2, *call3, *element3, *getter, *setter;
} pf_type;

extern const pf_type PF_TYPE_ROWS[PF_N_TYPES];

/* The <T> of the get/set calls of row `id` in FMI `version` (2 or 3); NULL: that version lacks it. */
const char *pf_call_type(int id, int version);
/* The row of a spec kind ("real", ...); PF_UNKNOWN_TYPE for another. */
int pf_type_of_kind(const char *kind);

#endif
