/*
 * HydraulicPump: engine-driven pressure-compensated variable-displacement pump
 * (Eaton PV3-240-10 class, docs/data.md §2.1 and §2.3). Quasi-static and algebraic: the
 * compensator sets the pressure from the delivered flow, the swashplate strokes to deliver
 * Q_demand plus the case drain, and the shaft power follows from the mechanical efficiency
 * and a constant drag torque. Equations: README.md.
 */
#include <math.h>

#include "component.h"

void setStartValues(ModelInstance *comp) {
    M(Q_demand) = 0.0;
    M(omega) = 392.69908169872417; /* 3750 rpm */

    M(p_nom) = 20684271.879504;         /* 3000 psi */
    M(dp_droop) = 1034213.5939752;      /* 150 psi */
    M(Q_rated) = 0.002365882365;        /* 37.5 US gpm */
    M(D_max) = 6.259397372071792e-06;   /* 2.40 in3/rev */
    M(Q_case_nom) = 2.5e-5;             /* 1.5 L/min */
    M(eta_mech) = 0.90;
    M(tau_drag) = 2.5;
    M(omega_min) = 10.0;

    M(p_sys) = 0.0;
    M(P_hyd) = 0.0;
    M(P_shaft) = 0.0;
    M(tau_shaft) = 0.0;
    M(P_loss) = 0.0;
    M(Q_case) = 0.0;
    M(stroke) = 0.0;
    M(eta_pump) = 0.0;
}

Status calculateValues(ModelInstance *comp) {
    double p, q_disp;

    if (!(M(omega) >= M(omega_min))) {
        logError(comp, "%s: input omega = %.6g rad/s is below omega_min = %.6g rad/s "
                 "(P_shaft/omega undefined: is the engine running?)",
                 comp->instanceName, M(omega), M(omega_min));
        return Error;
    }
    if (!(M(Q_demand) >= 0.0)) {
        logError(comp, "%s: input Q_demand = %.6g m3/s is negative: a pump only delivers flow",
                 comp->instanceName, M(Q_demand));
        return Error;
    }
    /* compensator with linear droop, pressure cannot go below zero */
    p = fmax(M(p_nom) - M(dp_droop) * M(Q_demand) / M(Q_rated), 0.0);
    /* laminar case drain: proportional to pressure */
    M(Q_case) = M(Q_case_nom) * p / M(p_nom);
    q_disp = M(Q_demand) + M(Q_case);

    M(p_sys) = p;
    M(P_hyd) = p * M(Q_demand);
    /* displacement power through the mechanical efficiency, plus constant drag torque */
    M(P_shaft) = p * q_disp / M(eta_mech) + M(tau_drag) * M(omega);
    M(tau_shaft) = M(P_shaft) / M(omega);
    M(P_loss) = M(P_shaft) - M(P_hyd);
    M(stroke) = q_disp / (M(D_max) * M(omega));
    M(eta_pump) = M(P_shaft) > 0.0 ? M(P_hyd) / M(P_shaft) : 0.0;
    return OK;
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double *value) {
    switch (vr) {
        case vr_Q_demand: *value = M(Q_demand); return OK;
        case vr_omega: *value = M(omega); return OK;
        case vr_p_sys: *value = M(p_sys); return OK;
        case vr_P_hyd: *value = M(P_hyd); return OK;
        case vr_P_shaft: *value = M(P_shaft); return OK;
        case vr_tau_shaft: *value = M(tau_shaft); return OK;
        case vr_P_loss: *value = M(P_loss); return OK;
        case vr_Q_case: *value = M(Q_case); return OK;
        case vr_stroke: *value = M(stroke); return OK;
        case vr_eta_pump: *value = M(eta_pump); return OK;
        case vr_p_nom: *value = M(p_nom); return OK;
        case vr_dp_droop: *value = M(dp_droop); return OK;
        case vr_Q_rated: *value = M(Q_rated); return OK;
        case vr_D_max: *value = M(D_max); return OK;
        case vr_Q_case_nom: *value = M(Q_case_nom); return OK;
        case vr_eta_mech: *value = M(eta_mech); return OK;
        case vr_tau_drag: *value = M(tau_drag); return OK;
        case vr_omega_min: *value = M(omega_min); return OK;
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
        case vr_Q_demand: vibInput(comp, &M(Q_demand), value); return OK;
        case vr_omega: vibInput(comp, &M(omega), value); return OK;
        case vr_p_nom: return setParameter(comp, vr, &M(p_nom), value, 0.0, 1, HUGE_VAL);
        case vr_dp_droop: return setParameter(comp, vr, &M(dp_droop), value, 0.0, 0, HUGE_VAL);
        case vr_Q_rated: return setParameter(comp, vr, &M(Q_rated), value, 0.0, 1, HUGE_VAL);
        case vr_D_max: return setParameter(comp, vr, &M(D_max), value, 0.0, 1, HUGE_VAL);
        case vr_Q_case_nom: return setParameter(comp, vr, &M(Q_case_nom), value, 0.0, 0, HUGE_VAL);
        case vr_eta_mech: return setParameter(comp, vr, &M(eta_mech), value, 0.0, 1, 1.0);
        case vr_tau_drag: return setParameter(comp, vr, &M(tau_drag), value, 0.0, 0, HUGE_VAL);
        case vr_omega_min: return setParameter(comp, vr, &M(omega_min), value, 0.0, 1, HUGE_VAL);
        case vr_p_sys:
        case vr_P_hyd:
        case vr_P_shaft:
        case vr_tau_shaft:
        case vr_P_loss:
        case vr_Q_case:
        case vr_stroke:
        case vr_eta_pump:
            return refuseOutput(comp, vr, vrName(vr));
    }
    return refuseUnknown(comp, vr);
}

Status doStep(ModelInstance *comp, double t, double h) {
    /* quasi-static model: no state to advance */
    (void)comp;
    (void)t;
    (void)h;
    return OK;
}
