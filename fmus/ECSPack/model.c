/*
 * ECSPack: conventional bleed-air ECS pack (A320 class, docs/data.md §4.1 and §4.2). The pack
 * flow control valve schedules flow_factor (LO/NORM/HI) times the fresh-air demand; hot trim
 * air is tapped upstream of the pack on top of it. Also usable as a pneumatic wing anti-ice
 * load (flow_factor 1, trim_fraction 0). Algebraic. Equations: README.md.
 */
#include <math.h>

#include "component.h"

/* ISA temperature (ISO 2533), as in fmus/ElectricECS */
#define ISA_T0 288.15       /* K */
#define ISA_LAPSE 0.0065    /* K/m, troposphere */
#define ISA_H_TROPO 11000.0 /* m */
#define ISA_T_TROPO 216.65  /* K */
#define ISA_H_MIN -500.0    /* m */
#define ISA_H_MAX 20000.0   /* m, top of the isothermal layer */

void setStartValues(ModelInstance *comp) {
    M(mdot_demand) = 0.0;

    M(flow_factor) = 1.0;
    M(trim_fraction) = 0.025;
    M(cp_air) = 1005.0;
    M(T_bleed) = 473.15;
    M(dT_isa) = 0.0;
    M(altitude) = 0.0;
    M(T_amb) = ISA_T0;

    M(mdot_bleed) = 0.0;
    M(P_pneu) = 0.0;
    M(mdot_trim) = 0.0;
}

Status calculateValues(ModelInstance *comp) {
    double mdot_pack;

    if (!(M(mdot_demand) >= 0.0)) {
        logError(comp, "%s: input mdot_demand = %.6g kg/s is negative: expected a flow >= 0",
                 comp->instanceName, M(mdot_demand));
        return Error;
    }
    if (!(M(altitude) >= ISA_H_MIN && M(altitude) <= ISA_H_MAX)) {
        logError(comp, "%s: input altitude = %.6g m is outside the ISA model range [%g, %g] m",
                 comp->instanceName, M(altitude), ISA_H_MIN, ISA_H_MAX);
        return Error;
    }
    M(T_amb) = (M(altitude) < ISA_H_TROPO ? ISA_T0 - ISA_LAPSE * M(altitude) : ISA_T_TROPO) + M(dT_isa);
    mdot_pack = M(flow_factor) * M(mdot_demand);
    M(mdot_trim) = M(trim_fraction) * mdot_pack;
    M(mdot_bleed) = mdot_pack + M(mdot_trim);
    /* bookkeeping only: enthalpy of the bleed above ambient (docs/data.md §4.2) */
    M(P_pneu) = M(mdot_bleed) * M(cp_air) * (M(T_bleed) - M(T_amb));
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_mdot_demand: *value = M(mdot_demand); return OK;
        case vr_mdot_bleed: *value = M(mdot_bleed); return OK;
        case vr_P_pneu: *value = M(P_pneu); return OK;
        case vr_mdot_trim: *value = M(mdot_trim); return OK;
        case vr_flow_factor: *value = M(flow_factor); return OK;
        case vr_trim_fraction: *value = M(trim_fraction); return OK;
        case vr_cp_air: *value = M(cp_air); return OK;
        case vr_T_bleed: *value = M(T_bleed); return OK;
        case vr_dT_isa: *value = M(dT_isa); return OK;
        case vr_altitude: *value = M(altitude); return OK;
        case vr_T_amb: *value = M(T_amb); return OK;
    }
    return refuseUnknown(comp, vr);
}

/* Store a parameter after checking the mode and lo <= value <= hi (lo excluded if lo_open). */
static Status setParameter(ModelInstance *comp, ValueReference vr, double *field, double value,
                           double lo, int lo_open, double hi) {
    return setParameterInRange(comp, vr, vrName(vr), vrUnit(vr), field, value, lo, lo_open, hi);
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_mdot_demand: vibInput(comp, &M(mdot_demand), value); return OK;
        case vr_flow_factor: return setParameter(comp, vr, &M(flow_factor), value, 0.0, 1, 2.0);
        case vr_trim_fraction: return setParameter(comp, vr, &M(trim_fraction), value, 0.0, 0, 1.0);
        case vr_cp_air: return setParameter(comp, vr, &M(cp_air), value, 0.0, 1, HUGE_VAL);
        case vr_T_bleed: return setParameter(comp, vr, &M(T_bleed), value, 0.0, 1, HUGE_VAL);
        case vr_dT_isa: return setParameter(comp, vr, &M(dT_isa), value, -100.0, 0, 100.0);
        case vr_altitude: vibInput(comp, &M(altitude), value); return OK;
        case vr_mdot_bleed:
        case vr_P_pneu:
        case vr_mdot_trim:
        case vr_T_amb:
            return refuseOutput(comp, vr, vrName(vr));
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    /* algebraic model: no state to advance */
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}
