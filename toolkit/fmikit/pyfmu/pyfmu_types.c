/*
 * The variable types of the Python FMU (pyfmu_types.h): the rows as data.
 */
#include "pyfmu_types.h"

#include <string.h>

#define PF_TYPE_ROW(id, kind, call2, call3, element3, getter, setter) \
    {kind, call2, call3, element3, getter, setter},
const pf_type PF_TYPE_ROWS[PF_N_TYPES] = {PF_TYPES(PF_TYPE_ROW)};
#undef PF_TYPE_ROW

const char *pf_call_type(int id, int version) {
    return version == 2 ? PF_TYPE_ROWS[id].call2 : PF_TYPE_ROWS[id].call3;
}

int pf_type_of_kind(const char *kind) {
    for (int id = 0; id < PF_N_TYPES; id++)
        if (strcmp(PF_TYPE_ROWS[id].kind, kind) == 0) return id;
    return PF_UNKNOWN_TYPE;
}
