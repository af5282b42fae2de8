/*
 * Engine: quasi-steady fuel-flow delta of one turbofan caused by the systems' off-takes,
 * along the mission (docs/data.md §5.2, §9.1):
 *   tsfc_op     = mdot_fuel_base / thrust          (tsfc when thrust or base is 0)
 *   idle_weight = clamp((throttle_approach - throttle) / (throttle_approach - throttle_idle), 0, 1)
 *   k_P_op      = k_P + (k_P_idle - k_P) * idle_weight
 *   k_B_op      = k_B * thrust / F_ref * (1 + (bleed_hp_factor - 1) * idle_weight)
 *   mdot_fuel_shaft = tsfc_op * k_P_op * P_shaft
 *   mdot_fuel_bleed = tsfc_op * k_B_op * mdot_bleed
 *   mdot_fuel_ram   = tsfc_op * (1 - idle_weight) * D_ram
 *   mdot_fuel_delta = mdot_fuel_shaft + mdot_fuel_bleed + mdot_fuel_ram
 *   mdot_fuel       = mdot_fuel_base + mdot_fuel_delta
 *   fuel_delta_rel  = mdot_fuel_delta / mdot_fuel_base   (0 when mdot_fuel_base == 0)
 *   dmdot_dmass     = (1 - idle_weight) * mdot_fuel_base / m_aircraft   (0 when m_aircraft == 0)
 *   omega_out       = omega_spool
 *   m_fuel_delta(t_k + h) = m_fuel_delta(t_k) + mdot_fuel_delta(t_k) * h
 * The integral is exact for inputs held constant over each communication step.
 */
#include "component.h"

void setStartValues(ModelInstance *comp) {
    M(P_shaft) = 0.0;
    M(mdot_bleed) = 0.0;
    M(mdot_fuel_base) = 0.3425; /* CFM56-5B4 cruise, docs/data.md §5.1 */
    M(omega_spool) = 0.0;
    M(thrust) = 22240.0;    /* N, CFM56-5B4 cruise thrust, docs/data.md §5.1 */
    M(throttle) = 1.0;      /* at or above the approach setting: no idle correction */
    M(D_ram) = 0.0;
    M(m_aircraft) = 64000.0; /* kg, A320 short-haul take-off mass, docs/data.md §9.3 */
    M(m_fuel_delta) = 0.0;
    M(tsfc) = 1.54e-5;  /* kg/(N.s), CFM56-5B4 cruise SFC, docs/data.md §5.1 */
    M(k_P) = 0.002;     /* N/W, Scholz et al. 2013, docs/data.md §5.2 */
    M(k_B) = 745.0;     /* N/(kg/s), 3.35 %/(kg/s) x 22.24 kN, docs/data.md §5.2 */
    M(k_P_idle) = 0.003; /* N/W, top of the §5.2 range ("higher at idle"), docs/data.md §9.1 */
    M(bleed_hp_factor) = 1.8; /* HP (9th) over IP (5th) stage enthalpy rise, docs/data.md §9.1 */
    M(throttle_idle) = 0.07;     /* ICAO idle setting, docs/data.md §6.1 */
    M(throttle_approach) = 0.30; /* ICAO approach setting, docs/data.md §6.1 */
    M(F_ref) = 22240.0;          /* N, thrust at which k_B holds, docs/data.md §5.2 */
    M(mdot_fuel_delta) = 0.0;
    M(mdot_fuel) = M(mdot_fuel_base);
    M(fuel_delta_rel) = 0.0;
    M(omega_out) = 0.0;
    M(mdot_fuel_shaft) = 0.0;
    M(mdot_fuel_bleed) = 0.0;
    M(mdot_fuel_ram) = 0.0;
    M(dmdot_dmass) = 0.0;
    M(tsfc_op) = M(tsfc);
    M(idle_weight) = 0.0;
}

