/*
 * vib reference-FMU framework: the contract between the FMI glue (fmus/common/)
 * and one component's physics (fmus/<Name>/model.c).
 *
 * The framework owns every fmi2* / fmi3* entry point, the mode state machine,
 * status escalation, logging, FMU state save/restore and serialization.
 * A component supplies config.h (identifier, token, ValueReference, ModelData)
 * and the five model callbacks declared at the end of this file.
 *
 * Value reference 0 is reserved for the independent variable `time`; the
 * framework answers it, model.c never sees it.
 */
#ifndef VIB_COMPONENT_H
#define VIB_COMPONENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "config.h"

#ifndef MODEL_IDENTIFIER
#error "config.h must define MODEL_IDENTIFIER"
#endif
#ifndef INSTANTIATION_TOKEN
#error "config.h must define INSTANTIATION_TOKEN"
#endif

#if defined(__GNUC__)
#define VIB_PRINTF(fmt_index, first_arg) __attribute__((format(printf, fmt_index, first_arg)))
#else
#define VIB_PRINTF(fmt_index, first_arg)
#endif

/* Stringify a macro's value: VIB_STR(MODEL_IDENTIFIER) -> "Engine". */
#define VIB_STR_(x) #x
#define VIB_STR(x) VIB_STR_(x)

/* Same numbers as fmi2Status / fmi3Status. */
typedef enum { OK = 0, Warning = 1, Discard = 2, Error = 3, Fatal = 4 } Status;

/* Modes are bits so that a set of allowed modes is one mask. */
typedef enum {
    ModeInstantiated = 1 << 0,
    ModeInitialization = 1 << 1,
    ModeStep = 1 << 2,        /* FMI 2 "stepComplete", FMI 3 "Step Mode" */
    ModeStepFailed = 1 << 3,  /* doStep returned Discard */
    ModeTerminated = 1 << 4,
    ModeError = 1 << 5,       /* unusable until Reset / SetFMUState / Free */
    ModeFatal = 1 << 6        /* only Free is allowed */
} Mode;

typedef struct ModelInstance ModelInstance;

/* The api file (fmi2_api.c / fmi3_api.c) forwards a formatted message to the FMI logger. */
typedef void (*LogSink)(ModelInstance *comp, Status status, const char *category,
                        const char *message);

#define VIB_LAST_ERROR_LEN 1024

struct ModelInstance {
    char *instanceName;
    int fmiVersion;                 /* 2 or 3 */
    Mode mode;
    const char *function;           /* FMI function being executed, prefixes every log */

    /* logger: generic function pointer, cast back by the api file that stored it */
    void (*fmiLogger)(void);
    void *environment;
    LogSink logSink;
    bool loggingOn;                 /* debug logging (logInfo); errors are always logged */
    char lastError[VIB_LAST_ERROR_LEN];

    /* time: t = segmentStart + segmentSteps * segmentStep while h stays constant */
    double time;
    double startTime;
    double stopTime;
    bool stopTimeDefined;
    double segmentStart;
    double segmentStep;
    uint64_t segmentSteps;

    bool valuesDirty;               /* calculateValues runs lazily on the next get or step */
    ModelData modelData;
};

/* Access a field of the instance's ModelData: M(P_shaft). */
#define M(v) (comp->modelData.v)

/* Optional declarations in config.h (both default to off, the conservative behaviour):
 *   #define VIB_SET_TRACKS_CHANGES 1
 *       setFloat64 stores every input through vibInput (below), which marks the values
 *       dirty only when the stored bits change. In Step mode (where only inputs can be set:
 *       parameters are fixed) a set of the value an input already holds then leaves the
 *       outputs as they are, so the next get does not run calculateValues again for the same
 *       inputs (the same operations on the same bits give the same bits). In the other modes
 *       every set still marks the values dirty.
 *   #define VIB_STEP_KEEPS_VALUES 1
 *       doStep changes nothing calculateValues reads (no state it depends on; it never reads
 *       the time), so the outputs computed for the inputs at t stay valid after the step and
 *       the framework does not mark them dirty. */
/*   #define VIB_VR_IS_INDEX N
 *   #define VIB_VR_LAST_FIELD name
 *       value references 1..N are the first N fields of ModelData, doubles, in this order
 *       (name: the field of value reference N), and getFloat64 of each is the plain read of
 *       its field: the framework reads them itself, without the model's switch. The offset
 *       of the last one is checked at compile time.
 *   #define VIB_PLAIN_INPUT(vr) ((vr) == vr_a || (vr) == vr_b)
 *       with the three above: the inputs whose setFloat64 case is exactly
 *       vibInput(comp, &M(field), value); the framework stores them itself.
 *   #define VIB_INPUT_CHANGED(vr) statement
 *       optional, with VIB_PLAIN_INPUT: what the model's setFloat64 does besides vibInput
 *       when the bits of plain input vr changed (comp in scope). */
#ifndef VIB_SET_TRACKS_CHANGES
#define VIB_SET_TRACKS_CHANGES 0
#endif
#ifndef VIB_VR_IS_INDEX
#define VIB_VR_IS_INDEX 0
#endif
#if VIB_VR_IS_INDEX > 0
#ifndef VIB_VR_LAST_FIELD
#error "VIB_VR_IS_INDEX needs VIB_VR_LAST_FIELD, the ModelData field of value reference VIB_VR_IS_INDEX"
#endif
/* the field of value reference N is the N-th double */
typedef char vibVrIndexCheck[offsetof(ModelData, VIB_VR_LAST_FIELD) ==
                                     (VIB_VR_IS_INDEX - 1) * sizeof(double)
                                 ? 1
                                 : -1];
#endif
#ifndef VIB_STEP_KEEPS_VALUES
#define VIB_STEP_KEEPS_VALUES 0
#endif

