/*
 * The values by type of the Python FMU layer (pyfmu_values.c): every fmi<v>Get<T>/fmi<v>Set<T> of every
 * FMI version, over the rows of pyfmu_types.h and the adapter's calls (pf_api.calls). Called after
 * pf_enter, as the other calls of the layer.
 */
#ifndef PYFMU_VALUES_H
#define PYFMU_VALUES_H

#include <stddef.h>

#include "pyfmu_layer.h"

/* The api's call `index` (its get or its set) on n_values values of the value references vr[]. */
int pf_get(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, void *values, size_t n_values);
int pf_set(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, const void *values, size_t n_values);
/* A call of a type no variable of this FMU has: each reference refused with what it is instead. */
int pf_no_such_type(pf_instance *s, const char *call, const char *type, const unsigned vr[], size_t nvr);

#if PF_FMI3_TYPES
/* fmi3GetBinary/fmi3SetBinary (the api's call `index`): each value with its size. A value got stays valid
 * until the next get of Strings or Binaries; a value set is copied. */
int pf_get_binary(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, size_t sizes[],
                  const unsigned char *values[], size_t n_values);
int pf_set_binary(pf_instance *s, size_t index, const unsigned vr[], size_t nvr, const size_t sizes[],
                  const unsigned char *const values[], size_t n_values);
#endif

#endif