Status calculateValues(ModelInstance *comp) {
    double span = M(throttle_approach) - M(throttle_idle);
    double w, tsfc_op, k_p, k_b;
    if (span > 0.0) {
        w = (M(throttle_approach) - M(throttle)) / span;
    } else { /* throttle_idle was set at or above throttle_approach: a step at idle */
        w = M(throttle) <= M(throttle_idle) ? 1.0 : 0.0;
    }
    if (w < 0.0) w = 0.0;
    if (w > 1.0) w = 1.0;
    tsfc_op = (M(thrust) > 0.0 && M(mdot_fuel_base) > 0.0) ? M(mdot_fuel_base) / M(thrust) : M(tsfc);
    k_p = M(k_P) + (M(k_P_idle) - M(k_P)) * w;
    k_b = M(k_B) * (M(thrust) / M(F_ref)) * (1.0 + (M(bleed_hp_factor) - 1.0) * w);
    M(idle_weight) = w;
    M(tsfc_op) = tsfc_op;
    M(mdot_fuel_shaft) = tsfc_op * k_p * M(P_shaft);
    M(mdot_fuel_bleed) = tsfc_op * k_b * M(mdot_bleed);
    M(mdot_fuel_ram) = tsfc_op * (1.0 - w) * M(D_ram);
    M(mdot_fuel_delta) = M(mdot_fuel_shaft) + M(mdot_fuel_bleed) + M(mdot_fuel_ram);
    M(mdot_fuel) = M(mdot_fuel_base) + M(mdot_fuel_delta);
    M(fuel_delta_rel) = M(mdot_fuel_base) != 0.0 ? M(mdot_fuel_delta) / M(mdot_fuel_base) : 0.0;
    M(dmdot_dmass) = M(m_aircraft) > 0.0 ? (1.0 - w) * M(mdot_fuel_base) / M(m_aircraft) : 0.0;
    M(omega_out) = M(omega_spool);
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_P_shaft: *value = M(P_shaft); return OK;
        case vr_mdot_bleed: *value = M(mdot_bleed); return OK;
        case vr_mdot_fuel_base: *value = M(mdot_fuel_base); return OK;
        case vr_omega_spool: *value = M(omega_spool); return OK;
        case vr_mdot_fuel_delta: *value = M(mdot_fuel_delta); return OK;
        case vr_mdot_fuel: *value = M(mdot_fuel); return OK;
        case vr_fuel_delta_rel: *value = M(fuel_delta_rel); return OK;
        case vr_omega_out: *value = M(omega_out); return OK;
        case vr_m_fuel_delta: *value = M(m_fuel_delta); return OK;
        case vr_tsfc: *value = M(tsfc); return OK;
        case vr_k_P: *value = M(k_P); return OK;
        case vr_k_B: *value = M(k_B); return OK;
        case vr_thrust: *value = M(thrust); return OK;
        case vr_throttle: *value = M(throttle); return OK;
        case vr_D_ram: *value = M(D_ram); return OK;
        case vr_m_aircraft: *value = M(m_aircraft); return OK;
        case vr_mdot_fuel_shaft: *value = M(mdot_fuel_shaft); return OK;
        case vr_mdot_fuel_bleed: *value = M(mdot_fuel_bleed); return OK;
        case vr_mdot_fuel_ram: *value = M(mdot_fuel_ram); return OK;
        case vr_dmdot_dmass: *value = M(dmdot_dmass); return OK;
        case vr_tsfc_op: *value = M(tsfc_op); return OK;
        case vr_idle_weight: *value = M(idle_weight); return OK;
        case vr_k_P_idle: *value = M(k_P_idle); return OK;
        case vr_bleed_hp_factor: *value = M(bleed_hp_factor); return OK;
        case vr_throttle_idle: *value = M(throttle_idle); return OK;
        case vr_throttle_approach: *value = M(throttle_approach); return OK;
        case vr_F_ref: *value = M(F_ref); return OK;
    }
    return refuseUnknown(comp, vr);
}

/* Refuse a value below `minimum` for the named variable. */
static Status atLeast(ModelInstance *comp, ValueReference vr, const char *name, double value,
                      double minimum, const char *unit) {
    if (value < minimum) {
        logError(comp, "%s (value reference %u) = %g %s is invalid: expected >= %g %s", name,
                 (unsigned)vr, value, unit, minimum, unit);
        return Error;
    }
    return OK;
}

/* Refuse a value that is not strictly above `minimum`. */
static Status above(ModelInstance *comp, ValueReference vr, const char *name, double value,
                    double minimum, const char *unit) {
    if (!(value > minimum)) {
        logError(comp, "%s (value reference %u) = %g %s is invalid: expected > %g %s", name,
                 (unsigned)vr, value, unit, minimum, unit);
        return Error;
    }
    return OK;
}

