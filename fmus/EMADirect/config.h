/* EMADirect: generated layout (value references, ModelData); see README.md. */
#ifndef EMADIRECT_CONFIG_H
#define EMADIRECT_CONFIG_H

#define MODEL_IDENTIFIER EMADirect
#define INSTANTIATION_TOKEN "{b151a818-6dfc-49ae-8163-abce54bf3d56}"
/* value references 1..37 are ModelData's first 37 doubles, read by the framework */
#define VIB_VR_IS_INDEX 37
#define VIB_VR_LAST_FIELD start_at_demand

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_phi_demand = 1, /* input [rad] */
    vr_tau_load = 2, /* input [N.m] */
    vr_V_bus = 3, /* input [V] */
    vr_phi = 4, /* output [rad] */
    vr_phi_dot = 5, /* output [rad/s] */
    vr_I_bus = 6, /* output [A] */
    vr_I_motor = 7, /* output [A] */
    vr_P_el = 8, /* output [W] */
    vr_tracking_error = 9, /* output [rad] */
    vr_phi_ddot = 10, /* output [rad/s2] */
    vr_omega_motor = 11, /* output [rad/s] */
    vr_tau_motor = 12, /* output [N.m] */
    vr_P_mech = 13, /* output [W] */
    vr_V_motor = 14, /* output [V] */
    vr_E_el = 15, /* output [J] */
    vr_E_mech = 16, /* output [J] */
    vr_E_dissipated = 17, /* output [J] */
    vr_P_dissipated = 18, /* output [W] */
    vr_current_limited = 19, /* output [1] */
    vr_N = 20, /* parameter [1] */
    vr_J_motor = 21, /* parameter [kg.m2] */
    vr_J_surface = 22, /* parameter [kg.m2] */
    vr_eta_fwd = 23, /* parameter [1] */
    vr_eta_back = 24, /* parameter [1] */
    vr_K_t = 25, /* parameter [N.m/A] */
    vr_R_phase = 26, /* parameter [Ohm] */
    vr_eta_inv = 27, /* parameter [1] */
    vr_P_idle = 28, /* parameter [W] */
    vr_regen = 29, /* parameter [1] */
    vr_V_min = 30, /* parameter [V] */
    vr_Kp = 31, /* parameter [A/rad] */
    vr_Ki = 32, /* parameter [A/(rad.s)] */
    vr_Kd = 33, /* parameter [A.s/rad] */
    vr_I_max = 34, /* parameter [A] */
    vr_phi_start = 35, /* parameter [rad] */
    vr_dt_max = 36, /* parameter [s] */
    vr_start_at_demand = 37 /* parameter [1] */
} ValueReference;

