/*
 * ElectricLoad, algebraic (ZIP-type load without the current term):
 *   r     = V_bus / V_nom
 *   P_el  = P_demand * ((1 - k_Z) + k_Z * r * r)   (constant power / constant impedance mix)
 *   I_bus = P_el / V_bus
 * V_bus < V_min is refused with an Error naming V_bus and the instance.
 */
#include "component.h"

void setStartValues(ModelInstance *comp) {
    M(P_demand) = 0.0;
    M(V_bus) = 270.0;
    M(V_nom) = 270.0; /* 270 V DC bus, docs/data.md §3.1 */
    M(k_Z) = 0.0;     /* pure constant power (regulated power electronics) */
    M(V_min) = 50.0;
    M(P_el) = 0.0;
    M(I_bus) = 0.0;
}

Status calculateValues(ModelInstance *comp) {
    double r;
    if (M(V_bus) < M(V_min)) {
        logError(comp, "instance %s: V_bus = %g V is below V_min = %g V", comp->instanceName,
                 M(V_bus), M(V_min));
        return Error;
    }
    if (M(k_Z) == 0.0 && M(V_bus) <= M(V_nom) * 1e300) {
        /* constant power (the default): r = V_bus/V_nom > 0 is finite here, so
           (1 - 0) + (0*r)*r is 1.0 exactly and P_el = P_demand * 1.0 = P_demand; the same
           bits without the division (an algebraic loop calls this again at every iterate) */
        M(P_el) = M(P_demand);
    } else {
        r = M(V_bus) / M(V_nom);
        M(P_el) = M(P_demand) * ((1.0 - M(k_Z)) + M(k_Z) * r * r);
    }
    M(I_bus) = M(P_el) / M(V_bus);
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_P_demand: *value = M(P_demand); return OK;
        case vr_V_bus: *value = M(V_bus); return OK;
        case vr_P_el: *value = M(P_el); return OK;
        case vr_I_bus: *value = M(I_bus); return OK;
        case vr_V_nom: *value = M(V_nom); return OK;
        case vr_k_Z: *value = M(k_Z); return OK;
        case vr_V_min: *value = M(V_min); return OK;
    }
    return refuseUnknown(comp, vr);
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_P_demand: vibInput(comp, &M(P_demand), value); return OK; /* < 0: the load feeds the bus */
        case vr_V_bus: vibInput(comp, &M(V_bus), value); return OK;      /* checked against V_min on use */
        case vr_P_el: return refuseOutput(comp, vr, "P_el");
        case vr_I_bus: return refuseOutput(comp, vr, "I_bus");
        case vr_V_nom:
            if (!isParameterSettable(comp)) return refuseParameter(comp, vr, "V_nom");
            if (!(value > 0.0)) {
                logError(comp, "parameter V_nom (value reference %u) = %g V is invalid: expected > 0 V",
                         (unsigned)vr, value);
                return Error;
            }
            M(V_nom) = value;
            return OK;
        case vr_k_Z:
            if (!isParameterSettable(comp)) return refuseParameter(comp, vr, "k_Z");
            if (!(value >= 0.0 && value <= 1.0)) {
                logError(comp, "parameter k_Z (value reference %u) = %g is invalid: expected 0 <= k_Z <= 1",
                         (unsigned)vr, value);
                return Error;
            }
            M(k_Z) = value;
            return OK;
        case vr_V_min:
            if (!isParameterSettable(comp)) return refuseParameter(comp, vr, "V_min");
            if (!(value > 0.0)) {
                logError(comp, "parameter V_min (value reference %u) = %g V is invalid: expected > 0 V",
                         (unsigned)vr, value);
                return Error;
            }
            M(V_min) = value;
            return OK;
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    /* algebraic: nothing to integrate; calculateValues already checked V_bus at t */
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}
