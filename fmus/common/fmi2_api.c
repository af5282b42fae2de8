/*
 * vib reference-FMU framework: every fmi2* entry point (FMI 2.0 Co-Simulation).
 * Each function checks the mode, calls the shared framework / model callback, and
 * escalates the status (component.c: vibBegin / vibEnd). Model Exchange functions and
 * non-Real types are exported but refuse cleanly with an Error and a log line.
 */
/* A tool compiling sources/ without a buildDescription (FMI 2) gets an FMI 2 build. */
#ifndef FMI_VERSION
#define FMI_VERSION 2
#endif

#if FMI_VERSION == 2

#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#include "component.h"

/* Enter an entry point: bind comp, refuse (Error) if the mode does not allow it. */
#define BEGIN(name, mask)                                  \
    ModelInstance *comp = (ModelInstance *)c;              \
    if (!vibBegin(comp, name, (unsigned)(mask))) {         \
        return comp != NULL && comp->mode == ModeFatal ? fmi2Fatal : fmi2Error; \
    }
#define END(status) return (fmi2Status)vibEnd(comp, (status))

static void logSink2(ModelInstance *comp, Status status, const char *category,
                     const char *message) {
    fmi2CallbackLogger logger = (fmi2CallbackLogger)comp->fmiLogger;
    char escaped[2 * VIB_LAST_ERROR_LEN];
    size_t i = 0;
    size_t j = 0;
    if (logger == NULL) {
        return;
    }
    /* the FMI 2 logger formats its message printf-style: escape '%' */
    while (message[i] != '\0' && j + 2 < sizeof escaped) {
        if (message[i] == '%') {
            escaped[j++] = '%';
        }
        escaped[j++] = message[i++];
    }
    escaped[j] = '\0';
    logger((fmi2ComponentEnvironment)comp->environment, comp->instanceName, (fmi2Status)status,
           category, escaped);
}

/* ---- common functions ------------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    BEGIN("fmi2SetDebugLogging", VIB_MASK_NOT_FATAL)
    (void)nCategories;
    (void)categories;
    comp->loggingOn = loggingOn ? true : false;
    END(OK);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    ModelInstance *comp;
    (void)fmuResourceLocation;
    (void)visible;
    comp = vibCreateInstance(instanceName, 2,
                             functions != NULL ? (void (*)(void))functions->logger : NULL,
                             functions != NULL ? functions->componentEnvironment : NULL,
                             logSink2, loggingOn ? true : false);
    if (comp == NULL) {
        return NULL;
    }
    comp->function = "fmi2Instantiate";
    if (fmuType != fmi2CoSimulation) {
        logError(comp, "%s supports Co-Simulation only (fmuType = %d)",
                 VIB_STR(MODEL_IDENTIFIER), (int)fmuType);
        vibFreeInstance(comp);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        logError(comp, "GUID mismatch: expected %s but got %s", INSTANTIATION_TOKEN,
                 fmuGUID != NULL ? fmuGUID : "(null)");
        vibFreeInstance(comp);
        return NULL;
    }
    comp->function = NULL;
    return comp;
}

void fmi2FreeInstance(fmi2Component c) {
    vibFreeInstance((ModelInstance *)c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment", ModeInstantiated)
    (void)toleranceDefined;
    (void)tolerance;
    vibSetupExperiment(comp, startTime, stopTimeDefined ? true : false, stopTime);
    END(OK);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN("fmi2EnterInitializationMode", ModeInstantiated)
    comp->mode = ModeInitialization;
    END(OK);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN("fmi2ExitInitializationMode", ModeInitialization)
    comp->mode = ModeStep;
    comp->valuesDirty = true;
    logInfo(comp, "%s initialized at t = %.16g s", comp->instanceName, comp->time);
    END(OK);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN("fmi2Terminate", VIB_MASK_TERMINATE)
    comp->mode = ModeTerminated;
    END(OK);
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN("fmi2Reset", VIB_MASK_NOT_FATAL)
    vibReset(comp);
    END(OK);
}

/* ---- values -------------------------------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    BEGIN("fmi2GetReal", VIB_MASK_GET)
    END(vibGetFloat64(comp, vr, nvr, value));
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    BEGIN("fmi2SetReal", VIB_MASK_SET)
    END(vibSetFloat64(comp, vr, nvr, value));
}

#define NO_VARIABLES(fname, mask, kind)                                                 \
    BEGIN(fname, mask)                                                                  \
    (void)vr;                                                                           \
    (void)value;                                                                        \
    if (nvr == 0) {                                                                     \
        END(OK);                                                                        \
    }                                                                                   \
    logError(comp, "%s has no " kind " variables (value reference %u)", comp->instanceName, \
             vr[0]);                                                                    \
    END(Error)

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    NO_VARIABLES("fmi2GetInteger", VIB_MASK_GET, "Integer");
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    NO_VARIABLES("fmi2GetBoolean", VIB_MASK_GET, "Boolean");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    NO_VARIABLES("fmi2GetString", VIB_MASK_GET, "String");
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    NO_VARIABLES("fmi2SetInteger", VIB_MASK_SET, "Integer");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    NO_VARIABLES("fmi2SetBoolean", VIB_MASK_SET, "Boolean");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    NO_VARIABLES("fmi2SetString", VIB_MASK_SET, "String");
}

/* ---- FMU state ------------------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN("fmi2GetFMUstate", VIB_MASK_STATE)
    END(vibGetState(comp, FMUstate));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN("fmi2SetFMUstate", VIB_MASK_STATE)
    END(vibSetState(comp, FMUstate));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN("fmi2FreeFMUstate", VIB_MASK_STATE)
    END(vibFreeState(comp, FMUstate));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN("fmi2SerializedFMUstateSize", VIB_MASK_STATE)
    (void)FMUstate;
    if (size == NULL) {
        logError(comp, "size pointer is NULL");
        END(Error);
    }
    *size = vibSerializedSize();
    END(OK);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    BEGIN("fmi2SerializeFMUstate", VIB_MASK_STATE)
    END(vibSerialize(comp, FMUstate, serializedState, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    BEGIN("fmi2DeSerializeFMUstate", VIB_MASK_STATE)
    END(vibDeserialize(comp, serializedState, size, FMUstate));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    BEGIN("fmi2GetDirectionalDerivative", VIB_MASK_GET)
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    END(vibNotSupported(comp, "fmi2GetDirectionalDerivative"));
}

/* ---- Model Exchange: not provided ------------------------------------------------------ */