/* Log an error through the FMU's logger (always) and keep it as comp->lastError. */
void logError(ModelInstance *comp, const char *fmt, ...) VIB_PRINTF(2, 3);

/* Log an informational message (category logEvents) when debug logging is on. */
void logInfo(ModelInstance *comp, const char *fmt, ...) VIB_PRINTF(2, 3);

/* True while parameters may be set: Instantiated and Initialization mode. */
bool isParameterSettable(ModelInstance *comp);

/* Helpers for model.c's get/set switch: each logs an error naming the variable and its
 * value reference and returns Error. */
Status refuseOutput(ModelInstance *comp, ValueReference vr, const char *name);
Status refuseParameter(ModelInstance *comp, ValueReference vr, const char *name);
Status refuseUnknown(ModelInstance *comp, ValueReference vr);

/* Store a parameter after checking the mode and lo <= value <= hi (lo excluded if lo_open);
 * the error names the parameter, its value reference, the value with its unit and the range. */
Status setParameterInRange(ModelInstance *comp, ValueReference vr, const char *name,
                           const char *unit, double *field, double value, double lo, int lo_open,
                           double hi);

/* Store an input: *field = value; true (and the values marked dirty) when the bits changed.
 * Bits, not ==: -0.0 == 0.0 but may give other results (1/x, atan2, copysign). */
static inline bool vibInput(ModelInstance *comp, double *field, double value) {
    uint64_t a, b;
    memcpy(&a, field, sizeof a);
    memcpy(&b, &value, sizeof b);
    if (a == b) {
        return false;
    }
    *field = value;
    comp->valuesDirty = true;
    return true;
}

/* ---- implemented by every fmus/<Name>/model.c -------------------------------------- */

/* Set the start value of every variable in comp->modelData (inputs, parameters, states, outputs). */
void setStartValues(ModelInstance *comp);

/* Compute every output from the inputs, parameters and states. */
Status calculateValues(ModelInstance *comp);

/* Read one variable; unknown value reference -> logError naming it and return Error. */
Status getFloat64(ModelInstance *comp, ValueReference vr, double *value);

/* Write one variable; refuses unknown value references, outputs, and parameters when
 * !isParameterSettable(comp), each with a logError naming the value reference. */
Status setFloat64(ModelInstance *comp, ValueReference vr, double value);

/* Advance the states over [t, t + h] with the inputs held at their values at t. */
Status doStep(ModelInstance *comp, double t, double h);

/* ---- framework internals shared by fmi2_api.c and fmi3_api.c ------------------------- */

#define VIB_MODES_ALL                                                                  \
    (ModeInstantiated | ModeInitialization | ModeStep | ModeStepFailed | ModeTerminated | \
     ModeError | ModeFatal)
#define VIB_MASK_SET (ModeInstantiated | ModeInitialization | ModeStep)
#define VIB_MASK_GET (ModeInitialization | ModeStep | ModeStepFailed | ModeTerminated | ModeError)
#define VIB_MASK_STATE \
    (ModeInstantiated | ModeInitialization | ModeStep | ModeStepFailed | ModeTerminated | ModeError)
#define VIB_MASK_TERMINATE (ModeStep | ModeStepFailed | ModeError)
#define VIB_MASK_NOT_FATAL (VIB_MODES_ALL & ~ModeFatal)

ModelInstance *vibCreateInstance(const char *instanceName, int fmiVersion, void (*fmiLogger)(void),
                                 void *environment, LogSink logSink, bool loggingOn);
void vibFreeInstance(ModelInstance *comp);
const char *vibModeName(Mode mode);

/* vibBegin's refusal: log the illegal call sequence, mode -> Error (unless Fatal); false. */
bool vibRefuseCall(ModelInstance *comp, const char *function);

/* Enter function `function`: false (and Error logged, mode -> Error) if not allowed in mode.
 * Inline, with vibEnd: every get, set and doStep goes through both. */
static inline bool vibBegin(ModelInstance *comp, const char *function, unsigned allowedModes) {
    if (comp == NULL) {
        return false;
    }
    comp->function = function;
    if (((unsigned)comp->mode & allowedModes) == 0u) {
        return vibRefuseCall(comp, function);
    }
    return true;
}

/* Apply status escalation (Error -> ModeError, Fatal -> ModeFatal) and return status. */
static inline Status vibEnd(ModelInstance *comp, Status status) {
    if (comp == NULL) {
        return status;
    }
    if (status == Fatal) {
        comp->mode = ModeFatal;
    } else if (status == Error && comp->mode != ModeFatal) {
        comp->mode = ModeError;
    }
    comp->function = NULL;
    return status;
}

void vibSetupExperiment(ModelInstance *comp, double startTime, bool stopTimeDefined,
                        double stopTime);
void vibReset(ModelInstance *comp);
Status vibGetFloat64(ModelInstance *comp, const unsigned int vr[], size_t nvr, double value[]);
Status vibSetFloat64(ModelInstance *comp, const unsigned int vr[], size_t nvr,
                     const double value[]);
Status vibDoStep(ModelInstance *comp, double t, double h);
Status vibNotSupported(ModelInstance *comp, const char *what);

/* FMU state: an opaque heap snapshot; serialization is a checked memcpy of it. */
Status vibGetState(ModelInstance *comp, void **state);
Status vibSetState(ModelInstance *comp, const void *state);
Status vibFreeState(ModelInstance *comp, void **state);
size_t vibSerializedSize(void);
Status vibSerialize(ModelInstance *comp, const void *state, char *buffer, size_t size);
Status vibDeserialize(ModelInstance *comp, const char *buffer, size_t size, void **state);

#endif /* VIB_COMPONENT_H */
