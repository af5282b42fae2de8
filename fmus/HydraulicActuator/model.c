/*
 * HydraulicActuator: inverse servo-hydraulic actuator (A320 aileron by default, docs/data.md
 * §1.1 and §2.1). A symmetric ram drives the surface through a crank lever of arm r_arm; the
 * rod line is perpendicular to the lever at phi = phi_0. The servo valve meters supply flow
 * A*|v_rod| whatever the load direction, plus laminar internal leakage. Algebraic.
 * Equations: README.md.
 */
#include <math.h>

#include "component.h"

void setStartValues(ModelInstance *comp) {
    M(phi) = 0.0;
    M(phi_dot) = 0.0;
    M(phi_ddot) = 0.0;
    M(tau_load) = 0.0;
    M(p_sys) = 20684271.879504; /* 3000 psi */

    M(r_arm) = 0.0525;
    M(A_piston) = 22.7e-4;
    M(Q_leak_nom) = 5.0e-6;
    M(p_nom) = 20684271.879504;
    M(m_rod) = 1.5;
    M(J_surface) = 2.76;
    M(phi_0) = 0.0;
    M(phi_max) = 1.3962634015954636; /* 80 deg */

    M(Q) = 0.0;
    M(P_hyd) = 0.0;
    M(F_rod) = 0.0;
    M(v_rod) = 0.0;
    M(x_rod) = 0.0;
    M(a_rod) = 0.0;
    M(F_piston) = 0.0;
    M(dp_load) = 0.0;
    M(P_mech) = 0.0;
    M(Q_leak) = 0.0;
    M(kinematics_stale) = 1;
}

Status calculateValues(ModelInstance *comp) {
    const double theta = M(phi) - M(phi_0);
    const double r = M(r_arm);
    double c, s, tau_s;

    if (!(fabs(theta) <= M(phi_max))) {
        logError(comp, "%s: input phi = %.6g rad is %.6g rad from phi_0 = %.6g rad, beyond phi_max = %.6g rad "
                 "(the lever would be nearly parallel to the rod)",
                 comp->instanceName, M(phi), theta, M(phi_0), M(phi_max));
        return Error;
    }
    if (!(M(p_sys) >= 0.0)) {
        logError(comp, "%s: input p_sys = %.6g Pa is negative: expected a gauge pressure >= 0",
                 comp->instanceName, M(p_sys));
        return Error;
    }
    /* x_rod .. P_mech depend on everything but p_sys: computed again only after one of those
       was set (the same operations on the same values give the same bits) */
    if (M(kinematics_stale)) {
        c = cos(theta);
        s = sin(theta);

        /* crank kinematics x = r*sin(theta): v = r*cos*phi_dot, a = r*(cos*phi_ddot - sin*phi_dot^2) */
        M(x_rod) = r * s;
        M(v_rod) = r * c * M(phi_dot);
        M(a_rod) = r * (c * M(phi_ddot) - s * M(phi_dot) * M(phi_dot));

        /* statics through the lever: tau_s = F_rod * r * cos(theta), so F_rod*v_rod = tau_s*phi_dot */
        tau_s = M(tau_load) + M(J_surface) * M(phi_ddot);
        M(F_rod) = tau_s / (r * c);
        M(F_piston) = M(F_rod) + M(m_rod) * M(a_rod);
        M(dp_load) = M(F_piston) / M(A_piston);
        M(P_mech) = tau_s * M(phi_dot);
        M(kinematics_stale) = 0;
    }

    /* supply flow: metered A*|v| in both directions + laminar leakage */
    M(Q_leak) = M(Q_leak_nom) * M(p_sys) / M(p_nom);
    M(Q) = M(A_piston) * fabs(M(v_rod)) + M(Q_leak);
    M(P_hyd) = M(p_sys) * M(Q);
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_phi: *value = M(phi); return OK;
        case vr_phi_dot: *value = M(phi_dot); return OK;
        case vr_phi_ddot: *value = M(phi_ddot); return OK;
        case vr_tau_load: *value = M(tau_load); return OK;
        case vr_p_sys: *value = M(p_sys); return OK;
        case vr_Q: *value = M(Q); return OK;
        case vr_P_hyd: *value = M(P_hyd); return OK;
        case vr_F_rod: *value = M(F_rod); return OK;
        case vr_v_rod: *value = M(v_rod); return OK;
        case vr_x_rod: *value = M(x_rod); return OK;
        case vr_a_rod: *value = M(a_rod); return OK;
        case vr_F_piston: *value = M(F_piston); return OK;
        case vr_dp_load: *value = M(dp_load); return OK;
        case vr_P_mech: *value = M(P_mech); return OK;
        case vr_Q_leak: *value = M(Q_leak); return OK;
        case vr_r_arm: *value = M(r_arm); return OK;
        case vr_A_piston: *value = M(A_piston); return OK;
        case vr_Q_leak_nom: *value = M(Q_leak_nom); return OK;
        case vr_p_nom: *value = M(p_nom); return OK;
        case vr_m_rod: *value = M(m_rod); return OK;
        case vr_J_surface: *value = M(J_surface); return OK;
        case vr_phi_0: *value = M(phi_0); return OK;
        case vr_phi_max: *value = M(phi_max); return OK;
    }
    return refuseUnknown(comp, vr);
}

