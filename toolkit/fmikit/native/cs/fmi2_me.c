/*
 * FMI 2.0 Model Exchange over the same instance, value table and model hooks as the co-simulation layer.
 *
 * Included at the end of fmi2_cs.c when FMIKIT_MODEL_EXCHANGE is defined (one translation unit: the
 * instance, logging, failure latch and refresh are shared); the work of each call is the continuous part
 * of the layer (fmikit_continuous.c, shared with fmi3_me.c) over the model's hooks (fmikit_model.h):
 * states, derivatives, event indicators, the discrete update at an event and the next time event.
 *
 * State machine (FMI 2.0, section 3.2.3): fmi2ExitInitializationMode leads to Event Mode;
 * fmi2EnterContinuousTimeMode from Event Mode, fmi2EnterEventMode from either; every call outside the
 * states the standard allows it in is fmi2Error with the call and the state logged.
 */

#define ME_MODES (MODE_EVENT | MODE_CONTINUOUS_TIME)
#define ME_READ_MODES (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS_TIME | MODE_TERMINATED)

fmi2Status fmi2EnterEventMode(fmi2Component component) {
    ENTER("fmi2EnterEventMode", ME_MODES);
    return (fmi2Status)fk_me_enter_mode(c, "fmi2EnterEventMode", MODE_EVENT);
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info) {
    int needed = 0, changed = 0, defined = 0;
    double next = 0.0;
    ENTER("fmi2NewDiscreteStates", MODE_EVENT);
    if (!info) return fk_error(c, "fmi2NewDiscreteStates", "NULL event info");
    if (fk_me_update(c, "fmi2NewDiscreteStates", &needed, &changed, &defined, &next) != FK_OK) return fmi2Error;
    info->newDiscreteStatesNeeded = needed ? fmi2True : fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;     /* the nominals are constants */
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = defined ? fmi2True : fmi2False;
    info->nextEventTime = next;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) {
    ENTER("fmi2EnterContinuousTimeMode", MODE_EVENT);
    return (fmi2Status)fk_me_enter_mode(c, "fmi2EnterContinuousTimeMode", MODE_CONTINUOUS_TIME);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    ENTER("fmi2CompletedIntegratorStep", MODE_CONTINUOUS_TIME);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!fk_me_instance(c, "fmi2CompletedIntegratorStep") || fk_refused(c, "fmi2CompletedIntegratorStep")) return fmi2Error;
    if (!enterEventMode || !terminateSimulation) return fk_error(c, "fmi2CompletedIntegratorStep", "NULL argument");
    *enterEventMode = fmi2False;       /* no step events */
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
    ENTER("fmi2SetTime", ME_MODES);
    return (fmi2Status)fk_me_set_time(c, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
    ENTER("fmi2SetContinuousStates", MODE_CONTINUOUS_TIME);
    return (fmi2Status)fk_me_set_states(c, "fmi2SetContinuousStates", x, nx);
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
    ENTER("fmi2GetContinuousStates", ME_READ_MODES);
    return (fmi2Status)fk_me_get_states(c, "fmi2GetContinuousStates", x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real dx[], size_t nx) {
    ENTER("fmi2GetDerivatives", ME_MODES | MODE_TERMINATED);
    return (fmi2Status)fk_me_get_derivatives(c, "fmi2GetDerivatives", dx, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real z[], size_t ni) {
    ENTER("fmi2GetEventIndicators", ME_READ_MODES);
    return (fmi2Status)fk_me_get_event_indicators(c, "fmi2GetEventIndicators", z, ni);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[], size_t nx) {
    ENTER("fmi2GetNominalsOfContinuousStates", MODE_INSTANTIATED | ME_MODES | MODE_TERMINATED);
    return (fmi2Status)fk_me_get_nominals(c, "fmi2GetNominalsOfContinuousStates", x_nominal, nx);
}
