/* The FMI 3.0 functions a corpus FMU does not implement, each refused with fmi3Error (every FMI 3.0 binary
   exports the whole API: fmpy binds all of it). Include once, after fmi3Functions.h. Before including it,
   an FMU defines what it implements itself:
     FMI3_HAS_<TYPE> (INT32, INT64, UINT64, BOOLEAN, STRING): fmi3Get/Set<Type> (Float64 always);
     FMI3_MODEL_EXCHANGE: the Model Exchange functions (else they are refused here);
     FMI3_CO_SIMULATION: fmi3InstantiateCoSimulation and fmi3DoStep (else refused here).
   FMU state, derivatives, configuration mode, clocks and Scheduled Execution are refused in every FMU. */
#ifndef FMI3_REFUSED_H
#define FMI3_REFUSED_H

#define REFUSED(name, ...) fmi3Status name(__VA_ARGS__) { return fmi3Error; }
#define REFUSED_TYPE(T, C) \
    REFUSED(fmi3Get##T, fmi3Instance i, const fmi3ValueReference vr[], size_t n, C v[], size_t m) \
    REFUSED(fmi3Set##T, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const C v[], size_t m)

REFUSED_TYPE(Float32, fmi3Float32)
REFUSED_TYPE(Int8, fmi3Int8)
REFUSED_TYPE(UInt8, fmi3UInt8)
REFUSED_TYPE(Int16, fmi3Int16)
REFUSED_TYPE(UInt16, fmi3UInt16)
REFUSED_TYPE(UInt32, fmi3UInt32)
#ifndef FMI3_HAS_INT32
REFUSED_TYPE(Int32, fmi3Int32)
#endif
#ifndef FMI3_HAS_INT64
REFUSED_TYPE(Int64, fmi3Int64)
#endif
#ifndef FMI3_HAS_UINT64
REFUSED_TYPE(UInt64, fmi3UInt64)
#endif
#ifndef FMI3_HAS_BOOLEAN
REFUSED_TYPE(Boolean, fmi3Boolean)
#endif
#ifndef FMI3_HAS_STRING
REFUSED_TYPE(String, fmi3String)
#endif
REFUSED(fmi3GetBinary, fmi3Instance i, const fmi3ValueReference vr[], size_t n, size_t sizes[], fmi3Binary v[],
        size_t m)
REFUSED(fmi3SetBinary, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
        const fmi3Binary v[], size_t m)
REFUSED(fmi3GetClock, fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Clock v[])
REFUSED(fmi3SetClock, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Clock v[])

/* FMU state (canGetAndSetFMUState is false) */
REFUSED(fmi3GetFMUState, fmi3Instance i, fmi3FMUState *s)
REFUSED(fmi3SetFMUState, fmi3Instance i, fmi3FMUState s)
REFUSED(fmi3FreeFMUState, fmi3Instance i, fmi3FMUState *s)
REFUSED(fmi3SerializedFMUStateSize, fmi3Instance i, fmi3FMUState s, size_t *size)
REFUSED(fmi3SerializeFMUState, fmi3Instance i, fmi3FMUState s, fmi3Byte b[], size_t size)
REFUSED(fmi3DeserializeFMUState, fmi3Instance i, const fmi3Byte b[], size_t size, fmi3FMUState *s)

/* derivatives and dependencies (not provided) */
REFUSED(fmi3GetDirectionalDerivative, fmi3Instance i, const fmi3ValueReference u[], size_t nu,
        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 s[], size_t nss)
REFUSED(fmi3GetAdjointDerivative, fmi3Instance i, const fmi3ValueReference u[], size_t nu,
        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 s[], size_t nss)
REFUSED(fmi3GetOutputDerivatives, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[],
        fmi3Float64 v[], size_t m)
REFUSED(fmi3GetNumberOfVariableDependencies, fmi3Instance i, fmi3ValueReference vr, size_t *n)
REFUSED(fmi3GetVariableDependencies, fmi3Instance i, fmi3ValueReference d, size_t ed[], fmi3ValueReference in[],
        size_t ei[], fmi3DependencyKind k[], size_t n)

/* configuration mode, clocks' intervals and shifts, Scheduled Execution */
REFUSED(fmi3EnterConfigurationMode, fmi3Instance i)
REFUSED(fmi3ExitConfigurationMode, fmi3Instance i)
REFUSED(fmi3GetIntervalDecimal, fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[],
        fmi3IntervalQualifier q[])
REFUSED(fmi3GetIntervalFraction, fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
        fmi3UInt64 r[], fmi3IntervalQualifier q[])
REFUSED(fmi3GetShiftDecimal, fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[])
REFUSED(fmi3GetShiftFraction, fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
        fmi3UInt64 r[])
REFUSED(fmi3SetIntervalDecimal, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[])
REFUSED(fmi3SetIntervalFraction, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[],
        const fmi3UInt64 r[])
REFUSED(fmi3SetShiftDecimal, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[])
REFUSED(fmi3SetShiftFraction, fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[],
        const fmi3UInt64 r[])
REFUSED(fmi3EvaluateDiscreteStates, fmi3Instance i)
REFUSED(fmi3ActivateModelPartition, fmi3Instance i, fmi3ValueReference c, fmi3Float64 t)
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    return NULL;
}

#ifndef FMI3_MODEL_EXCHANGE
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    return NULL;
}
REFUSED(fmi3EnterContinuousTimeMode, fmi3Instance i)
REFUSED(fmi3CompletedIntegratorStep, fmi3Instance i, fmi3Boolean no_prior, fmi3Boolean *event, fmi3Boolean *stop)
REFUSED(fmi3SetTime, fmi3Instance i, fmi3Float64 t)
REFUSED(fmi3SetContinuousStates, fmi3Instance i, const fmi3Float64 x[], size_t n)
REFUSED(fmi3GetContinuousStateDerivatives, fmi3Instance i, fmi3Float64 dx[], size_t n)
REFUSED(fmi3GetEventIndicators, fmi3Instance i, fmi3Float64 z[], size_t n)
REFUSED(fmi3GetContinuousStates, fmi3Instance i, fmi3Float64 x[], size_t n)
REFUSED(fmi3GetNominalsOfContinuousStates, fmi3Instance i, fmi3Float64 x[], size_t n)
REFUSED(fmi3GetNumberOfEventIndicators, fmi3Instance i, size_t *n)
REFUSED(fmi3GetNumberOfContinuousStates, fmi3Instance i, size_t *n)
REFUSED(fmi3EnterEventMode, fmi3Instance i)
REFUSED(fmi3UpdateDiscreteStates, fmi3Instance i, fmi3Boolean *update, fmi3Boolean *stop, fmi3Boolean *nominals,
        fmi3Boolean *values, fmi3Boolean *defined, fmi3Float64 *next)
#endif

#ifndef FMI3_CO_SIMULATION
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    return NULL;
}
REFUSED(fmi3DoStep, fmi3Instance i, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event,
        fmi3Boolean *stop, fmi3Boolean *early, fmi3Float64 *last)
#endif
REFUSED(fmi3EnterStepMode, fmi3Instance i)

#endif
