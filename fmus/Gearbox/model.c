/*
 * Gearbox (accessory gearbox), algebraic:
 *   omega_i   = ratio_i * omega_in                              i = 1..4
 *   S         = ((P_1 + P_2) + P_3) + P_4
 *   P_offtake = S / eta   if S >= 0   (engine drives the machines: losses add)
 *             = S * eta   if S <  0   (power flows back into the engine: losses subtract)
 *   P_loss    = P_offtake - S  (>= 0 in both directions)
 * docs/data.md §3.2: gearbox loss ~1-2 %, eta = 0.98 by default.
 */
#include "component.h"

static const char *const OMEGA_NAMES[GEARBOX_PADS] = {"omega_1", "omega_2", "omega_3", "omega_4"};
static const char *const RATIO_NAMES[GEARBOX_PADS] = {"ratio_1", "ratio_2", "ratio_3", "ratio_4"};

void setStartValues(ModelInstance *comp) {
    int i;
    M(omega_in) = 0.0;
    for (i = 0; i < GEARBOX_PADS; i++) {
        M(P)[i] = 0.0;
        M(ratio)[i] = 1.0;
        M(omega)[i] = 0.0;
    }
    M(eta) = 0.98; /* docs/data.md §3.2: gearbox loss ~1-2 % */
    M(P_offtake) = 0.0;
    M(P_loss) = 0.0;
}

Status calculateValues(ModelInstance *comp) {
    int i;
    double sum = ((M(P)[0] + M(P)[1]) + M(P)[2]) + M(P)[3];
    for (i = 0; i < GEARBOX_PADS; i++) {
        M(omega)[i] = M(ratio)[i] * M(omega_in);
    }
    M(P_offtake) = sum >= 0.0 ? sum / M(eta) : sum * M(eta);
    M(P_loss) = M(P_offtake) - sum;
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_omega_in: *value = M(omega_in); return OK;
        case vr_P_1: case vr_P_2: case vr_P_3: case vr_P_4:
            *value = M(P)[vr - vr_P_1];
            return OK;
        case vr_omega_1: case vr_omega_2: case vr_omega_3: case vr_omega_4:
            *value = M(omega)[vr - vr_omega_1];
            return OK;
        case vr_P_offtake: *value = M(P_offtake); return OK;
        case vr_P_loss: *value = M(P_loss); return OK;
        case vr_ratio_1: case vr_ratio_2: case vr_ratio_3: case vr_ratio_4:
            *value = M(ratio)[vr - vr_ratio_1];
            return OK;
        case vr_eta: *value = M(eta); return OK;
    }
    return refuseUnknown(comp, vr);
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_omega_in:
            if (value < 0.0) {
                logError(comp, "omega_in (value reference %u) = %g rad/s is invalid: expected >= 0",
                         (unsigned)vr, value);
                return Error;
            }
            vibInput(comp, &M(omega_in), value);
            return OK;
        case vr_P_1: case vr_P_2: case vr_P_3: case vr_P_4:
            vibInput(comp, &M(P)[vr - vr_P_1], value); /* negative: the machine returns power to the shaft */
            return OK;
        case vr_omega_1: case vr_omega_2: case vr_omega_3: case vr_omega_4:
            return refuseOutput(comp, vr, OMEGA_NAMES[vr - vr_omega_1]);
        case vr_P_offtake: return refuseOutput(comp, vr, "P_offtake");
        case vr_P_loss: return refuseOutput(comp, vr, "P_loss");
        case vr_ratio_1: case vr_ratio_2: case vr_ratio_3: case vr_ratio_4:
            if (!isParameterSettable(comp)) {
                return refuseParameter(comp, vr, RATIO_NAMES[vr - vr_ratio_1]);
            }
            if (!(value > 0.0)) {
                logError(comp, "parameter %s (value reference %u) = %g is invalid: expected > 0",
                         RATIO_NAMES[vr - vr_ratio_1], (unsigned)vr, value);
                return Error;
            }
            M(ratio)[vr - vr_ratio_1] = value;
            return OK;
        case vr_eta:
            if (!isParameterSettable(comp)) {
                return refuseParameter(comp, vr, "eta");
            }
            if (!(value > 0.0 && value <= 1.0)) {
                logError(comp, "parameter eta (value reference %u) = %g is invalid: expected 0 < eta <= 1",
                         (unsigned)vr, value);
                return Error;
            }
            M(eta) = value;
            return OK;
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    /* algebraic: nothing to integrate */
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}