/* An input that must be >= 0. */
static Status setNonNegative(ModelInstance *comp, ValueReference vr, const char *name,
                             double value, const char *unit, double *slot) {
    Status status = atLeast(comp, vr, name, value, 0.0, unit);
    if (status == OK) vibInput(comp, slot, value);
    return status;
}

/* A fixed parameter that must be >= minimum (strict: > minimum). */
static Status setParameter(ModelInstance *comp, ValueReference vr, const char *name,
                           double value, double minimum, int strict, const char *unit,
                           double *slot) {
    Status status;
    if (!isParameterSettable(comp)) return refuseParameter(comp, vr, name);
    status = strict ? above(comp, vr, name, value, minimum, unit)
                    : atLeast(comp, vr, name, value, minimum, unit);
    if (status == OK) *slot = value;
    return status;
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    Status status;
    switch (vr) {
        case vr_P_shaft:
            vibInput(comp, &M(P_shaft), value); /* negative: power fed back into the shaft */
            return OK;
        case vr_D_ram:
            vibInput(comp, &M(D_ram), value); /* negative: net thrust recovered by the systems' exits */
            return OK;
        case vr_mdot_bleed: return setNonNegative(comp, vr, "mdot_bleed", value, "kg/s", &M(mdot_bleed));
        case vr_mdot_fuel_base:
            return setNonNegative(comp, vr, "mdot_fuel_base", value, "kg/s", &M(mdot_fuel_base));
        case vr_omega_spool: return setNonNegative(comp, vr, "omega_spool", value, "rad/s", &M(omega_spool));
        case vr_thrust: return setNonNegative(comp, vr, "thrust", value, "N", &M(thrust));
        case vr_throttle: return setNonNegative(comp, vr, "throttle", value, "1", &M(throttle));
        case vr_m_aircraft: return setNonNegative(comp, vr, "m_aircraft", value, "kg", &M(m_aircraft));
        case vr_mdot_fuel_delta: return refuseOutput(comp, vr, "mdot_fuel_delta");
        case vr_mdot_fuel: return refuseOutput(comp, vr, "mdot_fuel");
        case vr_fuel_delta_rel: return refuseOutput(comp, vr, "fuel_delta_rel");
        case vr_omega_out: return refuseOutput(comp, vr, "omega_out");
        case vr_m_fuel_delta: return refuseOutput(comp, vr, "m_fuel_delta");
        case vr_mdot_fuel_shaft: return refuseOutput(comp, vr, "mdot_fuel_shaft");
        case vr_mdot_fuel_bleed: return refuseOutput(comp, vr, "mdot_fuel_bleed");
        case vr_mdot_fuel_ram: return refuseOutput(comp, vr, "mdot_fuel_ram");
        case vr_dmdot_dmass: return refuseOutput(comp, vr, "dmdot_dmass");
        case vr_tsfc_op: return refuseOutput(comp, vr, "tsfc_op");
        case vr_idle_weight: return refuseOutput(comp, vr, "idle_weight");
        case vr_tsfc: return setParameter(comp, vr, "tsfc", value, 0.0, 0, "kg/(N.s)", &M(tsfc));
        case vr_k_P: return setParameter(comp, vr, "k_P", value, 0.0, 0, "N/W", &M(k_P));
        case vr_k_B: return setParameter(comp, vr, "k_B", value, 0.0, 0, "N/(kg/s)", &M(k_B));
        case vr_k_P_idle: return setParameter(comp, vr, "k_P_idle", value, 0.0, 0, "N/W", &M(k_P_idle));
        case vr_bleed_hp_factor:
            return setParameter(comp, vr, "bleed_hp_factor", value, 1.0, 0, "1", &M(bleed_hp_factor));
        case vr_throttle_idle:
            return setParameter(comp, vr, "throttle_idle", value, 0.0, 0, "1", &M(throttle_idle));
        case vr_throttle_approach:
            status = setParameter(comp, vr, "throttle_approach", value, M(throttle_idle), 1, "1",
                                  &M(throttle_approach));
            return status;
        case vr_F_ref: return setParameter(comp, vr, "F_ref", value, 0.0, 1, "N", &M(F_ref));
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    (void)t;
    /* mdot_fuel_delta is current: the framework ran calculateValues for the inputs at t */
    M(m_fuel_delta) += M(mdot_fuel_delta) * h;
    return OK;
}