#define ME_NOT_SUPPORTED(fname)                                   \
    BEGIN(fname, VIB_MODES_ALL)                                   \
    END(vibNotSupported(comp, fname " (Model Exchange)"))

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ME_NOT_SUPPORTED("fmi2EnterEventMode");
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    (void)eventInfo;
    ME_NOT_SUPPORTED("fmi2NewDiscreteStates");
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ME_NOT_SUPPORTED("fmi2EnterContinuousTimeMode");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    ME_NOT_SUPPORTED("fmi2CompletedIntegratorStep");
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    (void)time;
    ME_NOT_SUPPORTED("fmi2SetTime");
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    ME_NOT_SUPPORTED("fmi2SetContinuousStates");
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    (void)derivatives;
    (void)nx;
    ME_NOT_SUPPORTED("fmi2GetDerivatives");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators;
    (void)ni;
    ME_NOT_SUPPORTED("fmi2GetEventIndicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    ME_NOT_SUPPORTED("fmi2GetContinuousStates");
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    (void)x_nominal;
    (void)nx;
    ME_NOT_SUPPORTED("fmi2GetNominalsOfContinuousStates");
}

/* ---- Co-Simulation ------------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    BEGIN("fmi2SetRealInputDerivatives", VIB_MASK_SET)
    (void)vr;
    (void)order;
    (void)value;
    if (nvr == 0) {
        END(OK);
    }
    END(vibNotSupported(comp, "fmi2SetRealInputDerivatives (maxOutputDerivativeOrder is 0)"));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    BEGIN("fmi2GetRealOutputDerivatives", VIB_MASK_GET)
    (void)vr;
    (void)order;
    (void)value;
    if (nvr == 0) {
        END(OK);
    }
    END(vibNotSupported(comp, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)"));
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Status status;
    BEGIN("fmi2DoStep", ModeStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    status = vibDoStep(comp, currentCommunicationPoint, communicationStepSize);
    if (status == Discard) {
        comp->mode = ModeStepFailed;
    }
    END(status);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN("fmi2CancelStep", VIB_MODES_ALL)
    END(vibNotSupported(comp, "fmi2CancelStep (doStep is synchronous)"));
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN("fmi2GetStatus", ModeStep | ModeStepFailed | ModeTerminated)
    if (value == NULL) {
        logError(comp, "value pointer is NULL");
        END(Error);
    }
    if (s == fmi2DoStepStatus) {
        *value = comp->mode == ModeStepFailed ? fmi2Discard : fmi2OK;
        END(OK);
    }
    END(Discard);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN("fmi2GetRealStatus", ModeStep | ModeStepFailed | ModeTerminated)
    if (value == NULL) {
        logError(comp, "value pointer is NULL");
        END(Error);
    }
    if (s == fmi2LastSuccessfulTime) {
        *value = comp->time;
        END(OK);
    }
    END(Discard);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN("fmi2GetIntegerStatus", ModeStep | ModeStepFailed | ModeTerminated)
    (void)s;
    (void)value;
    END(Discard);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN("fmi2GetBooleanStatus", ModeStep | ModeStepFailed | ModeTerminated)
    if (value == NULL) {
        logError(comp, "value pointer is NULL");
        END(Error);
    }
    if (s == fmi2Terminated) {
        /* a discarded step cannot be continued: the master must stop or restore a state */
        *value = comp->mode == ModeStepFailed ? fmi2True : fmi2False;
        END(OK);
    }
    END(Discard);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN("fmi2GetStringStatus", ModeStep | ModeStepFailed | ModeTerminated)
    (void)s;
    (void)value;
    END(Discard);
}

#else
/* ISO C forbids an empty translation unit; this file is compiled for FMI 3 builds too. */
typedef int vibFmi2ApiNotBuilt;
#endif /* FMI_VERSION == 2 */
