/*
 * vib reference-FMU framework: instance life cycle, logging, mode checks, status
 * escalation, get/set with NaN refusal, doStep time keeping, FMU state and serialization.
 * Version independent: fmi2_api.c and fmi3_api.c are thin adapters over these functions.
 */
#include "component.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define VIB_STATE_MAGIC "VIBSTATE"
#define VIB_STATE_FORMAT 1u
#define VIB_TOKEN_LEN 64

/* Relative and absolute tolerance for matching communication points and the stop time. */
#define VIB_TIME_RTOL 1e-12
#define VIB_TIME_ATOL 1e-12

typedef struct {
    char magic[8];
    uint32_t format;
    uint32_t modelDataSize;
    char token[VIB_TOKEN_LEN];
    int32_t mode;
    int32_t stopTimeDefined;
    double time;
    double startTime;
    double stopTime;
    double segmentStart;
    double segmentStep;
    uint64_t segmentSteps;
    ModelData modelData;
} StateSnapshot;

/* ---- logging ---------------------------------------------------------------------------- */

static void emit(ModelInstance *comp, Status status, const char *category, const char *fmt,
                 va_list args) {
    char line[VIB_LAST_ERROR_LEN];
    int n = 0;
    if (comp->function != NULL) {
        n = snprintf(line, sizeof line, "%s: ", comp->function);
        if (n < 0 || (size_t)n >= sizeof line) {
            n = 0;
        }
    }
    vsnprintf(line + n, sizeof line - (size_t)n, fmt, args);
    if (status >= Error) {
        memcpy(comp->lastError, line, sizeof line);
    }
    if (comp->logSink != NULL) {
        comp->logSink(comp, status, category, line);
    }
}

void logError(ModelInstance *comp, const char *fmt, ...) {
    va_list args;
    if (comp == NULL) {
        return;
    }
    va_start(args, fmt);
    emit(comp, Error, "logStatusError", fmt, args);
    va_end(args);
}

void logInfo(ModelInstance *comp, const char *fmt, ...) {
    va_list args;
    if (comp == NULL || !comp->loggingOn) {
        return;
    }
    va_start(args, fmt);
    emit(comp, OK, "logEvents", fmt, args);
    va_end(args);
}

bool isParameterSettable(ModelInstance *comp) {
    return comp != NULL && (comp->mode == ModeInstantiated || comp->mode == ModeInitialization);
}

Status refuseOutput(ModelInstance *comp, ValueReference vr, const char *name) {
    logError(comp, "variable %s (value reference %u) is an output and cannot be set", name,
             (unsigned)vr);
    return Error;
}

Status refuseParameter(ModelInstance *comp, ValueReference vr, const char *name) {
    logError(comp,
             "parameter %s (value reference %u) is fixed: it can only be set in Instantiated or "
             "InitializationMode, not in %s",
             name, (unsigned)vr, vibModeName(comp->mode));
    return Error;
}

Status refuseUnknown(ModelInstance *comp, ValueReference vr) {
    logError(comp, "unknown value reference %u", (unsigned)vr);
    return Error;
}

Status setParameterInRange(ModelInstance *comp, ValueReference vr, const char *name,
                           const char *unit, double *field, double value, double lo, int lo_open,
                           double hi) {
    const int dimensionless = unit[0] == '1' && unit[1] == '\0';
    if (!isParameterSettable(comp)) {
        return refuseParameter(comp, vr, name);
    }
    if ((lo_open ? !(value > lo) : !(value >= lo)) || !(value <= hi)) {
        logError(comp,
                 "parameter %s (value reference %u) = %.16g%s%s is invalid: expected a value in %s%g, %g]",
                 name, (unsigned)vr, value, dimensionless ? "" : " ", dimensionless ? "" : unit,
                 lo_open ? "(" : "[", lo, hi);
        return Error;
    }
    *field = value;
    return OK;
}

const char *vibModeName(Mode mode) {
    switch (mode) {
        case ModeInstantiated: return "Instantiated";
        case ModeInitialization: return "InitializationMode";
        case ModeStep: return "StepMode";
        case ModeStepFailed: return "StepFailed";
        case ModeTerminated: return "Terminated";
        case ModeError: return "Error";
        case ModeFatal: return "Fatal";
    }
    return "unknown";
}