/* Store a parameter after checking the mode and lo <= value <= hi (lo excluded if lo_open). */
static Status setParameter(ModelInstance *comp, ValueReference vr, double *field, double value,
                           double lo, int lo_open, double hi) {
    return setParameterInRange(comp, vr, vrName(vr), vrUnit(vr), field, value, lo, lo_open, hi);
}

/* A kinematic input (everything but p_sys): the kinematics are stale once its bits change. */
static Status setKinematic(ModelInstance *comp, double *field, double value) {
    if (vibInput(comp, field, value)) {
        M(kinematics_stale) = 1;
    }
    return OK;
}

Status setFloat64(ModelInstance *comp, ValueReference vr, double value) {
    switch (vr) {
        case vr_phi: return setKinematic(comp, &M(phi), value);
        case vr_phi_dot: return setKinematic(comp, &M(phi_dot), value);
        case vr_phi_ddot: return setKinematic(comp, &M(phi_ddot), value);
        case vr_tau_load: return setKinematic(comp, &M(tau_load), value);
        case vr_p_sys: vibInput(comp, &M(p_sys), value); return OK;
        default: break;
    }
    /* parameters (and refused outputs / unknowns): the kinematics are recomputed */
    M(kinematics_stale) = 1;
    switch (vr) {
        case vr_phi:
        case vr_phi_dot:
        case vr_phi_ddot:
        case vr_tau_load:
        case vr_p_sys:
            return OK; /* handled above */
        case vr_r_arm: return setParameter(comp, vr, &M(r_arm), value, 0.0, 1, HUGE_VAL);
        case vr_A_piston: return setParameter(comp, vr, &M(A_piston), value, 0.0, 1, HUGE_VAL);
        case vr_Q_leak_nom: return setParameter(comp, vr, &M(Q_leak_nom), value, 0.0, 0, HUGE_VAL);
        case vr_p_nom: return setParameter(comp, vr, &M(p_nom), value, 0.0, 1, HUGE_VAL);
        case vr_m_rod: return setParameter(comp, vr, &M(m_rod), value, 0.0, 0, HUGE_VAL);
        case vr_J_surface: return setParameter(comp, vr, &M(J_surface), value, 0.0, 0, HUGE_VAL);
        case vr_phi_0: return setParameter(comp, vr, &M(phi_0), value, -3.2, 0, 3.2);
        /* < pi/2: cos(phi - phi_0) must stay away from zero */
        case vr_phi_max: return setParameter(comp, vr, &M(phi_max), value, 0.0, 1, 1.5);
        case vr_Q:
        case vr_P_hyd:
        case vr_F_rod:
        case vr_v_rod:
        case vr_x_rod:
        case vr_a_rod:
        case vr_F_piston:
        case vr_dp_load:
        case vr_P_mech:
        case vr_Q_leak:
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
