/*
 * vib reference-FMU framework: every fmi3* entry point (FMI 3.0 Co-Simulation without
 * event mode). Each function checks the mode, calls the shared framework / model
 * callback, and escalates the status (component.c: vibBegin / vibEnd). Model Exchange,
 * Scheduled Execution, clocks and non-Float64 types are exported but refuse cleanly.
 */
/* A tool compiling sources/ without a buildDescription (FMI 2) gets an FMI 2 build. */
#ifndef FMI_VERSION
#define FMI_VERSION 2
#endif

#if FMI_VERSION == 3

#include <stdio.h>
#include <string.h>

#include "fmi3Functions.h"

#include "component.h"

#define BEGIN(name, mask)                                                      \
    ModelInstance *comp = (ModelInstance *)instance;                          \
    if (!vibBegin(comp, name, (unsigned)(mask))) {                            \
        return comp != NULL && comp->mode == ModeFatal ? fmi3Fatal : fmi3Error; \
    }
#define END(status) return (fmi3Status)vibEnd(comp, (status))

static void logSink3(ModelInstance *comp, Status status, const char *category,
                     const char *message) {
    fmi3LogMessageCallback logger = (fmi3LogMessageCallback)comp->fmiLogger;
    if (logger != NULL) {
        logger((fmi3InstanceEnvironment)comp->environment, (fmi3Status)status, category, message);
    }
}

/* Log before an instance exists (refused instantiation). */
static void logRefusal(fmi3LogMessageCallback logMessage, fmi3InstanceEnvironment env,
                       const char *message) {
    if (logMessage != NULL) {
        logMessage(env, fmi3Error, "logStatusError", message);
    }
}

/* ---- inquire version, logging, instantiation --------------------------------------------- */