/* ---- life cycle ------------------------------------------------------------------------- */

static void resetTime(ModelInstance *comp, double startTime) {
    comp->startTime = startTime;
    comp->time = startTime;
    comp->segmentStart = startTime;
    comp->segmentStep = 0.0;
    comp->segmentSteps = 0;
}

ModelInstance *vibCreateInstance(const char *instanceName, int fmiVersion, void (*fmiLogger)(void),
                                 void *environment, LogSink logSink, bool loggingOn) {
    ModelInstance *comp;
    size_t n;
    if (instanceName == NULL) {
        instanceName = "";
    }
    comp = (ModelInstance *)calloc(1, sizeof(ModelInstance));
    if (comp == NULL) {
        return NULL;
    }
    n = strlen(instanceName);
    comp->instanceName = (char *)malloc(n + 1);
    if (comp->instanceName == NULL) {
        free(comp);
        return NULL;
    }
    memcpy(comp->instanceName, instanceName, n + 1);
    comp->fmiVersion = fmiVersion;
    comp->fmiLogger = fmiLogger;
    comp->environment = environment;
    comp->logSink = logSink;
    comp->loggingOn = loggingOn;
    vibReset(comp);
    return comp;
}

void vibFreeInstance(ModelInstance *comp) {
    if (comp == NULL) {
        return;
    }
    free(comp->instanceName);
    free(comp);
}

void vibReset(ModelInstance *comp) {
    comp->mode = ModeInstantiated;
    comp->stopTime = 0.0;
    comp->stopTimeDefined = false;
    comp->lastError[0] = '\0';
    resetTime(comp, 0.0);
    memset(&comp->modelData, 0, sizeof(ModelData));
    setStartValues(comp);
    comp->valuesDirty = true;
}

void vibSetupExperiment(ModelInstance *comp, double startTime, bool stopTimeDefined,
                        double stopTime) {
    resetTime(comp, startTime);
    comp->stopTimeDefined = stopTimeDefined;
    comp->stopTime = stopTimeDefined ? stopTime : 0.0;
}

/* ---- mode machine and status escalation ----------------------------------------------- */

bool vibRefuseCall(ModelInstance *comp, const char *function) {
    logError(comp, "Illegal call sequence: %s is not allowed in mode %s", function,
             vibModeName(comp->mode));
    if (comp->mode != ModeFatal) {
        comp->mode = ModeError;
    }
    return false;
}

Status vibNotSupported(ModelInstance *comp, const char *what) {
    logError(comp, "%s is not supported by %s", what, comp->instanceName);
    return Error;
}

/* ---- values ------------------------------------------------------------------------------ */

static Status refresh(ModelInstance *comp) {
    Status status;
    if (!comp->valuesDirty || comp->mode == ModeError) {
        return OK;
    }
    status = calculateValues(comp);
    if (status <= Warning) {
        comp->valuesDirty = false;
    }
    return status;
}

Status vibGetFloat64(ModelInstance *comp, const unsigned int vr[], size_t nvr, double value[]) {
    Status status = OK;
    Status s;
    size_t i;
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        logError(comp, "value reference or value array is NULL");
        return Error;
    }
    if (nvr == 0) {
        return OK;
    }
    status = refresh(comp);
    if (status > Warning) {
        return status;
    }
    for (i = 0; i < nvr; i++) {
#if VIB_VR_IS_INDEX > 0
        /* value references 1..N: the N first doubles of ModelData (component.h); vr 0 wraps
           around to UINT_MAX and falls through */
        const unsigned int r = vr[i] - 1u;
        if (r < (unsigned int)VIB_VR_IS_INDEX) {
            memcpy(&value[i], (const char *)&comp->modelData + r * sizeof(double), sizeof(double));
            continue;
        }
#endif
        if (vr[i] == 0u) {
            value[i] = comp->time;
            continue;
        }
        s = getFloat64(comp, (ValueReference)vr[i], &value[i]);
        if (s > status) {
            status = s;
        }
        if (status > Warning) {
            break;
        }
    }
    return status;
}

