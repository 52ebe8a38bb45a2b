/*
 * The FMI functions both versions have and both adapters pass straight to the layer, written once: each
 * row names the call in FMI 2.0 and in FMI 3.0, its allowed states, its parameters and the layer function
 * it is. An adapter (fmi2_python.c, fmi3_python.c) defines its words, then expands the rows into its
 * functions (PF_SHARED_CALLS(PF_ENTRY)) and its get/set pairs into theirs (PF_VALUE_ENTRIES):
 *
 *   PF_EXPORT, PF_STATUS       its export mark and status type (fmi2Status)
 *   PF_INSTANCE, PF_STATE      its instance and FMU-state types (fmi2Component, fmi2FMUstate)
 *   PF_BYTE, PF_VR             its byte and value-reference types
 *   PF_NAME(n2, n3)            the function of a row (fmi2##n2), PF_TEXT(n2, n3) its name as text
 *   PF_N_VALUES_PARAM          the get/set calls' parameter after the values (", size_t nValues" or
 *   PF_N_VALUES                nothing) and the number of values (nValues or nvr)
 *   PF_FLOAT64, PF_BOOL_T      its Real and Boolean types (fmi2Real, fmi2Boolean), for Model Exchange
 *
 * The parameter names are the standard's (FMI 3.0's where they differ); the layer is pyfmu_layer.h.
 */
#ifndef PYFMU_CALLS_H
#define PYFMU_CALLS_H

#include "pyfmu_layer.h"
#include "pyfmu_values.h"

/* The start of an entry point: the instance, its call checked against the states `allowed`. */
#define PF_ENTER(call, allowed)                                                   \
    pf_instance *s = (pf_instance *)instance;                                     \
    if (!s || !pf_enter(s, call, allowed)) return (PF_STATUS)PF_ERROR;

/* X(FMI 2.0 name, FMI 3.0 name, allowed states, (parameters), the layer's call); CALL: the call's name */
#define PF_SHARED_CALLS(X)                                                                               \
    X(ExitInitializationMode, ExitInitializationMode, PF_IN(PF_INITIALIZATION), (PF_INSTANCE instance),    \
      pf_exit_initialization(s, CALL))                                                                   \
    X(Terminate, Terminate, PF_IN(PF_STEP) | PF_IN(PF_STEP_FAILED) | PF_ME_MODES, (PF_INSTANCE instance), \
      pf_terminate(s, CALL))                                                                             \
    X(Reset, Reset, PF_ALIVE, (PF_INSTANCE instance), pf_reset(s, CALL))                                 \
    X(GetFMUstate, GetFMUState, PF_ALIVE, (PF_INSTANCE instance, PF_STATE *FMUState),                     \
      pf_get_state(s, CALL, (void **)FMUState))                                                          \
    X(SetFMUstate, SetFMUState, PF_ALIVE, (PF_INSTANCE instance, PF_STATE FMUState),                      \
      pf_set_state(s, CALL, FMUState))                                                                   \
    X(FreeFMUstate, FreeFMUState, PF_ANY_STATE, (PF_INSTANCE instance, PF_STATE *FMUState),               \
      pf_free_state(s, CALL, (void **)FMUState))                                                         \
    X(SerializedFMUstateSize, SerializedFMUStateSize, PF_ALIVE,                                          \
      (PF_INSTANCE instance, PF_STATE FMUState, size_t *size), pf_state_size(s, CALL, FMUState, size))    \
    X(SerializeFMUstate, SerializeFMUState, PF_ALIVE,                                                    \
      (PF_INSTANCE instance, PF_STATE FMUState, PF_BYTE serializedState[], size_t size),                  \
      pf_serialize_state(s, CALL, FMUState, (char *)serializedState, size))                              \
    X(DeSerializeFMUstate, DeserializeFMUState, PF_ALIVE,                                                \
      (PF_INSTANCE instance, const PF_BYTE serializedState[], size_t size, PF_STATE *FMUState),           \
      pf_deserialize_state(s, CALL, (const char *)serializedState, size, (void **)FMUState))

/* The Model Exchange functions both versions have with the same parameters, passed straight to the layer
 * (the state machines of FMI 2.0 section 3.2.3 and FMI 3.0 section 3.2): rows as PF_SHARED_CALLS', each
 * adapter expands them (PF_ME_CALLS(PF_ENTRY)). A Co-Simulation instance is never in Event Mode or
 * Continuous-Time Mode: they refuse it by its state. fmi<v>EnterEventMode is the adapter's (FMI 3.0
 * Co-Simulation has an event mode of its own, which this FMU has not). */