const char *fmi3GetVersion(void) {
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    BEGIN("fmi3SetDebugLogging", VIB_MASK_NOT_FATAL)
    (void)nCategories;
    (void)categories;
    comp->loggingOn = loggingOn;
    END(OK);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    logRefusal(logMessage, instanceEnvironment,
               "fmi3InstantiateModelExchange: " VIB_STR(MODEL_IDENTIFIER)
               " supports Co-Simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    ModelInstance *comp;
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    comp = vibCreateInstance(instanceName, 3, (void (*)(void))logMessage, instanceEnvironment,
                             logSink3, loggingOn);
    if (comp == NULL) {
        logRefusal(logMessage, instanceEnvironment,
                   "fmi3InstantiateCoSimulation: out of memory");
        return NULL;
    }
    comp->function = "fmi3InstantiateCoSimulation";
    if (instantiationToken == NULL || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        logError(comp, "instantiationToken mismatch: expected %s but got %s", INSTANTIATION_TOKEN,
                 instantiationToken != NULL ? instantiationToken : "(null)");
        vibFreeInstance(comp);
        return NULL;
    }
    if (eventModeUsed) {
        logError(comp, "%s has no event mode (hasEventMode=\"false\"); eventModeUsed must be false",
                 VIB_STR(MODEL_IDENTIFIER));
        vibFreeInstance(comp);
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        logError(comp, "%s provides no intermediate update variables",
                 VIB_STR(MODEL_IDENTIFIER));
        vibFreeInstance(comp);
        return NULL;
    }
    comp->function = NULL;
    return comp;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    logRefusal(logMessage, instanceEnvironment,
               "fmi3InstantiateScheduledExecution: " VIB_STR(MODEL_IDENTIFIER)
               " supports Co-Simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    vibFreeInstance((ModelInstance *)instance);
}

/* ---- initialization, termination, reset -------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN("fmi3EnterInitializationMode", ModeInstantiated)
    (void)toleranceDefined;
    (void)tolerance;
    vibSetupExperiment(comp, startTime, stopTimeDefined, stopTime);
    comp->mode = ModeInitialization;
    END(OK);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN("fmi3ExitInitializationMode", ModeInitialization)
    comp->mode = ModeStep;
    comp->valuesDirty = true;
    logInfo(comp, "%s initialized at t = %.16g s", comp->instanceName, comp->time);
    END(OK);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    BEGIN("fmi3EnterEventMode", VIB_MODES_ALL)
    END(vibNotSupported(comp, "fmi3EnterEventMode (hasEventMode is false)"));
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN("fmi3Terminate", VIB_MASK_TERMINATE)
    comp->mode = ModeTerminated;
    END(OK);
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN("fmi3Reset", VIB_MASK_NOT_FATAL)
    vibReset(comp);
    END(OK);
}

/* ---- Float64 ------------------------------------------------------------------------------ */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    BEGIN("fmi3GetFloat64", VIB_MASK_GET)
    if (nValues != nValueReferences) {
        logError(comp, "all variables are scalars: nValues = %lu must equal nValueReferences = %lu",
                 (unsigned long)nValues, (unsigned long)nValueReferences);
        END(Error);
    }
    END(vibGetFloat64(comp, valueReferences, nValueReferences, values));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    BEGIN("fmi3SetFloat64", VIB_MASK_SET)
    if (nValues != nValueReferences) {
        logError(comp, "all variables are scalars: nValues = %lu must equal nValueReferences = %lu",
                 (unsigned long)nValues, (unsigned long)nValueReferences);
        END(Error);
    }
    END(vibSetFloat64(comp, valueReferences, nValueReferences, values));
}

/* ---- other types: there are no such variables ------------------------------------------ */

#define NO_VARIABLES_BODY(fname, mask, kind)                                              \
    BEGIN(fname, mask)                                                                    \
    if (nValueReferences == 0) {                                                          \
        END(OK);                                                                          \
    }                                                                                     \
    logError(comp, "%s has no " kind " variables (value reference %u)", comp->instanceName, \
             (unsigned)valueReferences[0]);                                               \
    END(Error)

#define GET_NONE(fn, T, kind)                                                              \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],       \
                  size_t nValueReferences, T values[], size_t nValues) {                   \
        (void)values;                                                                      \
        (void)nValues;                                                                     \
        NO_VARIABLES_BODY(#fn, VIB_MASK_GET, kind);                                        \
    }
#define SET_NONE(fn, T, kind)                                                              \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],       \
                  size_t nValueReferences, const T values[], size_t nValues) {             \
        (void)values;                                                                      \
        (void)nValues;                                                                     \
        NO_VARIABLES_BODY(#fn, VIB_MASK_SET, kind);                                        \
    }

GET_NONE(fmi3GetFloat32, fmi3Float32, "Float32")
GET_NONE(fmi3GetInt8, fmi3Int8, "Int8")
GET_NONE(fmi3GetUInt8, fmi3UInt8, "UInt8")
GET_NONE(fmi3GetInt16, fmi3Int16, "Int16")
GET_NONE(fmi3GetUInt16, fmi3UInt16, "UInt16")
GET_NONE(fmi3GetInt32, fmi3Int32, "Int32")
GET_NONE(fmi3GetUInt32, fmi3UInt32, "UInt32")
GET_NONE(fmi3GetInt64, fmi3Int64, "Int64")
GET_NONE(fmi3GetUInt64, fmi3UInt64, "UInt64")
GET_NONE(fmi3GetBoolean, fmi3Boolean, "Boolean")
GET_NONE(fmi3GetString, fmi3String, "String")
SET_NONE(fmi3SetFloat32, fmi3Float32, "Float32")
SET_NONE(fmi3SetInt8, fmi3Int8, "Int8")
SET_NONE(fmi3SetUInt8, fmi3UInt8, "UInt8")
SET_NONE(fmi3SetInt16, fmi3Int16, "Int16")
SET_NONE(fmi3SetUInt16, fmi3UInt16, "UInt16")
SET_NONE(fmi3SetInt32, fmi3Int32, "Int32")
SET_NONE(fmi3SetUInt32, fmi3UInt32, "UInt32")
SET_NONE(fmi3SetInt64, fmi3Int64, "Int64")
SET_NONE(fmi3SetUInt64, fmi3UInt64, "UInt64")
SET_NONE(fmi3SetBoolean, fmi3Boolean, "Boolean")
SET_NONE(fmi3SetString, fmi3String, "String")

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
    (void)valueSizes;
    (void)values;
    (void)nValues;
    NO_VARIABLES_BODY("fmi3GetBinary", VIB_MASK_GET, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)valueSizes;
    (void)values;
    (void)nValues;
    NO_VARIABLES_BODY("fmi3SetBinary", VIB_MASK_SET, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[]) {
    (void)values;
    NO_VARIABLES_BODY("fmi3GetClock", VIB_MASK_GET, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[]) {
    (void)values;
    NO_VARIABLES_BODY("fmi3SetClock", VIB_MASK_SET, "Clock");
}

/* ---- dependencies and derivatives: declared in the XML, not queried at run time --------- */

#define NOT_SUPPORTED(fname, mask) \
    BEGIN(fname, mask)             \
    END(vibNotSupported(comp, fname))

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference;
    (void)nDependencies;
    NOT_SUPPORTED("fmi3GetNumberOfVariableDependencies (see ModelStructure)", VIB_MODES_ALL);
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    NOT_SUPPORTED("fmi3GetVariableDependencies (see ModelStructure)", VIB_MODES_ALL);
}

/* ---- FMU state ------------------------------------------------------------------------------ */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN("fmi3GetFMUState", VIB_MASK_STATE)
    END(vibGetState(comp, FMUState));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    BEGIN("fmi3SetFMUState", VIB_MASK_STATE)
    END(vibSetState(comp, FMUState));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN("fmi3FreeFMUState", VIB_MASK_STATE)
    END(vibFreeState(comp, FMUState));
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    BEGIN("fmi3SerializedFMUStateSize", VIB_MASK_STATE)
    (void)FMUState;
    if (size == NULL) {
        logError(comp, "size pointer is NULL");
        END(Error);
    }
    *size = vibSerializedSize();
    END(OK);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN("fmi3SerializeFMUState", VIB_MASK_STATE)
    END(vibSerialize(comp, FMUState, (char *)serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    BEGIN("fmi3DeserializeFMUState", VIB_MASK_STATE)
    END(vibDeserialize(comp, (const char *)serializedState, size, FMUState));
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetDirectionalDerivative", VIB_MODES_ALL);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetAdjointDerivative", VIB_MODES_ALL);
}

/* ---- configuration mode and clocks: not provided ----------------------------------------- */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterConfigurationMode (no structural parameters)", VIB_MODES_ALL);
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3ExitConfigurationMode (no structural parameters)", VIB_MODES_ALL);
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalDecimal (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalFraction (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    NOT_SUPPORTED("fmi3GetShiftDecimal (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3GetShiftFraction (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    NOT_SUPPORTED("fmi3SetIntervalDecimal (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3SetIntervalFraction (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    NOT_SUPPORTED("fmi3SetShiftDecimal (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    NOT_SUPPORTED("fmi3SetShiftFraction (no clocks)", VIB_MODES_ALL);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EvaluateDiscreteStates (no event mode)", VIB_MODES_ALL);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    NOT_SUPPORTED("fmi3UpdateDiscreteStates (no event mode)", VIB_MODES_ALL);
}

/* ---- Model Exchange: not provided ---------------------------------------------------------- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterContinuousTimeMode (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    NOT_SUPPORTED("fmi3CompletedIntegratorStep (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    NOT_SUPPORTED("fmi3SetTime (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3SetContinuousStates (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    (void)derivatives;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStateDerivatives (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    (void)eventIndicators;
    (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetEventIndicators (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStates (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    (void)nominals;
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNominalsOfContinuousStates (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetNumberOfEventIndicators (Model Exchange)", VIB_MODES_ALL);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNumberOfContinuousStates (Model Exchange)", VIB_MODES_ALL);
}

/* ---- Co-Simulation -------------------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    NOT_SUPPORTED("fmi3EnterStepMode (no event mode: exitInitializationMode enters step mode)",
                  VIB_MODES_ALL);
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
    (void)valueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    BEGIN("fmi3GetOutputDerivatives", VIB_MASK_GET)
    if (nValueReferences == 0) {
        END(OK);
    }
    END(vibNotSupported(comp, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)"));
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Status status;
    BEGIN("fmi3DoStep", ModeStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    status = vibDoStep(comp, currentCommunicationPoint, communicationStepSize);
    if (status == Discard) {
        comp->mode = ModeStepFailed;
    }
    if (eventHandlingNeeded != NULL) {
        *eventHandlingNeeded = false;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = status == Discard;
    }
    if (earlyReturn != NULL) {
        *earlyReturn = false;
    }
    if (lastSuccessfulTime != NULL) {
        *lastSuccessfulTime = comp->time;
    }
    END(status);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    NOT_SUPPORTED("fmi3ActivateModelPartition (Scheduled Execution)", VIB_MODES_ALL);
}

#else
/* ISO C forbids an empty translation unit; this file is compiled for FMI 2 builds too. */
typedef int vibFmi3ApiNotBuilt;
#endif /* FMI_VERSION == 3 */