Status vibSetFloat64(ModelInstance *comp, const unsigned int vr[], size_t nvr,
                     const double value[]) {
    Status status = OK;
    Status s;
    size_t i;
    /* in Step mode a model that tracks its inputs' changes marks the values dirty itself
       (vibInput); else every stored value does */
    const bool markAll = !VIB_SET_TRACKS_CHANGES || comp->mode != ModeStep;
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        logError(comp, "value reference or value array is NULL");
        return Error;
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 0u) {
            logError(comp, "value reference 0 is the independent variable time and cannot be set");
            return Error;
        }
        if (!isfinite(value[i])) {
            logError(comp, "value reference %u: refusing non-finite value %g", vr[i], value[i]);
            return Error;
        }
#if defined(VIB_PLAIN_INPUT) && VIB_VR_IS_INDEX > 0 && VIB_SET_TRACKS_CHANGES
        if (VIB_PLAIN_INPUT(vr[i])) {
            /* an input whose setFloat64 case is vibInput on its field (config.h) */
            if (vibInput(comp,
                         (double *)((char *)&comp->modelData + (vr[i] - 1u) * sizeof(double)),
                         value[i])) {
#ifdef VIB_INPUT_CHANGED
                VIB_INPUT_CHANGED(vr[i]);
#endif
            }
            if (markAll) {
                comp->valuesDirty = true;
            }
            continue;
        }
#endif
        s = setFloat64(comp, (ValueReference)vr[i], value[i]);
        if (s > status) {
            status = s;
        }
        if (status > Warning) {
            return status;
        }
        if (markAll) {
            comp->valuesDirty = true;
        }
    }
    return status;
}

static bool isClose(double a, double b) {
    double d = fabs(a - b);
    return d <= VIB_TIME_ATOL || d <= VIB_TIME_RTOL * fmax(fabs(a), fabs(b));
}

Status vibDoStep(ModelInstance *comp, double t, double h) {
    Status status;
    double end;
    if (!isfinite(t) || !isfinite(h) || h <= 0.0) {
        logError(comp, "communication step size must be finite and > 0, got h = %.16g at t = %.16g",
                 h, t);
        return Error;
    }
    if (!isClose(t, comp->time)) {
        logError(comp, "expected currentCommunicationPoint = %.16g but got %.16g", comp->time, t);
        return Error;
    }
    end = t + h;
    if (comp->stopTimeDefined && end > comp->stopTime && !isClose(end, comp->stopTime)) {
        logError(comp, "step from t = %.16g by h = %.16g ends at %.16g, past the stop time %.16g",
                 t, h, end, comp->stopTime);
        return Error;
    }
    /* the model sees the inputs and the outputs they imply at t */
    status = refresh(comp);
    if (status > Warning) {
        return status;
    }
    status = doStep(comp, comp->time, h);
    if (status > Warning) {
        return status;
    }
    /* integer step count inside a segment of constant h: t = start + n*h, never t += h */
    if (h != comp->segmentStep) {
        comp->segmentStart = comp->time;
        comp->segmentStep = h;
        comp->segmentSteps = 0;
    }
    comp->segmentSteps += 1;
    comp->time = comp->segmentStart + (double)comp->segmentSteps * h;
    if (!VIB_STEP_KEEPS_VALUES) {
        comp->valuesDirty = true;
    }
    return status;
}

/* ---- FMU state --------------------------------------------------------------------------- */

static void snapshot(const ModelInstance *comp, StateSnapshot *s) {
    memset(s, 0, sizeof *s);
    memcpy(s->magic, VIB_STATE_MAGIC, sizeof s->magic);
    s->format = VIB_STATE_FORMAT;
    s->modelDataSize = (uint32_t)sizeof(ModelData);
    strncpy(s->token, INSTANTIATION_TOKEN, VIB_TOKEN_LEN - 1);
    s->mode = (int32_t)comp->mode;
    s->stopTimeDefined = comp->stopTimeDefined ? 1 : 0;
    s->time = comp->time;
    s->startTime = comp->startTime;
    s->stopTime = comp->stopTime;
    s->segmentStart = comp->segmentStart;
    s->segmentStep = comp->segmentStep;
    s->segmentSteps = comp->segmentSteps;
    s->modelData = comp->modelData;
}