typedef struct {
    double phi_demand; /* input [rad] */
    double tau_load; /* input [N.m] */
    double V_bus; /* input [V] */
    double phi; /* output [rad] */
    double phi_dot; /* output [rad/s] */
    double I_bus; /* output [A] */
    double I_motor; /* output [A] */
    double P_el; /* output [W] */
    double tracking_error; /* output [rad] */
    double phi_ddot; /* output [rad/s2] */
    double omega_motor; /* output [rad/s] */
    double tau_motor; /* output [N.m] */
    double P_mech; /* output [W] */
    double V_motor; /* output [V] */
    double E_el; /* output [J] */
    double E_mech; /* output [J] */
    double E_dissipated; /* output [J] */
    double P_dissipated; /* output [W] */
    double current_limited; /* output [1] */
    double N; /* parameter [1] */
    double J_motor; /* parameter [kg.m2] */
    double J_surface; /* parameter [kg.m2] */
    double eta_fwd; /* parameter [1] */
    double eta_back; /* parameter [1] */
    double K_t; /* parameter [N.m/A] */
    double R_phase; /* parameter [Ohm] */
    double eta_inv; /* parameter [1] */
    double P_idle; /* parameter [W] */
    double regen; /* parameter [1] */
    double V_min; /* parameter [V] */
    double Kp; /* parameter [A/rad] */
    double Ki; /* parameter [A/(rad.s)] */
    double Kd; /* parameter [A.s/rad] */
    double I_max; /* parameter [A] */
    double phi_start; /* parameter [rad] */
    double dt_max; /* parameter [s] */
    double start_at_demand; /* parameter [1] */
    double z; /* state: integral of the tracking error [rad.s] */
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_phi_demand: return "phi_demand";
        case vr_tau_load: return "tau_load";
        case vr_V_bus: return "V_bus";
        case vr_phi: return "phi";
        case vr_phi_dot: return "phi_dot";
        case vr_I_bus: return "I_bus";
        case vr_I_motor: return "I_motor";
        case vr_P_el: return "P_el";
        case vr_tracking_error: return "tracking_error";
        case vr_phi_ddot: return "phi_ddot";
        case vr_omega_motor: return "omega_motor";
        case vr_tau_motor: return "tau_motor";
        case vr_P_mech: return "P_mech";
        case vr_V_motor: return "V_motor";
        case vr_E_el: return "E_el";
        case vr_E_mech: return "E_mech";
        case vr_E_dissipated: return "E_dissipated";
        case vr_P_dissipated: return "P_dissipated";
        case vr_current_limited: return "current_limited";
        case vr_N: return "N";
        case vr_J_motor: return "J_motor";
        case vr_J_surface: return "J_surface";
        case vr_eta_fwd: return "eta_fwd";
        case vr_eta_back: return "eta_back";
        case vr_K_t: return "K_t";
        case vr_R_phase: return "R_phase";
        case vr_eta_inv: return "eta_inv";
        case vr_P_idle: return "P_idle";
        case vr_regen: return "regen";
        case vr_V_min: return "V_min";
        case vr_Kp: return "Kp";
        case vr_Ki: return "Ki";
        case vr_Kd: return "Kd";
        case vr_I_max: return "I_max";
        case vr_phi_start: return "phi_start";
        case vr_dt_max: return "dt_max";
        case vr_start_at_demand: return "start_at_demand";
    }
    return "(unknown)";
}

/* unit of a value reference, for error messages */
static inline const char *vrUnit(ValueReference vr) {
    switch (vr) {
        case vr_phi_demand: return "rad";
        case vr_tau_load: return "N.m";
        case vr_V_bus: return "V";
        case vr_phi: return "rad";
        case vr_phi_dot: return "rad/s";
        case vr_I_bus: return "A";
        case vr_I_motor: return "A";
        case vr_P_el: return "W";
        case vr_tracking_error: return "rad";
        case vr_phi_ddot: return "rad/s2";
        case vr_omega_motor: return "rad/s";
        case vr_tau_motor: return "N.m";
        case vr_P_mech: return "W";
        case vr_V_motor: return "V";
        case vr_E_el: return "J";
        case vr_E_mech: return "J";
        case vr_E_dissipated: return "J";
        case vr_P_dissipated: return "W";
        case vr_current_limited: return "1";
        case vr_N: return "1";
        case vr_J_motor: return "kg.m2";
        case vr_J_surface: return "kg.m2";
        case vr_eta_fwd: return "1";
        case vr_eta_back: return "1";
        case vr_K_t: return "N.m/A";
        case vr_R_phase: return "Ohm";
        case vr_eta_inv: return "1";
        case vr_P_idle: return "W";
        case vr_regen: return "1";
        case vr_V_min: return "V";
        case vr_Kp: return "A/rad";
        case vr_Ki: return "A/(rad.s)";
        case vr_Kd: return "A.s/rad";
        case vr_I_max: return "A";
        case vr_phi_start: return "rad";
        case vr_dt_max: return "s";
        case vr_start_at_demand: return "1";
    }
    return "";
}

#endif /* EMADIRECT_CONFIG_H */
