/*
 * FMI 3.0 Model Exchange over the same instance, value table and model hooks as the co-simulation layer.
 *
 * Included at the end of fmi3_cs.c when FMIKIT_MODEL_EXCHANGE is defined (one translation unit: the
 * instance, logging, failure latch and refresh are shared); the checks and the work of each function
 * are the continuous part of the layer (fmikit_continuous.c, shared with fmi2_me.c) over the model's
 * hooks (fmikit_model.h): states, derivatives, event indicators, the discrete update at an event and the
 * next time event. fmi3GetFloat64 of a der(<state>) or event-indicator variable evaluates it at the
 * current time, states and inputs.
 *
 * State machine (FMI 3.0, section 3.2): fmi3ExitInitializationMode leads to Event Mode;
 * fmi3EnterContinuousTimeMode from Event Mode, fmi3EnterEventMode from either; every call outside the
 * states the standard allows it in is fmi3Error with the call and the state logged.
 */

#define ME_EVAL_MODES (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS_TIME | MODE_TERMINATED)

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    const char *call = "fmi3InstantiateModelExchange";
    (void)resourcePath, (void)visible;
    if (!logMessage) return NULL;
    if (MODEL->n_continuous_states == 0) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "%s implements FMI 3.0 Co-Simulation only (it has no continuous states)",
                          MODEL->model_identifier);
        return NULL;
    }
    if (!instantiation_ok(call, instanceName, instantiationToken, instanceEnvironment, logMessage)) return NULL;
    return new_instance(call, instanceName, loggingOn, instanceEnvironment, logMessage, 1);
}

fmi3Status fmi3EnterEventMode(fmi3Instance inst) {
    ENTER("fmi3EnterEventMode", MODE_EVENT | MODE_CONTINUOUS_TIME);
    return (fmi3Status)fk_me_enter_mode(c, "fmi3EnterEventMode", MODE_EVENT);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance inst, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    int needed = 0, changed = 0, defined = 0;
    double next = 0.0;
    ENTER("fmi3UpdateDiscreteStates", MODE_EVENT);
    if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
        !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
        return fk_error(c, "fmi3UpdateDiscreteStates", "NULL argument");
    if (fk_me_update(c, "fmi3UpdateDiscreteStates", &needed, &changed, &defined, &next) != FK_OK) return fmi3Error;
    *discreteStatesNeedUpdate = needed ? fmi3True : fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;      /* the nominals are constants */
    *valuesOfContinuousStatesChanged = changed ? fmi3True : fmi3False;
    *nextEventTimeDefined = defined ? fmi3True : fmi3False;
    *nextEventTime = next;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance inst) {
    ENTER("fmi3EnterContinuousTimeMode", MODE_EVENT);
    return (fmi3Status)fk_me_enter_mode(c, "fmi3EnterContinuousTimeMode", MODE_CONTINUOUS_TIME);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance inst, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    ENTER("fmi3CompletedIntegratorStep", MODE_CONTINUOUS_TIME);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!fk_me_instance(c, "fmi3CompletedIntegratorStep") || fk_refused(c, "fmi3CompletedIntegratorStep"))
        return fmi3Error;
    if (!enterEventMode || !terminateSimulation) return fk_error(c, "fmi3CompletedIntegratorStep", "NULL argument");
    *enterEventMode = fmi3False;       /* no step events */
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance inst, fmi3Float64 time) {
    ENTER("fmi3SetTime", MODE_EVENT | MODE_CONTINUOUS_TIME);
    return (fmi3Status)fk_me_set_time(c, "fmi3SetTime", time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance inst, const fmi3Float64 x[], size_t n) {
    ENTER("fmi3SetContinuousStates", MODE_CONTINUOUS_TIME);
    return (fmi3Status)fk_me_set_states(c, "fmi3SetContinuousStates", x, n);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance inst, fmi3Float64 x[], size_t n) {
    ENTER("fmi3GetContinuousStates", ME_EVAL_MODES);
    return (fmi3Status)fk_me_get_states(c, "fmi3GetContinuousStates", x, n);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance inst, fmi3Float64 dx[], size_t n) {
    ENTER("fmi3GetContinuousStateDerivatives", ME_EVAL_MODES);
    return (fmi3Status)fk_me_get_derivatives(c, "fmi3GetContinuousStateDerivatives", dx, n);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance inst, fmi3Float64 z[], size_t n) {
    ENTER("fmi3GetEventIndicators", ME_EVAL_MODES);
    return (fmi3Status)fk_me_get_event_indicators(c, "fmi3GetEventIndicators", z, n);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance inst, fmi3Float64 nominals[], size_t n) {
    ENTER("fmi3GetNominalsOfContinuousStates", ME_EVAL_MODES);
    return (fmi3Status)fk_me_get_nominals(c, "fmi3GetNominalsOfContinuousStates", nominals, n);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance inst, size_t *n) {
    ENTER("fmi3GetNumberOfEventIndicators", ANY_MODE);
    if (!fk_me_instance(c, "fmi3GetNumberOfEventIndicators")) return fmi3Error;
    if (!n) return fk_error(c, "fmi3GetNumberOfEventIndicators", "NULL argument");
    *n = MODEL->n_event_indicators;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance inst, size_t *n) {
    ENTER("fmi3GetNumberOfContinuousStates", ANY_MODE);
    if (!fk_me_instance(c, "fmi3GetNumberOfContinuousStates")) return fmi3Error;
    if (!n) return fk_error(c, "fmi3GetNumberOfContinuousStates", "NULL argument");
    *n = MODEL->n_continuous_states;
    return fmi3OK;
}