static Status checkSnapshot(ModelInstance *comp, const StateSnapshot *s) {
    char token[VIB_TOKEN_LEN];
    memset(token, 0, sizeof token);
    strncpy(token, INSTANTIATION_TOKEN, VIB_TOKEN_LEN - 1);
    if (memcmp(s->magic, VIB_STATE_MAGIC, sizeof s->magic) != 0) {
        logError(comp, "FMU state is not a vib FMU state (bad magic)");
        return Error;
    }
    if (s->format != VIB_STATE_FORMAT) {
        logError(comp, "FMU state has format version %u, expected %u", (unsigned)s->format,
                 VIB_STATE_FORMAT);
        return Error;
    }
    if (s->modelDataSize != (uint32_t)sizeof(ModelData)) {
        logError(comp, "FMU state holds %u bytes of model data, expected %u",
                 (unsigned)s->modelDataSize, (unsigned)sizeof(ModelData));
        return Error;
    }
    if (memcmp(s->token, token, VIB_TOKEN_LEN) != 0) {
        logError(comp, "FMU state belongs to a different model (token %.63s, expected %s)",
                 s->token, INSTANTIATION_TOKEN);
        return Error;
    }
    if (s->mode != ModeInstantiated && s->mode != ModeInitialization && s->mode != ModeStep &&
        s->mode != ModeStepFailed && s->mode != ModeTerminated && s->mode != ModeError) {
        logError(comp, "FMU state has an invalid mode %d", (int)s->mode);
        return Error;
    }
    return OK;
}

Status vibGetState(ModelInstance *comp, void **state) {
    if (state == NULL) {
        logError(comp, "FMU state pointer is NULL");
        return Error;
    }
    if (*state == NULL) {
        *state = calloc(1, sizeof(StateSnapshot));
        if (*state == NULL) {
            logError(comp, "out of memory allocating the FMU state");
            return Error;
        }
    }
    snapshot(comp, (StateSnapshot *)*state);
    return OK;
}

Status vibSetState(ModelInstance *comp, const void *state) {
    const StateSnapshot *s = (const StateSnapshot *)state;
    Status status;
    if (s == NULL) {
        logError(comp, "FMU state is NULL");
        return Error;
    }
    status = checkSnapshot(comp, s);
    if (status != OK) {
        return status;
    }
    comp->mode = (Mode)s->mode;
    comp->stopTimeDefined = s->stopTimeDefined != 0;
    comp->time = s->time;
    comp->startTime = s->startTime;
    comp->stopTime = s->stopTime;
    comp->segmentStart = s->segmentStart;
    comp->segmentStep = s->segmentStep;
    comp->segmentSteps = s->segmentSteps;
    comp->modelData = s->modelData;
    comp->valuesDirty = true;
    return OK;
}

Status vibFreeState(ModelInstance *comp, void **state) {
    (void)comp;
    if (state != NULL) {
        free(*state);
        *state = NULL;
    }
    return OK;
}

size_t vibSerializedSize(void) {
    return sizeof(StateSnapshot);
}

Status vibSerialize(ModelInstance *comp, const void *state, char *buffer, size_t size) {
    if (state == NULL || buffer == NULL) {
        logError(comp, "FMU state or buffer is NULL");
        return Error;
    }
    if (size != sizeof(StateSnapshot)) {
        logError(comp, "serialization buffer has %lu bytes, expected %lu", (unsigned long)size,
                 (unsigned long)sizeof(StateSnapshot));
        return Error;
    }
    memcpy(buffer, state, sizeof(StateSnapshot));
    return OK;
}

Status vibDeserialize(ModelInstance *comp, const char *buffer, size_t size, void **state) {
    StateSnapshot s;
    Status status;
    if (buffer == NULL || state == NULL) {
        logError(comp, "serialized FMU state or state pointer is NULL");
        return Error;
    }
    if (size != sizeof(StateSnapshot)) {
        logError(comp, "serialized FMU state has %lu bytes, expected %lu", (unsigned long)size,
                 (unsigned long)sizeof(StateSnapshot));
        return Error;
    }
    memcpy(&s, buffer, sizeof s);
    status = checkSnapshot(comp, &s);
    if (status != OK) {
        return status;
    }
    if (*state == NULL) {
        *state = malloc(sizeof(StateSnapshot));
        if (*state == NULL) {
            logError(comp, "out of memory allocating the FMU state");
            return Error;
        }
    }
    memcpy(*state, &s, sizeof s);
    return OK;
}