#define PF_ME_CALLS(X)                                                                                   \
    X(SetTime, SetTime, PF_ME_MODES, (PF_INSTANCE instance, PF_FLOAT64 time), pf_me_set_time(s, CALL, time)) \
    X(SetContinuousStates, SetContinuousStates, PF_IN(PF_CONTINUOUS_TIME),                               \
      (PF_INSTANCE instance, const PF_FLOAT64 continuousStates[], size_t nContinuousStates),                \
      pf_me_set_states(s, CALL, continuousStates, nContinuousStates))                                    \
    X(GetContinuousStates, GetContinuousStates, PF_ME_READ,                                              \
      (PF_INSTANCE instance, PF_FLOAT64 continuousStates[], size_t nContinuousStates),                      \
      pf_me_get(s, CALL, PF_ME_STATES, continuousStates, nContinuousStates))                             \
    X(GetDerivatives, GetContinuousStateDerivatives, PF_ME_MODES | PF_IN(PF_TERMINATED),                 \
      (PF_INSTANCE instance, PF_FLOAT64 derivatives[], size_t nContinuousStates),                           \
      pf_me_get(s, CALL, PF_ME_DERIVATIVES, derivatives, nContinuousStates))                             \
    X(GetEventIndicators, GetEventIndicators, PF_ME_READ,                                                \
      (PF_INSTANCE instance, PF_FLOAT64 eventIndicators[], size_t nEventIndicators),                        \
      pf_me_get(s, CALL, PF_ME_INDICATORS, eventIndicators, nEventIndicators))                           \
    X(GetNominalsOfContinuousStates, GetNominalsOfContinuousStates,                                      \
      PF_IN(PF_INSTANTIATED) | PF_ME_MODES | PF_IN(PF_TERMINATED),                                       \
      (PF_INSTANCE instance, PF_FLOAT64 nominals[], size_t nContinuousStates),                              \
      pf_me_get(s, CALL, PF_ME_NOMINALS, nominals, nContinuousStates))                                   \
    X(EnterContinuousTimeMode, EnterContinuousTimeMode, PF_IN(PF_EVENT), (PF_INSTANCE instance),         \
      pf_me_enter_mode(s, CALL, PF_CONTINUOUS_TIME))

/* fmi<v>CompletedIntegratorStep, the same in both versions but for its Boolean type: the adapter writes
 * PF_COMPLETED_INTEGRATOR_STEP once. */
#define PF_COMPLETED_INTEGRATOR_STEP                                                                      \
    PF_EXPORT PF_STATUS PF_NAME(CompletedIntegratorStep, CompletedIntegratorStep)(                        \
        PF_INSTANCE instance, PF_BOOL_T noSetFMUStatePriorToCurrentPoint, PF_BOOL_T *enterEventMode,      \
        PF_BOOL_T *terminateSimulation) {                                                                 \
        static const char CALL[] = PF_TEXT(CompletedIntegratorStep, CompletedIntegratorStep);             \
        PF_ENTER(CALL, PF_IN(PF_CONTINUOUS_TIME))                                                         \
        (void)noSetFMUStatePriorToCurrentPoint;                                                           \
        int enter = 0, stop = 0;                                                                          \
        int st = pf_me_completed_step(s, CALL, enterEventMode ? &enter : NULL,                            \
                                      terminateSimulation ? &stop : NULL);                                \
        if (st > PF_WARNING) return (PF_STATUS)st;                                                        \
        *enterEventMode = enter ? 1 : 0;                                                                  \
        *terminateSimulation = stop ? 1 : 0;                                                              \
        return (PF_STATUS)st;                                                                             \
    }

/* One function of a PF_SHARED_CALLS or PF_ME_CALLS row. */
#define PF_ENTRY(n2, n3, allowed, params, call)                                   \
    PF_EXPORT PF_STATUS PF_NAME(n2, n3) params {                                  \
        static const char CALL[] = PF_TEXT(n2, n3);                               \
        PF_ENTER(CALL, allowed)                                                   \
        return (PF_STATUS)call;                                                   \
    }

/* The get and the set of one of the adapter's calls (T: its <T>, CT: the C type of a value); the
 * adapter's enum names the call CALL_<T>, its index in pf_api.calls. */
#define PF_VALUE_ENTRIES(T, CT, storage)                                                                  \
    PF_EXPORT PF_STATUS PF_NAME(Get##T, Get##T)(PF_INSTANCE instance, const PF_VR vr[], size_t nvr,       \
                                                CT values[] PF_N_VALUES_PARAM) {                          \
        PF_ENTER(PF_TEXT(Get##T, Get##T), PF_GET_STATES)                                                  \
        return (PF_STATUS)pf_get(s, CALL_##T, vr, nvr, (void *)values, PF_N_VALUES);                      \
    }                                                                                                     \
    PF_EXPORT PF_STATUS PF_NAME(Set##T, Set##T)(PF_INSTANCE instance, const PF_VR vr[], size_t nvr,       \
                                                const CT values[] PF_N_VALUES_PARAM) {                    \
        PF_ENTER(PF_TEXT(Set##T, Set##T), PF_SET_STATES)                                                  \
        return (PF_STATUS)pf_set(s, CALL_##T, vr, nvr, (const void *)values, PF_N_VALUES);                \
    }

/* The adapter's get/set calls from its list of X(T, CT, storage): their indexes CALL_<T>, their number
 * N_CALLS (it must fit the instance's table of their rows: a compile error otherwise) and CALLS, the
 * pf_call of each, for pf_api.calls. */
#define PF_CALL_INDEX(T, CT, storage) CALL_##T,
#define PF_CALL_ENTRY(T, CT, storage) {PF_TEXT(Get##T, Get##T), PF_TEXT(Set##T, Set##T), #T, storage},
#define PF_DEFINE_CALLS(LIST)                                                     \
    enum { LIST(PF_CALL_INDEX) N_CALLS };                                         \
    typedef char pf_calls_fit[N_CALLS <= PF_MAX_CALLS ? 1 : -1];                  \
    static const pf_call CALLS[N_CALLS] = {LIST(PF_CALL_ENTRY)};

#endif
