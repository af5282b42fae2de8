/*
 * Generator (DC 270 V with GCU), algebraic:
 *   V_bus     = V_ref - R_source * I_load        (regulated voltage with droop)
 *   P_el      = V_bus * I_load                   (delivered to the bus)
 *   P_loss    = P_0 + k_loss * P_el^2            (docs/data.md §3.2: eta = P/(P + P0 + k P^2))
 *   P_shaft   = P_el + P_loss
 *   tau_shaft = P_shaft / omega
 * Refused operating points (Error): omega < omega_min, V_bus <= 0 (current beyond the
 * short-circuit current V_ref / R_source).
 */
#include "component.h"

void setStartValues(ModelInstance *comp) {
    M(I_load) = 0.0;
    M(omega) = 1000.0;
    M(V_ref) = 270.0;
    M(R_source) = 0.0243;                  /* 3 % droop (8.1 V) at 333.3 A = 90 kW / 270 V */
    M(P_0) = 6000.0;                       /* docs/data.md §3.2, 90 kVA IDG */
    M(k_loss) = 1.4880952380952381e-06;    /* 1/672000 W: eta(72 kW) = 0.84, docs/data.md §3.2 */
    M(omega_min) = 50.0;
    M(V_bus) = M(V_ref);
    M(P_el) = 0.0;
    M(P_loss) = M(P_0);
    M(P_shaft) = M(P_0);
    M(tau_shaft) = M(P_0) / M(omega);
}

Status calculateValues(ModelInstance *comp) {
    if (M(omega) < M(omega_min)) {
        logError(comp, "instance %s: omega = %g rad/s is below omega_min = %g rad/s",
                 comp->instanceName, M(omega), M(omega_min));
        return Error;
    }
    M(V_bus) = M(V_ref) - M(R_source) * M(I_load);
    if (M(V_bus) <= 0.0) {
        logError(comp,
                 "instance %s: I_load = %g A gives V_bus = %g V <= 0 (short-circuit current "
                 "V_ref/R_source = %g A)",
                 comp->instanceName, M(I_load), M(V_bus), M(V_ref) / M(R_source));
        return Error;
    }
    M(P_el) = M(V_bus) * M(I_load);
    M(P_loss) = M(P_0) + M(k_loss) * M(P_el) * M(P_el);
    M(P_shaft) = M(P_el) + M(P_loss);
    M(tau_shaft) = M(P_shaft) / M(omega);
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_I_load: *value = M(I_load); return OK;
        case vr_omega: *value = M(omega); return OK;
        case vr_V_bus: *value = M(V_bus); return OK;
        case vr_P_el: *value = M(P_el); return OK;
        case vr_P_loss: *value = M(P_loss); return OK;
        case vr_P_shaft: *value = M(P_shaft); return OK;
        case vr_tau_shaft: *value = M(tau_shaft); return OK;
        case vr_V_ref: *value = M(V_ref); return OK;
        case vr_R_source: *value = M(R_source); return OK;
        case vr_P_0: *value = M(P_0); return OK;
        case vr_k_loss: *value = M(k_loss); return OK;
        case vr_omega_min: *value = M(omega_min); return OK;
    }
    return refuseUnknown(comp, vr);
}

/* Set a parameter that must satisfy value > minimum (strict) or value >= minimum. */
static Status setParameter(ModelInstance *comp, ValueReference vr, const char *name,
                           const char *unit, double *target, double value, double minimum,
                           bool strict) {
    if (!isParameterSettable(comp)) {
        return refuseParameter(comp, vr, name);
    }
    if (strict ? !(value > minimum) : !(value >= minimum)) {
        logError(comp, "parameter %s (value reference %u) = %g %s is invalid: expected %s %g %s",
                 name, (unsigned)vr, value, unit, strict ? ">" : ">=", minimum, unit);
        return Error;
    }
    *target = value;
    return OK;
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_I_load: vibInput(comp, &M(I_load), value); return OK;
        case vr_omega: vibInput(comp, &M(omega), value); return OK;
        case vr_V_bus: return refuseOutput(comp, vr, "V_bus");
        case vr_P_el: return refuseOutput(comp, vr, "P_el");
        case vr_P_loss: return refuseOutput(comp, vr, "P_loss");
        case vr_P_shaft: return refuseOutput(comp, vr, "P_shaft");
        case vr_tau_shaft: return refuseOutput(comp, vr, "tau_shaft");
        case vr_V_ref: return setParameter(comp, vr, "V_ref", "V", &M(V_ref), value, 0.0, true);
        case vr_R_source:
            return setParameter(comp, vr, "R_source", "Ohm", &M(R_source), value, 0.0, false);
        case vr_P_0: return setParameter(comp, vr, "P_0", "W", &M(P_0), value, 0.0, false);
        case vr_k_loss:
            return setParameter(comp, vr, "k_loss", "1/W", &M(k_loss), value, 0.0, false);
        case vr_omega_min:
            return setParameter(comp, vr, "omega_min", "rad/s", &M(omega_min), value, 0.0, true);
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    /* algebraic: nothing to integrate; calculateValues already checked omega at t */
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}
