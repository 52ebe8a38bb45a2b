/* The FMI 2.0 functions a corpus FMU does not implement, each refused with fmi2Error (a call with no value
   reference returns fmi2OK). Include once, after fmi2Functions.h. Before including it, an FMU defines what it
   implements itself:
     FMI2_HAS_<TYPE> (INTEGER, BOOLEAN, STRING): fmi2Get/Set<Type> (Real always);
     FMI2_MODEL_EXCHANGE: the Model Exchange functions (else they are refused here);
     FMI2_CO_SIMULATION: the Co-Simulation functions (else refused here).
   FMU state and derivatives are refused in every FMU. */
#ifndef FMI2_REFUSED_H
#define FMI2_REFUSED_H

#define REFUSED(name, ...) fmi2Status name(__VA_ARGS__) { return fmi2Error; }
#define REFUSED_TYPE(T, C) \
    fmi2Status fmi2Get##T(fmi2Component c, const fmi2ValueReference vr[], size_t n, C v[]) { \
        return n ? fmi2Error : fmi2OK; } \
    fmi2Status fmi2Set##T(fmi2Component c, const fmi2ValueReference vr[], size_t n, const C v[]) { \
        return n ? fmi2Error : fmi2OK; }

#ifndef FMI2_HAS_INTEGER
REFUSED_TYPE(Integer, fmi2Integer)
#endif
#ifndef FMI2_HAS_BOOLEAN
REFUSED_TYPE(Boolean, fmi2Boolean)
#endif
#ifndef FMI2_HAS_STRING
REFUSED_TYPE(String, fmi2String)
#endif

/* FMU state (canGetAndSetFMUstate is false) and derivatives (not provided) */
REFUSED(fmi2GetFMUstate, fmi2Component c, fmi2FMUstate *s)
REFUSED(fmi2SetFMUstate, fmi2Component c, fmi2FMUstate s)
REFUSED(fmi2FreeFMUstate, fmi2Component c, fmi2FMUstate *s)
REFUSED(fmi2SerializedFMUstateSize, fmi2Component c, fmi2FMUstate s, size_t *n)
REFUSED(fmi2SerializeFMUstate, fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n)
REFUSED(fmi2DeSerializeFMUstate, fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
REFUSED(fmi2GetDirectionalDerivative, fmi2Component c, const fmi2ValueReference u[], size_t nu,
        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[])

#ifndef FMI2_MODEL_EXCHANGE
REFUSED(fmi2EnterEventMode, fmi2Component c)
REFUSED(fmi2NewDiscreteStates, fmi2Component c, fmi2EventInfo *info)
REFUSED(fmi2EnterContinuousTimeMode, fmi2Component c)
REFUSED(fmi2CompletedIntegratorStep, fmi2Component c, fmi2Boolean no_prior, fmi2Boolean *event, fmi2Boolean *stop)
REFUSED(fmi2SetTime, fmi2Component c, fmi2Real t)
REFUSED(fmi2SetContinuousStates, fmi2Component c, const fmi2Real x[], size_t n)
REFUSED(fmi2GetDerivatives, fmi2Component c, fmi2Real dx[], size_t n)
REFUSED(fmi2GetEventIndicators, fmi2Component c, fmi2Real z[], size_t n)
REFUSED(fmi2GetContinuousStates, fmi2Component c, fmi2Real x[], size_t n)
REFUSED(fmi2GetNominalsOfContinuousStates, fmi2Component c, fmi2Real x[], size_t n)
#endif

#ifndef FMI2_CO_SIMULATION
REFUSED(fmi2DoStep, fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior)
REFUSED(fmi2CancelStep, fmi2Component c)
REFUSED(fmi2SetRealInputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
        const fmi2Integer order[], const fmi2Real v[])
REFUSED(fmi2GetRealOutputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
        const fmi2Integer order[], fmi2Real v[])
REFUSED(fmi2GetStatus, fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
REFUSED(fmi2GetRealStatus, fmi2Component c, const fmi2StatusKind s, fmi2Real *v)
REFUSED(fmi2GetIntegerStatus, fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
REFUSED(fmi2GetBooleanStatus, fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
REFUSED(fmi2GetStringStatus, fmi2Component c, const fmi2StatusKind s, fmi2String *v)
#endif

#endif
